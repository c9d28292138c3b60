"""The numbering a structure file refers to: members (0-based index) and thesis points (element centres).

Cracks are placed by ``member`` + ``position`` or by ``point``; outputs by ``point``,
``member`` + ``xi`` or ``deck_x``. This figure draws the frame with every member's index
in a box at its middle and every point number at its element centre, the deck's x axis,
and the cracks (orange crosses). Drawn on a bare Agg canvas (no pyplot state).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from fe_frame.fem.mesh import Mesh
from fe_frame.io_safety import save_figure

#: Member colours by kind (the mode-shape figure draws the deck heavier, as here).
_KIND = {"beam": "#1a5276", "column": "0.35"}


def plot_numbering(mesh: Mesh, path: str | Path, *, title: str = "") -> Path:
    """Write a PNG of the members (boxed indices) and thesis points (small numbers) of ``mesh``.

    Parameters
    ----------
    mesh : Mesh
    path : str or Path
        PNG to write (folders are created).
    title : str
        Figure title.
    """
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    extent = float(max(hi - lo))
    width = 11.0
    height = float(np.clip(width * (hi[1] - lo[1] + 0.25 * extent) / (hi[0] - lo[0] + 0.25 * extent), 3.0, 9.0))
    fig = Figure(figsize=(width, height + 0.6), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    # Many elements make point labels collide: label every k-th one (always the first and last of a member).
    n_labels = mesh.n_elements
    step = max(1, int(np.ceil(n_labels / 120)))
    for i, m in enumerate(mesh.members):
        (x0, y0), (x1, y1) = m.start, m.end
        deck = m.kind == "beam" and m.storey == max(mm.storey for mm in mesh.members)
        ax.plot([x0, x1], [y0, y1], color=_KIND[m.kind], lw=3.0 if deck else 2.0, solid_capstyle="round", zorder=2)
        # Member boxes beside the member (below a beam, left of a column), point numbers on the other side.
        box = np.array([-0.025, 0.0]) if m.kind == "column" else np.array([0.0, -0.04])
        ax.text((x0 + x1) / 2 + box[0] * extent, (y0 + y1) / 2 + box[1] * extent, str(i),
                ha="center", va="center", fontsize=10, weight="bold",
                color="w", zorder=5, bbox={"boxstyle": "round,pad=0.25", "fc": _KIND[m.kind], "ec": "none"})
        ends = {m.elements[0], m.elements[-1]}
        for e in m.elements:
            if e % step and e not in ends:
                continue
            a, b = mesh.nodes[mesh.elements[e]]
            c = (a + b) / 2
            vertical = abs(b[0] - a[0]) < abs(b[1] - a[1])
            off = np.array([0.01, 0.0]) if vertical else np.array([0.0, 0.012])
            ax.text(*(c + off * extent), str(e + 1), fontsize=6.5, color="#7b241c", zorder=4,
                    ha="left" if vertical else "center", va="center" if vertical else "bottom")
            ax.plot(*c, ".", color="#7b241c", ms=2.5, zorder=3)
    for e, crack in ((e, c) for e, cs in mesh.cracks.items() for c in cs):
        a, b = mesh.nodes[mesh.elements[e]]
        p = a + crack.xi * (b - a)
        ax.plot(*p, marker="X", color="#e67e22", ms=11, mec="k", mew=0.7, zorder=6,
                label=f"crack a/h = {crack.depth_ratio:g} in element {e} (point {e + 1})")
    fixed = np.unique(mesh.fixed_dofs // 3)
    ax.plot(mesh.nodes[fixed, 0], mesh.nodes[fixed, 1], "^", color="0.25", ms=9, ls="none", zorder=5,
            label="fixed base")
    ax.plot([], [], "s", color=_KIND["beam"], ms=9, ls="none", label="member index (0-based), beam")
    ax.plot([], [], "s", color=_KIND["column"], ms=9, ls="none", label="member index, column")
    ax.plot([], [], ".", color="#7b241c", ls="none",
            label="thesis point number (element centre, element index + 1)" + (f", every {step}th" if step > 1
                                                                              else ""))
    ax.set_aspect("equal")
    pad = 0.08 * extent
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_xlabel("x along the deck [m] (deck_x of outputs and cracks)")
    ax.set_ylabel("height [m]")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2, fontsize=8, frameon=False)
    ax.set_title(title or "member and point numbering", fontsize=11)
    ax.grid(alpha=0.2)
    out = Path(path)
    save_figure(fig, out, dpi=110, bbox_inches="tight")  # the legend below the axes stays in the file
    return out
