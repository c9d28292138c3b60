"""The §2.3 study's parameters and grids: Table 2.1 forces, time steps, free-vibration lengths, reading
windows, the full and quick grids and the frames' names and output points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Table 2.1: each moving force [N].
FORCE = 50.0
#: §2.3.1.3: forces in the series.
N_FORCES = 10
#: Time step of the L1 = 1 m frames [s]: 113 steps per period of mode 2 (58.8 Hz); the modal
#: path keeps every mode up to 667 Hz (10 steps per period), ≥ 99.7 % of the static deflection.
DT = 1.5e-4
#: Steps per period of mode 2 in the impact-factor runs (L1 = 1.5, 2 m frames are slower:
#: their step grows with their period, and their runs cost the same number of steps).
STEPS_PER_PERIOD = 113
#: Free vibration after the force leaves, impact factor runs [s]: > one period of mode 1
#: (14.9 Hz) and ~5 of mode 2, where an undamped free vibration reaches its largest value.
FREE_VIBRATION_IF = 0.08
#: Free vibration of the series runs [s]: an FFT resolution of 10 Hz separates mode 2
#: (≈ 57 Hz) from modes 1 (≈ 14 Hz) and 4–5 (≈ 96 Hz) of every frame.
FREE_VIBRATION_SERIES = 0.1
#: Free vibration of the time-history runs [s] (finer spectra: 3.3 Hz resolution).
FREE_VIBRATION_HISTORIES = 0.3
#: Element size of §2.3.1.2 [m].
FINE_ELEMENT = 0.125
#: |I| below this counts as the "small dynamic effect" of §2.3.1.1 (the thesis gives no level).
SMALL_EFFECT = 0.05
#: Resonance speed: largest DMF within this relative distance of f₂·Lf.
RESONANCE_WINDOW = 0.15
#: Cancellation speed: smallest mode-2 free vibration within this relative distance of Sv = n/(n + 2).
CANCELLATION_WINDOW = 0.25
#: Free-vibration spectra kept per case: bins on 0 … f_max [Hz].
SPECTRUM_BINS, SPECTRUM_F_MAX = 301, 150.0
#: Spectrum bins of sweeps that keep histories: a sweep keeping arrays with spectrum_bins = 0
#: trips `scenarios.sweep.table.collect` (it reads the arrays' names, not the arrays), so
#: these keep a token 2-bin spectrum.
HISTORY_SWEEP_BINS = 2
#: Point whose contour map the thesis reads its resonance and cancellation speeds from (per bay count).
READ_POINT = {1: 1, 2: 1, 3: 2}


@dataclass(frozen=True)
class Grid:
    """The study's grids.

    Attributes
    ----------
    sv : tuple of float
        Speed parameters of the impact-factor runs [-].
    if_frames : tuple of (int, float)
        (bays, L1 [m]) of the impact-factor frames.
    length_frames : tuple of (int, float)
        (bays, L1 [m]) of the Fig. 2.9 runs.
    series_bays : tuple of int
        Bay counts of the force-series study.
    speeds : tuple of float
        Speeds [m/s] of the series rows read at 1 m/s (Lf = 0 and the thesis's resonance spacings).
    map_speeds : tuple of float
        Speeds [m/s] of the map rows (surfaces and the mean DMF).
    spacings : tuple of float
        Spacings Lf [m] of the maps, common to every frame.
    """

    sv: tuple[float, ...]
    if_frames: tuple[tuple[int, float], ...]
    length_frames: tuple[tuple[int, float], ...]
    series_bays: tuple[int, ...]
    speeds: tuple[float, ...]
    map_speeds: tuple[float, ...]
    spacings: tuple[float, ...]


def _spacings() -> tuple[float, ...]:
    # The thesis's surface grid (Lf = 0, 0.2, …, 2 m) and, around the minimum of the mean
    # DMF, its 0.02 m step.
    coarse = np.round(np.arange(0.0, 2.0 + 1e-9, 0.2), 2)
    fine = np.round(np.arange(0.60, 0.74 + 1e-9, 0.02), 2)
    return tuple(float(v) for v in sorted(set(coarse) | set(fine)))


def _sv_grid() -> tuple[float, ...]:
    # 0.01 where a limit (small effect, Sv < 0.12) or a peak (0.40 … 0.90) is read, 0.02 elsewhere.
    parts = [np.arange(0.01, 0.12 + 1e-9, 0.01), np.arange(0.14, 0.38 + 1e-9, 0.02),
             np.arange(0.40, 0.90 + 1e-9, 0.01), np.arange(0.92, 1.0 + 1e-9, 0.02)]
    return tuple(float(v) for v in np.round(np.concatenate(parts), 2))


def impact_time_step(f2_hz: float) -> float:
    """Time step [s] of an impact-factor run: `STEPS_PER_PERIOD` steps per period of mode 2 (2 digits)."""
    return float(f"{1.0 / (STEPS_PER_PERIOD * f2_hz):.2g}")


FULL = Grid(
    sv=_sv_grid(),
    if_frames=tuple((n, L1) for L1 in (1.0, 1.5, 2.0) for n in (1, 2, 3)),
    length_frames=tuple((n, L1) for L1 in (1.0, 1.5, 2.0) for n in (1, 2, 3, 4)),
    series_bays=(1, 2, 3),
    speeds=tuple(float(v) for v in range(1, 101)),
    map_speeds=tuple(float(v) for v in range(1, 101, 2)),
    spacings=_spacings(),
)

QUICK = Grid(
    sv=(0.1, 0.3, 0.5, 0.6, 0.7, 0.8, 0.9),
    if_frames=((1, 1.0), (2, 1.0)),
    length_frames=((1, 1.0), (2, 1.0)),
    series_bays=(1,),
    speeds=tuple(float(v) for v in range(30, 91, 5)),
    map_speeds=tuple(float(v) for v in range(30, 91, 5)),
    spacings=(0.0, 0.6, 1.0),
)

#: The thesis's resonance spacings Lf [m] per bay count (thesis.json section_2_3_1_3_successive_forces).
THESIS_RESONANCE_LF = {1: (0.72, 1.0, 1.58), 2: (1.1, 1.34, 1.68), 3: (1.28, 1.44, 1.76)}


def frame_name(bays: int, L1: float) -> str:
    return f"table_2_1_frame_{bays}_bay" if L1 == 1.0 else f"table_2_1_frame_{bays}_bay_L1_{L1}"


def force_outputs(bays: int, L1: float) -> list[dict]:
    return [{"name": f"p{j}", "deck_x": (j - 0.5) * L1} for j in range(1, bays + 1)]


