"""Spectrum of the free vibration of one run, with the structure's natural frequencies marked."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fe_frame.io_safety import save_figure
from fe_frame.post.passage_measures import free_vibration_spectrum  # noqa: E402
from fe_frame.results import Result  # noqa: E402
from scenarios.sweep.post import match_mode  # noqa: E402


def plot_spectrum(result: Result, points: list[str], path: str | Path, *, mode_frequencies: np.ndarray,
                  f_max: float | None = None, title: str = "") -> Path:
    """Amplitude spectra of the free vibration (t ≥ t_leave) of ``points``, modes as dashed lines.

    Parameters
    ----------
    result : Result
    points : list of str
        Output points whose displacement is transformed.
    path : str or Path
        PNG to write.
    mode_frequencies : ndarray, shape (n_modes,)
        Natural frequencies of the structure [Hz]; the dominant peak is matched to one.
    f_max : float, optional
        Upper frequency shown [Hz]; default 1.25 × the 6th mode.
    """
    path = Path(path)
    fm = np.asarray(mode_frequencies, dtype=float)
    top = f_max if f_max is not None else 1.25 * fm[min(5, fm.size - 1)]
    fig, ax = plt.subplots(figsize=(10, 5), constrained_layout=True)
    for p in points:
        spec = free_vibration_spectrum(result.t, result.point(p), result.t_leave)
        keep = spec.frequency <= top
        m = match_mode(spec.dominant_frequency, fm) if spec.dominant_frequency > 0 else None
        label = f"{p}: peak {spec.dominant_frequency:.4g} Hz" + (f" ≈ mode {m.mode} ({m.frequency_hz:.4g} Hz)"
                                                                   if m else "")
        ax.plot(spec.frequency[keep], spec.amplitude[keep] * 1e3, lw=1.2, label=label)
    for j, f in enumerate(fm):
        if f <= top:
            ax.axvline(f, color="0.5", ls="--", lw=0.8)
            ax.text(f, ax.get_ylim()[1], f" {j + 1}", fontsize=8, color="0.4", va="top")
    ax.set_xlim(0, top)
    ax.set_xlabel("frequency [Hz]   (dashed: natural frequencies, numbered)")
    ax.set_ylabel("amplitude [mm]")
    ax.set_title(title or "free vibration after the last axle leaves")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)  # off the data
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path
