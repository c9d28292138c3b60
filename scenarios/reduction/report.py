"""The report of `scenarios.reduction.study`: tables (Markdown, CSV), figures (PNG), JSON.

Everything here is generated from the study's per-case dicts; nothing is typed in by hand
except the explanations of mechanisms, which quote the numbers of the run they describe.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from fe_frame.reduction.error import METRICS

if TYPE_CHECKING:
    from scenarios.reduction.study import StudyResult

TARGET = 0.005

FAMILIES = ("first-n", "deck-share", "cut-off", "craig-bampton", "component-modes", "static-correction", "rule")
MARKERS = {"first-n": "o-", "deck-share": "s", "cut-off": "^", "craig-bampton": "D", "component-modes": "v",
           "static-correction": "P", "rule": "*", "exudyn": "X"}
SHORT = {"deck_deflection": "defl.", "deck_acceleration": "deck acc.", "car_body_acceleration": "car acc.",
         "contact_force": "contact"}


def _pct(x: float) -> str:
    return "—" if x is None or not np.isfinite(x) else f"{100 * x:.3g} %"


def _rows(cases: Sequence[dict]) -> list[dict]:
    return [r for c in cases for r in c["rows"] + c.get("exudyn", [])]


def write_csv(cases: Sequence[dict], path: Path) -> Path:
    """One row per run: case, family, label, n, f_max, CPU time, time ratio, errors."""
    rows = _rows(cases)
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    return path


def _grid(n: int) -> tuple[int, int]:
    cols = min(4, n)
    return (n + cols - 1) // cols, cols


def plot_fronts(cases: Sequence[dict], path: Path, *, x: str) -> Path:
    """Worst metric error against reduced DOFs (``x="n"``) or CPU time ratio (``x="time_ratio"``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nr, nc = _grid(len(cases))
    fig, axes = plt.subplots(nr, nc, figsize=(4.2 * nc, 3.3 * nr), squeeze=False)
    for ax, c in zip(axes.ravel(), cases):
        for fam in (*FAMILIES, "exudyn"):
            rows = [r for r in c["rows"] + c.get("exudyn", []) if r["family"] == fam]
            if not rows:
                continue
            xs = np.array([r[x] for r in rows], dtype=float)
            ys = np.maximum(np.array([r["worst"] for r in rows], dtype=float), 1e-6)
            order = np.argsort(xs)
            style = MARKERS[fam]
            ax.semilogy(xs[order], ys[order], style, ms=6 if fam == "rule" else 4, label=fam,
                        lw=1 if "-" in style else 0)
        ax.axhline(TARGET, color="k", lw=0.8, ls="--")
        if x == "time_ratio":
            ax.axvline(1.0, color="grey", lw=0.8, ls=":")
        ax.set_title(c["case"]["key"], fontsize=9)
        ax.set_xlabel("reduced DOFs" if x == "n" else "CPU time / full-FE CPU time", fontsize=8)
        ax.set_ylabel("worst metric error", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[len(cases):]:
        ax.axis("off")
    axes.ravel()[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_metric_convergence(cases: Sequence[dict], path: Path) -> Path:
    """Each metric's error of the first-n models against f_n / f_EN, all cases overlaid."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7), squeeze=False)
    for ax, metric in zip(axes.ravel(), METRICS):
        for c in cases:
            rows = [r for r in c["rows"] if r["family"] == "first-n"]
            xs = np.array([r["f_max_hz"] for r in rows]) / c["band"]["filter_hz"]
            ys = np.array([r[f"err_{metric}"] for r in rows], dtype=float)
            if np.all(~np.isfinite(ys)):
                continue
            ax.loglog(xs, np.maximum(ys, 1e-6), ".-", lw=0.8, ms=3, label=c["case"]["key"])
        ax.axhline(TARGET, color="k", lw=0.8, ls="--")
        ax.axvline(1.94, color="grey", lw=0.8, ls=":")
        ax.set_title(metric.replace("_", " "), fontsize=9)
        ax.set_xlabel("highest kept frequency / f_EN", fontsize=8)
        ax.set_ylabel("relative error", fontsize=8)
    axes[0, 0].legend(fontsize=5, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def storey_cases(cases: Sequence[dict]) -> list[dict]:
    """The cases of multi-storey frames (N ≥ 1 storeys of the Table 2.3 or §5.2 frames)."""
    return [c for c in cases if "storey" in c["case"]["structure"]]


def plot_storey_modes(cases: Sequence[dict], path: Path) -> Path:
    """Deflection error of the first-n models of the storey frames, N + 1 marked (thesis §2.4.4)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for c in storey_cases(cases):
        rows = sorted((r for r in c["rows"] if r["family"] == "first-n"), key=lambda r: r["n"])
        n = np.array([r["n"] for r in rows])
        e = np.maximum(np.array([r["err_deck_deflection"] for r in rows]), 1e-6)
        line = ax.semilogy(n, e, "o-", ms=3, label=f"{c['case']['key']} (N = {c['case']['storeys']})")[0]
        ax.axvline(c["case"]["storeys"] + 1, color=line.get_color(), ls=":", lw=1)
    ax.axhline(TARGET, color="k", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("first n modes kept")
    ax.set_ylabel("peak deck deflection error")
    ax.set_title("N-storey frames: error of the first n modes (dotted: n = N + 1)", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _smallest(rows: Sequence[dict], key: str = "worst", target: float = TARGET) -> dict | None:
    ok = [r for r in rows if np.isfinite(r[key]) and r[key] < target]
    return min(ok, key=lambda r: r["n"]) if ok else None


def _first_n_below(c: dict, key: str, target: float) -> int | None:
    """Smallest grid n from which every larger first-n model stays below ``target``."""
    rows = sorted((r for r in c["rows"] if r["family"] == "first-n"), key=lambda r: r["n"])
    best = None
    for r in reversed(rows):
        if np.isfinite(r[key]) and r[key] < target:
            best = r["n"]
        else:
            break
    return best


def _md_table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(x) for x in r) + " |" for r in rows]
    return "\n".join(lines)


def _rule_row(c: dict, method: str) -> dict:
    return next(r for r in c["rows"] if r["family"] == "rule" and r["label"] == f"select({method})")


def markdown(study: StudyResult, figures: dict[str, Path]) -> str:
    """The report text."""
    cases = study.cases
    out = ["# Reduced structures against the full-FE reference (issue 7)", ""]
    out.append(
        f"Generated by `python -m scenarios.reduction.study` — {len(cases)} cases, "
        f"{study.wall_time_s:.0f} s wall time. "
        "Each case is one thesis frame, one thesis train and one speed at the resonance of the frame's dominant "
        "deck mode (V = f_dom·L_f). Every reduced run integrates the same coupled equations as the reference "
        "(Newmark, same dt), so the differences are truncation error only. Errors are |reduced/reference − 1| of the "
        "peak of each metric: deck deflection; deck acceleration and dynamic contact force |P − W|, both "
        "low-pass filtered (zero-phase Butterworth, order 4) at f_EN = max(30 Hz, 1.5·f₁, f₃) of the deck "
        "(EN 1990 A2.4.4.2.1(4)P); car-body vertical acceleration. \"worst\" is the largest of the four. Times are "
        "CPU seconds of the run (the machine was shared; on an idle core they are the wall times)."
    )
    out += ["", "## Cases", ""]
    out.append(_md_table(
        ["case", "structure", "train", "damping", "V [m/s]", "dt [ms]", "f_EN [Hz]", "f_dom [Hz] (mode)",
         "full DOFs", "steps", "ref CPU [s]"],
        [[c["case"]["key"], c["case"]["structure"], c["case"]["train"], c["case"]["damping"], f"{c['speed_m_s']:.2f}",
          f"{1e3 * c['dt_s']:.3g}", f"{c['band']['filter_hz']:.3g}",
          f"{c['band']['dominant_hz']:.3g} ({c['band']['dominant_mode']})", c["n_free"], c["n_steps"],
          f"{c['reference']['cpu_time_s']:.2f}"] for c in cases],
    ))
    out += ["", "## The selection rule (`fe_frame.reduction.mode_selection.select`)", ""]
    rule_rows = []
    n_pass = {"modal": 0, "static-correction": 0}
    for c in cases:
        for method in ("modal", "static-correction"):
            s = c["selections"][method]
            r = _rule_row(c, method)
            ok = r["worst"] < TARGET
            n_pass[method] += ok
            rule_rows.append([
                c["case"]["key"], method + (" (capped)" if s.get("limited_by_time_step") else ""),
                f"{s['n']} / {c['n_free']}", s["n_extra"], f"{s['max_frequency_hz']:.4g}",
                _pct(s["estimated_error"]), *(_pct(r[f"err_{m}"]) for m in METRICS), _pct(r["worst"]),
                "yes" if ok else "**no**", f"{r['time_ratio']:.2f}",
            ])
    out.append(
        f"The \"modal\" rule met 0.5 % on every metric in {n_pass['modal']} of {len(cases)} cases, the "
        f"\"static-correction\" rule in {n_pass['static-correction']} of {len(cases)}. n: reduced coordinates / "
        "full free DOFs; extra: static vectors; f_max: highest frequency of the reduced model (dt ≤ 1/(10·f_max)); "
        "time: CPU time of the reduced run / that of the full-FE run. \"capped\": the study's time step (which "
        "resolves at most 4·f_cut) kept the rule from adding all the static vectors it wanted, so its estimate "
        "exceeds the target."
    )
    out += ["", _md_table(
        ["case", "method", "n", "extra", "f_max [Hz]", "estimate", *(SHORT[m] for m in METRICS), "worst", "< 0.5 %",
         "time ratio"], rule_rows)]
    if any(c.get("exudyn") for c in cases):
        out += ["", "The same selections on the Exudyn back end (generalized-α, ρ∞ = 0.9: its numerical damping "
                "and integrator differ from the reference's Newmark, so these errors include the integrators' "
                "difference):", ""]
        out.append(_md_table(
            ["case", "run", "n", *(SHORT[m] for m in METRICS), "worst", "time ratio"],
            [[r["case"], r["label"], r["n"], *(_pct(r[f"err_{m}"]) for m in METRICS), _pct(r["worst"]),
              f"{r['time_ratio']:.2f}"] for c in cases for r in c.get("exudyn", [])],
        ))
    out += ["", "## How well the reference itself has converged", ""]
    sens = [c["reference"]["dt_sensitivity"] for c in cases]
    raw_a = max(x["deck_acceleration_raw"] for x in sens)
    raw_p = max((x["contact_force_raw"] for x in sens if np.isfinite(x["contact_force_raw"])), default=float("nan"))
    filt = max(max(x[m] for m in METRICS if np.isfinite(x[m])) for x in sens)
    out.append(
        "The full-FE run repeated at dt/2: the relative change of each peak. Unfiltered deck accelerations change "
        f"by up to {_pct(raw_a)} and unfiltered contact forces by up to {_pct(raw_p)}: a wheel (or force) comes "
        "off the rigid approach track onto the deck at a kink (the column top rotates) and the Hermite deck "
        "curvature jumps at every node; these shocks load every mode, and the peaks they leave depend on dt. The "
        f"filtered peaks change by at most {_pct(filt)}, which is why the study (like EN 1990) judges those. The "
        "0.5 % target is a truncation error at the same dt; the reference itself is converged in dt to this table."
    )
    out += ["", _md_table(
        ["case", *(SHORT[m] for m in METRICS), "deck acc. raw", "contact raw"],
        [[c["case"]["key"], *(_pct(c["reference"]["dt_sensitivity"][m]) for m in METRICS),
          _pct(c["reference"]["dt_sensitivity"]["deck_acceleration_raw"]),
          _pct(c["reference"]["dt_sensitivity"]["contact_force_raw"])] for c in cases],
    )]
    out += ["", "## Error–cost fronts", ""]
    out.append(
        "Worst metric error against reduced DOFs and against CPU time (dashed: 0.5 %). first-n: the first n "
        "modes; deck-share: the modes with a deck energy share ≥ 0.1; cut-off: f ≤ f_EN, f ≤ 1.94·f_EN "
        "and the first N + 1 modes; craig-bampton: u_y of 3 or of all deck nodes as boundary + fixed-interface "
        "modes ≤ f_EN; static-correction: f ≤ f_EN or the first N + 1 modes plus 10 static residual vectors; "
        "rule: `select` with its two methods."
    )
    out += ["", f"![fronts against DOFs]({figures['fronts_dofs'].name})", "",
            f"![fronts against time]({figures['fronts_time'].name})", ""]
    fam_rows = []
    for c in cases:
        row = [c["case"]["key"]]
        for fam in FAMILIES:
            best = _smallest([r for r in c["rows"] if r["family"] == fam])
            row.append("—" if best is None else f"{best['n']} ({best['time_ratio']:.2f}×)")
        fam_rows.append(row)
    out += ["Smallest model of each family with every metric below 0.5 % (reduced DOFs, CPU time ratio); "
            "— : none in the family reached it.", "", _md_table(["case", *FAMILIES], fam_rows), ""]
    out += ["Each metric of the first-n models against the highest kept frequency over f_EN (dotted: the rule's "
            "1.94·f_EN):", "", f"![metric convergence]({figures['metric_convergence'].name})", ""]
    out += ["## Thesis claims", "", "### An N-storey frame needs at least N + 1 modes (§2.4.4)", ""]
    st_rows = []
    for c in storey_cases(cases):
        N = c["case"]["storeys"]
        fn = {r["n"]: r for r in c["rows"] if r["family"] == "first-n"}
        dyn = max(c["modal_contributions"], key=lambda d: d["deflection_share"])
        st_rows.append([
            c["case"]["key"], N, c["band"]["dominant_mode"], dyn["mode"],
            _pct(fn[N]["err_deck_deflection"]) if N in fn else "—",
            _pct(fn[N + 1]["err_deck_deflection"]) if N + 1 in fn else "—",
            _first_n_below(c, "err_deck_deflection", 0.05) or "—",
            _first_n_below(c, "worst", TARGET) or "—",
        ])
    out.append(_md_table(
        ["case", "N", "dominant mode (static)", "dominant mode (dynamic)", "defl. error, first N",
         "defl. error, first N + 1", "first n: defl. < 5 %", "first n: all < 0.5 %"], st_rows))
    out += ["", f"![storey frames]({figures['storey_modes'].name})", ""]
    out.append(
        "Dominant mode (static): the mode carrying most of the static deck deflection under the train; "
        "(dynamic): the largest share of the peak deck deflection in the run. \"first n\" columns: the smallest "
        "n of the grid from which all larger first-n models stay below the bound."
    )
    out += ["", "### Which modes the trains excite (§4)", ""]
    ex_rows = []
    for c in cases:
        top = sorted(c["modal_contributions"], key=lambda d: -d["deflection_share"])[:3]
        topa = sorted(c["modal_contributions"], key=lambda d: -d["acceleration_share"])[:3]
        ex_rows.append([
            c["case"]["key"],
            ", ".join(f"{d['mode']} ({d['f_hz']:.3g} Hz, {100 * d['deflection_share']:.0f} %)" for d in top),
            ", ".join(f"{d['mode']} ({d['f_hz']:.3g} Hz, {100 * d['acceleration_share']:.0f} %)" for d in topa),
        ])
    out.append("Share of each mode in the peak deck deflection / filtered deck acceleration at the point of the "
               "reference's peak deflection (the rule's modal model; shares of peaks do not add up to 100 %).")
    out += ["", _md_table(["case", "deflection: mode (f, share)", "acceleration: mode (f, share)"], ex_rows), ""]
    out += ["## Findings", "", *findings(cases), ""]
    return "\n".join(out)


def findings(cases: Sequence[dict]) -> list[str]:
    """Bullet points computed from the cases."""
    lines = []
    for method in ("modal", "static-correction"):
        fails = [(c["case"]["key"], _rule_row(c, method)) for c in cases if _rule_row(c, method)["worst"] >= TARGET]
        if fails:
            what = "; ".join(f"{k}: {_worst_metric(r)} {_pct(r['worst'])}" for k, r in fails)
            lines.append(f"- The \"{method}\" rule missed 0.5 % in {len(fails)} of {len(cases)} cases: {what}.")
        else:
            lines.append(f"- The \"{method}\" rule kept every metric below 0.5 % in all {len(cases)} cases.")
    fixed = []
    for c in cases:
        a, b = _rule_row(c, "modal"), _rule_row(c, "static-correction")
        if a["worst"] >= TARGET:
            fixed.append(f"{c['case']['key']} {_pct(a['err_deck_acceleration'])} → {_pct(b['err_deck_acceleration'])} "
                         f"with {c['selections']['static-correction']['n_extra']} vectors")
    extra = [c["selections"]["static-correction"]["n_extra"] for c in cases]
    lines.append(
        f"- Static residual vectors are what makes the difference: the static-correction rule adds {min(extra)}–"
        f"{max(extra)} of them to the band" + (f"; where the modal rule missed, the deck acceleration error went "
                                               f"{'; '.join(fixed)}." if fixed else ".")
        + " A moving axle leaves a short-wave quasi-static residual under the wheel; the dropped modes carry it "
        "at the passing frequencies k·V/l_e and k·V/a, inside the EN band, so the filter cannot remove it and "
        "more normal modes converge on it slowly (the first-n curves of the coach cases flatten at 0.5–1 %)."
    )
    conv = []
    for m in METRICS:
        ratios = []
        for c in cases:
            n = _first_n_below(c, f"err_{m}", TARGET)
            row = next((r for r in c["rows"] if r["family"] == "first-n" and r["n"] == n), None)
            if row is not None and np.isfinite(row[f"err_{m}"]):
                ratios.append(row["f_max_hz"] / c["band"]["filter_hz"])
        n_cases = sum(any(np.isfinite(r[f"err_{m}"]) for r in c["rows"]) for c in cases)
        if ratios:
            conv.append(f"{SHORT[m]} {np.median(ratios):.2g}·f_EN (max {max(ratios):.2g}; {len(ratios)} of {n_cases} "
                        "cases converge on the grid)")
    lines.append("- First n modes, smallest highest-kept frequency from which each metric stays below 0.5 % (median "
                 "over cases): " + "; ".join(conv) + ". Deflections, car-body accelerations and contact forces "
                 "converge well inside the EN band; filtered deck accelerations need the band and more.")
    ratios = [_rule_row(c, "static-correction")["n"] / c["n_free"] for c in cases]
    lines.append(f"- The default rule kept {100 * min(ratios):.0f}–{100 * max(ratios):.0f} % of the free DOFs: the "
                 "thesis frames are meshed with 5 m (steel frames: 0.25 m) elements, so the full models are small "
                 f"({min(c['n_free'] for c in cases)}–{max(c['n_free'] for c in cases)} DOFs) and the band up to "
                 "1.94·f_EN holds a large share of their modes. On finer meshes the band stays and the share falls.")
    t = [_rule_row(c, m)["time_ratio"] for c in cases for m in ("modal", "static-correction")]
    lines.append(f"- CPU time of a rule's run / the full-FE run: {min(t):.2f}–{max(t):.2f} "
                 f"(median {np.median(t):.2f}). On the reference back end a reduced run is hardly cheaper: a step "
                 "costs the Python overhead of the coupled step, not the size of the structure, and the full model "
                 "is only ~100 DOFs.")
    exu = [r for c in cases for r in c.get("exudyn", [])]
    if exu:
        parts = []
        for method in ("modal", "static-correction"):
            rows = [r for r in exu if r["label"] == f"exudyn select({method})"]
            t_m = [r["time_ratio"] for r in rows]
            parts.append(f"select({method}) met 0.5 % in {sum(r['worst'] < TARGET for r in rows)} of {len(rows)} "
                         f"cases at {min(t_m):.2f}–{max(t_m):.2f} of the full-FE CPU time")
        gap = 0.0
        for c in cases:
            for r in c.get("exudyn", []):
                ref = _rule_row(c, r["label"].removeprefix("exudyn select(").removesuffix(")"))
                d = [abs(r[f"err_{m}"] - ref[f"err_{m}"]) for m in METRICS if np.isfinite(r[f"err_{m}"])]
                gap = max([gap, *d])
        lines.append(f"- On the Exudyn back end the same reduced models give errors within {_pct(gap)} of the "
                     "reference back end's (its generalized-α damps little below f_EN): " + "; ".join(parts) + ".")
    st = storey_cases(cases)
    if st:
        ok = [c["case"]["key"] for c in st if c["band"]["dominant_mode"] == c["case"]["storeys"] + 1]
        fn = [{r["n"]: r["err_deck_deflection"] for r in c["rows"] if r["family"] == "first-n"} for c in st]
        e_n = [f[c["case"]["storeys"]] for f, c in zip(fn, st) if c["case"]["storeys"] in f]
        e_n1 = [f[c["case"]["storeys"] + 1] for f, c in zip(fn, st) if c["case"]["storeys"] + 1 in f]
        need = [f"{c['case']['key']} {_first_n_below(c, 'worst', TARGET) or '—'}" for c in st]
        lines.append(
            f"- N + 1 (§2.4.4): the dominant deck mode is mode N + 1 in {len(ok)} of {len(st)} storey cases. The "
            f"first N modes sway the columns and miss {_pct(min(e_n))}–{_pct(max(e_n))} of the peak deck deflection, "
            f"so N + 1 modes are necessary — but not sufficient: the first N + 1 still miss {_pct(min(e_n1))}–"
            f"{_pct(max(e_n1))} (more as N grows), and 0.5 % on every metric took the first {', '.join(need)} modes."
        )
    for fam, what in (("deck-share", "Picking modes by deck participation (share ≥ 0.1)"),
                      ("craig-bampton", "Craig–Bampton with deck nodes as boundary")):
        hit = sum(_smallest([r for r in c["rows"] if r["family"] == fam]) is not None for c in cases)
        lines.append(f"- {what} reached 0.5 % in {hit} of {len(cases)} cases" + (
            ": it drops the low-share modes that together carry a good part of the deck motion." if fam == "deck-share"
            else ": its constraint modes raise the model's highest frequency (so the time step it needs) and leave "
                 "the deck accelerations worse than static vectors on the same band do."))
    return lines


def _worst_metric(r: dict) -> str:
    errs = {m: r[f"err_{m}"] for m in METRICS if np.isfinite(r[f"err_{m}"])}
    return SHORT[max(errs, key=errs.get)]


def write_report(study: StudyResult, out: Path) -> dict[str, Path]:
    """Write report.md, errors.csv, cases.json and the figures into ``out``; their paths."""
    out.mkdir(parents=True, exist_ok=True)
    files = {
        "csv": write_csv(study.cases, out / "errors.csv"),
        "fronts_dofs": plot_fronts(study.cases, out / "fronts_dofs.png", x="n"),
        "fronts_time": plot_fronts(study.cases, out / "fronts_time.png", x="time_ratio"),
        "metric_convergence": plot_metric_convergence(study.cases, out / "metric_convergence.png"),
        "storey_modes": plot_storey_modes(study.cases, out / "storey_modes.png"),
    }
    (out / "cases.json").write_text(json.dumps(study.cases, indent=1, default=float))
    files["json"] = out / "cases.json"
    (out / "report.md").write_text(markdown(study, files))
    files["report"] = out / "report.md"
    return files
