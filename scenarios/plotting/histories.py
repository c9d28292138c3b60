"""Time histories of one run: structure points by direction, their accelerations, car bodies and contact forces.

One panel per kind and direction, so that a pier's horizontal sway and the deck's vertical
deflection are never read on one axis: vertical displacements [mm], horizontal displacements
[mm], then the accelerations of each direction [m/s²] low-pass filtered at the run's f_EN (the
values to judge against EN 1990, `fe_frame.post.filters.lowpass`), the raw ones in light grey
behind them. Car-body bounce [mm] and wheel contact forces [kN] follow for trains of vehicles;
moving forces have neither (their "contact force" is their constant load). Up to
`MAX_CURVES` curves are drawn one by one; beyond that the panel shows the envelope of all
(shaded) and the curve that reaches furthest from its rest value, and its legend says so. The
legends stand beside the panels, off the data.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fe_frame.fem.points import OutputPoint  # noqa: E402
from fe_frame.io_safety import save_figure  # noqa: E402
from fe_frame.post.filters import lowpass  # noqa: E402
from fe_frame.results import Result  # noqa: E402
from scenarios.plotting.styles import line_style  # noqa: E402

#: A panel draws at most this many curves one by one; more are drawn as their envelope and the worst.
MAX_CURVES = 8
#: Colour of the raw (unfiltered) accelerations behind the filtered ones.
RAW_GREY = "0.78"


def _curves(ax, t: np.ndarray, names: Sequence[str], data: np.ndarray, what: str,  # noqa: ANN001
            rest: np.ndarray | None = None, suffix: str = "") -> None:
    """``data`` (n, n_t) over ``t`` one by one, or beyond `MAX_CURVES` its envelope and the worst curve;
    ``suffix`` follows every curve's name in the legend."""
    if len(names) <= MAX_CURVES:
        for k, (name, y) in enumerate(zip(names, data)):
            ax.plot(t, y, lw=1.0, label=name + suffix, **line_style(k))
        return
    rest = np.zeros(len(names)) if rest is None else np.asarray(rest, dtype=float)
    worst = int(np.argmax(np.max(np.abs(data - rest[:, None]), axis=1)))
    ax.fill_between(t, data.min(axis=0), data.max(axis=0), color="tab:blue", alpha=0.25, lw=0,
                    label=f"envelope of all {len(names)} {what}{suffix}")
    ax.plot(t, data[worst], lw=1.0, color="k", label=f"{names[worst]}{suffix}: furthest from rest")


def plot_histories(result: Result, path: str | Path, *, title: str = "",
                   outputs: Sequence[OutputPoint] | None = None) -> Path:
    """Panels over time t [s], shaded after t_f (the last axle leaves: free vibration); module docstring.

    Parameters
    ----------
    result : Result
    path : str or Path
        PNG to write.
    title : str
    outputs : sequence of OutputPoint, optional
        The run's output points, for their directions; without them every point counts as vertical.

    Returns
    -------
    Path
    """
    path = Path(path)
    tt = result.t
    direction = {p.name: p.direction for p in outputs or ()}
    by_dir = {d: [i for i, n in enumerate(result.point_names) if direction.get(n, "vertical") == d]
              for d in ("vertical", "horizontal")}
    meta = result.metadata
    f_cut = meta.plausibility.cutoff_hz if meta is not None and meta.plausibility is not None else None
    dt = float(tt[1] - tt[0]) if tt.size > 1 else 1.0
    body = [i for i, n in enumerate(result.vehicle_dof_names) if n.endswith("body.y")]
    vehicles = len(result.vehicle_dof_names) > 0  # moving forces have no DOF and a constant "contact force"
    panels: list[tuple[str, str, list[int]]] = []
    panels += [(f"{d} displacement [mm]", "u", idx) for d, idx in by_dir.items() if idx]
    panels += [(f"{d} acceleration [m/s²]", "a", idx) for d, idx in by_dir.items() if idx]
    if body:
        panels.append(("car-body bounce [mm]", "body", body))
    if vehicles and result.wheel_names:
        panels.append(("contact force [kN]", "wheel", []))
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 2.6 * len(panels) + 0.8), sharex=True, squeeze=False,
                             constrained_layout=True)
    axes = axes[:, 0]
    for ax, (label, kind, idx) in zip(axes, panels):
        if kind == "u":
            _curves(ax, tt, [result.point_names[i] for i in idx], result.displacement[idx] * 1e3, "points")
        elif kind == "a":
            names = [result.point_names[i] for i in idx]
            raw = result.acceleration[idx]
            filt = lowpass(raw, dt, f_cut) if f_cut is not None else raw
            for y in raw if f_cut is not None else ():
                ax.plot(tt, y, lw=0.6, color=RAW_GREY, zorder=1)
            if f_cut is not None:
                ax.plot([], [], lw=0.6, color=RAW_GREY, label="raw (all modes)")
            _curves(ax, tt, names, filt, "points", suffix=f" ≤ f_EN = {f_cut:.3g} Hz" if f_cut is not None else "")
        elif kind == "body":
            _curves(ax, tt, [result.vehicle_dof_names[i] for i in idx], result.vehicle_displacement[idx] * 1e3,
                    "car bodies")
        else:
            f = result.contact_force / 1e3
            _curves(ax, tt, list(result.wheel_names), f, "wheels", rest=f[:, 0])
        ax.set_ylabel(label, fontsize=9)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))  # beside the curves, not on them
    tf = result.t_leave
    axes[-1].set_xlabel(f"time t [s]   (shaded after t_f = {tf:.3g} s, when the last axle leaves the deck: "
                        "free vibration)")
    for a in axes:
        a.grid(alpha=0.3)
        if 0 < tf < float(np.max(tt)):
            a.axvspan(tf, float(np.max(tt)), color="0.92", zorder=0)
    axes[0].set_title(title or "time histories")
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path
