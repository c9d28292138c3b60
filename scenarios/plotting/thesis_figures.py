"""Figures of the thesis studies: panels of curves, surfaces with their contour maps, colour maps.

The studies compute what to draw (from their sweep tables); these functions only lay it
out: one PNG per call, every axis labelled with its unit, reference lines and marked
points with a legend entry, so a figure reads without the report around it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import PowerNorm  # noqa: E402

from fe_frame.io_safety import save_figure
from scenarios.plotting.figure_jobs import drawn

#: Colours of reference lines (resonance, cancellation, thesis values), in order.
MARK_COLOURS = ("tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink")


@dataclass(frozen=True)
class Line:
    """A curve: ``y`` over ``x`` (shape (n,) each) with its legend ``label`` and matplotlib ``style``."""

    x: np.ndarray
    y: np.ndarray
    label: str = ""
    style: str = "-"
    width: float = 1.2
    colour: str | None = None


@dataclass(frozen=True)
class Mark:
    """A reference line (``x`` or ``y`` given: vertical / horizontal) or point (both given)."""

    label: str
    x: float | None = None
    y: float | None = None


@dataclass(frozen=True)
class Panel:
    """One axes of a `line_panels` figure."""

    title: str
    xlabel: str
    ylabel: str
    lines: Sequence[Line] = field(default_factory=tuple)
    marks: Sequence[Mark] = field(default_factory=tuple)
    shade_from: float | None = None  # x beyond which the background is grey (free vibration)
    xlim: tuple[float, float] | None = None


#: Resolution of the PNGs [dots per inch].
DPI = 110


def _finish(fig: plt.Figure, path: Path) -> Path:
    # The constrained layout is computed once at the PNG's resolution, then the figure is drawn once: savefig
    # with a layout engine would first draw the whole figure without output only to lay it out (a third of
    # the figure's time), then draw it again with the engine switched off, which is what happens here.
    fig.set_dpi(DPI)
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)
        fig.set_layout_engine(None)  # no engine (not "none", a placeholder that savefig would lay out for)
    save_figure(fig, path, dpi=DPI)
    plt.close(fig)
    return path


def _draw_marks(ax: plt.Axes, marks: Sequence[Mark]) -> None:
    colours: dict[str, str] = {}
    for m in marks:
        first = m.label not in colours
        colour = colours.setdefault(m.label, MARK_COLOURS[len(colours) % len(MARK_COLOURS)])
        label = m.label if first else None  # one legend entry per kind of mark
        if m.x is not None and m.y is not None:
            ax.plot([m.x], [m.y], "*", color=colour, ms=11, label=label, zorder=5)
        elif m.x is not None:
            ax.axvline(m.x, color=colour, ls="--", lw=1.0, label=label)
        elif m.y is not None:
            ax.axhline(m.y, color=colour, ls="--", lw=1.0, label=label)


@drawn
def line_panels(panels: Sequence[Panel], path: str | Path, *, ncols: int = 1, title: str = "",
                panel_size: tuple[float, float] = (6.0, 3.4)) -> Path:
    """A grid of line plots, one `Panel` each, written to PNG ``path``."""
    path = Path(path)
    n = len(panels)
    if n == 0:
        raise ValueError("line_panels needs at least one panel")
    ncols = max(1, min(ncols, n))
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(panel_size[0] * ncols, panel_size[1] * nrows),
                             squeeze=False, constrained_layout=True)
    for ax, p in zip(axes.ravel(), panels):
        for ln in p.lines:
            ax.plot(ln.x, ln.y, ln.style, lw=ln.width, ms=3, label=ln.label or None, color=ln.colour)
        if p.shade_from is not None:
            lo, hi = ax.get_xlim()
            if hi > p.shade_from:
                ax.axvspan(p.shade_from, hi, color="0.92", zorder=0)
                ax.set_xlim(lo, hi)
        _draw_marks(ax, p.marks)
        if p.xlim is not None:
            ax.set_xlim(*p.xlim)
        ax.set_title(p.title, fontsize=10)
        ax.set_xlabel(p.xlabel)
        ax.set_ylabel(p.ylabel)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[1]:
            ax.legend(fontsize=7.5, loc="best")
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title, fontsize=11)
    return _finish(fig, path)


@drawn
def surface_contour(x: np.ndarray, y: np.ndarray, z: np.ndarray, path: str | Path, *, xlabel: str, ylabel: str,
                    zlabel: str, title: str, lines: Sequence[Line] = (), marks: Sequence[Mark] = ()) -> Path:
    """A 3-D surface of ``z`` (shape (len(y), len(x))) beside its filled contour map.

    ``lines`` are drawn on the contour map (e.g. the resonance line V = f·Lf), ``marks``
    as points or reference lines on it. The largest value is starred on both views.
    """
    path = Path(path)
    X, Y = np.meshgrid(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    Z = np.asarray(z, dtype=float)
    if Z.shape != X.shape or min(Z.shape) < 2:
        raise ValueError(f"surface_contour needs z of shape (len(y), len(x)) with both >= 2, got {Z.shape} for "
                         f"{len(y)} y and {len(x)} x values")
    fig = plt.figure(figsize=(14, 5.6), constrained_layout=True)
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.plot_surface(X, Y, np.ma.masked_invalid(Z), cmap="viridis", linewidth=0, antialiased=True)
    ax3.set_xlabel(xlabel)
    ax3.set_ylabel(ylabel)
    ax3.set_zlabel(zlabel)
    ax3.view_init(elev=30, azim=-130)
    ax = fig.add_subplot(1, 2, 2)
    levels = 24
    cs = ax.contourf(X, Y, Z, levels=levels, cmap="viridis")
    ax.contour(X, Y, Z, levels=levels, colors="k", linewidths=0.25, alpha=0.5)
    fig.colorbar(cs, ax=ax, label=zlabel)
    for ln in lines:
        ax.plot(ln.x, ln.y, ln.style, color="k", lw=2.0 if ln.width >= 1.2 else ln.width, label=ln.label or None)
    _draw_marks(ax, marks)
    if np.any(np.isfinite(Z)):
        k = np.unravel_index(int(np.nanargmax(Z)), Z.shape)
        ax.plot(X[k], Y[k], "r*", ms=13, label=f"max {Z[k]:.3g} at ({X[k]:.3g}, {Y[k]:.3g})")
        ax3.scatter([X[k]], [Y[k]], [Z[k]], color="r", marker="*", s=120)
    ax.set_xlim(float(np.min(X)), float(np.max(X)))
    ax.set_ylim(float(np.min(Y)), float(np.max(Y)))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8, loc="upper left", framealpha=0.85)
    fig.suptitle(title, fontsize=11)
    return _finish(fig, path)


@dataclass(frozen=True)
class MapPanel:
    """One colour map: ``z`` (shape (len(y), len(x))) over ``x`` × ``y``, with reference lines and points."""

    title: str
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    xlabel: str
    ylabel: str
    zlabel: str
    hlines: Sequence[tuple[float, str]] = field(default_factory=tuple)  # (y, text), e.g. natural frequencies
    marks: Sequence[Mark] = field(default_factory=tuple)


@drawn
def map_panels(panels: Sequence[MapPanel], path: str | Path, *, ncols: int = 2, title: str = "",
               panel_size: tuple[float, float] = (7.0, 4.6), gamma: float = 1.0) -> Path:
    """Colour maps side by side (e.g. speed × frequency × amplitude), one `MapPanel` each.

    ``gamma`` < 1 stretches the low end of the colour scale (colour ∝ z^gamma), so that
    peaks much smaller than the largest one stay visible; the colour bar keeps z's values.
    """
    path = Path(path)
    n = len(panels)
    if n == 0:
        raise ValueError("map_panels needs at least one panel")
    ncols = max(1, min(ncols, n))
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(panel_size[0] * ncols, panel_size[1] * nrows),
                             squeeze=False, constrained_layout=True)
    for ax, p in zip(axes.ravel(), panels):
        z = np.ma.masked_invalid(np.asarray(p.z, dtype=float))
        norm = PowerNorm(gamma, vmin=0.0, vmax=float(z.max())) if gamma != 1.0 and z.count() else None
        mesh = ax.pcolormesh(np.asarray(p.x, dtype=float), np.asarray(p.y, dtype=float), z, cmap="magma",
                             shading="nearest", norm=norm)
        fig.colorbar(mesh, ax=ax, label=p.zlabel)
        x_right = float(np.max(p.x))
        y_lo, y_hi = float(np.min(p.y)), float(np.max(p.y))
        last = -np.inf
        for yv, text in sorted(p.hlines):
            if y_lo <= yv <= y_hi:
                ax.axhline(yv, color="w", ls=":", lw=0.8, alpha=0.8)
                if yv - last > 0.035 * (y_hi - y_lo):  # labels closer than this would overprint
                    ax.text(x_right, yv, f"{text} ", color="w", fontsize=7, va="bottom", ha="right")
                    last = yv
        for j, m in enumerate(p.marks):
            if m.x is not None and m.y is not None:
                ax.plot([m.x], [m.y], "o", mfc="none", mec=MARK_COLOURS[j % len(MARK_COLOURS)], mew=1.6, ms=10,
                        label=m.label)
        ax.set_title(p.title, fontsize=10)
        ax.set_xlabel(p.xlabel)
        ax.set_ylabel(p.ylabel)
        if ax.get_legend_handles_labels()[1]:
            ax.legend(fontsize=7, loc="upper left", framealpha=0.8)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title, fontsize=11)
    return _finish(fig, path)
