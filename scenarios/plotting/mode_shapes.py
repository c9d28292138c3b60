"""Mode-shape figures: the deformed frame over the undeformed one, one panel per mode.

Inside each element the deformed shape is the element's own interpolation — linear
axial displacement and cubic Hermite transverse displacement (thesis eq. 2.6–2.7) in the
element's local axes — so curved members look curved even on coarse meshes. Cracks are marked by an orange cross.
The shapes are mass-normalised (φᵀMφ = 1, so a displacement of φ is in kg^-½); each is drawn with
its largest displacement at a fixed share of the frame's extent, and its panel states max |φ| and
the factor it is drawn with. A legend below the panels names the colours (the dominant kind of each
mode: deck, sway, vertical) and the marks. Figures are drawn on a bare Agg canvas (no pyplot
state), safe in scripts and tests.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from fe_frame.fem.assembly import Assembled
from fe_frame.fem.elements import hermite
from fe_frame.fem.mesh import Mesh
from fe_frame.fem.modal import Modes, Participation
from fe_frame.io_safety import save_figure

#: Largest drawn displacement as a fraction of the structure's larger extent.
DEFAULT_AMPLITUDE = 0.12

_KIND_COLOURS = {"deck": "#c0392b", "sway": "#2471a3", "vertical": "#7d3c98"}


def element_curves(mesh: Mesh, u_full: np.ndarray, scale: float, n_points: int = 13) -> np.ndarray:
    """Deformed centre lines of all elements.

    Parameters
    ----------
    mesh : Mesh
    u_full : ndarray, shape (n_dofs,)
        Global displacement vector (u_x, u_y, θ per node) [m, rad].
    scale : float
        Factor applied to the displacements before drawing [-].
    n_points : int
        Points per element along ξ ∈ [0, 1].

    Returns
    -------
    ndarray, shape (n_elements, n_points, 2)
        x, y of the deformed centre line [m].
    """
    xi = np.linspace(0.0, 1.0, n_points)
    a, b = mesh.elements[:, 0], mesh.elements[:, 1]
    pa, pb = mesh.nodes[a], mesh.nodes[b]
    d = pb - pa
    L = np.hypot(d[:, 0], d[:, 1])
    t = d / L[:, None]  # unit tangent (c, s)
    nrm = np.stack([-t[:, 1], t[:, 0]], axis=1)  # unit normal (-s, c)
    ua = u_full[np.stack([3 * a, 3 * a + 1], axis=1)]
    ub = u_full[np.stack([3 * b, 3 * b + 1], axis=1)]
    # local axial u and transverse w at both ends; rotations are the same in both frames
    u1, u2 = np.einsum("ej,ej->e", ua, t), np.einsum("ej,ej->e", ub, t)
    w1, w2 = np.einsum("ej,ej->e", ua, nrm), np.einsum("ej,ej->e", ub, nrm)
    th1, th2 = u_full[3 * a + 2], u_full[3 * b + 2]
    curves = np.empty((mesh.n_elements, n_points, 2))
    for e in range(mesh.n_elements):
        N = hermite(xi, L[e])[0]  # (n_points, 4)
        w = N @ np.array([w1[e], th1[e], w2[e], th2[e]])
        u = (1.0 - xi) * u1[e] + xi * u2[e]
        base = pa[e] + np.outer(xi, d[e])
        curves[e] = base + scale * (np.outer(u, t[e]) + np.outer(w, nrm[e]))
    return curves


def _legend_handles(kinds, idx: list[int], cracked: bool, colour_default: str) -> list:  # noqa: ANN001
    """Legend entries: a line per mode kind drawn (or one for all), the undeformed frame, nodes, supports, cracks."""
    from matplotlib.lines import Line2D

    shown = sorted({kinds[k] for k in idx}, key=list(_KIND_COLOURS).index) if kinds is not None else []
    handles = [Line2D([], [], color=_KIND_COLOURS[k], lw=2.2, label=f"{k} mode") for k in shown]
    if not handles:
        handles = [Line2D([], [], color=colour_default, lw=2.2, label="mode shape")]
    handles += [Line2D([], [], color="0.72", lw=1.0, ls="--", label="undeformed"),
                Line2D([], [], color="k", marker=".", ls="none", ms=5, label="element ends"),
                Line2D([], [], color="0.25", marker="^", ls="none", ms=7, label="fixed support")]
    if cracked:
        handles.append(Line2D([], [], color="#e67e22", marker="X", ls="none", ms=8, mec="k", mew=0.6, label="crack"))
    return handles


def plot_modes(
    mesh: Mesh,
    system: Assembled,
    modes: Modes,
    path: str | Path,
    *,
    title: str | None = None,
    participation: Participation | None = None,
    mode_indices: Sequence[int] | None = None,
    n_cols: int | None = None,
    amplitude: float = DEFAULT_AMPLITUDE,
) -> Path:
    """Write a PNG with one panel per mode: deformed shape over the undeformed frame.

    Parameters
    ----------
    mesh, system, modes
        The structure and its modes (shapes on the free DOFs of ``system``).
    path : str or Path
        PNG file to write (folders are created).
    title : str, optional
        Figure title.
    participation : Participation, optional
        If given, each panel names the mode's dominant kind (deck / sway / vertical).
    mode_indices : sequence of int, optional
        0-based modes to draw (default: all).
    n_cols : int, optional
        Panels per row (default: up to 4).
    amplitude : float
        Largest drawn displacement as a fraction of the structure's extent [-].

    Returns
    -------
    Path
        The file written.
    """
    idx = list(range(modes.n_modes)) if mode_indices is None else [int(k) for k in mode_indices]
    if not idx:
        raise ValueError("mode_indices must name at least one mode, got none")
    for k in idx:
        if not 0 <= k < modes.n_modes:
            raise ValueError(f"mode_indices holds {k}, outside [0, {modes.n_modes - 1}]")
    if not 0.0 < amplitude <= 1.0:
        raise ValueError(f"amplitude must lie in (0, 1], got {amplitude!r}")
    kinds = participation.dominant() if participation is not None else None
    full = system.dofs.expand(modes.shapes[:, idx])
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    extent = float(max(hi - lo))
    n_cols = n_cols or min(len(idx), 4)
    n_rows = math.ceil(len(idx) / n_cols)
    aspect = (hi[1] - lo[1] + 0.3 * extent) / (hi[0] - lo[0] + 0.3 * extent)
    panel_w = 3.6
    panel_h = min(max(panel_w * aspect, 1.8), 6.0) + 0.5
    legend_h = 0.7
    fig = Figure(figsize=(panel_w * n_cols, panel_h * n_rows + (0.5 if title else 0.0) + legend_h), dpi=110)
    FigureCanvasAgg(fig)
    undeformed = element_curves(mesh, np.zeros(mesh.n_dofs), 0.0, n_points=2)
    fixed_nodes = np.unique(mesh.fixed_dofs // 3)
    widths = np.full(mesh.n_elements, 1.6)
    widths[mesh.deck_elements] = 2.2  # the deck drawn a little heavier
    for p, k in enumerate(idx):
        ax = fig.add_subplot(n_rows, n_cols, p + 1)
        u = full[:, p]
        trans = np.hypot(u[0::3], u[1::3]).max()
        scale = amplitude * extent / trans if trans > 0 else 0.0
        ax.add_collection(LineCollection(undeformed, colors="0.72", linewidths=1.0, linestyles="--", zorder=1))
        kind = kinds[k] if kinds is not None else None
        colour = _KIND_COLOURS.get(kind, "#1a5276")
        curves = element_curves(mesh, u, scale)
        ax.add_collection(LineCollection(curves, colors=colour, linewidths=widths, capstyle="round", zorder=3))
        for e, crack in ((e, c) for e, cs in mesh.cracks.items() for c in cs):
            seg = curves[e]
            s_ = np.linspace(0.0, 1.0, seg.shape[0])
            ax.plot(np.interp(crack.xi, s_, seg[:, 0]), np.interp(crack.xi, s_, seg[:, 1]), marker="X",
                    color="#e67e22", ms=8, mec="k", mew=0.6, zorder=6)
        ends = np.concatenate([curves[:, 0], curves[-1:, -1]])
        ax.plot(ends[:, 0], ends[:, 1], ".", color="k", ms=2.5, zorder=4)
        ax.plot(mesh.nodes[fixed_nodes, 0], mesh.nodes[fixed_nodes, 1], marker="^", ls="none",
                color="0.25", ms=7, zorder=5)
        label = f"Mode {k + 1}: {modes.frequencies_hz[k]:.4f} Hz"
        if kind is not None:
            label += f"  ({kind})"
        ax.set_title(f"{label}\nmax |φ| = {trans:.3g} kg$^{{-1/2}}$, drawn × {scale:.3g}", fontsize=9)
        ax.set_aspect("equal")
        pad = (amplitude + 0.06) * extent
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_axis_off()
    fig.legend(handles=_legend_handles(kinds, idx, bool(mesh.cracks), colour_default="#1a5276"),
               loc="lower center", ncol=7, fontsize=8, frameon=False,
               title=f"mass-normalised shapes (φᵀMφ = 1), each drawn with its largest displacement at "
                     f"{amplitude:.0%} of the frame's extent ({extent:.4g} m)", title_fontsize=8)
    bottom = legend_h / fig.get_figheight()
    if title:
        fig.suptitle(title, fontsize=11)
        fig.tight_layout(rect=(0.0, bottom, 1.0, 1.0 - 0.45 / fig.get_figheight()))
    else:
        fig.tight_layout(rect=(0.0, bottom, 1.0, 1.0))
    out = Path(path)
    save_figure(fig, out)
    return out
