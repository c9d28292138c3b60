"""One study's files: ``study.md`` (its table, notes, findings, figures, assumptions, sweeps) and ``result.json``.

`study_section` is also the per-study part of the whole thesis report (`scenarios.thesis.report`).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict
from pathlib import Path
from typing import Any

from fe_frame.io_safety import make_folder, write_text
from scenarios.thesis.compare import Comparison, ThesisStudyResult


def format_number(v: float, unit: str = "") -> str:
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
        diff = format_number(c.difference, c.unit) if math.isfinite(c.ours) else "—"
        rel = f"{c.relative_difference:+.1%}" if math.isfinite(c.relative_difference) and math.isfinite(c.ours) \
            else "—"
    status = {"agrees": "agrees", "differs": "**differs**", "input": "input", "not determined": "**not determined**"}
    return (f"| `{c.key}` | {c.label} | {format_number(c.thesis, c.unit)} | {format_number(c.ours, c.unit)} | "
            f"{diff} | {rel} | {c.unit} | {status[c.status]} |")


TABLE_HEAD = ("| thesis key | quantity | thesis | ours | ours − thesis | rel. | unit | |\n"
              "| --- | --- | ---: | ---: | ---: | ---: | --- | --- |")


def study_section(result: ThesisStudyResult, base: Path, *, level: int = 2) -> str:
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


def result_json(result: ThesisStudyResult) -> dict[str, Any]:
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


def json_default(x: Any) -> Any:
    """``default`` of `json.dumps` for study data: numpy scalars as Python numbers, paths as text."""
    if hasattr(x, "item"):
        return x.item()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"cannot write {type(x).__name__} as JSON")


def write_study(result: ThesisStudyResult, out: Path) -> Path:
    """Write ``out/study.md`` and ``out/result.json`` for one study; returns the Markdown path."""
    make_folder(out)
    md = write_text(out / "study.md", study_section(result, out, level=1) + "\n")
    write_text(out / "result.json", json.dumps(result_json(result), indent=1, default=json_default))
    return md
