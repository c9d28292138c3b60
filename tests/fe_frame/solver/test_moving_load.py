"""The moving-load fast path: exact modal recursion against closed forms and the reference back end.

References: the closed-form response of a damped oscillator to a suddenly applied constant
load (a load linear over every step, for which the recursion is exact at any step);
Frýba's modal series of the continuous beam under one moving force (helper
`fryba_series` of test_moving_force.py, Neves beam of thesis Table 3.1); the reference
back end (Newmark) on the same normal modes.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from fe_frame import Modal, OutputPoint, Scenario, SimplySupportedBeam, StructureModel, Train, run_reference
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.modal_recursion import ModalRecursion
from fe_frame.solver.moving_load import AxleSet, MovingLoadModel
from fe_frame.solver.moving_load_peaks import sweep_peaks
from fe_frame.solver.moving_load_run import run_moving_load
from fe_frame.vehicles.library import vehicle_by_name
from tests.fe_frame.solver.test_moving_force import MID, SEC, L, P, fryba_series

BEAM = SimplySupportedBeam(L, SEC, element_size=0.5)


@pytest.fixture(scope="module")
def model() -> StructureModel:
    return StructureModel.build(BEAM, None, n_modes=30)


@pytest.mark.parametrize("dt", [1e-3, 0.05, 0.4])
def test_recursion_is_exact_for_a_load_linear_over_each_step(dt: float) -> None:
    # A constant load switched on at t = 0 is linear over every step: the recursion must give
    # q = (1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t))/ω² to round-off, whatever ω·dt (here
    # 0.006 … 75 rad per step).
    om, ze = np.array([6.0, 30.0, 190.0]), np.array([0.02, 0.0, 0.3])
    t = np.arange(400) * dt
    q, qd, qdd = ModalRecursion.build(om, ze, dt).integrate(np.ones((3, t.size)))
    w, z = om[:, None], ze[:, None]
    wd = w * np.sqrt(1 - z**2)
    exact = (1 - np.exp(-z * w * t) * (np.cos(wd * t) + z / np.sqrt(1 - z**2) * np.sin(wd * t))) / w**2
    assert np.all(np.abs(q - exact).max(axis=1) * om**2 < 1e-9)  # relative to the static 1/ω²
    np.testing.assert_allclose(qdd, 1.0 - 2 * z * w * qd - w**2 * q, rtol=0, atol=1e-12)


def test_recursion_equals_the_state_update() -> None:
    rec = ModalRecursion.build(np.array([11.1, 120.0]), np.array([0.015, 0.015]), 8.4e-4)
    p = np.cumsum(np.random.default_rng(1).standard_normal((2, 5000)), axis=1)
    q, qd, _ = rec.integrate(p)
    q2, qd2 = rec.integrate_states(p)
    # Poles within ζωΔt ≈ 1e-4 of the unit circle: the blocks keep the state update to round-off.
    assert np.abs(q - q2).max() < 1e-12 * np.abs(q2).max()
    assert np.abs(qd - qd2).max() < 1e-12 * np.abs(qd2).max()
    # Without velocities, q̈ comes from its own weights: the equation of motion to round-off.
    q3, qd3, qdd3 = rec.integrate(p, velocity=False)
    assert qd3 is None and np.array_equal(q3, q)
    qdd = rec.integrate(p)[2]
    assert np.abs(qdd3 - qdd).max() < 1e-10 * np.abs(qdd).max()


def test_single_force_matches_frybas_series(model: StructureModel) -> None:
    # 20 modes + static correction; the only errors are the dynamic part of the truncated
    # modes (~1e-6 here) and the linear interpolation of the modal load between samples,
    # (Ω₁Δt)²/8 relative: 1.8e-6 at Δt = 1 ms, 4.4e-5 at 5 ms for V = 30 m/s.
    V = 30.0
    errs = []
    for dt in (1e-3, 5e-3):
        sc = Scenario(BEAM, Train.moving_forces([P], positions=[0.0]), speed=V, dt=dt, outputs=MID, n_modes=20)
        r = run_moving_load(sc, model=model)
        k = r.t <= L / V
        exact = fryba_series(L / 2, r.t[k], V)
        errs.append(np.abs(r.displacement[0, k] - exact).max() / np.abs(exact).max())
    assert errs[0] < 5e-6, errs
    assert errs[1] < 1e-4, errs
    # Without the static correction, 20 modes miss the truncated modes' static share (8.5e-5).
    sc = Scenario(BEAM, Train.moving_forces([P], positions=[0.0]), speed=V, dt=1e-3, outputs=MID, n_modes=20)
    bare = run_moving_load(sc, model=model, static_correction=False)
    k = bare.t <= L / V
    exact = fryba_series(L / 2, bare.t[k], V)
    assert np.abs(bare.displacement[0, k] - exact).max() / np.abs(exact).max() > 20 * errs[0]


def test_all_speeds_and_trains_at_once_equal_single_runs(model: StructureModel) -> None:
    damping = Modal(0.02, 6)
    mdl = StructureModel.build(BEAM, damping, n_modes=6)
    pts = (OutputPoint("mid", deck_x=L / 2), OutputPoint("q", deck_x=L / 4))
    modal = MovingLoadModel(mdl, mdl.reduced(6), pts)
    trains = [Train.moving_forces([P] * 4, spacing=3.3), Train.moving_forces([P, 2 * P], spacing=7.1)]
    speeds = np.array([20.0, 37.3, 55.0])
    dt = 1e-3
    pk = sweep_peaks(modal, [AxleSet(*_axles(t)) for t in trains], speeds, dt, free_vibration=0.2, f_cut=30.0)
    for i, train in enumerate(trains):
        for j, V in enumerate(speeds):
            sc = Scenario(BEAM, train, speed=float(V), dt=dt, damping=damping, outputs=pts, free_vibration=0.2)
            r = run_moving_load(sc, modal=modal)
            np.testing.assert_allclose(pk.displacement[i, j], np.abs(r.displacement).max(1), rtol=1e-12)
            np.testing.assert_allclose(pk.acceleration[i, j], np.abs(r.acceleration).max(1), rtol=1e-12)
            assert pk.n_steps[i, j] == r.t.size - 1
    # Only the quantities and points asked for (the EN check's choice): the same peaks, NaN elsewhere.
    few = sweep_peaks(modal, [AxleSet(*_axles(t)) for t in trains], speeds, dt, free_vibration=0.2, f_cut=30.0,
                      filtered_points=[1], displacement_points=[0], velocity_points=[], acceleration_points=[1])
    np.testing.assert_allclose(few.displacement[..., 0], pk.displacement[..., 0], rtol=1e-12)
    np.testing.assert_allclose(few.acceleration[..., 1], pk.acceleration[..., 1], rtol=1e-10)
    np.testing.assert_allclose(few.acceleration_filtered[..., 1], pk.acceleration_filtered[..., 1], rtol=1e-10)
    assert np.all(np.isnan(few.velocity)) and np.all(np.isnan(few.displacement[..., 1]))
    assert np.all(np.isnan(few.acceleration[..., 0])) and np.all(np.isnan(few.acceleration_filtered[..., 0]))
    # Runs shared among two processes: the same peaks, bit for bit, as in this process at the workers' one
    # BLAS thread (`process_pool` pins them, `vsi` itself): a product split among threads may round apart.
    two = sweep_peaks(modal, [AxleSet(*_axles(t)) for t in trains], speeds, dt, free_vibration=0.2, f_cut=30.0,
                      workers=2)
    with threadpool_limits(limits=1, user_api="blas"):
        one = sweep_peaks(modal, [AxleSet(*_axles(t)) for t in trains], speeds, dt, free_vibration=0.2, f_cut=30.0)
    for name in ("displacement", "velocity", "acceleration", "acceleration_filtered", "n_steps"):
        np.testing.assert_array_equal(getattr(two, name), getattr(one, name))
        np.testing.assert_allclose(getattr(two, name), getattr(pk, name), rtol=1e-13)


def _axles(train: Train) -> tuple[np.ndarray, np.ndarray]:
    from fe_frame.vehicles.train import train_matrices

    tm = train_matrices(train)
    return tm.wheel_s, tm.static_loads


def test_reference_back_end_converges_to_the_recursion_at_second_order() -> None:
    # Same 3 modes, same damping: Newmark's only error is its period error (ωΔt)²/12, so the
    # difference of the peak must fall by ~4 per halving of Δt.
    damping = Modal(0.01, 3)
    mdl = StructureModel.build(BEAM, damping, n_modes=3)
    train = Train.moving_forces([P] * 6, spacing=6.0)
    base = Scenario(BEAM, train, speed=40.0, dt=2e-3, damping=damping, outputs=MID, free_vibration=0.3, n_modes=3)
    errs = []
    for dt in (2e-3, 1e-3, 5e-4):
        sc = replace(base, dt=dt)
        fast = run_moving_load(sc, model=mdl, reduced=mdl.reduced(3), static_correction=False)
        ref = run_reference(sc, model=mdl, reduced=mdl.reduced(3))
        errs.append(np.abs(fast.acceleration - ref.acceleration).max() / np.abs(ref.acceleration).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 1.7) & (orders < 2.4)), (errs, orders)


def test_result_conventions(model: StructureModel) -> None:
    sc = Scenario(BEAM, Train.moving_forces([P, P], spacing=2.0), speed=25.0, dt=2e-3, outputs=MID, entry=-1.0,
                  free_vibration=0.1, n_modes=5)
    r = run_moving_load(sc, model=model)
    ref = run_reference(sc, model=model)
    np.testing.assert_array_equal(r.t, ref.t)
    np.testing.assert_allclose(r.wheel_x, ref.wheel_x, atol=1e-12)
    np.testing.assert_allclose(r.contact_force, ref.contact_force)
    assert r.t_leave == ref.t_leave
    assert r.displacement.min() < 0  # a downward load deflects the beam downward (upward positive)
    assert r.metadata.backend == "modal-5" and "exact modal recursion" in r.metadata.extras.route


def test_vehicles_with_mass_and_coupling_damping_are_refused(model: StructureModel) -> None:
    sc = Scenario(BEAM, Train.of(vehicle_by_name("neves_sprung_mass"), 1), speed=25.0, dt=2e-3, outputs=MID)
    with pytest.raises(ValueError, match="moving forces only"):
        run_moving_load(sc, model=model)
    red = model.reduced(3)
    D = red.D.copy()
    D[0, 1] = D[1, 0] = 0.3 * D[0, 0] + 1.0
    with pytest.raises(ValueError, match="couples modes 1 and 2"):
        MovingLoadModel(model, replace(red, D=D), MID)
    # Rayleigh damping is diagonal on the modes: accepted.
    ray = StructureModel.build(BEAM, Rayleigh(0.02), n_modes=4)
    MovingLoadModel(ray, ray.reduced(4), MID)


def test_projected_outputs_are_the_products_with_the_integrated_modes() -> None:
    # ModalRecursion.project sums the outputs mode by mode: the products of integrate's modal
    # histories with the rows, to round-off (the order of the sum), with and without velocities.
    rng = np.random.default_rng(3)
    om = 2 * np.pi * np.array([3.0, 11.0, 27.0, 60.0])
    rec = ModalRecursion.build(om, np.array([0.02, 0.01, 0.05, 0.0]), 1e-3)
    p = rng.standard_normal((5, 4, 400))  # 5 runs
    rows_u, rows_v, rows_a = rng.standard_normal((2, 4)), rng.standard_normal((3, 4)), rng.standard_normal((1, 4))
    q, qd, qdd = rec.integrate(p)
    u, v, a = rec.project(p, rows_u, rows_v, rows_a)
    for got, want in ((u, rows_u @ q), (v, rows_v @ qd), (a, rows_a @ qdd)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max())
    q2, _, qdd2 = rec.integrate(p, velocity=False)
    u2, v2, a2 = rec.project(p, rows_u, np.zeros((0, 4)), rows_a)
    assert v2.shape == (5, 0, 400)
    np.testing.assert_allclose(u2, rows_u @ q2, rtol=0, atol=1e-12 * np.abs(u2).max())
    np.testing.assert_allclose(a2, rows_a @ qdd2, rtol=0, atol=1e-12 * np.abs(a2).max())
