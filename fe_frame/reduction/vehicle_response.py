"""A train whose wheels follow prescribed heights: its body DOFs and its contact forces.

The vehicle equations of the coupled system (`fe_frame.solver.coupled`) with the wheel heights
y_i(t) given instead of solved for:

    M_zz z̈ + C_zz ż + K_zz z = −(C_wzᵀ ẏ + K_wzᵀ y),
    P = W + m_w ÿ + c_w ẏ + k_w y + C_wz ż + K_wz z     (upward rail force on each wheel),

z measured from static equilibrium on a level rigid track. The error estimates of a reduced
structure (`fe_frame.reduction.truncation`) drive the train by the rail (wheels on a rigid track
following the irregularity) and by a deck deflection under the wheels, decoupled from the
structure. The linear system is integrated exactly for inputs linear between samples (the
first-order hold of Van Loan 1978: one matrix exponential, then a two-term recursion), so
there is no period error whatever the step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from fe_frame._checks import positive
from fe_frame.vehicles.train import TrainMatrices


@dataclass(frozen=True)
class VehicleResponse:
    """The train's answer to prescribed wheel heights.

    Attributes
    ----------
    contact_force : ndarray, shape (n_w, n_t)
        Upward rail force on each wheel [N], static load included.
    z, z_acc : ndarray, shape (n_z, n_t)
        Vehicle DOFs from static equilibrium [m, rad] and their accelerations [m/s², rad/s²].
    """

    contact_force: np.ndarray
    z: np.ndarray
    z_acc: np.ndarray


def vehicle_response(train: TrainMatrices, y: np.ndarray, yd: np.ndarray, ydd: np.ndarray, dt: float, *,
                     static: bool = True) -> VehicleResponse:
    """The train's DOFs and contact forces when its wheels move by ``y`` (module notes).

    Parameters
    ----------
    train : TrainMatrices
    y, yd, ydd : ndarray, shape (n_w, n_t)
        Wheel heights [m] (upward) and their first and second time derivatives at t_k = k·dt,
        the train at rest in static equilibrium at t = 0 relative to ``y[:, 0]``.
    dt : float
        Sampling step [s].
    static : bool
        Include the static wheel loads W in the contact forces (False: the dynamic part alone, the
        answer to a perturbation of the heights).
    """
    positive("dt", dt)
    y, yd, ydd = (np.asarray(a, dtype=float) for a in (y, yd, ydd))
    n_w, n_t = y.shape
    if n_w != train.n_w or yd.shape != y.shape or ydd.shape != y.shape:
        raise ValueError(f"y, yd, ydd must have shape ({train.n_w}, n_t), got {y.shape}, {yd.shape}, {ydd.shape}")
    n_z = train.n_z
    force = (train.m_w[:, None] * ydd + train.c_w[:, None] * yd + train.k_w[:, None] * y)
    if static:
        force = force + train.static_loads[:, None]
    if n_z == 0:
        return VehicleResponse(force, np.zeros((0, n_t)), np.zeros((0, n_t)))
    Minv = np.linalg.inv(train.Mzz)
    A = np.block([[np.zeros((n_z, n_z)), np.eye(n_z)], [-Minv @ train.Kzz, -Minv @ train.Czz]])
    B = np.vstack([np.zeros((n_z, 2 * n_w)), -Minv @ np.hstack([train.Kwz.T, train.Cwz.T])])
    u = np.vstack([y, yd])  # (2 n_w, n_t)
    n_x, n_u = 2 * n_z, 2 * n_w
    # Van Loan: exp of [[A, B, 0], [0, 0, I], [0, 0, 0]]·h carries (x, u_k, slope) over one step.
    aug = np.zeros((n_x + 2 * n_u, n_x + 2 * n_u))
    aug[:n_x, :n_x] = A
    aug[:n_x, n_x:n_x + n_u] = B
    aug[n_x:n_x + n_u, n_x + n_u:] = np.eye(n_u)
    E = sla.expm(aug * dt)
    Phi, Ga, Gb = E[:n_x, :n_x], E[:n_x, n_x:n_x + n_u], E[:n_x, n_x + n_u:]
    # The train starts in equilibrium with its wheels at y[:, 0] (the static deflection it stands on).
    x = np.zeros((n_x, n_t))
    x0 = np.linalg.solve(train.Kzz, -train.Kwz.T @ y[:, 0])
    x[:n_z, 0] = x0
    slope = np.diff(u, axis=1) / dt
    drive = Ga @ u[:, :-1] + Gb @ slope  # (n_x, n_t - 1)
    state = x[:, 0]
    for k in range(n_t - 1):
        state = Phi @ state + drive[:, k]
        x[:, k + 1] = state
    z, zd = x[:n_z], x[n_z:]
    z_acc = Minv @ (-(train.Czz @ zd) - train.Kzz @ z - train.Cwz.T @ yd - train.Kwz.T @ y)
    return VehicleResponse(force + train.Cwz @ zd + train.Kwz @ z, z, z_acc)
