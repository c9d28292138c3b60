"""Do the error estimates hold on structures no rule was tuned to? Random frames against the full FE model.

Each case draws, from a seeded generator: a plane frame (1–4 bays of 15–40 m, 1–3 storeys of
6–18 m, concrete deck and column sections, 0–2 cracks of a/h 0.1–0.5 anywhere), a train (10-DOF
coaches, 4-DOF cars, moving oscillators, or the coaches' axle loads as moving forces), a speed of
20–85 m/s, a rail (smooth, or a sinusoid of 0.3–1.5 mm over 2–20 m), Rayleigh damping of 1–3 %
and a step of 0.5–2 ms (at most one deck element per step). The full-FE reference
(`fe_frame.solver.reference.run_reference`) runs it; each reduction (the automatic rule without a
``[reduction]``, and ``[reduction] method = "modes"``, ``"static-correction"``, ``"cms"`` left to
the rule) runs it with the same integrator and step on the reference back end, so every
difference is the reduction's. Per quantity, the measured error (`fe_frame.reduction.error.peak_errors`)
is set beside the estimate the selection made before the run (`ModeSelection.estimates`).

``python -m scenarios.reduction_study.random_frames --cases 40 --seed 1 --out out/random_frames``
writes ``random_frames.csv`` (one row per case, method and quantity) and ``summary.md`` (the
statistics table of `statistics`); ``tests/scenarios/reduction_study/test_random_frames.py`` runs
a smaller draw in the slow tier.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from fe_frame.errors import SimulationError
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model_cache import structure_model
from fe_frame.fem.points import OutputPoint
from fe_frame.io_safety import make_folder, write_file, write_text
from fe_frame.reduction.choose import reduce_structure
from fe_frame.reduction.error import peak_errors
from fe_frame.reduction.truncation import QUANTITIES
from fe_frame.reduction_choice import Reduction
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.structure.frames import Crack, PlaneFrame
from fe_frame.structure.section import Section
from fe_frame.track.irregularity import Sinusoid
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.real_trains import axle_load_train
from fe_frame.vehicles.train import Train, train_matrices

#: The reductions compared: a label and the scenario's ``reduction`` (None: no ``[reduction]`` table).
REDUCTIONS: tuple[tuple[str, Reduction | None], ...] = (
    ("default", None), ("modes", Reduction("modes")), ("static-correction", Reduction("static-correction")),
    ("cms", Reduction("cms")),
)

#: Errors below this share of the tolerance count as agreeing whatever their ratio: the reference's own
#: round-off and integrator differences are of that size.
NOISE = 0.1

TRAINS = ("lou2005_coach", "yang1999_car", "section_5_1_oscillator", "axle loads")


def _section(rng: np.random.Generator, I_lo: float, I_hi: float, m_lo: float, m_hi: float, b: float) -> Section:
    I = float(rng.uniform(I_lo, I_hi))
    h = (12 * I / b) ** (1 / 3)
    return Section(E=float(rng.uniform(2.8e10, 3.8e10)), A=b * h, I=I, mass_per_length=float(rng.uniform(m_lo, m_hi)),
                   b=b, h=h)


def random_case(rng: np.random.Generator, index: int) -> tuple[Scenario, dict]:
    """One random passage (module notes) and a description of it."""
    bays = int(rng.integers(1, 5))
    storeys = int(rng.integers(1, 4))
    bay_lengths = tuple(float(round(rng.uniform(15.0, 40.0), 1)) for _ in range(bays))
    heights = tuple(float(round(rng.uniform(6.0, 18.0), 1)) for _ in range(storeys))
    element = float(min(min(bay_lengths) / rng.integers(5, 11), min(heights) / 2))
    deck = _section(rng, 0.8, 5.0, 1.2e4, 2.5e4, 4.0)
    column = _section(rng, 0.5, 6.0, 0.8e4, 2.0e4, 3.0)
    per_storey = 1 + 2 * bays
    cracks = []
    for _ in range(int(rng.integers(0, 3))):
        storey, k = int(rng.integers(0, storeys)), int(rng.integers(0, per_storey))
        member = storey * per_storey + k
        length = heights[storey] if k % 2 == 0 else bay_lengths[(k - 1) // 2]
        cracks.append(Crack(member, float(round(rng.uniform(0.15, 0.85) * length, 2)),
                            float(round(rng.uniform(0.1, 0.5), 2))))
    cracks = [c for i, c in enumerate(cracks) if all(c.member != d.member for d in cracks[:i])]
    frame = PlaneFrame(bay_lengths=bay_lengths, storey_heights=heights, beam_section=deck, column_section=column,
                       element_size=element, cracks=tuple(cracks))
    kind = TRAINS[int(rng.integers(0, len(TRAINS)))]
    count = int(rng.integers(1, 6)) if kind == "lou2005_coach" else int(rng.integers(2, 6))
    train = Train.of(vehicle_by_name("lou2005_coach" if kind == "axle loads" else kind), count)
    if kind == "axle loads":
        train = axle_load_train(train)
    speed = float(round(rng.uniform(20.0, 85.0), 1))
    dt = float(rng.choice([5e-4, 1e-3, 2e-3]))
    l_min = min(min(bay_lengths) / round(min(bay_lengths) / element), element)
    while dt > l_min / speed:
        dt /= 2
    irregularity = None
    if rng.random() < 0.5:
        irregularity = Sinusoid(float(round(rng.uniform(0.3e-3, 1.5e-3), 5)), float(round(rng.uniform(2.0, 20.0), 1)))
    zeta = float(round(rng.uniform(0.01, 0.03), 3))
    x = np.cumsum((0.0,) + bay_lengths)
    outputs = tuple(OutputPoint(f"bay{i + 1}_{q}", deck_x=float(x[i] + f * (x[i + 1] - x[i])))
                    for i in range(bays) for q, f in (("quarter", 0.25), ("mid", 0.5)))
    sc = Scenario(frame, train, speed=speed, dt=dt, damping=Rayleigh(zeta), irregularity=irregularity,
                  free_vibration=0.5, outputs=outputs, name=f"random{index}")
    about = {"case": index, "bays": bays, "storeys": storeys, "bay_lengths_m": bay_lengths, "heights_m": heights,
             "element_m": round(element, 3), "cracks": len(cracks), "train": f"{count} x {kind}", "speed_m_s": speed,
             "dt_s": dt, "irregularity": "none" if irregularity is None else
             f"{irregularity.amplitude * 1e3:g} mm / {irregularity.wavelength:g} m", "zeta": zeta}
    return sc, about


def evaluate(scenario: Scenario, about: dict,
             reductions: Sequence[tuple[str, Reduction | None]] = REDUCTIONS) -> list[dict]:
    """Rows (method × quantity) of estimate beside measured error for one case; refusals as rows with a reason."""
    model = structure_model(scenario.structure, scenario.damping)
    W = train_matrices(scenario.train).static_loads
    t0 = time.process_time()
    full = run_reference(scenario, model=model)
    t_full = time.process_time() - t0
    rows = []
    for label, spec in reductions:
        base = {**about, "method": label, "n_free": model.system.dofs.n_free, "full_cpu_s": round(t_full, 2)}
        t0 = time.process_time()
        try:
            sel = reduce_structure(model, scenario, spec)
        except ValueError as exc:
            rows.append({**base, "status": "refused", "reason": str(exc)})
            continue
        t_sel = time.process_time() - t0
        t0 = time.process_time()
        try:
            red = run_reference(scenario, model=model, reduced=sel.reduced_model)
        except (ValueError, SimulationError) as exc:
            rows.append({**base, "status": "failed", "reason": str(exc)})
            continue
        t_red = time.process_time() - t0
        measured = peak_errors(red, full, W, filter_hz=sel.band.filter_hz)
        for q in QUANTITIES:
            est = sel.estimates[q].relative
            if not (math.isfinite(est) and math.isfinite(measured[q])):
                continue
            rows.append({**base, "status": "ok", "quantity": q, "estimate": est,
                         "likely": sel.estimates[q].likely_relative, "measured": measured[q],
                         "n_coordinates": sel.n_modes, "within_tolerance": sel.within_tolerance,
                         "limited_by_time_step": sel.limited_by_time_step, "select_cpu_s": round(t_sel, 2),
                         "reduced_cpu_s": round(t_red, 2), "tolerance": sel.tolerance})
    return rows


def statistics(rows: Sequence[dict]) -> list[dict]:
    """Per method and quantity: how often the estimate is at least the measured error, and the worst misses.

    Columns: ``n``, ``held`` (estimate ≥ measured, or both below `NOISE` of the tolerance: the reference's
    own round-off and integrator differences live there), ``share_held``, ``worst_ratio`` (max measured /
    estimate), ``median_overestimate`` (median estimate / measured), ``max_measured``,
    ``claimed_but_missed`` (cases the selection said were within tolerance whose measured error is not), and
    the same ``likely_held``, ``likely_worst_ratio`` for the likely error.
    """
    out = []
    ok = [r for r in rows if r["status"] == "ok"]
    for method in dict.fromkeys(r["method"] for r in rows):
        for q in QUANTITIES:
            sel = [r for r in ok if r["method"] == method and r["quantity"] == q]
            if not sel:
                continue
            est = np.array([r["estimate"] for r in sel])
            lik = np.array([r["likely"] for r in sel])
            mea = np.array([r["measured"] for r in sel])
            floor = NOISE * np.array([r["tolerance"] for r in sel])
            held = (est >= mea) | (np.maximum(est, mea) < floor)
            likely_held = (lik >= mea) | (np.maximum(lik, mea) < floor)
            ratio = mea / np.maximum(est, 1e-300)
            over = est / np.maximum(mea, 1e-12)
            missed = sum(1 for r in sel if r["within_tolerance"] and r["measured"] > r["tolerance"])
            out.append({"method": method, "quantity": q, "n": len(sel),
                        "held": int(held.sum()), "share_held": float(held.mean()), "worst_ratio": float(ratio.max()),
                        "median_overestimate": float(np.median(over)), "max_measured": float(mea.max()),
                        "claimed_but_missed": missed, "likely_held": int(likely_held.sum()),
                        "likely_worst_ratio": float(np.max(mea / np.maximum(lik, 1e-300)))})
    return out


def refusals(rows: Sequence[dict]) -> dict[str, int]:
    """Per method, the cases it refused or failed (each with its reason in the rows)."""
    out: dict[str, int] = {}
    for r in rows:
        out.setdefault(r["method"], 0)
    for method in out:
        out[method] = len({r["case"] for r in rows if r["method"] == method and r["status"] != "ok"})
    return out


def summary_markdown(stats: Sequence[dict], refused: dict[str, int], *, n_cases: int, seed: int) -> str:
    head = ("| method | quantity | n | estimate ≥ measured | worst measured/estimate | median estimate/measured "
            "| largest measured | said within tolerance but not | likely ≥ measured | worst measured/likely |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n")
    lines = [f"| {s['method']} | {s['quantity']} | {s['n']} | {s['held']} ({100 * s['share_held']:.0f} %) | "
             f"{s['worst_ratio']:.2f} | {s['median_overestimate']:.2f} | {100 * s['max_measured']:.3g} % | "
             f"{s['claimed_but_missed']} | {s['likely_held']} | {s['likely_worst_ratio']:.2f} |" for s in stats]
    note = "; ".join(f"{m}: {n}" for m, n in refused.items() if n)
    return (f"# Error estimates on {n_cases} random frames (seed {seed})\n\n" + head + "\n".join(lines) + "\n"
            + (f"\nCases refused or failed (the rule said why): {note}.\n" if note else ""))


def run(n_cases: int, seed: int, out: str | Path | None = None, *, progress: bool = False) -> tuple[list, list]:
    """Draw ``n_cases`` random passages with ``seed`` and evaluate every reduction; write the files to ``out``."""
    rng = np.random.default_rng(seed)
    rows: list[dict] = []
    for i in range(n_cases):
        sc, about = random_case(rng, i)
        case_rows = evaluate(sc, about)
        rows += case_rows
        if progress:
            print(f"[{i + 1}/{n_cases}] {about['train']} at {about['speed_m_s']} m/s, {about['bays']} bays x "
                  f"{about['storeys']} storeys: " + ", ".join(sorted({r['method'] + ':' + r['status']
                                                                       for r in case_rows})), flush=True)
    stats = statistics(rows)
    if out is not None:
        folder = make_folder(out)
        keys = list(dict.fromkeys(k for r in rows for k in r))

        def table(fh) -> None:  # noqa: ANN001
            w = csv.DictWriter(fh, fieldnames=keys, restval="")
            w.writeheader()
            w.writerows(rows)

        write_file(folder / "random_frames.csv", table, text=True)
        write_text(folder / "summary.md", summary_markdown(stats, refusals(rows), n_cases=n_cases, seed=seed))
    return rows, stats


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m scenarios.reduction_study.random_frames",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=40, help="random passages (default %(default)s)")
    ap.add_argument("--seed", type=int, default=1, help="generator seed (default %(default)s)")
    ap.add_argument("--out", default="out/random_frames", help="output folder (default %(default)s)")
    args = ap.parse_args(argv)
    rows, stats = run(args.cases, args.seed, args.out, progress=True)
    print(summary_markdown(stats, refusals(rows), n_cases=args.cases, seed=args.seed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
