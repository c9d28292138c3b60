"""How far can a thesis frame be reduced? Reduced structures against the full-FE reference.

For each case (a thesis frame, a thesis train, one speed at the resonance of the frame's
dominant deck mode, V = f_dom·L_f) the full-FE reference run is compared with runs of
the *same* equations on reduced structures (`fe_frame.solver.reference.run_reference` with
``reduced=``), so every difference is truncation error:

* ``first-n``: the first n normal modes, n = 1 … N;
* ``deck-share``: the modes whose deck-vertical energy share is ≥ 0.1;
* ``cut-off``: every mode up to f_EN = max(30 Hz, 1.5·f₁, f₃) (EN 1990 A2.4.4.2.1(4)P),
  up to 1.94·f_EN, and the thesis's "N + 1 modes" for an N-storey frame (§2.4.4);
* ``craig-bampton``: u_y of 3 or of all deck nodes as boundary + fixed-interface modes
  up to f_EN;
* ``component-modes``: one Craig–Bampton substructure per bay, fixed-interface modes up to
  f_EN or up to the rule's cut-off (`scenarios.reduction.cms`);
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

Run ``python -m scenarios.reduction.study --out out/reduction`` (about 10 minutes on two
cores) or ``--quick`` (three cases, coarse grids, for tests).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.modal import Modes, participation, solve_modes
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.reduction.error import PassageMetrics, passage_metrics, relative_errors, worst_error
from fe_frame.reduction.mode_selection import (
    STEPS_PER_PERIOD,
    ModeSelection,
    StaticLoadCases,
    craig_bampton_up_to,
    select,
    static_correction,
)
from fe_frame.reduction.reduced_model import ReducedModel, deck_boundary_dofs, modal_reduction
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.solver.coupled import CoupledSystem
from fe_frame.solver.integrators import INTEGRATORS
from fe_frame.solver.reference import run_reference
from fe_frame.solver.structure_operator import ReducedStructure
from fe_frame.structure.library import structure_by_name
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train, train_matrices
from scenarios.reduction.cms import cms_variants

#: The target of issue 7 on every metric [-].
TARGET = 0.005


# --- cases ------------------------------------------------------------------------------


@dataclass(frozen=True)
class StudyCase:
    """One frame, one train, one speed (found from the frame's dominant deck mode).

    Attributes
    ----------
    key : str
        Short name used in tables and file names.
    structure : str
        `fe_frame.structure.library` name.
    train : str
        "forces:<F>x<n>@<Lf>" (n forces F [N] every Lf [m]), "axle-forces:<vehicle>x<n>"
        (the vehicle's static axle loads as moving forces) or "<vehicle>x<n>" (named vehicles).
    resonance_length : float
        L_f [m]: the repeat length of the loads; V = f_dom·L_f (k = 1).
    damping : str
        "none", "rayleigh-<zeta>" (modes 1, 2) or "modal-<zeta>" (every mode).
    storeys : int
        N of the frame (for the N + 1 check).
    source : str
        Where the thesis uses this pairing.
    """

    key: str
    structure: str
    train: str
    resonance_length: float
    damping: str
    storeys: int
    source: str


def _cases() -> tuple[StudyCase, ...]:
    out = []
    # §2.3.1.3: 10 forces of 50 N on the 1 m steel frames; Lf of the thesis's first resonance.
    for n, lf in ((1, 0.72), (2, 1.1), (3, 1.28), (4, 1.28)):
        out.append(StudyCase(f"steel_{n}bay_forces", f"table_2_1_frame_{n}_bay", f"forces:50x10@{lf}", lf, "none", 1,
                             "§2.3.1.3 (10 forces, F = 50 N)"))
    # §2.4: forces F = 60822 N every 15 m (L = 0.5) on the 30 m storey frames, undamped.
    for n in range(1, 5):
        out.append(StudyCase(f"storey{n}_forces", f"table_2_3_storey_frame_{n}", "forces:60822x5@15", 15.0, "none", n,
                             "§2.4 (forces every 15 m)"))
    # §5.1: 26 m oscillators on the cracked 35 m bay frames, undamped.
    for n in range(1, 4):
        out.append(StudyCase(f"cracked{n}bay_oscillators", f"section_5_1_cracked_frame_{n}_bay",
                             "section_5_1_oscillatorx5", 26.0, "none", 1, "§5.1 (oscillators, crack at point 11)"))
    # §4.2: 10-DOF coaches on the viaducts, Rayleigh 2 %.
    for n in range(1, 4):
        out.append(StudyCase(f"viaduct{n}bay_coaches", f"table_4_2_viaduct_{n}_bay", "lou2005_coachx3", 23.5,
                             "rayleigh-0.02", 1, "§4.2 (10-DOF coaches)"))
    # §5.2: coaches on the cracked storey frames, modal damping 2 % on every mode.
    for n in range(1, 4):
        out.append(StudyCase(f"cracked{n}storey_coaches", f"section_5_2_cracked_storey_frame_{n}_storey",
                             "lou2005_coachx3", 23.5, "modal-0.02", n, "§5.2 (10-DOF coaches, crack at the top beam)"))
    # §4.1 and the other train models on the 3-bay viaduct.
    out.append(StudyCase("viaduct3bay_cars", "table_4_2_viaduct_3_bay", "yang1999_carx3", 25.0, "rayleigh-0.025", 1,
                         "§4.1 (4-DOF cars)"))
    out.append(StudyCase("viaduct3bay_axleforces", "table_4_2_viaduct_3_bay", "axle-forces:lou2005_coachx3", 23.5,
                         "rayleigh-0.02", 1, "§4.2 train as moving forces"))
    out.append(StudyCase("viaduct3bay_oscillators", "table_4_2_viaduct_3_bay", "section_5_1_oscillatorx5", 26.0,
                         "none", 1, "§5.1 oscillators on the §4.2 frame"))
    return tuple(out)


CASES: tuple[StudyCase, ...] = _cases()

#: The cases of ``--quick``: one of each family that runs in seconds.
QUICK_KEYS = ("storey2_forces", "cracked1bay_oscillators", "viaduct1bay_coaches")


def case_by_key(key: str) -> StudyCase:
    for c in CASES:
        if c.key == key:
            return c
    raise ValueError(f"case {key!r} is unknown; known: {', '.join(c.key for c in CASES)}")


def build_train(spec: str) -> Train:
    """The train of a `StudyCase.train` string."""
    if spec.startswith("forces:"):
        load_count, lf = spec[len("forces:"):].split("@")
        load, count = load_count.split("x")
        return Train.moving_forces([float(load)] * int(count), spacing=float(lf))
    if spec.startswith("axle-forces:"):
        name, count = spec[len("axle-forces:"):].rsplit("x", 1)
        tm = train_matrices(Train.of(vehicle_by_name(name), int(count)))
        return Train.moving_forces(list(tm.static_loads), positions=list(tm.wheel_s - tm.wheel_s.min()))
    name, count = spec.rsplit("x", 1)
    return Train.of(vehicle_by_name(name), int(count))


def build_damping(spec: str, n_free: int) -> Rayleigh | Modal | None:
    """The damping of a `StudyCase.damping` string; "modal-ζ" damps all ``n_free`` modes."""
    if spec == "none":
        return None
    kind, zeta = spec.split("-")
    if kind == "rayleigh":
        return Rayleigh(float(zeta), (1, 2))
    if kind == "modal":
        return Modal(float(zeta), n_free)
    raise ValueError(f"damping {spec!r} is unknown: use 'none', 'rayleigh-<zeta>' or 'modal-<zeta>'")


def deck_points(length: float, element: float) -> tuple[OutputPoint, ...]:
    """Vertical output points at the inner deck nodes and the element centres."""
    xs = np.union1d(np.arange(0.0, length + 1e-9, element), np.arange(element / 2, length, element))
    xs = xs[(xs > 1e-9) & (xs < length - 1e-9)]
    return tuple(OutputPoint(f"deck_{x:.4g}", deck_x=float(x)) for x in xs)


@dataclass
class PreparedCase:
    """A case made ready: model, scenario (speed and step fixed) and the rule's selections."""

    case: StudyCase
    model: StructureModel
    scenario: Scenario
    static_loads: np.ndarray
    selections: dict[str, ModeSelection]
    modes_all: Modes
    f_top: float


#: Highest frequency the study's time step must resolve, as a multiple of f_EN: the
#: sweeps reach 2.5·f_EN so that the error curves go past the rule's 1.94·f_EN.
SWEEP_SPAN = 2.5

#: The static vectors of the rule may reach this multiple of its band's cut-off at most:
#: on the 1 m steel frames they would otherwise reach 3 kHz and the time step 30 µs.
#: Beyond it the rule is capped (and the report says so).
STATIC_SPAN = 4.0


def prepare(case: StudyCase, *, quick: bool = False) -> PreparedCase:
    """Model, resonant speed, time step and the rule's selections of ``case``.

    The speed is V = f_dom·L_f (k = 1 of V = f·L_f/k), f_dom the mode carrying most of the
    static deck deflection under the train: the loads then repeat at that mode's period. The
    time step is the smaller of one deck element per step and 1/(10·f_top), f_top covering
    the sweeps (2.5·f_EN) and both rules' models, so every variant runs at the reference's dt.
    """
    structure = structure_by_name(case.structure)
    n_free = StructureModel.build(structure, None, n_modes=2).system.dofs.n_free
    damping = build_damping(case.damping, n_free)
    model = StructureModel.build(structure, damping, n_modes=20)
    train = build_train(case.train)
    points = deck_points(model.deck.length, model.min_deck_element())
    # A first scenario (speed 1 m/s) only to find the band and so the dominant deck mode.
    probe = Scenario(structure, train, speed=1.0, dt=1e-3, damping=damping, outputs=points, name=case.key)
    band = select(model, probe, max_frequency_hz=np.inf).band
    speed = band.dominant_hz * case.resonance_length
    # Free vibration: a few periods of the dominant mode (peaks of a resonant passage come
    # while the train is on the deck or just after), at most 0.5 s.
    free = min(0.3, 3.0 / band.dominant_hz) if quick else min(0.5, 5.0 / band.dominant_hz)
    sc = replace(probe, speed=speed, dt=model.min_deck_element() / speed, free_vibration=free)
    sel = {m: select(model, sc, method=m, max_frequency_hz=np.inf) for m in ("modal", "static-correction")}
    band = sel["modal"].band
    f_top = max(SWEEP_SPAN * band.filter_hz, sel["modal"].max_frequency_hz,
                min(sel["static-correction"].max_frequency_hz, STATIC_SPAN * band.cutoff_hz))
    dt = min(model.min_deck_element() / speed, 1.0 / (STEPS_PER_PERIOD * f_top))
    sc = replace(sc, dt=dt)
    sel = {m: select(model, sc, method=m, on_time_step_limit="cap") for m in ("modal", "static-correction")}
    modes_all = solve_modes(model.system, _n_massive(model))
    return PreparedCase(case, model, sc, train_matrices(train).static_loads, sel, modes_all, f_top)


def _n_massive(model: StructureModel) -> int:
    row_mass = np.asarray(abs(model.system.M).sum(axis=1)).ravel()
    return int(np.count_nonzero(row_mass))


# --- variants ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Variant:
    """A reduced structure to run: family ("first-n", …), label and the model itself."""

    family: str
    label: str
    reduced: ReducedModel


def _first_n_grid(n_max: int, storeys: int, quick: bool) -> list[int]:
    base = [1, 2, 3, 6, 10, 16, 24, 32, 48, 64, 96]
    if quick:
        base = [1, 2, 3, 6, 12, 24, 48]
    grid = sorted({n for n in base + [storeys, storeys + 1] if n <= n_max} | {n_max})
    return grid


def variants(p: PreparedCase, *, quick: bool = False) -> list[Variant]:
    """Every reduced structure the study runs for case ``p`` (all within the case's time step)."""
    m = p.model
    modes = p.modes_all
    f = modes.frequencies_hz
    f_dt = 1.0 / (STEPS_PER_PERIOD * p.scenario.dt)
    usable = int(np.count_nonzero(f <= f_dt))
    band = p.selections["modal"].band
    f_en = band.filter_hz
    out: list[Variant] = []

    def modal(idx: np.ndarray) -> ReducedModel:
        return modal_reduction(m.system, m.deck, modes, np.asarray(idx, dtype=int), m.damping)

    for n in _first_n_grid(usable, p.case.storeys, quick):
        out.append(Variant("first-n", f"first {n}", modal(np.arange(n))))
    part = participation(m.mesh, m.system, modes)
    for share in (0.1,):
        idx = np.flatnonzero((part.deck_vertical >= share) & (f <= f_dt))
        if idx.size:
            out.append(Variant("deck-share", f"deck share >= {share}", modal(idx)))
    for label, lim in (("f <= f_EN", f_en), ("f <= 1.94 f_EN", 1.94 * f_en)):
        idx = np.flatnonzero(f <= min(lim, f_dt))
        out.append(Variant("cut-off", label, modal(idx)))
    out.append(Variant("cut-off", f"first N+1 = {p.case.storeys + 1}", modal(np.arange(p.case.storeys + 1))))
    n_deck_nodes = m.deck.elements.size + 1
    for n_b in ((3,) if quick else (3, n_deck_nodes)):
        boundary = deck_boundary_dofs(m.deck, min(n_b, n_deck_nodes))
        red, _ = craig_bampton_up_to(m, boundary, f_en)
        if red.omega.max() / (2 * np.pi) <= f_dt:
            out.append(Variant("craig-bampton", f"CB {boundary.size} deck nodes + fixed ≤ f_EN", red))
    cases = StaticLoadCases(m, p.scenario)
    band_en = np.flatnonzero(f <= min(f_en, f_dt))
    first = np.arange(p.case.storeys + 1)
    static_variants = [("f <= f_EN", band_en, 10)] if quick else [
        ("f <= f_EN", band_en, 10), (f"first N+1 = {p.case.storeys + 1}", first, 10)]
    for label, idx, k in static_variants:
        red = static_correction(m, modal(idx), cases, k, max_frequency_hz=f_dt)
        out.append(Variant("static-correction", f"{label} + {red.n - idx.size} static", red))
    cms, _ = cms_variants(m, band, f_dt)  # component-mode synthesis beside the global modes
    out += [Variant(*v) for v in cms]
    for method, s in p.selections.items():
        out.append(Variant("rule", f"select({method})", s.reduced_model))
    return out




# --- running a case ---------------------------------------------------------------------


def _metrics(p: PreparedCase, result: Result) -> PassageMetrics:
    return passage_metrics(result, p.static_loads, filter_hz=p.selections["modal"].band.filter_hz)


def _timed(fn: Callable[[], object]) -> tuple[object, float]:
    """(result, CPU seconds of this process): on a shared machine wall time measures the neighbours."""
    t0 = time.process_time()
    out = fn()
    return out, time.process_time() - t0


def modal_histories(p: PreparedCase, reduced: ReducedModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, q, q̈) of a run of ``p.scenario`` on ``reduced``: the coordinates themselves.

    The same equations as `run_reference` (which reports points, not coordinates), kept
    here for the modal contributions; shapes (n_t,), (r, n_t), (r, n_t).
    """
    sc = p.scenario
    system = CoupledSystem(ReducedStructure(reduced), train_matrices(sc.train), sc.speed, sc.x_lead0, sc.irregularity)
    n = system.n
    solver = INTEGRATORS[sc.integrator](system, 0.0, np.zeros(n), np.zeros(n), sc.duration(p.model.deck.length), sc.dt)
    t, q, a = [solver.t], [solver.X[: reduced.n].copy()], [solver.Xdd[: reduced.n].copy()]
    while solver.status == "running":
        msg = solver.step()
        if msg is not None:
            raise RuntimeError(f"case {p.case.key!r}: {msg}")
        t.append(solver.t)
        q.append(solver.X[: reduced.n].copy())
        a.append(solver.Xdd[: reduced.n].copy())
    return np.array(t), np.array(q).T, np.array(a).T


def modal_contributions(p: PreparedCase, reference: Result) -> list[dict]:
    """Share of each kept mode in the peak deck deflection and filtered acceleration of the
    rule's modal model, at the deck point of the reference's peak deflection."""
    from fe_frame.reduction.error import lowpass

    sel = p.selections["modal"]
    red = sel.reduced_model
    t, q, a = modal_histories(p, red)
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
        "speed_m_s": sc.speed, "dt_s": sc.dt, "n_steps": int(round(sc.duration(model.deck.length) / sc.dt)),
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

#: Environment variables that fix the thread count of the BLAS numpy may be built on.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@dataclass
class StudyResult:
    """All cases of one study run, and the files written."""

    cases: list[dict]
    files: dict[str, Path] = field(default_factory=dict)
    wall_time_s: float = 0.0


def run(
    out: str | Path | None = None,
    *,
    quick: bool = False,
    keys: Sequence[str] | None = None,
    processes: int | None = None,
    exudyn: bool = False,
    progress: bool = False,
) -> StudyResult:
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
        saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
        os.environ.update({k: "1" for k in BLAS_THREAD_VARIABLES if saved[k] is None})
        try:
            with ProcessPoolExecutor(max_workers=processes, mp_context=multiprocessing.get_context("spawn")) as pool:
                for fut in as_completed([pool.submit(_run_case_job, j) for j in jobs]):
                    report(fut.result())
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
    results = [done[k] for k in keys]
    study = StudyResult(results, wall_time_s=time.perf_counter() - t0)
    if out is not None:
        from scenarios.reduction.report import write_report

        study.files = write_report(study, Path(out))
    return study


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m scenarios.reduction.study", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/reduction_study", help="output directory (default: %(default)s)")
    ap.add_argument("--quick", action="store_true", help="three cases, coarse grids (for tests)")
    ap.add_argument("--cases", nargs="*", metavar="KEY", help="case keys (default: all); --list shows them")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    ap.add_argument("--processes", type=int, default=None, help="worker processes (default: min(2, CPUs))")
    ap.add_argument("--exudyn", action="store_true", help="also run the rule's selections on the Exudyn back end")
    args = ap.parse_args(argv)
    if args.list:
        for c in CASES:
            print(f"{c.key:28s} {c.structure:44s} {c.train:32s} {c.source}")
        return 0
    study = run(args.out, quick=args.quick, keys=args.cases, processes=args.processes, exudyn=args.exudyn,
                progress=True)
    print(f"{len(study.cases)} cases in {study.wall_time_s:.0f} s; report: {study.files.get('report')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
