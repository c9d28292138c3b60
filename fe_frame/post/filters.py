"""The low-pass filter of deck accelerations and contact forces at the EN 1990 frequency.

EN 1990 A2.4.4.2.1(4)P counts deck accelerations "up to" f_EN = max(30 Hz, 1.5·f₁, f₃)
(`fe_frame.codes.en1990.acceleration_cutoff_hz`). One filter serves every place that reads a
filtered peak (the EN 1991-2 check, the reduction study's metrics, the mode-selection rule,
the console and summary of a run): zero phase, gain exactly 1 up to the cut-off — a mode at
f₃, often right at the cut-off, keeps its full amplitude — then a raised-cosine roll-off to
0 at (1 + transition)·f_cut, applied by FFT on a record extended point-symmetrically at
both ends (r and r' stay continuous there, so the ends do not ring).
"""

from __future__ import annotations

import numpy as np

from fe_frame._checks import non_negative, positive

#: Relative width of the raised-cosine roll-off above the cut-off [-].
TRANSITION = 0.1


def filter_gain(f_hz: np.ndarray | float, f_cut: float, *, transition: float = TRANSITION) -> np.ndarray:
    """Amplitude gain of `lowpass` at frequencies ``f_hz`` [Hz]: 1 up to ``f_cut``, a raised
    cosine down to 0 at (1 + ``transition``)·``f_cut``, 0 above."""
    f = np.asarray(f_hz, dtype=float)
    f_stop = (1.0 + transition) * f_cut
    gain = np.where(f <= f_cut, 1.0, 0.0)
    if transition > 0:
        ramp = (f > f_cut) & (f < f_stop)
        gain = np.where(ramp, 0.5 * (1 + np.cos(np.pi * (f - f_cut) / (f_stop - f_cut))), gain)
    return gain


def lowpass(history: np.ndarray, dt: float, f_cut: float | None, *, transition: float = TRANSITION) -> np.ndarray:
    """Zero-phase low-pass of histories sampled at ``dt`` [s]: gain `filter_gain`.

    Parameters
    ----------
    history : ndarray, shape (..., n_t)
        Signals along the last axis.
    dt : float
        Sampling step [s].
    f_cut : float or None
        Cut-off frequency [Hz]. None, or a cut-off at or above the Nyquist frequency
        1/(2 dt), returns the input unchanged: such a record holds nothing above it.
    transition : float
        Relative width of the roll-off [-].

    Returns
    -------
    ndarray, shape (..., n_t)
    """
    positive("dt", dt)
    non_negative("transition", transition)
    y = np.asarray(history, dtype=float)
    if f_cut is None or f_cut >= 0.5 / dt:
        return y
    positive("f_cut", f_cut)
    n = y.shape[-1]
    if n < 3:
        return y.copy()
    # Before the first sample: point-symmetric ("odd") about the first value, so r and r' stay
    # continuous there (zeros would put a step into a record that starts in motion, and the
    # sharp roll-off would ring it by Gibbs' 9 %). After the last sample: an even mirror. An odd
    # extension there would pin the filtered end to the raw last sample, which carries every
    # mode above the cut-off, and its influence reaches ~1/(transition·f_cut) back into the record.
    first = y[..., :1]
    ext = np.concatenate([2 * first - y[..., :0:-1], y, y[..., -2::-1]], axis=-1)
    gain = filter_gain(np.fft.rfftfreq(ext.shape[-1], dt), f_cut, transition=transition)
    out = np.fft.irfft(np.fft.rfft(ext, axis=-1) * gain, n=ext.shape[-1], axis=-1)
    return out[..., n - 1 : 2 * n - 1]
