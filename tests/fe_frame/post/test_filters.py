"""The one EN low-pass filter (fe_frame.post.filters): its gain, its inverse, and what it does to signals."""

import numpy as np
import pytest

from fe_frame import lowpass
from fe_frame.post.filters import filter_gain


def test_gain_is_one_in_the_band_a_raised_cosine_above_and_zero_past_the_roll_off():
    f = np.array([0.0, 15.0, 30.0, 31.5, 33.0, 40.0])
    g = filter_gain(f, 30.0)
    assert g[:3] == pytest.approx([1.0, 1.0, 1.0])  # a mode at f_EN keeps its full amplitude
    assert g[3] == pytest.approx(0.5, rel=1e-12)  # the cosine's midpoint, 1.05 f_cut
    assert g[4:] == pytest.approx([0.0, 0.0])


def _onset(t: np.ndarray, rise: float = 0.2) -> np.ndarray:
    """A C² ramp from 0 to 1 over ``rise`` [s]: passage records start at rest, as the filter assumes."""
    x = np.clip(t / rise, 0.0, 1.0)
    return x**3 * (10 - 15 * x + 6 * x**2)


def test_lowpass_keeps_the_band_and_removes_above():
    dt = 1e-3
    t = np.arange(0, 4.0, dt)
    low = _onset(t) * np.sin(2 * np.pi * 29.0 * t)  # just below a 30 Hz cut-off
    high = _onset(t) * 0.5 * np.sin(2 * np.pi * 45.0 * t)  # above the 33 Hz end of the roll-off
    out = lowpass(low + high, dt, 30.0)
    # The 0.2 s onset spreads the 29 Hz tone over ~±5 Hz, partly above the cut-off: the kept
    # sine is 6 % short at 0.2 s, 1.2 % at 0.4 s, 0.17 % from 0.6 s on (measured). At the end
    # the even mirror leaves a kink in a sine cut off mid-period, which rings ~1/(0.1·f_cut) =
    # 0.33 s back into the record: real records end in free vibration. In between the kept
    # sine passes within 0.3 % and the removed one is gone (measured 1e-4).
    inner = slice(600, -750)
    assert np.max(np.abs(out[inner] - low[inner])) < 3e-3
    assert np.max(np.abs(lowpass(high, dt, 30.0)[:-750])) < 1e-3


def test_lowpass_filters_along_the_last_axis_and_passes_what_lies_below_nyquist():
    dt = 1e-3
    t = np.arange(0.0, 2.0, dt)
    slow = _onset(t) * np.sin(2 * np.pi * 3.0 * t)
    fast = _onset(t) * np.sin(2 * np.pi * 240.0 * t)
    out = lowpass(np.vstack([slow, slow + fast]), dt, 30.0)
    head = slice(0, -500)
    assert np.abs(out[1, head] - out[0, head]).max() < 1e-3
    assert np.abs(out[0, head] - slow[head]).max() < 1e-3
    assert np.array_equal(lowpass(slow, dt, 600.0), slow)  # cut-off above Nyquist: nothing to remove
    assert np.array_equal(lowpass(slow, dt, None), slow)
    with pytest.raises(ValueError, match="dt"):
        lowpass(slow, -1.0, 30.0)


def test_lowpass_starts_from_rest():
    """A record that starts at rest stays at rest before its first motion (no mirrored pre-history)."""
    dt = 1e-3
    t = np.arange(0.0, 3.0, dt)
    y = np.where(t > 1.0, _onset(t - 1.0) * np.sin(2 * np.pi * 5.0 * (t - 1.0)), 0.0)
    out = lowpass(y, dt, 30.0)
    assert np.max(np.abs(out[t < 0.7])) < 1e-3 * np.max(np.abs(y))
    assert np.max(np.abs(out[(t > 1.3) & (t < 2.4)] - y[(t > 1.3) & (t < 2.4)])) < 1e-3


def _lowpass_full_extension(y: np.ndarray, dt: float, f_cut: float) -> np.ndarray:
    """The filter with extensions as long as the record and no padding (numpy's FFT)."""
    n = y.shape[-1]
    ext = np.concatenate([2 * y[..., :1] - y[..., :0:-1], y, y[..., -2::-1]], axis=-1)
    gain = filter_gain(np.fft.rfftfreq(ext.shape[-1], dt), f_cut)
    return np.fft.irfft(np.fft.rfft(ext, axis=-1) * gain, n=ext.shape[-1], axis=-1)[..., n - 1 : 2 * n - 1]


def test_short_extensions_and_fast_fft_lengths_change_the_record_only_by_the_impulse_response_tail():
    """Extensions of EXTENSION_DECAYS/(transition·f_cut) and a padded FFT against the full-length
    extensions: a record in motion at both ends (a decaying mix of 5, 22, 29.5 and 40 Hz,
    8 s at 0.84 ms, length 9525 = 3 · 5² · 127) moves by < 2e-6 of its peak (measured 5e-7)."""
    dt = 0.84e-3
    t = np.arange(9525) * dt
    y = np.exp(-0.2 * t) * (np.sin(2 * np.pi * 5 * t + 0.3) + 0.5 * np.sin(2 * np.pi * 22 * t)
                            + 0.3 * np.cos(2 * np.pi * 29.5 * t) + 0.4 * np.sin(2 * np.pi * 40 * t))
    ref = _lowpass_full_extension(y, dt, 30.0)
    assert np.max(np.abs(lowpass(y, dt, 30.0) - ref)) < 2e-6 * np.max(np.abs(ref))
