"""The filtered peaks of the EN check taken between samples (`interpolated_peaks`): observed orders on a closed form."""

from __future__ import annotations

import numpy as np

from fe_frame.solver.moving_load_peaks import interpolated_peaks


def _worst_errors(samples_per_period: int) -> tuple[float, float]:
    """Largest error (relative) of the sample maximum and of the vertex over 200 phases of a·cos(ωt) sampled at
    ``samples_per_period``, a = −1.7 (the peak is a trough: |x| counts), over the quarter periods either side."""
    theta = 2 * np.pi / samples_per_period
    phases = np.linspace(0.0, 1.0, 200, endpoint=False)
    t = np.arange(-(samples_per_period // 4) + 1, samples_per_period // 4 + 1)
    x = -1.7 * np.cos(theta * (t[None, :] - phases[:, None]))
    return float(np.max(1 - np.abs(x).max(axis=1) / 1.7)), float(np.max(np.abs(interpolated_peaks(x) / 1.7 - 1)))


def test_vertex_converges_at_fourth_order_the_sample_maximum_at_second() -> None:
    (s10, v10), (s20, v20) = _worst_errors(10), _worst_errors(20)
    # Sample maximum: 1 − cos(θ/2) at worst, order 2 (4.9 % at 10 samples per period, 1.2 % at 20).
    assert 1.9 < np.log2(s10 / s20) < 2.1 and abs(s20 - (1 - np.cos(np.pi / 20))) < 1e-12
    # Vertex: order 4 (measured 3.5e-3 and 2.3e-4 at 10 and 20 samples per period).
    assert 3.7 < np.log2(v10 / v20) < 4.3, (v10, v20)
    assert v20 < 3e-4


def test_ends_and_plateaus_keep_the_sample() -> None:
    x = np.array([[3.0, 1.0, 0.0, 0.5], [0.0, 1.0, 2.0, -4.0], [1.0, 2.0, 2.0, 1.0], [0.0, 0.0, 0.0, 0.0]])
    got = interpolated_peaks(x)
    assert got[0] == 3.0 and got[1] == 4.0 and got[3] == 0.0  # at an end: the end sample
    # Two equal samples: the vertex half-way, above them (the parabola through 1, 2, 2: 2 + 1/8).
    assert got[2] == 2.125
    assert interpolated_peaks(np.array([[5.0]]))[0] == 5.0
