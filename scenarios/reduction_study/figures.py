"""The reduction study's figures: error–cost fronts, each metric against the highest kept frequency,
and the N + 1 modes of the storey frames (PNG).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from fe_frame.io_safety import save_figure
from fe_frame.reduction.error import METRICS
from scenarios.reduction_study.result import FAMILIES, KAPPA, TARGET

MARKERS = {"first-n": "o-", "deck-share": "s", "cut-off": "^", "craig-bampton": "D", "component-modes": "v",
           "static-correction": "P", "rule": "*", "exudyn": "X"}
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
    save_figure(fig, path, dpi=90)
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
        ax.axvline(KAPPA, color="grey", lw=0.8, ls=":")
        ax.set_title(metric.replace("_", " "), fontsize=9)
        ax.set_xlabel("highest kept frequency / f_EN", fontsize=8)
        ax.set_ylabel("relative error", fontsize=8)
    axes[0, 0].legend(fontsize=5, ncol=2)
    fig.tight_layout()
    save_figure(fig, path, dpi=90)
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
    save_figure(fig, path, dpi=90)
    plt.close(fig)
    return path


