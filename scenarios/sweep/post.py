"""Post-processing of sweep cases and sweep tables: the figures `fe_frame.post.passage_measures` lacks.

`fe_frame.post.passage_measures` supplies DMF, impact factor (eq. 2.17), Sv, mean DMF (eq. 2.19),
the static references, spectra and the critical / cancellation speed formulas. This
module adds what a sweep needs on top of them:

* passenger comfort class of a car body from its peak vertical acceleration
  (EN 1990 Annex A2, Table A2.9: 1.0 / 1.3 / 2.0 m/s² = very good / good / acceptable);
* identification of the structural mode behind a spectral peak, and the speeds whose dominant
  free-vibration mode is not the one most speeds share (`frequency_outliers`);
* a "lumped" static reference (thesis §2.3.1.3: the whole train's load at the point);
* the deck position of an output point;
* numerical peaks and troughs of a response curve over speed, set beside the critical
  speeds V = f·Lf/k and the cancellation speeds of Yang et al. (1997).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame.codes.en1990 import comfort_level
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.post.passage_measures import cancellation_speeds, critical_speeds, static_response


def car_body_comfort(peaks: dict[str, float]) -> dict[str, tuple[float, str]]:
    """Peak vertical acceleration [m/s²] and comfort level of every car body in ``peaks``.

    ``peaks`` is `Result.peaks()`; car bodies are the vehicle DOFs named "carK.body.y".
    Returns {"carK.body": (a_max, level)} in train order.
    """
    out: dict[str, tuple[float, str]] = {}
    for key, value in peaks.items():
        if key.endswith(".body.y.acceleration"):
            out[key[: -len(".y.acceleration")]] = (value, comfort_level(value))
    return out


@dataclass(frozen=True)
class ModeMatch:
    """The structural mode nearest to a measured frequency.

    Attributes
    ----------
    mode : int
        1-based mode number.
    frequency_hz : float
        That mode's natural frequency [Hz].
    relative_difference : float
        (f_measured − f_mode)/f_mode [-].
    """

    mode: int
    frequency_hz: float
    relative_difference: float


def match_mode(frequency_hz: float, mode_frequencies_hz: np.ndarray) -> ModeMatch:
    """The mode whose natural frequency is nearest (relatively) to ``frequency_hz`` [Hz].

    Parameters
    ----------
    frequency_hz : float
        A spectral peak [Hz], > 0.
    mode_frequencies_hz : ndarray, shape (n_modes,)
        Natural frequencies of the structure [Hz], ascending.
    """
    f = np.asarray(mode_frequencies_hz, dtype=float)
    if f.ndim != 1 or f.size == 0:
        raise ValueError(f"mode_frequencies_hz must be a non-empty 1-D array, got shape {f.shape}")
    if not frequency_hz > 0:
        raise ValueError(f"frequency_hz must be > 0, got {frequency_hz!r}")
    k = int(np.argmin(np.abs(np.log(frequency_hz / f))))
    return ModeMatch(k + 1, float(f[k]), float((frequency_hz - f[k]) / f[k]))


def frequency_outliers(speeds: np.ndarray, frequencies_hz: np.ndarray, modes: np.ndarray) -> str:
    """The speeds whose dominant free-vibration mode differs from the one most speeds share, as text.

    ``speeds`` [m/s], ``frequencies_hz`` (``fft.frequency_hz``) and ``modes`` (``fft.mode``, the mode
    each matches), shape (n,), NaN where a case has none. A speed where the common mode's free
    vibration nearly cancels (a cancellation speed) leaves a higher mode dominant: e.g.
    "V = 20 m/s: 19.71 Hz, mode 8 (the others: mode 2)". Empty when every speed shares one mode.
    """
    m = np.asarray(modes, dtype=float)
    ok = np.isfinite(m)
    if ok.sum() < 2:
        return ""
    values, counts = np.unique(m[ok], return_counts=True)
    common = values[int(np.argmax(counts))]
    odd = np.flatnonzero(ok & (m != common))
    return "; ".join(f"V = {float(speeds[i]):.4g} m/s: {float(frequencies_hz[i]):.4g} Hz, mode {int(m[i])}"
                     for i in odd) + (f" (the others: mode {int(common)})" if odd.size else "")


def point_deck_x(model: StructureModel, point: OutputPoint) -> float:
    """Deck coordinate x [m] of an output point on the deck.

    Raises
    ------
    ValueError
        If the point does not lie on the deck (e.g. a column point).
    """
    if point.deck_x is not None:
        return float(point.deck_x)
    e, xi = point.locate(model.mesh, model.deck)
    hit = np.flatnonzero(np.asarray(model.deck.elements) == e)
    if hit.size == 0:
        raise ValueError(f"output point {point.name!r} (element {e}) is not on the deck")
    k = int(hit[0])
    return float(model.deck.x_start[k] + xi * (model.deck.x_start[k + 1] - model.deck.x_start[k]))


def lumped_static_response(model: StructureModel, point: OutputPoint, total_load: float) -> float:
    """Static response at ``point`` [m] to the whole train's load ``total_load`` [N] acting at the point.

    The thesis's Rs of §2.3.1.3 (Fig. 2.11): "the load is applied separately to the centre
    of each beam and taken as 10 × F", whatever the spacing.
    """
    return static_response(model, point, [(point_deck_x(model, point), float(total_load))])


def local_extrema(x: np.ndarray, y: np.ndarray, *, kind: str = "max", count: int = 3) -> list[tuple[float, float]]:
    """The ``count`` largest local maxima (or smallest minima) of the curve y(x), best first.

    Interior points only (end points are not called peaks); NaNs are skipped.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        E.g. speeds [m/s] and DMF [-], x ascending.
    kind : {"max", "min"}
    count : int

    Returns
    -------
    list of (x, y)
    """
    if kind not in ("max", "min"):
        raise ValueError(f"kind must be 'max' or 'min', got {kind!r}")
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x and y must be 1-D of equal length, got {x.shape} and {y.shape}")
    ok = np.isfinite(y)
    x, y = x[ok], y[ok]
    if y.size < 3:
        return []
    s = y if kind == "max" else -y
    inner = np.flatnonzero((s[1:-1] > s[:-2]) & (s[1:-1] >= s[2:])) + 1
    best = inner[np.argsort(-s[inner], kind="stable")][:count]
    return [(float(x[i]), float(y[i])) for i in best]


@dataclass(frozen=True)
class SpeedComparison:
    """Resonance and cancellation speeds beside the peaks and troughs of a DMF-speed curve.

    Attributes
    ----------
    peaks, troughs : list of (float, float)
        Numerically found (speed [m/s], DMF) local maxima / minima, best first.
    frequency_hz : float
        The mode frequency used in the formulas [Hz].
    spacing : float
        Load spacing Lf [m].
    span : float
        Span L [m] of the cancellation formula.
    critical : ndarray, shape (k_max,)
        V = f·Lf/k [m/s], k = 1..k_max (eq. 2.20); NaN for Lf = 0 (coincident loads never resonate).
    cancellation : ndarray, shape (i_max,)
        V = 2fL/(2i − 1) [m/s], i = 1..i_max (Yang et al. 1997).
    """

    peaks: list[tuple[float, float]]
    troughs: list[tuple[float, float]]
    frequency_hz: float
    spacing: float
    span: float
    critical: np.ndarray
    cancellation: np.ndarray


def compare_speeds(
    speeds: np.ndarray, dmf: np.ndarray, *, frequency_hz: float, spacing: float, span: float, k_max: int = 3
) -> SpeedComparison:
    """Critical and cancellation speeds of a mode beside the numerical extrema of DMF(V).

    Parameters
    ----------
    speeds : ndarray, shape (n,)
        Speeds [m/s], ascending.
    dmf : ndarray, shape (n,)
        The response curve (DMF or peak deflection).
    frequency_hz : float
        Frequency of the mode that dominates (e.g. the free-vibration FFT peak) [Hz].
    spacing : float
        Load / vehicle spacing Lf [m].
    span : float
        Span L [m] (the thesis's L₁, the first top beam).
    k_max : int
        Number of critical and cancellation speeds listed.
    """
    return SpeedComparison(
        peaks=local_extrema(speeds, dmf, kind="max", count=k_max),
        troughs=local_extrema(speeds, dmf, kind="min", count=k_max),
        frequency_hz=float(frequency_hz), spacing=float(spacing), span=float(span),
        critical=critical_speeds(frequency_hz, spacing, k_max) if spacing > 0 else np.full(k_max, np.nan),
        cancellation=cancellation_speeds(frequency_hz, span, k_max),
    )
