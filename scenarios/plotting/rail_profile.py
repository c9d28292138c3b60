"""The rail profile of a run and its speed history: what the wheels ride on, and how fast.

A small figure beside a run's histories (``vsi run`` writes it as ``profile.png``): the rail height
r(x) [mm] over every wheel's path, the deck shaded, its slope r'(x) [mrad] below (a linear profile's
rounded corners show as ramps of the slope), and, when the speed changes, the train's speed over time.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fe_frame.io_safety import save_figure  # noqa: E402
from fe_frame.scenario import Scenario  # noqa: E402
from fe_frame.track.profiles import wheel_path  # noqa: E402

#: Samples of the profile drawn (enough for a corner rounded over 1e-4 of the path).
SAMPLES = 20001


def plot_rail_profile(scenario: Scenario, path: str | Path, *, title: str = "") -> Path:
    """Draw the rail profile (and a changing speed) of ``scenario`` into the PNG ``path``.

    Raises
    ------
    ValueError
        If the scenario has neither a rail profile nor a changing speed (nothing to draw).
    """
    irr = scenario.irregularity
    if irr is None and not scenario.varying_speed:
        raise ValueError(f"scenario {scenario.name!r} has a level rail and a constant speed: no profile to draw")
    rows = (2 if irr is not None else 0) + (1 if scenario.varying_speed else 0)
    fig, axes = plt.subplots(rows, 1, figsize=(7, 1.9 * rows + 0.6), constrained_layout=True, squeeze=False)
    axes = list(axes[:, 0])
    L = scenario.deck_length()
    if irr is not None:
        lo, hi = wheel_path(scenario)
        x = np.linspace(lo, hi, SAMPLES)
        for ax, d, scale, label in ((axes[0], 0, 1e3, "rail height r [mm]"),
                                    (axes[1], 1, 1e3, "slope r' [mrad]")):
            ax.plot(x, scale * np.asarray(irr(x, d)), lw=1.0, color="C0")
            ax.axvspan(0.0, L, color="0.85", zorder=0, label="deck" if d == 0 else None)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8, loc="upper right")
        axes[1].set_xlabel("x along the track [m] (0: the deck's left end; upward r positive)")
        axes = axes[2:]
    if scenario.varying_speed:
        ax = axes[0]
        t = np.linspace(0.0, scenario.duration(L), 2001)
        v = scenario.motion.velocity(t)
        ax.plot(t, v, color="C1", lw=1.2)
        t_leave = scenario.leave_time(L)
        if np.isfinite(t_leave):
            ax.axvline(t_leave, color="0.5", ls="--", lw=0.8, label="last axle leaves the deck")
            ax.legend(fontsize=8)
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("train speed [m/s]")
        ax.grid(alpha=0.3)
    fig.suptitle(title or scenario.name, fontsize=10)
    path = save_figure(fig, Path(path), dpi=110)
    plt.close(fig)
    return path
