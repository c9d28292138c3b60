"""The braking study's figures: the pier-top sway over time per case, and every case's peaks against the
vertical-only model's (PNG, `scenarios.braking_study.study`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fe_frame.io_safety import save_figure  # noqa: E402
from scenarios.plotting.styles import line_style  # noqa: E402


def plot_sway(per: dict, frame: str, path: Path) -> Path:
    """Sway of the first top-storey joint [mm] and the train's speed [m/s] over time, one curve per case."""
    fig, (ax, av) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True,
                                 gridspec_kw={"height_ratios": (3, 1)})
    shown = [k for k in per["histories"] if not k.startswith("decelerating")]
    for i, label in enumerate(shown):
        t, sway, speed = per["histories"][label]
        style = line_style(i)
        ax.plot(t, sway * 1e3, lw=1.1, label=label, **style)
        av.plot(t, speed, lw=1.1, **style)
    ax.set_ylabel("sway of the first top joint [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    ax.set_title(f"{frame}: braking at 1 m/s² from the start of each bay, against the vertical-only model",
                 fontsize=9)
    av.set_ylabel("speed [m/s]")
    av.set_xlabel(f"time t [s] (0: the first axle {-per['entry_m']:g} m before the deck)")
    av.grid(alpha=0.3)
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def plot_peaks(results: dict, path: Path) -> Path:
    """Peak sway and peak summed base shear of every case, as multiples of the vertical-only model's."""
    fig, axes = plt.subplots(1, len(results), figsize=(5.5 * len(results), 4.5), constrained_layout=True,
                             squeeze=False)
    for ax, (frame, per) in zip(axes[0], results.items()):
        v = per["cases"]["vertical"]
        labels = list(per["cases"])
        x = np.arange(len(labels))
        sway = [per["cases"][k]["sway_m"] / v["sway_m"] for k in labels]
        shear = [per["cases"][k]["base_shear_N"] / v["base_shear_N"] for k in labels]
        ax.bar(x - 0.2, sway, 0.4, label="peak sway")
        ax.bar(x + 0.2, shear, 0.4, label="peak base shear (all columns)")
        ax.axhline(1.0, color="0.4", lw=0.8, ls="--")
        ax.set_yscale("log")  # the EN 1991-2 load case is an order of magnitude above the train's own braking
        ax.set_xticks(x, labels, rotation=35, ha="right", fontsize=8)
        ax.set_ylabel("× the vertical-only model")
        ax.set_title(frame, fontsize=9)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8)
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path
