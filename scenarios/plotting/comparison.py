"""Comparison figures for validation studies: panels of labelled curves over a common layout.

Drawn on a bare Agg canvas (no pyplot state), so scripts and tests can call them freely.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from fe_frame.io_safety import save_figure

_VLINE_COLOURS = ("0.25", "#8e44ad", "0.55", "#c0392b")  # marker lines, apart from the default cycle


@dataclass(frozen=True)
class Curve:
    """One line: ``x`` and ``y`` of equal shape (n,), in the panel's units.

    ``style`` is a matplotlib format string, ``width`` the line width [pt], ``colour`` a
    matplotlib colour (None: the next of the axes' cycle).
    """

    x: np.ndarray
    y: np.ndarray
    label: str
    style: str = "-"
    width: float = 1.2
    colour: str | None = None


@dataclass(frozen=True)
class Panel:
    """One axes: title, axis labels (with units) and its curves; ``vlines`` mark x positions (e.g. t_leave)."""

    title: str
    xlabel: str
    ylabel: str
    curves: tuple[Curve, ...]
    vlines: tuple[tuple[float, str], ...] = field(default=())


def save_panels(path: str | Path, panels: Sequence[Panel], *, suptitle: str = "", ncols: int = 1,
                panel_size: tuple[float, float] = (7.0, 3.4)) -> Path:
    """Write ``panels`` as one PNG (``ncols`` per row) and return its path.

    Parameters
    ----------
    path : str or Path
        Output file; parent directories are created.
    panels : sequence of Panel
    suptitle : str
        Figure title.
    ncols : int
        Panels per row.
    panel_size : (float, float)
        Width and height of one panel [inch].
    """
    if len(panels) == 0:
        raise ValueError("save_panels needs at least one panel")
    path = Path(path)
    nrows = -(-len(panels) // ncols)
    fig = Figure(figsize=(panel_size[0] * ncols, panel_size[1] * nrows + (0.4 if suptitle else 0.0)),
                 layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, panel in zip(axes, panels):
        for c in panel.curves:
            ax.plot(c.x, c.y, c.style, lw=c.width, label=c.label, **({"color": c.colour} if c.colour else {}))
        for k, (x, label) in enumerate(panel.vlines):
            ax.axvline(x, color=_VLINE_COLOURS[k % len(_VLINE_COLOURS)], ls="-.", lw=1.0, label=label)
        ax.set_title(panel.title, fontsize=10)
        ax.set_xlabel(panel.xlabel)
        ax.set_ylabel(panel.ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    if suptitle:
        fig.suptitle(suptitle, fontsize=11)
    save_figure(fig, path, dpi=120)
    return path
