"""The free vibration of a whole reduced structure (fe_frame.reduction.free_vibration) against the matrix exponential.

Independent reference: the state x = (q, q̇) of M q̈ + D q̇ + K q = 0 evolves as x(t) = e^{At} x(0),
A = [[0, I], [−M⁻¹K, −M⁻¹D]] (`scipy.linalg.expm`), with no modes and no recursion. Superposition:
a second state added at a later time evolves on top of the first.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla

from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import VIADUCT_SECTION
from fe_frame.reduction.component_modes import component_modes
from fe_frame.reduction.free_vibration import FreeVibration
from fe_frame.structure.frames import PlaneFrame


def _reduced():  # noqa: ANN202
    st = PlaneFrame.regular(bays=3, storeys=1, bay_length=25.0, storey_height=25.0, section=VIADUCT_SECTION,
                            element_size=5.0)
    return component_modes(StructureModel.build(st, Rayleigh(0.02), n_modes=2), max_frequency_hz=30.0).reduced


def _exact(red, x0: np.ndarray, t: float) -> np.ndarray:  # noqa: ANN001
    r = red.n
    Minv = np.linalg.inv(red.M)
    A = np.block([[np.zeros((r, r)), np.eye(r)], [-Minv @ red.K, -Minv @ red.D]])
    return sla.expm(A * t) @ x0


def test_the_free_vibration_is_the_matrix_exponential_of_the_structure() -> None:
    red, dt = _reduced(), 1e-3
    free = FreeVibration(red, dt)
    rng = np.random.default_rng(3)
    q0, v0 = rng.standard_normal(red.n) * 1e-3, rng.standard_normal(red.n) * 1e-2
    free.add(q0, v0)
    eta = free.advance(200)  # (3, r, 201)
    q1, v1 = rng.standard_normal(red.n) * 1e-3, rng.standard_normal(red.n) * 1e-2
    free.add(q1, v1)  # started at t = 0.2 s, on top of the first
    eta2 = free.advance(300)
    x = _exact(red, np.concatenate([q0, v0]), 0.5) + _exact(red, np.concatenate([q1, v1]), 0.3)
    phi = free.modes
    # Round-off of 500 exact steps and of expm (the largest |q| is ~1e-2, |q̇| ~1).
    np.testing.assert_allclose(phi @ eta2[0, :, -1], x[: red.n], rtol=0, atol=1e-9 * np.abs(x[: red.n]).max())
    np.testing.assert_allclose(phi @ eta2[1, :, -1], x[red.n:], rtol=0, atol=1e-9 * np.abs(x[red.n:]).max())
    # The second start adds its modal state Φᵀ M (q, q̇) to the first's at that time.
    np.testing.assert_allclose(eta2[:2, :, 0], eta[:2, :, -1] + free.modal(q1, v1), rtol=0, atol=1e-12)
    # The accelerations obey the equation of motion without load: M q̈ = −D q̇ − K q.
    q, v, a = (phi @ eta2[j] for j in range(3))
    np.testing.assert_allclose(red.M @ a, -red.D @ v - red.K @ q, rtol=0, atol=1e-9 * np.abs(red.K @ q).max())


def test_refuses_damping_that_couples_the_modes() -> None:
    red = _reduced()
    D = red.D.copy()
    D[0, 1] = D[1, 0] = D[0, 1] + 0.3 * np.sqrt(D[0, 0] * D[1, 1])  # a dashpot between two coordinates only
    with pytest.raises(ValueError, match="damping couples modes"):
        FreeVibration(dataclasses.replace(red, D=D), 1e-3)
