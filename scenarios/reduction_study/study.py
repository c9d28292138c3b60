"""How far can a thesis frame be reduced? Reduced structures against the full-FE reference.

For each case (a thesis frame, a thesis train, one speed at the resonance of the frame's
dominant deck mode, V = f_dom·L_f) the full-FE reference run is compared with runs of
the *same* equations on reduced structures (`fe_frame.solver.reference.run_reference` with
``reduced=``), so every difference is truncation error:

* ``first-n``: the first n normal modes, n = 1 … N;
* ``deck-share``: the modes whose deck-vertical energy share is ≥ 0.1;
* ``cut-off``: every mode up to f_EN = max(30 Hz, 1.5·f₁, f₃) (EN 1990 A2.4.4.2.1(4)P),
  up to κ·f_EN (the selection rule's band, κ = 1.94), and the thesis's "N + 1 modes" for an
  N-storey frame (§2.4.4);
* ``craig-bampton``: u_y of 3 or of all deck nodes as boundary + fixed-interface modes
  up to f_EN;
* ``component-modes``: one Craig–Bampton substructure per bay, fixed-interface modes up to
  f_EN or up to the rule's cut-off (`scenarios.reduction_study.cms`);
* ``static-correction``: the f_EN band or the first N + 1 modes, plus static residual
  vectors of the train's axle loads (`fe_frame.reduction.mode_selection`);
* ``rule``: `fe_frame.reduction.mode_selection.select` with its "modal" and "static-correction" methods.

Metrics (`fe_frame.reduction.error`): peak deck deflection, deck acceleration and
dynamic contact force (both low-pass filtered at f_EN), car-body acceleration. The
reference is also run at dt/2, which says how well the reference itself has converged
in each metric. Outputs (in ``--out``): ``report.md`` with tables and figures,
``errors.csv`` (one row per run), ``cases.json``, ``fronts_dofs.png`` and
``fronts_time.png`` (error against reduced DOFs and against CPU time),
``metric_convergence.png`` (each metric against the highest kept frequency) and
``storey_modes.png`` (the N + 1 claim).

Run ``python -m scenarios.reduction_study.study --out out/reduction`` (about 10 minutes on two
cores) or ``--quick`` (three cases, coarse grids, for tests).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import as_completed
from dataclasses import replace
from pathlib import Path

import numpy as np

from fe_frame.fem.modal import participation
from fe_frame.parallel import process_pool
from fe_frame.reduction.error import PassageMetrics, passage_metrics, relative_errors, worst_error
from fe_frame.results import Result
from fe_frame.solver.reference import run_reference
from fe_frame.time_grid import step_count
from fe_frame.vehicles.train import train_matrices
from scenarios.reduction_study.cases import CASES, QUICK_KEYS, StudyCase, case_by_key, train_label
from scenarios.reduction_study.report import write_report
from scenarios.reduction_study.result import ReductionStudyResult
from scenarios.reduction_study.variants import PreparedCase, prepare, variants

# --- running a case ---------------------------------------------------------------------


def _metrics(p: PreparedCase, result: Result) -> PassageMetrics:
    return passage_metrics(result, p.static_loads, filter_hz=p.selections["modal"].band.filter_hz)


def _timed(fn: Callable[[], object]) -> tuple[object, float]:
    """(result, CPU seconds of this process): on a shared machine wall time measures the neighbours."""
    t0 = time.process_time()
    out = fn()
    return out, time.process_time() - t0


def modal_contributions(p: PreparedCase, reference: Result) -> list[dict]:
    """Share of each kept mode in the peak deck deflection and filtered acceleration of the
    rule's modal model, at the deck point of the reference's peak deflection."""
    from fe_frame.post.filters import lowpass

    sel = p.selections["modal"]
    red = sel.reduced_model
    # The coordinates of the same run the rule's rows integrate (run_reference on ``red``).
    coords = run_reference(p.scenario, model=p.model, reduced=red, keep_coordinates=True).metadata.extras
    q, a = coords.coordinates, coords.coordinate_accelerations  # (r, n_t) each
    i_pk = int(np.argmax(np.max(np.abs(reference.displacement), axis=1)))
    x_pk = p.scenario.outputs[i_pk].deck_x
    row = red.deck_rows(x_pk)[0][0]  # (r,)
    w_k = row[:, None] * q
    dt = p.scenario.dt
    a_k = lowpass(row[:, None] * a, dt, sel.band.filter_hz)
    w_tot = float(np.max(np.abs(w_k.sum(0))))
    a_tot = float(np.max(np.abs(a_k.sum(0))))
    part = participation(p.model.mesh, p.model.system, p.modes_all)
    out = []
    for j, mode in enumerate(red.mode_numbers):
        out.append({
            "mode": int(mode), "f_hz": float(red.omega[j] / (2 * np.pi)),
            "deck_share": float(part.deck_vertical[mode - 1]),
            "deflection_share": float(np.max(np.abs(w_k[j])) / w_tot),
            "acceleration_share": float(np.max(np.abs(a_k[j])) / a_tot),
        })
    return out


def run_case(case: StudyCase, *, quick: bool = False, exudyn: bool = False) -> dict:
    """Every variant of ``case`` against its full-FE reference; a JSON-ready dict."""
    t_prep = time.perf_counter()
    p = prepare(case, quick=quick)
    t_prep = time.perf_counter() - t_prep
    sc, model = p.scenario, p.model
    ref, t_ref = _timed(lambda: run_reference(sc, model=model))
    m_ref = _metrics(p, ref)
    half, _ = _timed(lambda: run_reference(replace(sc, dt=sc.dt / 2), model=model))
    m_half = _metrics(p, half)
    dt_sensitivity = relative_errors(m_ref, m_half)
    rows = []
    for v in variants(p, quick=quick):
        res, t_run = _timed(lambda v=v: run_reference(sc, model=model, reduced=v.reduced))
        err = relative_errors(_metrics(p, res), m_ref)
        rows.append({
            "case": case.key, "family": v.family, "label": v.label, "n": v.reduced.n,
            "f_max_hz": float(v.reduced.omega.max() / (2 * np.pi)), "cpu_time_s": t_run,
            "time_ratio": t_run / t_ref, **{f"err_{k}": e for k, e in err.items()},
            "worst": worst_error(err),
        })
    exu_rows = _exudyn_rows(p, m_ref, t_ref) if exudyn else []
    band = p.selections["modal"].band
    return {
        "case": {**case.__dict__},
        "speed_m_s": sc.speed, "dt_s": sc.dt, "n_steps": step_count(sc.duration(model.deck.length), sc.dt),
        "n_free": model.system.dofs.n_free, "n_train_dofs": train_matrices(sc.train).n_z,
        "band": band.__dict__, "f_top_hz": p.f_top,
        "frequencies_hz": [float(x) for x in p.modes_all.frequencies_hz[:40]],
        "reference": {"metrics": m_ref.as_dict(), "cpu_time_s": t_ref, "dt_half_metrics": m_half.as_dict(),
                      "dt_sensitivity": dt_sensitivity},
        "selections": {
            k: {"n": s.n_modes, "rule": s.rule, "estimated_error": s.estimated_error,
                "static_residual": s.static_residual, "filter_leakage": s.filter_leakage,
                "mode_numbers": [int(x) for x in s.mode_numbers], "n_extra": s.n_extra,
                "max_frequency_hz": s.max_frequency_hz, "limited_by_time_step": s.limited_by_time_step}
            for k, s in p.selections.items()
        },
        "rows": rows,
        "exudyn": exu_rows,
        "modal_contributions": modal_contributions(p, ref),
        "prepare_time_s": t_prep,
    }


def _exudyn_rows(p: PreparedCase, m_ref: PassageMetrics, t_ref: float) -> list[dict]:
    """The rule's selections run by the Exudyn back end, if it can be imported."""
    try:
        from exudyn_models.backend import run_exudyn
    except ImportError:
        return []
    out = []
    for method, s in p.selections.items():
        res, t_run = _timed(lambda s=s: run_exudyn(p.scenario, model=p.model, reduced=s.reduced_model))
        err = relative_errors(_metrics(p, res), m_ref)
        out.append({"case": p.case.key, "family": "exudyn", "label": f"exudyn select({method})", "n": s.n_modes,
                    "cpu_time_s": t_run, "time_ratio": t_run / t_ref, **{f"err_{k}": e for k, e in err.items()},
                    "worst": worst_error(err)})
    return out


def _run_case_job(args: tuple[str, bool, bool]) -> dict:
    key, quick, exudyn = args
    return run_case(case_by_key(key), quick=quick, exudyn=exudyn)


# --- the study ------------------------------------------------------------------------

def run(
    out: str | Path | None = None,
    *,
    quick: bool = False,
    keys: Sequence[str] | None = None,
    processes: int | None = None,
    exudyn: bool = False,
    progress: bool = False,
) -> ReductionStudyResult:
    """Run the study; write the report, tables and figures to ``out`` if given.

    Parameters
    ----------
    out : path, optional
        Output directory (created).
    quick : bool
        The `QUICK_KEYS` cases with coarse grids (seconds per case), for tests.
    keys : sequence of str, optional
        Case keys to run (default: all, or the quick ones).
    processes : int, optional
        Worker processes (default: min(2, CPUs)); 1 runs in this process.
    exudyn : bool
        Also run the rule's selections on the Exudyn back end (skipped if it cannot be imported).
    progress : bool
        Print a line to stderr as each case finishes.
    """
    t0 = time.perf_counter()
    if keys is None:
        keys = QUICK_KEYS if quick else tuple(c.key for c in CASES)
    for k in keys:
        case_by_key(k)
    if processes is None:
        processes = min(2, os.cpu_count() or 1)
    jobs = [(k, quick, exudyn) for k in keys]
    done: dict[str, dict] = {}

    def report(r: dict) -> None:
        done[r["case"]["key"]] = r
        if progress:
            cpu = r["prepare_time_s"] + r["reference"]["cpu_time_s"] + sum(x["cpu_time_s"] for x in r["rows"])
            print(f"[{len(done)}/{len(jobs)}] {r['case']['key']}: {len(r['rows'])} runs, ~{cpu:.0f} CPU s",
                  file=sys.stderr, flush=True)

    if processes <= 1 or len(jobs) == 1:
        for j in jobs:
            report(_run_case_job(j))
    else:
        # Fresh (spawned) workers with one BLAS thread each: from r ≈ 100 OpenBLAS threads the
        # dense solve of a reduced step, and two workers on two cores then wait on each other
        # (measured 8.7 ms instead of 0.27 ms per 101×101 solve on a busy machine).
        with process_pool(processes, start_method="spawn") as pool:
            for fut in as_completed([pool.submit(_run_case_job, j) for j in jobs]):
                report(fut.result())
    results = [done[k] for k in keys]
    study = ReductionStudyResult(results, wall_time_s=time.perf_counter() - t0)
    if out is not None:
        study.files = write_report(study, Path(out))
    return study


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m scenarios.reduction_study.study", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/reduction_study", help="output directory (default: %(default)s)")
    ap.add_argument("--quick", action="store_true", help="three cases, coarse grids (for tests)")
    ap.add_argument("--cases", nargs="*", metavar="KEY", help="case keys (default: all); --list shows them")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    ap.add_argument("--processes", type=int, default=None, help="worker processes (default: min(2, CPUs))")
    ap.add_argument("--exudyn", action="store_true", help="also run the rule's selections on the Exudyn back end")
    args = ap.parse_args(argv)
    if args.list:
        for c in CASES:
            print(f"{c.key:28s} {c.structure:44s} {train_label(c.train, c.axle_loads):36s} {c.source}")
        return 0
    study = run(args.out, quick=args.quick, keys=args.cases, processes=args.processes, exudyn=args.exudyn,
                progress=True)
    print(f"{len(study.cases)} cases in {study.wall_time_s:.0f} s; report: {study.files.get('report')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
