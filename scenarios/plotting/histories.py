"""Time histories of one run: structure points, car bodies and contact forces."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fe_frame.io_safety import save_figure
from fe_frame.results import Result  # noqa: E402
from scenarios.plotting.styles import line_style  # noqa: E402


def plot_histories(result: Result, path: str | Path, *, title: str = "") -> Path:
    """Four panels over time t [s], shaded after t_f (the last axle leaves: free vibration).

    Deflections [mm] and accelerations [m/s²] of the structure points, car-body bounce
    [mm], and wheel contact forces [kN]. Returns the PNG path.
    """
    path = Path(path)
    tt = result.t
    fig, axes = plt.subplots(4, 1, figsize=(10, 11), sharex=True, constrained_layout=True)
    panels = [
        (axes[0], result.point_names, result.displacement * 1e3, "structure displacement [mm]"),
        (axes[1], result.point_names, result.acceleration, "structure acceleration [m/s²]"),
    ]
    body = [i for i, n in enumerate(result.vehicle_dof_names) if n.endswith("body.y")]
    panels.append((axes[2], [result.vehicle_dof_names[i] for i in body],
                   result.vehicle_displacement[body] * 1e3, "car-body bounce [mm]"))
    for ax, names, data, label in panels:
        shown = list(range(len(names)))
        if len(shown) > 8:  # a long train: first, middle and last car keep the plot readable
            shown = sorted({0, len(names) // 2, len(names) - 1})
        for k, i in enumerate(shown):
            ax.plot(tt, data[i], lw=1.0, label=names[i], **line_style(k))
        ax.set_ylabel(label)
        if shown:
            ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))  # beside the curves, not on them
    ax = axes[3]
    wheels = list(range(len(result.wheel_names)))
    if len(wheels) > 8:
        wheels = sorted({0, len(wheels) // 2, len(wheels) - 1})
    for k, i in enumerate(wheels):
        ax.plot(tt, result.contact_force[i] / 1e3, lw=1.0, label=result.wheel_names[i], **line_style(k))
    ax.set_ylabel("contact force [kN]")
    if wheels:
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))
    tf = result.t_leave
    ax.set_xlabel(f"time t [s]   (shaded after t_f = {tf:.3g} s, when the last axle leaves the deck: "
                  "free vibration)")
    for a in axes:
        a.grid(alpha=0.3)
        if 0 < tf < float(np.max(tt)):
            a.axvspan(tf, float(np.max(tt)), color="0.92", zorder=0)
    axes[0].set_title(title or "time histories")
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path
