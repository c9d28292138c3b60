"""The thesis report: every study run through the sweep engine, every thesis response number beside ours.

`run_report` runs the studies of `scenarios.cli.study.STUDIES` in order (each into
``OUT/studies/<name>``; their sweeps resume if already stored) and writes
``OUT/thesis_report.md``: the run's back end, machine and measured time with the slow
parts named; one table with every number of ``responses`` in the thesis's reference
(`scenarios.thesis.compare.THESIS_RESPONSES`) beside ours, the difference and whether it
agrees; the explanation of every disagreement; each study's figures, findings and
assumptions; and the assumptions common to all of them. ``OUT/thesis_report.json``
holds the same numbers.
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from scenarios.thesis.compare import (
    RELATIVE_TOLERANCE,
    SPEED_TOLERANCE_M_S,
    THESIS_RESPONSES,
    Comparison,
    StudyResult,
    numeric_leaves,
    uncovered,
)

#: Findings about the thesis's parameters that hold for every study (fe_frame.structure.library's notes).
COMMON_ASSUMPTIONS: tuple[str, ...] = (
    "Structures are those of `fe_frame.structure.library` (Euler–Bernoulli members, 3 DOF per node, consistent mass, "
    "fixed column bases, rigid joints), with the parameters the thesis's own frequencies imply where its tables leave "
    "them out or contradict them:",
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
    "thesis only illustrates are coarser (each study says where). Moving-force series come from one single-force "
    "run per speed by superposition (`scenarios.sweep.superposition`).",
)


def _fmt(v: float, unit: str = "") -> str:
    """A number for the tables: speeds to 0.01 m/s without trailing zeros, others to 4 significant digits."""
    if not math.isfinite(v):
        return "—"
    if abs(v) < 5e-13:
        v = 0.0  # no "-0" for a difference that rounds away
    if unit == "m/s":
        text = f"{v:.2f}".rstrip("0").rstrip(".")
    else:
        text = f"{v:.4g}"
    return "0" if text in ("-0", "-0.0") else text


def comparison_row(c: Comparison) -> str:
    """One Markdown table row: key, what, thesis, ours, difference, relative difference, status."""
    if c.kind == "input":
        diff, rel = "", ""
    else:
        diff = _fmt(c.difference, c.unit) if math.isfinite(c.ours) else "—"
        rel = f"{c.relative_difference:+.1%}" if math.isfinite(c.relative_difference) and math.isfinite(c.ours) \
            else "—"
    status = {"agrees": "agrees", "differs": "**differs**", "input": "input", "not determined": "**not determined**"}
    return (f"| `{c.key}` | {c.label} | {_fmt(c.thesis, c.unit)} | {_fmt(c.ours, c.unit)} | {diff} | {rel} | "
            f"{c.unit} | {status[c.status]} |")


TABLE_HEAD = ("| thesis key | quantity | thesis | ours | ours − thesis | rel. | unit | |\n"
              "| --- | --- | ---: | ---: | ---: | ---: | --- | --- |")


def study_section(result: StudyResult, base: Path, *, level: int = 2) -> str:
    """Markdown of one study: table, disagreements explained, findings, figures, assumptions, timing.

    Figure links are relative to ``base`` (the folder of the Markdown file).
    """
    h = "#" * level
    lines = [f"{h} {result.title}", "",
             f"Back end: **{result.backend}**; run time {result.wall_time_s:.1f} s.", "", TABLE_HEAD]
    lines += [comparison_row(c) for c in result.comparisons]
    lines.append("")
    notes = [c for c in result.comparisons if c.note and c.kind != "input"]
    if notes:
        lines += [f"{h}# How each number was obtained, and why we differ where we do", ""]
        for c in notes:
            flag = "**differs** — " if c.status in ("differs", "not determined") else ""
            lines.append(f"- {flag}*{c.label}* (`{c.key}`): {c.note}.")
        lines.append("")
    if result.findings:
        lines += [f"{h}# Findings", ""] + [f"- {f}" for f in result.findings] + [""]
    if result.figures:
        lines += [f"{h}# Figures", ""]
        for fig in result.figures:
            rel = os.path.relpath(fig.path, base)
            lines += [f"**{fig.caption}**", "", f"![{fig.caption}]({rel})", ""]
    if result.assumptions:
        lines += [f"{h}# Assumptions", ""] + [f"- {a}" for a in result.assumptions] + [""]
    if result.sweeps:
        lines += [f"{h}# Sweeps", "", "| sweep | cases | run now | wall time [s] |", "| --- | ---: | ---: | ---: |"]
        lines += [f"| {s.name} | {s.n_cases} | {s.n_run} | {s.wall_time_s:.1f} |" for s in result.sweeps]
        lines.append("")
    return "\n".join(lines)


def result_json(result: StudyResult) -> dict[str, Any]:
    """``result`` as JSON-ready data (comparisons with their status and differences)."""
    comps = []
    for c in result.comparisons:
        d = asdict(c)
        d.update(status=c.status, difference=c.difference, relative_difference=c.relative_difference)
        comps.append(d)
    return {"key": result.key, "title": result.title, "backend": result.backend, "wall_time_s": result.wall_time_s,
            "comparisons": comps, "figures": [{"path": str(f.path), "caption": f.caption} for f in result.figures],
            "findings": result.findings, "assumptions": result.assumptions,
            "sweeps": [asdict(s) for s in result.sweeps], "numbers": result.numbers}


def _json_default(x: Any) -> Any:
    if hasattr(x, "item"):
        return x.item()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"cannot write {type(x).__name__} as JSON")


def write_study(result: StudyResult, out: Path) -> Path:
    """Write ``out/study.md`` and ``out/result.json`` for one study; returns the Markdown path."""
    out.mkdir(parents=True, exist_ok=True)
    md = out / "study.md"
    md.write_text(study_section(result, out, level=1) + "\n", encoding="utf-8")
    (out / "result.json").write_text(json.dumps(result_json(result), indent=1, default=_json_default),
                                     encoding="utf-8")
    return md


def _machine() -> str:
    return f"{platform.node() or 'this machine'}, {os.cpu_count()} CPU(s), Python {platform.python_version()}"


def report_markdown(results: Sequence[StudyResult], out: Path, *, backend: str, quick: bool, wall_time_s: float,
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
        lines.append(f"- *{c.label}* (`{c.key}`): thesis {_fmt(c.thesis, c.unit)}, ours {_fmt(c.ours, c.unit)}{unit}. "
                     f"{c.note}.")
    lines += ["", "## Assumptions common to every study", ""] + [f"- {a}" for a in COMMON_ASSUMPTIONS] + [""]
    for r in results:
        lines += [study_section(r, out, level=2), ""]
    lines += ["## Reproduce", "",
              f"`vsi report thesis --backend {backend}{' --quick' if quick else ''} --out {out}` from a clean "
              "checkout; a rerun reads the stored sweep cases back instead of integrating them again.", ""]
    return "\n".join(lines)


def run_report(out: str | Path, *, backend: str = "exudyn", quick: bool = False, workers: int = 2,
               progress: bool = False, studies: Sequence[str] | None = None) -> Path:
    """Run the studies (default: all of `scenarios.cli.study.STUDIES`) and write ``thesis_report.md``.

    Returns
    -------
    Path
        ``out/thesis_report.md``.
    """
    from scenarios.cli.study import STUDIES, run_study

    out = Path(out)
    t0 = time.perf_counter()
    results = []
    for name in studies or list(STUDIES):
        results.append(run_study(name, out / "studies" / name, backend=backend, quick=quick, workers=workers,
                                 progress=progress))
    wall = time.perf_counter() - t0
    md = out / "thesis_report.md"
    md.write_text(report_markdown(results, out, backend=backend, quick=quick, wall_time_s=wall), encoding="utf-8")
    data = {"backend": backend, "quick": quick, "wall_time_s": wall, "machine": _machine(),
            "studies": [result_json(r) for r in results],
            "uncovered": uncovered([c for r in results for c in r.comparisons])}
    (out / "thesis_report.json").write_text(json.dumps(data, indent=1, default=_json_default), encoding="utf-8")
    return md
