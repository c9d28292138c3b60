"""Moving-force series by superposition: one single-force run gives every spacing and count.

A moving force carries no mass, so the structure's equations stay linear and time
invariant: a force P_k that follows the first one at s_k behind it enters the deck
τ_k = s_k/V later and produces (P_k/P_0)·u₁(t − τ_k), where u₁ is the response to the
first force alone (zero for t < 0: the structure is at rest before a force arrives).
The response of a series is the sum of these shifted copies, so a speed sweep over
force spacings Lf and numbers of forces needs one integration per speed (thesis
§2.3.1.3's 101 spacings × 100 speeds become 100 runs).

Shifts that are whole multiples of dt reproduce the direct run to round-off (the
integrator is shift invariant on its grid). Other shifts are interpolated between the
samples of u₁: cubic Hermite for displacement and velocity (their derivatives, velocity
and acceleration, are recorded) and linear for acceleration; the interpolation error
is of the order of the integrator's own O(dt²) error.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.solver.time_grid import sample_times
from fe_frame.vehicles.models import MovingForce
from fe_frame.vehicles.train import Train, train_matrices


def is_moving_force_train(train: Train) -> bool:
    """True when every vehicle of ``train`` is a `MovingForce` (massless: superposition holds)."""
    return all(isinstance(v, MovingForce) for v in train.vehicles)


def time_grid(scenario: Scenario, deck_length: float) -> np.ndarray:
    """The sample times t_n = n·dt [s] of a direct run of ``scenario`` (the integrators' rule), shape (n_t,)."""
    return sample_times(scenario.duration(deck_length), scenario.dt)


def single_force_scenario(series: list[Scenario], deck_length: float) -> Scenario:
    """The one-force run whose shifted copies give every scenario of ``series``.

    All scenarios of ``series`` must differ only in their (moving-force) trains. The run
    carries the first force of the first train, starts like them and lasts as long as
    the longest of them, so that every shifted copy is defined up to its end.

    Raises
    ------
    ValueError
        If a train is not made of moving forces, or the scenarios differ in anything but the train.
    """
    if not series:
        raise ValueError("superposition needs at least one moving-force scenario, got none")
    base = series[0]
    for s in series:
        if not is_moving_force_train(s.train):
            raise ValueError(f"scenario {s.name!r}: superposition needs a train of moving forces only, "
                             f"got {sorted({type(v).__name__ for v in s.train.vehicles})}")
        if replace(s, train=base.train, name=base.name) != base:
            raise ValueError(f"scenario {s.name!r} differs from {base.name!r} in more than its train; "
                             "superposition shares one single-force run between trains only")
    t_end = max(float(time_grid(s, deck_length)[-1]) for s in series)
    first = base.train.vehicles[0]
    # A single force ends at t_leave(single) < t_end; the extra time is free vibration,
    # which the later forces' copies need.
    return replace(base, train=Train((MovingForce(first.load, first.length),), (0.0,)),
                   t_end=t_end, free_vibration=0.0, name=f"{base.name}.single_force")


def _shift_hermite(t: np.ndarray, y: np.ndarray, dy: np.ndarray, tau: np.ndarray, dt: float) -> np.ndarray:
    """y(t − τ) from samples y, y' on the grid t (zero before t = 0): cubic Hermite.

    t : (n,), y and dy : (p, n), tau : (q,) shifts [s]; returns (q, p, n).
    """
    n = t.size
    out = np.zeros((tau.size, y.shape[0], n))
    for j, tk in enumerate(tau):
        s = t - tk
        valid = s >= -1e-12 * dt
        s = np.clip(s, 0.0, None)[valid]
        m = np.minimum((s / dt + 1e-9).astype(int), n - 1)
        th = s / dt - m
        th = np.where(th < 1e-9, 0.0, th)
        m1 = np.minimum(m + 1, n - 1)
        h00 = 2 * th**3 - 3 * th**2 + 1
        h10 = th**3 - 2 * th**2 + th
        h01 = -2 * th**3 + 3 * th**2
        h11 = th**3 - th**2
        out[j][:, valid] = h00 * y[:, m] + h10 * dt * dy[:, m] + h01 * y[:, m1] + h11 * dt * dy[:, m1]
    return out


def _shift_linear(t: np.ndarray, y: np.ndarray, tau: np.ndarray, dt: float) -> np.ndarray:
    """y(t − τ) by linear interpolation (zero before t = 0); shapes as `_shift_hermite`."""
    n = t.size
    out = np.zeros((tau.size, y.shape[0], n))
    for j, tk in enumerate(tau):
        s = t - tk
        valid = s >= -1e-12 * dt
        s = np.clip(s, 0.0, None)[valid]
        m = np.minimum((s / dt + 1e-9).astype(int), n - 1)
        th = s / dt - m
        th = np.where(th < 1e-9, 0.0, th)
        m1 = np.minimum(m + 1, n - 1)
        out[j][:, valid] = (1 - th) * y[:, m] + th * y[:, m1]
    return out


def superpose(single: Result, scenario: Scenario, deck_length: float) -> Result:
    """The `Result` of the moving-force ``scenario`` built from the single-force run ``single``.

    Parameters
    ----------
    single : Result
        Run of `single_force_scenario` (same structure, speed, dt, entry and outputs as
        ``scenario``, one force, lasting at least as long as ``scenario``).
    scenario : Scenario
        A train of moving forces (loads P_k at s_k behind the front).
    deck_length : float
        Deck length [m] (fixes the time grid and t_leave).

    Returns
    -------
    Result
        Same channels and time grid as a direct run of ``scenario``: point histories
        (n_points, n_t), no vehicle DOFs, each force's position and its constant contact force.
    """
    if not is_moving_force_train(scenario.train):
        raise ValueError(f"scenario {scenario.name!r}: superposition needs a train of moving forces only")
    if len(single.wheel_names) != 1:
        raise ValueError(f"the single-force run must carry one force, got {len(single.wheel_names)}")
    t = time_grid(scenario, deck_length)
    dt = scenario.dt
    if single.t.size < t.size or abs(single.t[1] - single.t[0] - dt) > 1e-9 * dt:
        raise ValueError(f"the single-force run (dt = {single.t[1] - single.t[0]} s, {single.t.size} samples) does "
                         f"not cover scenario {scenario.name!r} (dt = {dt} s, {t.size} samples)")
    tm = train_matrices(scenario.train)
    p0 = float(single.contact_force[0, 0])
    weights = tm.static_loads / p0
    s = tm.wheel_s - tm.wheel_s.min()
    tau = s / scenario.speed
    ts = single.t[: t.size]
    d = single.displacement[:, : t.size]
    v = single.velocity[:, : t.size]
    a = single.acceleration[:, : t.size]
    if np.allclose(tau / dt, np.round(tau / dt), rtol=0.0, atol=1e-9):
        # On-grid shifts: exact index shifts, no interpolation.
        k = np.round(tau / dt).astype(int)
        disp, vel, acc = (np.zeros_like(x) for x in (d, v, a))
        for w, kk in zip(weights, k):
            if kk < t.size:
                disp[:, kk:] += w * d[:, : t.size - kk]
                vel[:, kk:] += w * v[:, : t.size - kk]
                acc[:, kk:] += w * a[:, : t.size - kk]
    else:
        disp = np.einsum("q,qpn->pn", weights, _shift_hermite(ts, d, v, tau, dt))
        vel = np.einsum("q,qpn->pn", weights, _shift_hermite(ts, v, a, tau, dt))
        acc = np.einsum("q,qpn->pn", weights, _shift_linear(ts, a, tau, dt))
    x_lead0 = scenario.entry + float(tm.wheel_s.min())
    wheel_x = x_lead0 - tm.wheel_s[:, None] + scenario.speed * t[None, :]
    contact = np.repeat(tm.static_loads[:, None], t.size, axis=1)
    meta = dict(single.metadata)
    meta.update({
        "backend": f"{single.metadata.get('backend', '?')}+superposition",
        "scenario": scenario.name, "n_wheels": tm.n_w, "n_steps": int(t.size - 1),
        "superposed_forces": tm.n_w,
    })
    return Result(
        t=t, point_names=single.point_names, displacement=disp, velocity=vel, acceleration=acc,
        vehicle_dof_names=(), vehicle_displacement=np.zeros((0, t.size)), vehicle_velocity=np.zeros((0, t.size)),
        vehicle_acceleration=np.zeros((0, t.size)), wheel_names=tm.wheel_names, wheel_x=wheel_x,
        contact_force=contact, t_leave=scenario.leave_time(deck_length), metadata=meta,
    )
