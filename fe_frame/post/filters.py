"""The low-pass filter of deck accelerations and contact forces at the EN 1990 frequency.

EN 1990 A2.4.4.2.1(4)P counts deck accelerations "up to" f_EN = max(30 Hz, 1.5·f₁, f₃)
(`fe_frame.codes.en1990.acceleration_cutoff_hz`). One filter serves every place that reads a
filtered peak (the EN 1991-2 check, the reduction study's metrics, the mode-selection rule,
the console and summary of a run): zero phase, gain exactly 1 up to the cut-off — a mode at
f₃, often right at the cut-off, keeps its full amplitude — then a raised-cosine roll-off to
0 at (1 + transition)·f_cut, applied by FFT on a record extended before its first sample point-symmetrically
(r and r' stay continuous there, so the start does not ring) and after its last by an even
mirror. The roll-off's impulse response decays over ~1/(transition·f_cut), so each
extension is `EXTENSION_DECAYS` such times long (at most the record), and the FFT length
is the next fast one (zeros past the mirror; they reach the record only through the
impulse response's tail, ~1e-6 of the signal).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.fft as sfft

from fe_frame._checks import non_negative, positive

#: Relative width of the raised-cosine roll-off above the cut-off [-].
TRANSITION = 0.1
#: Length of each extension of the record in decay times 1/(transition·f_cut) of the
#: roll-off's impulse response [-] (HSLM passage records move by < 1.2e-6 of their peak, measured
#: against extensions as long as the record: `tests/fe_frame/post/test_filters.py`).
EXTENSION_DECAYS = 20.0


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


@lru_cache(maxsize=256)
def _gain(n_fft: int, dt: float, f_cut: float, transition: float) -> np.ndarray:
    # One per record length, step and cut-off: a sweep filters thousands of records of a few lengths.
    gain = filter_gain(sfft.rfftfreq(n_fft, dt), f_cut, transition=transition)
    gain.flags.writeable = False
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
    m = n - 1
    if transition > 0:
        m = min(m, int(np.ceil(EXTENSION_DECAYS / (transition * f_cut * dt))))
    # The extended record is written straight into the FFT's buffer (zeros past the mirror): an rfft
    # asked to pad copies its input once more (a 21-point HSLM passage: 1.1 ms for the transform, 2.8 ms
    # padded), and the gain is applied in place.
    n_ext = n + 2 * m
    n_fft = sfft.next_fast_len(n_ext, real=True)
    ext = np.empty(y.shape[:-1] + (n_fft,))
    np.subtract(2 * y[..., :1], y[..., m:0:-1], out=ext[..., :m])
    ext[..., m:m + n] = y
    ext[..., m + n:n_ext] = np.flip(y[..., n - 1 - m:n - 1], axis=-1)
    ext[..., n_ext:] = 0.0
    spectrum = sfft.rfft(ext, axis=-1)
    spectrum *= _gain(n_fft, float(dt), float(f_cut), float(transition))
    # scipy.fft's own number of threads (1 unless `scipy.fft.set_workers` says otherwise), like BLAS in
    # `fe_frame.parallel`: the processes are the parallelism. A thread per core in each worker made the
    # filter of a 21-point HSLM passage 2.7 times dearer (9.4 ms against 3.5 ms, 2 cores).
    return sfft.irfft(spectrum, n=n_fft, axis=-1)[..., m:m + n]
