"""The thesis report: every study run through the sweep engine, every thesis response number beside ours.

`run_report` runs the studies of `scenarios.thesis.studies.STUDIES` in order (each into
``OUT/studies/<name>``; their sweeps resume if already stored) and writes
``OUT/thesis_report.md``: the run's back end, machine and measured time with the slow
parts named; one table with every number of ``responses`` in the thesis's reference
(`scenarios.thesis.compare.THESIS_RESPONSES`) beside ours, the difference and whether it
agrees; the explanation of every disagreement; each study's figures, findings and
assumptions; and the assumptions common to all of them. ``OUT/thesis_report.json``
holds the same numbers. One study's own files are `scenarios.thesis.study_files`'s.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from fe_frame.io_safety import write_text
from scenarios.sweep.executors import shared_workers
from scenarios.thesis.compare import (
    RELATIVE_TOLERANCE,
    SPEED_TOLERANCE_M_S,
    THESIS_RESPONSES,
    ThesisStudyResult,
    numeric_leaves,
    uncovered,
)
from scenarios.thesis.studies import STUDIES, run_study
from scenarios.thesis.study_files import (
    TABLE_HEAD,
    comparison_row,
    format_number,
    json_default,
    result_json,
    study_section,
)

#: Findings about the thesis's parameters that hold for every study (fe_frame.fem.structure_library's notes).
COMMON_ASSUMPTIONS: tuple[str, ...] = (
    "Structures are those of `fe_frame.fem.structure_library` (Euler–Bernoulli members, 3 DOF per node, consistent "
    "mass, fixed column bases, rigid joints), with the parameters the thesis's own frequencies imply where its tables "
    "leave them out or contradict them:",
    "Table 4.2 states 25 m members and no area A for the viaduct frames, but its Table 4.3 frequencies are those of "
    "30 m members (the Table 2.3 geometry) with A = 8.7 m², m = 1.2e4 kg/m, E = 2.87e9 Pa, I = 2.9 m⁴ and 5 m "
    "elements: all 15 values agree to 0.016 %, while 25 m members miss by 43 % whatever A is. The §4 studies use "
    "30 m members (so that the frequencies, and with them the critical speeds, are the thesis's).",
    "§5.2 ('the structure of Table 4.2') numbers 15 elements per storey with the top-beam centre at point 8, i.e. "
    "5 elements of 5 m per member: 25 m members, as stated; its critical speeds fit this too. The §5.2 study uses "
    "25 m members: the same table implies 30 m in §4 and 25 m in §5.2.",
    "§5.1 gives neither A nor the b × h a crack needs. Its cracked-frame frequencies fit A = 8.7 m² and a "
    "rectangle b × h = 4.35 × 2.0 m (A = b·h, I = b·h³/12 = 2.9 m⁴) with a plane-strain crack to 0.005 %; the "
    "same b × h is given to the 2.87e9 Pa / 2.9 m⁴ sections of §5.2 (which the thesis cracks without a section "
    "depth).",
    "Vehicles are those of `fe_frame.vehicles.library` (Tables 3.1–3.3, 4.2, §5.1), measured from their static "
    "equilibrium on a level track; wheels never leave the rail; no rail irregularity (none is used in §2–§5).",
    "The structure starts undeformed at rest (self-weight is not part of the response); the deck carries every "
    "wheel's static load plus the dynamic part, so a DMF is (static + dynamic) / static as in the thesis.",
    "Back ends: the Exudyn co-simulation integrates a modal model (generalised-α, ρ∞ = 0.9) keeping every mode "
    "below 1/(10·dt), the limit its integrator needs; each study states how much of the static deflection those "
    "modes carry (97–99.8 %), which biases its DMFs low by as much because the static reference is the full FE "
    "model's. The reference back end integrates the full FE model (Newmark, average acceleration). Both run the "
    "same sweep files; only the back end constant differs.",
    "Every speed the thesis reads off a plot is read here on a 1 m/s grid too (a sweep axis); surfaces the "
    "thesis only illustrates are coarser (each study says where). Moving-force series run on the moving-load fast "
    "path whatever the back end constant (exact modal recursion, modes of the automatic rule plus the static "
    "correction of the rest; `fe_frame.solver.moving_load`).",
)


def _machine() -> str:
    return f"{platform.node() or 'this machine'}, {os.cpu_count()} CPU(s), Python {platform.python_version()}"


def report_markdown(results: Sequence[ThesisStudyResult], out: Path, *, backend: str, quick: bool, wall_time_s: float,
                    responses: Mapping[str, Any] = THESIS_RESPONSES) -> str:
    """The report's Markdown (see the module notes); figure links relative to ``out``."""
    comps = [c for r in results for c in r.comparisons]
    missing = uncovered(comps, responses)
    n_numbers = sum(1 for _ in numeric_leaves(responses))
    compared = [c for c in comps if c.kind != "input"]
    agree = sum(c.status == "agrees" for c in compared)
    sweeps = sorted(((s, r.key) for r in results for s in r.sweeps), key=lambda p: -p[0].wall_time_s)
    lines = [
        "# The thesis's studies, recomputed", "",
        f"Back end **{backend}**{' (quick grids: a smoke run, not the thesis comparison)' if quick else ''}; "
        f"{_machine()}; generated {time.strftime('%Y-%m-%d %H:%M')}.", "",
        f"**Total run time: {wall_time_s:.0f} s ({wall_time_s / 60:.1f} min)** for "
        f"{sum(s.n_cases for s, _ in sweeps)} sweep cases ({sum(s.n_run for s, _ in sweeps)} integrated or "
        "superposed in this run; the others were already stored and were read back).", "",
        "| study | run time [s] |", "| --- | ---: |",
    ]
    lines += [f"| {r.title} | {r.wall_time_s:.1f} |" for r in results]
    lines += ["", "Slowest sweeps: " + "; ".join(f"{s.name} ({k}): {s.wall_time_s:.0f} s for {s.n_cases} cases"
                                                  for s, k in sweeps[:6]) + ".", ""]
    lines += [
        "## Every thesis response number beside ours", "",
        f"{n_numbers} numbers in `responses` of the thesis reference; {len(compared)} comparisons "
        f"({agree} agree), {len(comps) - len(compared)} inputs used as given. Agreement: within "
        f"{SPEED_TOLERANCE_M_S:.0f} m/s for speeds the thesis read off its plots (1 m/s resolution on both sides, "
        f"plus the half-width of a resonance peak), within {RELATIVE_TOLERANCE:.0%} for other numbers, equality for "
        "mode numbers and crack points. Several of our rows may compare with one thesis number (the thesis states "
        "one value for several frames or points).", "",
    ]
    if missing:
        lines += ["Thesis numbers not compared: " + ", ".join(f"`{k}`" for k in missing) + ".", ""]
    else:
        lines += ["Every number of `responses` is compared below.", ""]
    lines.append(TABLE_HEAD)
    lines += [comparison_row(c) for c in comps]
    lines += ["", "## Where we differ, and why", ""]
    differ = [c for c in compared if c.status != "agrees"]
    if not differ:
        lines += ["Every compared number agrees within the tolerances above.", ""]
    for c in differ:
        unit = f" {c.unit}" if c.unit not in ("", "-") else ""
        lines.append(f"- *{c.label}* (`{c.key}`): thesis {format_number(c.thesis, c.unit)}, "
                     f"ours {format_number(c.ours, c.unit)}{unit}. {c.note}.")
    lines += ["", "## Assumptions common to every study", ""] + [f"- {a}" for a in COMMON_ASSUMPTIONS] + [""]
    for r in results:
        lines += [study_section(r, out, level=2), ""]
    lines += ["## Reproduce", "",
              f"`vsi report thesis --backend {backend}{' --quick' if quick else ''} --out {out}` from a clean "
              "checkout; a rerun reads the stored sweep cases back instead of integrating them again.", ""]
    return "\n".join(lines)


def run_report(out: str | Path, *, backend: str = "exudyn", quick: bool = False, workers: int = 2,
               progress: bool = False, studies: Sequence[str] | None = None) -> Path:
    """Run the studies (default: all of `scenarios.thesis.studies.STUDIES`) and write ``thesis_report.md``.

    Returns
    -------
    Path
        ``out/thesis_report.md``.
    """
    out = Path(out)
    t0 = time.perf_counter()
    results = []
    names = list(studies or STUDIES)
    from tqdm import tqdm

    # One bar over the studies above the sweeps' own bars: a long report says where it is.
    bar = tqdm(names, desc="thesis report", unit="study", disable=not progress, position=0)
    with shared_workers(workers):  # every sweep of every study on one pool: its workers start once
        for name in bar:
            bar.set_postfix_str(name)
            results.append(run_study(name, out / "studies" / name, backend=backend, quick=quick, workers=workers,
                                     progress=progress))
    wall = time.perf_counter() - t0
    md = out / "thesis_report.md"
    write_text(md, report_markdown(results, out, backend=backend, quick=quick, wall_time_s=wall))
    data = {"backend": backend, "quick": quick, "wall_time_s": wall, "machine": _machine(),
            "studies": [result_json(r) for r in results],
            "uncovered": uncovered([c for r in results for c in r.comparisons])}
    write_text(out / "thesis_report.json", json.dumps(data, indent=1, default=json_default))
    return md
