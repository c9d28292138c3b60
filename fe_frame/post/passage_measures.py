"""The measures of a passage: DMF, impact factor, static reference, spectra, resonance speeds.

Everything here works on plain arrays or on a `Result` and never knows which back end made
it. Conventions: displacements upward positive [m]; the static reference response is that
of the same FE model (thesis §2.3, §5.2), computed with `fe_frame.fem.static`.

* Impact factor and speed parameter, thesis eq. 2.17 (Yang et al. 1997):
  I = (Rd − Rs)/Rs and Sv = πV/(ω₂L₁).
* Dynamic magnification factor DMF = Rd/Rs, and its mean over speeds, eq. 2.19.
* Static axle loads of the 10-DOF coach, eq. 5.2–5.3, and the maximum static deflection
  at a point under a train's axle loads.
* Amplitude spectrum of the free vibration after the last axle has left.
* Resonance speeds V = f·Lf/k (eq. 2.20, 5.1) and the cancellation speeds of a simply
  supported beam (Yang et al. 1997).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.fft as sfft
import scipy.sparse as sp

from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.static import static_response as static_response_rows
from fe_frame.results import Result
from fe_frame.vehicles.models import GRAVITY, BogieCoach
from fe_frame.vehicles.train import Train, static_axle_loads

# --- magnification ---------------------------------------------------------------------


def peak_abs(history: np.ndarray) -> float:
    """Max |value| of a history (the thesis's "maximum dynamic deflection" Rd), same unit."""
    h = np.asarray(history, dtype=float)
    if h.size == 0:
        raise ValueError("history is empty: no samples to take a peak from")
    return float(np.max(np.abs(h)))


def dynamic_magnification_factor(dynamic_max: float | np.ndarray, static_max: float | np.ndarray) -> np.ndarray:
    """DMF = |Rd| / |Rs| [-] (thesis §2.3.1.3, §5.2); broadcasts over arrays."""
    rs = np.abs(np.asarray(static_max, dtype=float))
    if np.any(rs == 0):
        raise ValueError("static_max must be non-zero to form a magnification factor, got 0")
    return np.abs(np.asarray(dynamic_max, dtype=float)) / rs


def impact_factor(dynamic_max: float | np.ndarray, static_max: float | np.ndarray) -> np.ndarray:
    """I = (Rd − Rs)/Rs [-] of eq. 2.17, with Rd, Rs the peak magnitudes; broadcasts over arrays."""
    return dynamic_magnification_factor(dynamic_max, static_max) - 1.0


def speed_parameter(speed: float | np.ndarray, omega: float, span: float) -> np.ndarray:
    """Sv = πV/(ω L) [-] of eq. 2.17.

    Parameters
    ----------
    speed : float or ndarray
        V [m/s].
    omega : float
        Circular frequency [rad/s]; the thesis uses ω₂, the second mode of the frame.
    span : float
        Top-beam length L₁ [m].
    """
    if omega <= 0 or span <= 0:
        raise ValueError(f"omega and span must be > 0, got omega={omega!r}, span={span!r}")
    return np.pi * np.asarray(speed, dtype=float) / (omega * span)


def speed_from_parameter(sv: float | np.ndarray, omega: float, span: float) -> np.ndarray:
    """V = Sv·ω·L/π [m/s], the inverse of `speed_parameter`."""
    if omega <= 0 or span <= 0:
        raise ValueError(f"omega and span must be > 0, got omega={omega!r}, span={span!r}")
    return np.asarray(sv, dtype=float) * omega * span / np.pi


def mean_dmf(dmf: np.ndarray, *, axis: int = -1) -> np.ndarray:
    """Mean DMF over the speeds, X_m(L) = (1/N) Σ_V X(L, Sv(V)) of eq. 2.19.

    Parameters
    ----------
    dmf : ndarray, shape (..., n_speeds, ...)
        DMF values; the speeds V = 1, 2, ..., N m/s of the thesis run along ``axis``.
    axis : int
        The speed axis.

    Returns
    -------
    ndarray
        ``dmf`` averaged over ``axis`` (e.g. shape (n_spacings,) for a (n_spacings, n_speeds) grid).
    """
    a = np.asarray(dmf, dtype=float)
    if a.ndim == 0 or a.shape[axis] == 0:
        raise ValueError(f"dmf needs at least one speed along axis {axis}, got shape {a.shape}")
    return a.mean(axis=axis)


def result_dmf(result: Result, point: str, static_max: float) -> float:
    """DMF of the displacement history of output ``point`` of ``result`` against ``static_max`` [m]."""
    return float(dynamic_magnification_factor(peak_abs(result.point(point)), static_max))


# --- static reference ------------------------------------------------------------------


def bogie_coach_axle_loads(coach: BogieCoach, g: float = GRAVITY) -> tuple[float, float]:
    """(P1, P2) [N] of eq. 5.2–5.3: static load of each axle under the front and rear bogie.

    P1 = (mw + mb/2 + mv·d1/(2(d1 + d2)))·g acts on each axle of the front bogie (the bogie
    at d2 from the car body's centre of gravity carries the share d1/(d1 + d2) of the body),
    P2 = (mw + mb/2 + mv·d2/(2(d1 + d2)))·g on each axle of the rear bogie.
    """
    share = coach.mv / (coach.d1 + coach.d2)
    p1 = (coach.mw + 0.5 * coach.mb + 0.5 * share * coach.d1) * g
    p2 = (coach.mw + 0.5 * coach.mb + 0.5 * share * coach.d2) * g
    return float(p1), float(p2)


def train_axle_loads(train: Train, g: float = GRAVITY) -> tuple[np.ndarray, np.ndarray]:
    """Static axle loads (s [m] behind the front, downward W [N]) of a train on a level rigid track,
    sorted by s: `fe_frame.vehicles.train.static_axle_loads` (for coaches W equals eq. 5.2–5.3)."""
    return static_axle_loads(train, g)


def influence_line(model: StructureModel, point: OutputPoint, x: np.ndarray) -> np.ndarray:
    """Static response at ``point`` to a unit downward force at deck positions ``x``.

    `fe_frame.fem.static.static_response` with one unit load case per position: by
    Maxwell–Betti reciprocity the deck deflection under the point's unit "load" rᵀ (r = the
    point's output row), one sparse solve for all x.

    Parameters
    ----------
    model : StructureModel
    point : OutputPoint
        Where (and in which direction) the response is taken.
    x : ndarray, shape (n_x,)
        Load positions along the deck [m], 0 ≤ x ≤ deck length.

    Returns
    -------
    ndarray, shape (n_x,)
        Response [m/N] (negative: downward for a vertical point under the load).
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    unit = sp.identity(x.size, format="csr")
    return static_response_of(model, x, unit, (point,))[:, 0]


def static_response_of(model: StructureModel, x: np.ndarray, loads: np.ndarray | sp.spmatrix,
                       points: tuple[OutputPoint, ...]) -> np.ndarray:
    """Static responses [m] at ``points`` of ``model`` to load cases ``loads`` (n_cases, n_x) [N, downward]
    at deck positions ``x`` (n_x,): `fe_frame.fem.static.static_response`, shape (n_cases, n_points)."""
    return static_response_rows(model.system, model.deck, x, loads, model.output_matrix(points))


def static_response(model: StructureModel, point: OutputPoint, loads: list[tuple[float, float]]) -> float:
    """Static response at ``point`` [m] to downward deck point loads [(x [m], P [N]), ...]."""
    if not loads:
        return 0.0
    x = np.array([p[0] for p in loads], dtype=float)
    return float(static_response_of(model, x, np.array([[p[1] for p in loads]], dtype=float), (point,))[0, 0])


@dataclass(frozen=True)
class StaticMaximum:
    """The largest static response at a point as a train's axle loads cross the deck.

    Attributes
    ----------
    value : float
        Signed static response of largest magnitude [m] (Rs of eq. 2.17 is its magnitude).
    lead_x : float
        Position of the train's front end (s = 0) giving it [m].
    loads : tuple of (float, float)
        The (x [m], P [N]) of the axles on the deck in that position.
    """

    value: float
    lead_x: float
    loads: tuple[tuple[float, float], ...]


def max_static_response(
    model: StructureModel, train: Train, point: OutputPoint, *, resolution: float | None = None, g: float = GRAVITY
) -> StaticMaximum:
    """Maximum static response at ``point`` under the train's static axle loads (eq. 5.2–5.3).

    The thesis's Rs of §5.2 ("maximum static deflection at the midpoint of the top beam"
    under the axle loads P1, P2 of every car). The train is placed at every position that
    puts an axle on a deck node or on the point itself, plus a uniform grid of step
    ``resolution``; the response is exact for each placement (consistent loads, eq. 2.14).
    Every axle of ``train`` on the deck counts, so on a span longer than a car the adjacent
    bogies of two cars may give the maximum; pass a one-car train for one car's axles only
    (the thesis's Fig. 5.20, which would show its placement, is lost).

    Parameters
    ----------
    model : StructureModel
    train : Train
    point : OutputPoint
    resolution : float, optional
        Grid step of the train's front-end position [m]; default a tenth of the shortest deck element.
    g : float
        Gravity [m/s²].
    """
    s, W = static_axle_loads(train, g)
    L = model.deck.length
    h = resolution if resolution is not None else 0.1 * model.min_deck_element()
    if h <= 0:
        raise ValueError(f"resolution must be > 0 m, got {h!r}")
    # Candidate front-end positions: grid, plus axle i on each deck node and on the point (if on the deck).
    targets = list(model.deck.x_start)
    if point.deck_x is not None:
        targets.append(float(point.deck_x))
    lead = np.concatenate(
        [np.arange(s.min(), L + s.max() + h, h), (np.asarray(targets)[:, None] + s[None, :]).ravel()]
    )
    lead = np.unique(lead[(lead >= s.min()) & (lead <= L + s.max())])
    x = lead[:, None] - s[None, :]  # (n_lead, n_w) axle positions
    on = model.deck.on_deck(x)
    xs = np.unique(x[on])
    placement, axle = np.nonzero(on)
    cases = sp.csr_matrix((W[axle], (placement, np.searchsorted(xs, x[on]))), shape=(lead.size, xs.size))
    total = static_response_of(model, xs, cases, (point,))[:, 0]
    k = int(np.argmax(np.abs(total)))
    on_k = on[k]
    loads = tuple((float(xi), float(w)) for xi, w in zip(x[k][on_k], W[on_k]))
    return StaticMaximum(float(total[k]), float(lead[k]), loads)


# --- spectra ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Spectrum:
    """Single-sided amplitude spectrum.

    Attributes
    ----------
    frequency : ndarray, shape (n_f,)
        Frequencies [Hz].
    amplitude : ndarray, shape (n_f,)
        Amplitude of each harmonic, in the signal's unit (a sine of amplitude a reads ≈ a).
    dominant_frequency : float
        Frequency of the largest peak above 0 Hz [Hz], refined by parabolic interpolation.
    dominant_amplitude : float
        Its amplitude (the largest bin value).
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    dominant_frequency: float
    dominant_amplitude: float


def amplitude_spectrum(
    t: np.ndarray, y: np.ndarray, *, window: Literal["hann", "none"] = "hann", pad_factor: int = 4
) -> Spectrum:
    """Amplitude spectrum of a uniformly sampled signal.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Sample times [s], uniformly spaced.
    y : ndarray, shape (n,)
        Signal (its mean is removed first).
    window : {"hann", "none"}
        Taper; amplitudes are corrected by the window's coherent gain.
    pad_factor : int
        Zero-padding to ``pad_factor``·n points (finer frequency grid, same resolution).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape or t.size < 4:
        raise ValueError(f"t and y must be 1-D of equal length >= 4, got {t.shape} and {y.shape}")
    dt = np.diff(t)
    if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("t must be uniformly spaced and increasing for an FFT")
    if window not in ("hann", "none"):
        raise ValueError(f"window must be 'hann' or 'none', got {window!r}")
    if int(pad_factor) != pad_factor or pad_factor < 1:
        raise ValueError(f"pad_factor must be an integer >= 1, got {pad_factor!r}")
    n = y.size
    w = np.hanning(n) if window == "hann" else np.ones(n)
    yw = (y - y.mean()) * w
    m = int(pad_factor) * n
    amp = 2.0 * np.abs(sfft.rfft(yw, m)) / w.sum()  # scipy's pocketfft: numpy's numbers, 1.5-2.5x faster
    f = np.fft.rfftfreq(m, float(dt.mean()))
    k = 1 + int(np.argmax(amp[1:]))
    fk = f[k]
    if 1 <= k < amp.size - 1:  # parabolic refinement of the peak bin
        a, b, c = amp[k - 1], amp[k], amp[k + 1]
        den = a - 2 * b + c
        if den < 0:
            fk = f[k] + 0.5 * (a - c) / den * (f[1] - f[0])
    return Spectrum(f, amp, float(fk), float(amp[k]))


def free_vibration_spectrum(
    t: np.ndarray, y: np.ndarray, t_leave: float, *, window: Literal["hann", "none"] = "hann", pad_factor: int = 4
) -> Spectrum:
    """Amplitude spectrum of the free vibration, the samples with t ≥ ``t_leave`` [s].

    ``t_leave`` is when the last axle leaves the deck (`Result.t_leave`); shapes as in
    `amplitude_spectrum`.
    """
    t = np.asarray(t, dtype=float)
    keep = t >= t_leave - 1e-12
    if np.count_nonzero(keep) < 4:
        raise ValueError(f"fewer than 4 samples after t_leave = {t_leave} s: run a longer free vibration")
    return amplitude_spectrum(t[keep], np.asarray(y, dtype=float)[keep], window=window, pad_factor=pad_factor)


# --- characteristic speeds -------------------------------------------------------------


def critical_speeds(frequency_hz: float, spacing: float, k_max: int = 3) -> np.ndarray:
    """Resonance speeds V_k = f·Lf/k [m/s], k = 1..k_max (eq. 2.20, 5.1; Yang et al. 1997).

    A train of loads at constant spacing Lf [m] excites a mode of frequency f [Hz] at V_k.
    """
    if frequency_hz <= 0 or spacing <= 0:
        raise ValueError(f"frequency_hz and spacing must be > 0, got {frequency_hz!r} and {spacing!r}")
    if int(k_max) != k_max or k_max < 1:
        raise ValueError(f"k_max must be an integer >= 1, got {k_max!r}")
    return frequency_hz * spacing / np.arange(1, int(k_max) + 1)


def cancellation_speeds(frequency_hz: float, span: float, i_max: int = 3) -> np.ndarray:
    """Cancellation speeds of a simply supported beam, V_i = 2·f·L/(2i − 1) [m/s] (Yang et al. 1997).

    A single load leaving a span L [m] leaves the mode of frequency f [Hz] with a free
    vibration of amplitude ∝ |cos(π f L / V)|, which vanishes at these speeds; then the
    free vibrations of all loads of a train cancel. In terms of eq. 2.17's parameter,
    Sv = πV/(ωL) = 1/(2i − 1).
    """
    if frequency_hz <= 0 or span <= 0:
        raise ValueError(f"frequency_hz and span must be > 0, got {frequency_hz!r} and {span!r}")
    if int(i_max) != i_max or i_max < 1:
        raise ValueError(f"i_max must be an integer >= 1, got {i_max!r}")
    i = np.arange(1, int(i_max) + 1)
    return 2.0 * frequency_hz * span / (2 * i - 1)


def suppression_spacings(span: float, i_max: int = 3) -> np.ndarray:
    """Load spacings Lf [m] with L/Lf = i − 0.5 (eq. 2.18): resonance and cancellation coincide.

    At these spacings the resonance of a simply supported beam of span L [m] is suppressed
    (Yang et al. 1997); i = 1..i_max.
    """
    if span <= 0:
        raise ValueError(f"span must be > 0 m, got {span!r}")
    if int(i_max) != i_max or i_max < 1:
        raise ValueError(f"i_max must be an integer >= 1, got {i_max!r}")
    return span / (np.arange(1, int(i_max) + 1) - 0.5)
