"""The one EN low-pass filter (fe_frame.post.filters): its gain, its inverse, and what it does to signals."""

import numpy as np
import pytest

from fe_frame import lowpass
from fe_frame.post.filters import TRANSITION, filter_gain, leakage_factor


def test_gain_is_one_in_the_band_a_raised_cosine_above_and_zero_past_the_roll_off():
    f = np.array([0.0, 15.0, 30.0, 31.5, 33.0, 40.0])
    g = filter_gain(f, 30.0)
    assert g[:3] == pytest.approx([1.0, 1.0, 1.0])  # a mode at f_EN keeps its full amplitude
    assert g[3] == pytest.approx(0.5, rel=1e-12)  # the cosine's midpoint, 1.05 f_cut
    assert g[4:] == pytest.approx([0.0, 0.0])


def test_leakage_factor_inverts_the_gain():
    k = leakage_factor(0.005)
    assert k == pytest.approx(1.0 + TRANSITION * np.arccos(2 * 0.005 - 1) / np.pi, rel=1e-12)
    assert float(filter_gain(k * 30.0, 30.0)) == pytest.approx(0.005, rel=1e-9)
    assert 1.0 < k < 1.0 + TRANSITION
    with pytest.raises(ValueError, match="tolerance"):
        leakage_factor(1.5)


def test_lowpass_keeps_the_band_and_removes_above():
    dt = 1e-3
    t = np.arange(0, 4.0, dt)
    low = np.sin(2 * np.pi * 29.0 * t)  # just below a 30 Hz cut-off
    high = 0.5 * np.sin(2 * np.pi * 45.0 * t)  # above the 33 Hz end of the roll-off
    out = lowpass(low + high, dt, 30.0)
    # Away from the record's ends (0.25 s ≈ the 1/(3 Hz) decay time of the filter's impulse
    # response, set by its 3 Hz roll-off), the kept sine comes through within 1 % of its
    # amplitude and the removed one is gone; at the very ends the extension's jump in r''
    # leaves an error (measured: 14 % in the last sample).
    inner = slice(250, -250)
    assert np.max(np.abs(out[inner] - low[inner])) < 0.01
    assert np.max(np.abs(lowpass(high, dt, 30.0)[inner])) < 0.005


def test_lowpass_filters_along_the_last_axis_and_passes_what_lies_below_nyquist():
    dt = 1e-3
    t = np.arange(0.0, 2.0, dt)
    slow = np.sin(2 * np.pi * 3.0 * t)
    fast = np.sin(2 * np.pi * 240.0 * t)
    out = lowpass(np.vstack([slow, slow + fast]), dt, 30.0)
    # The 3 Hz wide roll-off gives an impulse response that decays over ~1/(3 Hz): the abrupt
    # start and end of the 240 Hz sine leak 7e-3 at 0.25 s from the ends, 3.7e-4 at 0.5 s
    # (measured); the 3 Hz sine, 10x below the cut-off, passes to 1e-7 there.
    inner = slice(500, -500)
    assert np.abs(out[1, inner] - out[0, inner]).max() < 1e-3
    assert np.abs(out[0, inner] - slow[inner]).max() < 1e-5
    assert np.array_equal(lowpass(slow, dt, 600.0), slow)  # cut-off above Nyquist: nothing to remove
    assert np.array_equal(lowpass(slow, dt, None), slow)
    with pytest.raises(ValueError, match="dt"):
        lowpass(slow, -1.0, 30.0)
