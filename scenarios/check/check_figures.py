"""The figures of an EN 1991-2 check: acceleration.png and dynamic_factor.png (`plot_check`).

Apart from the check's runs and report (`scenarios.check.en1991_check`) so that a process that
only draws (`scenarios.plotting.plotting_process`) imports the plotting library and this, not the solvers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fe_frame.codes.en1991_settings import CheckResult
from fe_frame.codes.hslm import HSLM_A
from fe_frame.io_safety import save_figure


def import_plotting() -> None:
    """Import what `plot_check` draws with (matplotlib on Agg, the line styles)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401

    import scenarios.plotting.styles  # noqa: F401


def trains_label(result: CheckResult) -> str:
    """The trains of a check in words: "HSLM-A1…A10", "HSLM-A1…A10 and <train>", or the trains' names."""
    hslm = [n for n in result.train_names if n in HSLM_A]
    others = [n for n in result.train_names if n not in HSLM_A]
    parts = []
    if len(hslm) == len(HSLM_A):
        parts.append("HSLM-A1…A10")
    elif hslm:
        parts.append(", ".join(hslm))
    parts += others
    return " and ".join([", ".join(parts[:-1]), parts[-1]] if len(parts) > 2 else parts)


def plot_check(result: CheckResult, out: Path, structure_label: str, *, parallel: bool = True) -> tuple[Path, Path]:
    """acceleration.png and dynamic_factor.png of a check: one line per train over the speeds it ran at.

    Each line passes through the grid's speeds and those refined around the train's peaks
    (`CheckResult.curve`); the HSLM envelope is the upper envelope of the drawn HSLM lines (the
    largest of them at each speed any of them ran at). The legends stand beside the axes, off the
    data; the titles name the structure and the trains that ran. With ``parallel``, where processes
    are forked (they inherit the loaded matplotlib), the second figure is drawn in one while this
    process draws the first; without, both are drawn here (their figures can be inspected).
    """
    import multiprocessing

    from fe_frame.parallel import process_pool

    if not parallel or multiprocessing.get_start_method() != "fork":
        return _draw_check_figure(result, out, structure_label, "acceleration"), _draw_check_figure(
            result, out, structure_label, "dynamic_factor")
    import_plotting()  # before the fork, so that the process drawing the second figure has it
    with process_pool(1) as pool:
        second = pool.submit(_draw_check_figure, result, out, structure_label, "dynamic_factor")
        return _draw_check_figure(result, out, structure_label, "acceleration"), second.result()


def _draw_check_figure(result: CheckResult, out: Path, structure_label: str, kind: str) -> Path:
    """One figure of `plot_check`: ``kind`` "acceleration" or "dynamic_factor"."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from scenarios.plotting.styles import line_style

    limit = result.settings.acceleration_limit
    trains = trains_label(result)
    fig, ax = plt.subplots(figsize=(10.5, 5), constrained_layout=True)
    k = 0
    hslm_curves = []
    for i, name in enumerate(result.train_names):
        c = result.curve(i)
        y = c.peak_acceleration if kind == "acceleration" else result.curve_dynamic_factor(i)
        if name in HSLM_A:
            ax.plot(c.speeds_kmh, y, lw=1.1, label=name, **line_style(k))
            hslm_curves.append((c.speeds_kmh, y))
            k += 1
        else:  # other trains in black, long dashes: apart from the ten coloured HSLM lines
            ax.plot(c.speeds_kmh, y, lw=1.8, color="k", ls=(0, (8, 3)), label=name)
    if kind == "acceleration" and hslm_curves:
        v = np.unique(np.concatenate([x for x, _ in hslm_curves]))
        env = np.max([np.interp(v, x, y) for x, y in hslm_curves], axis=0)
        # Wide and pale, under the trains' lines, so the train that sets it stays visible.
        ax.plot(v, env, color="k", lw=5.0, alpha=0.25, zorder=1, label="HSLM-A envelope")
    if kind == "acceleration":
        ax.axhline(limit, color="r", lw=1.5, ls=":", label=f"limit {limit:g} m/s² ({result.settings.track.value})")
        ax.set_ylim(bottom=0.0)
        ax.set_ylabel(f"peak deck acceleration [m/s²] (filtered ≤ {result.basis.cutoff_hz:.1f} Hz)")
        ax.set_title(f"{structure_label}: peak deck acceleration, {trains}", fontsize=10)
    else:
        ax.set_ylabel("dynamic factor y_dyn / y_stat [-]")
        ax.set_title(f"{structure_label}: midspan deflection, dynamic over static (max over spans), {trains}",
                     fontsize=10)
    ax.axvline(result.settings.line_speed_kmh, color="0.5", lw=0.8, ls="-.", label="line speed")
    ax.set_xlabel("speed [km/h]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    path = save_figure(fig, out / f"{kind}.png", dpi=130)
    plt.close(fig)
    return path
