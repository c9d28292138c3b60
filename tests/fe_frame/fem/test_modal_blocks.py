"""The modal recursion in blocks of steps (`fe_frame.fem.modal_blocks`) against the step-by-step state update."""

from __future__ import annotations

import numpy as np
import pytest

import fe_frame.fem.modal_blocks as modal_blocks
from fe_frame.fem.modal_blocks import BlockWeights
from fe_frame.fem.modal_recursion import ModalRecursion

# Modes from 2 to 30 Hz, one undamped, one overdamped, one critically damped; the step of the EN check.
OMEGA = 2 * np.pi * np.array([2.0, 4.7, 11.0, 30.0, 8.0, 15.0])
ZETA = np.array([0.015, 0.0, 0.05, 0.02, 1.7, 1.0])
DT = 1.68e-3


def _by_steps(rec: ModalRecursion, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈) of loads p (..., r, n_t) by `ModalRecursion.integrate_states` (a Python loop over steps)."""
    q, qd = np.zeros(p.shape), np.zeros(p.shape)
    for j in np.ndindex(*p.shape[:-2]):
        q[j], qd[j] = rec.integrate_states(p[j])
    c, w2 = (2 * rec.zeta * rec.omega)[:, None], (rec.omega**2)[:, None]
    return q, qd, p - c * qd - w2 * q


@pytest.mark.parametrize(("steps", "group"), [(32, 16), (5, 3), (1, 2)])
@pytest.mark.parametrize("n_t", [1, 2, 3, 5, 6, 32, 33, 34, 513, 520, 1500])
def test_blocks_equal_the_state_update(steps: int, group: int, n_t: int, monkeypatch: pytest.MonkeyPatch) -> None:
    # Record lengths around the block (B) and group (B·G) boundaries, a partial last block and
    # group, two leading axes; loads that start in motion (p_0 ≠ 0: the rest state ignores it).
    monkeypatch.setattr(modal_blocks, "GROUP_BLOCKS", group)
    rec = ModalRecursion.build(OMEGA, ZETA, DT)
    blocks = BlockWeights.build(rec.phi, rec.g0, rec.g1, rec.omega, rec.zeta, steps)
    p = 1.0 + np.cumsum(np.random.default_rng(n_t).standard_normal((2, 3, OMEGA.size, n_t)), axis=-1)
    q, qd, qdd = blocks.integrate(p)
    q2, qd2, qdd2 = _by_steps(rec, p)
    # The step-by-step update adds in another order: round-off of the sums over ~n_t/B blocks only.
    for got, want in ((q, q2), (qd, qd2), (qdd, qdd2)):
        assert got.shape == p.shape
        assert np.abs(got - want).max() <= 1e-12 * max(np.abs(want).max(), 1e-300)
    q3, qd3, qdd3 = blocks.integrate(p, velocity=False)
    assert qd3 is None and np.array_equal(q3, q)
    assert np.abs(qdd3 - qdd).max() <= 1e-12 * np.abs(qdd).max()


def test_rest_state_and_subset_of_modes() -> None:
    rec = ModalRecursion.build(OMEGA, ZETA, DT)
    p = np.random.default_rng(3).standard_normal((OMEGA.size, 200))
    q, qd, qdd = rec.integrate(p)
    assert np.all(q[:, 0] == 0) and np.all(qd[:, 0] == 0) and np.array_equal(qdd[:, 0], p[:, 0])
    # The weights of some modes integrate those modes alone, to the same numbers.
    q_sub, _, qdd_sub = rec.blocks.subset(slice(2, 5)).integrate(p[2:5], velocity=False)
    assert np.abs(q_sub - q[2:5]).max() <= 1e-12 * np.abs(q[2:5]).max()
    assert np.abs(qdd_sub - qdd[2:5]).max() <= 1e-12 * np.abs(qdd[2:5]).max()
    with pytest.raises(ValueError, match="steps"):
        BlockWeights.build(rec.phi, rec.g0, rec.g1, rec.omega, rec.zeta, 0)
