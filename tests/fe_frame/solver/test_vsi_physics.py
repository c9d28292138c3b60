"""Physics of the coupled vehicle–structure reference solver: limits, invariants, thesis §2.3.1.

* a very light sprung mass is a moving force; a slow one gives the static deflection;
  on a rigid deck every wheel carries its static load (eq. 5.2–5.3);
* energy balances of undamped runs close at the integrator's order;
* the response is linear in the loads (superposition);
* the sparse low-rank (Woodbury) solve equals a dense solve of the same equations;
* Table 2.1 frames: the loaded bay deflects down, its neighbours up; ten forces at
  Lf = 1 m, V = 2 m/s give ten peaks 0.5 s apart (Fig. 2.10).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.signal import find_peaks

from fe_frame import (
    BogieCoach,
    Cantilever,
    Modal,
    MovingForce,
    OutputPoint,
    Rayleigh,
    Scenario,
    SimplySupportedBeam,
    Sinusoid,
    SprungMass,
    StructureModel,
    Train,
    TwoAxleCar,
    max_static_response,
    run_reference,
)
from fe_frame.fem.static import deck_load_vector
from fe_frame.fem.structure_library import NEVES_SECTION, small_frame
from fe_frame.post.passage_measures import bogie_coach_axle_loads, influence_line
from fe_frame.solver.coupled import CoupledSystem
from fe_frame.solver.integrators import INTEGRATORS
from fe_frame.solver.structure_operator import FullStructure, ReducedStructure
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.motion import ConstantSpeed
from fe_frame.vehicles.train import TrainMatrices, train_matrices

L = 25.0
MID = (OutputPoint("mid", deck_x=L / 2),)
OMEGA_V = 16.66  # rad/s, the Table 3.1 oscillator's frequency √(kv/Mv)


@pytest.fixture(scope="module")
def beam_model() -> tuple[SimplySupportedBeam, StructureModel]:
    beam = SimplySupportedBeam(L, NEVES_SECTION, 1.0)
    return beam, StructureModel.build(beam)


def _coach(**kw: float) -> BogieCoach:
    p = dict(mv=4.175e4, Jv=2.08e6, mb=3.04e3, Jb=3.93e3, mw=1.78e3, kp=1.18e6, cp=3.92e4, ks=5.3e5, cs=9.02e4,
             d1=8.75, d2=8.75, Lb=1.25, Ld=3.0)
    p.update(kw)
    return BogieCoach(**p)


# --- limits ----------------------------------------------------------------------------


def test_light_sprung_mass_is_a_moving_force(beam_model) -> None:
    beam, model = beam_model
    V = 100 / 3.6
    dt = 1e-3
    mL = NEVES_SECTION.mass_per_length * L
    unit = run_reference(Scenario(beam, Train.of(MovingForce(1.0), 1), V, dt, outputs=MID, free_vibration=1.0),
                         model=model).point("mid")
    dev = {}
    for mu in (1e-3, 1e-4):
        Mv = mu * mL
        tr = Train.of(SprungMass(Mv, Mv * OMEGA_V**2), 1)  # same ωv, massless wheel
        w = run_reference(Scenario(beam, tr, V, dt, outputs=MID, free_vibration=1.0), model=model).point("mid")
        ref = Mv * GRAVITY * unit  # a moving force equal to the oscillator's weight
        dev[mu] = np.max(np.abs(w - ref)) / np.max(np.abs(ref))
        # The oscillator differs from its weight by its inertia force Mv·z̈, and z̈ follows the
        # deck, whose motion scales with Mv: the relative deviation is O(μ), μ = Mv/(mL).
        # Measured 0.71 μ over the whole history incl. 1 s of free vibration; bound μ.
        assert dev[mu] < mu, (mu, dev[mu])
    # ... and it vanishes linearly with μ (ratio 10 for a decade of μ; ±20 % for O(μ²) terms).
    assert 8.0 < dev[1e-3] / dev[1e-4] < 12.0


def test_slow_oscillator_gives_the_static_deflection(beam_model) -> None:
    beam, model = beam_model
    Mv = 5750.0
    train = Train.of(SprungMass(Mv, 1595e3), 1)
    W = Mv * GRAVITY
    # Static reference, eq. 5.2-style: the vehicle's weight at the point of largest effect.
    smax = max_static_response(model, train, MID[0])
    # 25 elements of 1 m put midspan at an element centre; Hermite interpolation of the exact
    # nodal values leaves 2e-5 against W L³/(48 EI).
    assert smax.value == pytest.approx(-W * L**3 / (48 * NEVES_SECTION.E * NEVES_SECTION.I), rel=5e-5)
    assert smax.lead_x == pytest.approx(L / 2)
    dev = {}
    for V, dt in ((0.25, 0.04), (0.5, 0.02)):
        res = run_reference(Scenario(beam, train, V, dt, outputs=MID), model=model)
        static = W * influence_line(model, MID[0], np.clip(V * res.t, 0.0, L))
        dev[V] = np.max(np.abs(res.point("mid") - static)) / abs(smax.value)
    # Quasi-static crossing: the dynamic part is of the order of the speed parameter
    # α = V/(2 f1 L) (0.001 at 0.25 m/s); measured 0.10 % and 0.21 %. Bound 0.15 % at 0.25 m/s,
    # and the deviation must halve with the speed.
    assert dev[0.25] < 1.5e-3
    assert 1.7 < dev[0.5] / dev[0.25] < 2.3


def test_contact_force_is_static_load_on_rigid_deck() -> None:
    """On ever stiffer decks the contact force tends to the static wheel loads of eq. 5.2–5.3.

    Decks 26, 105 and 418 times stiffer than the real beam (E up to 1.2e12 Pa, the stiffest
    material accepted): the dynamic part of the contact force is the inertia of deck motions and
    of the fast modes the wheels excite entering at the supports; measured 5.6e-3, 2.6e-3,
    7.5e-4 of W, falling by 0.47 and 0.29 per fourfold stiffening. Bounds: below 1e-3 at the
    stiffest, and at least 1.8 times smaller per fourfold stiffening.
    """
    coach = _coach(d1=8.0, d2=9.5)  # unequal, so that P1 ≠ P2
    train = Train.coupled([coach, SprungMass(5750.0, 1595e3, mw=450.0, length=4.0)])
    p1, p2 = bogie_coach_axle_loads(coach)
    expected = np.array([p1, p1, p2, p2, (5750.0 + 450.0) * GRAVITY])
    errors = []
    for E in (1.2e12 / 16, 1.2e12 / 4, 1.2e12):
        beam = SimplySupportedBeam(L, replace(NEVES_SECTION, E=E), 1.0)
        res = run_reference(Scenario(beam, train, 30.0, 1e-3, outputs=MID))
        errors.append(np.max(np.abs(res.contact_force - expected[:, None]) / expected[:, None]))
        assert res.loss_of_contact() == []
    assert errors[-1] < 1e-3 and errors[1] < errors[0] / 1.8 and errors[2] < errors[1] / 1.8, errors
    # And the train's static loads are eq. 5.2–5.3 exactly (front bogie carries d1/(d1+d2)).
    assert train_matrices(train).static_loads == pytest.approx(expected, rel=1e-12)


# --- linearity and the solver's algebra --------------------------------------------------


def test_superposition_of_moving_forces(beam_model) -> None:
    beam, model = beam_model
    V, dt, t_end = 30.0, 2e-3, 2.0
    loads, pos = (60e3, 35e3, 80e3), (0.0, 4.0, 11.0)
    multi = run_reference(Scenario(beam, Train.moving_forces(loads, positions=pos), V, dt, t_end=t_end,
                                   outputs=MID), model=model)
    total = np.zeros_like(multi.point("mid"))
    for P, s in zip(loads, pos):
        single = run_reference(Scenario(beam, Train.of(MovingForce(P), 1), V, dt, entry=-s, t_end=t_end,
                                        outputs=MID), model=model)
        total += single.point("mid")
    # Linear system, identical time grids: equal to round-off.
    assert np.max(np.abs(total - multi.point("mid"))) < 1e-10 * np.max(np.abs(total))


@pytest.mark.parametrize(
    ("damping", "integrator"),
    [(None, "newmark"), (Rayleigh(0.03), "wilson"), (Modal(0.02, 10), "newmark")],
    ids=["undamped-newmark", "rayleigh-wilson", "modal-newmark"],
)
def test_sparse_woodbury_solve_equals_dense_solve(beam_model, damping, integrator: str) -> None:  # noqa: ANN001
    # The full FE path (sparse factor + low-rank wheel update, + low-rank modal damping)
    # against the dense path on a "reduced" model that keeps every mode (an exact change of
    # basis): same equations, same steps. (run_reference would refuse this reduced model: dt is
    # far too coarse for its top mode, which a reduced back end must resolve; here both paths
    # see the same modes.)
    beam, _ = beam_model
    model = StructureModel.build(beam, damping)
    every_mode = model.reduced(model.system.dofs.n_free)
    train = train_matrices(
        Train.of(TwoAxleCar(mv=48e3, Jv=25e5, mw=5000.0, k=1500e3, c=85e3, d1=9.0, d2=9.0, Ld=3.5), 2))
    irr = Sinusoid(1e-3, 7.0)
    ops = (FullStructure(model.system.M, model.system.K, model.damping, model.deck), ReducedStructure(every_mode))
    mid = model.output_matrix(MID)
    hist = []
    for op, R in zip(ops, (mid, mid @ every_mode.basis)):
        system = CoupledSystem(op, train, ConstantSpeed(float(train.wheel_s.min()), 40.0), irr)
        solver = INTEGRATORS[integrator](system, 0.0, np.zeros(system.n), np.zeros(system.n), 1.5, 2e-3)
        h = []
        while solver.status == "running":
            assert solver.step() is None
            h.append(np.concatenate([np.atleast_1d(R @ solver.X[: system.n_s]), solver.X[system.n_s:]]))
        hist.append(np.array(h))
    a, b = hist
    # Round-off through two different factorisations (condition ~1e10): measured 3e-10 to 4e-10
    # of each channel's peak; bound 1e-7.
    assert np.all(np.max(np.abs(a - b), axis=0) < 1e-7 * np.max(np.abs(a), axis=0))


# --- energy ------------------------------------------------------------------------------


def _drive(model: StructureModel, train: Train, speed: float, dt: float, t_end: float, irregularity=None):  # noqa: ANN001, ANN202
    """Step Newmark on the full coupled system; return an evaluator system and every state."""
    tm = train_matrices(train)
    op = FullStructure(model.system.M, model.system.K, model.damping, model.deck)
    x0 = float(tm.wheel_s.min())  # the first axle at x = 0 at t = 0
    system = CoupledSystem(op, tm, ConstantSpeed(x0, speed), irregularity)
    solver = INTEGRATORS["newmark"](system, 0.0, np.zeros(system.n), np.zeros(system.n), t_end, dt)
    states = [(solver.t, solver.X.copy(), solver.Xd.copy(), solver.Xdd.copy())]
    while solver.status == "running":
        assert solver.step() is None
        states.append((solver.t, solver.X.copy(), solver.Xd.copy(), solver.Xdd.copy()))
    evaluator = CoupledSystem(op, tm, ConstantSpeed(x0, speed), irregularity)
    evaluator.set_coefficients(0.0, 0.0)  # solve() then returns Ẍ from M(t)Ẍ = f − CẊ − KX
    return evaluator, tm, states


def _power_and_energy(model: StructureModel, ev: CoupledSystem, tm: TrainMatrices, t: float, X, Xd):  # noqa: ANN001, ANN202
    """Power fed in by the constraint of constant speed, and the total mechanical energy.

    E = ½u̇ᵀMu̇ + ½uᵀKu (structure) + ½żᵀM_zż + ½Σm_w ẏ² + ½[z; y]ᵀK_v[z; y] + Σ W_i y_i, the
    last term being gravity's potential with the vehicle DOFs measured from static
    equilibrium. With the wheels held on the rail y_i = w(x_i(t)) + r(x_i(t)), the only
    non-conservative agent is the one keeping ẋ_i = V: dE/dt = Σ P_i V (w'(x_i) + r'(x_i)),
    P_i the upward contact force (static load included).
    """
    ns = ev.n_s
    a = ev.solve(t, ev.residual(t, X, Xd))
    u, v, z, zd = X[:ns], Xd[:ns], X[ns:], Xd[ns:]
    kin = ev.kinematics(t)
    y, yd, ydd = ev.wheel_motion(kin, u, v, a[:ns])
    P = ev.contact_forces(kin, y, yd, ydd, z, zd)
    slope = kin.r[1].copy()
    if kin.on.any():
        slope[kin.on] += model.deck.deflection(u, kin.x[kin.on], derivative=1)
    M, K = model.system.M, model.system.K
    e = (0.5 * v @ (M @ v) + 0.5 * u @ (K @ u) + 0.5 * zd @ tm.Mzz @ zd + 0.5 * np.sum(tm.m_w * yd**2)
         + 0.5 * z @ tm.Kzz @ z + y @ tm.Kwz @ z + 0.5 * np.sum(tm.k_w * y**2) + np.sum(tm.static_loads * y))
    return float(np.sum(P * kin.v * slope)), float(e)


def _energy_closure(model: StructureModel, ev: CoupledSystem, tm: TrainMatrices, states: list) -> float:
    """max_t |E(t) − E(0) − ∫P V (w' + r') dt| / max_t |E(t) − E(0)|, trapezoidal work.

    With wheel mass the contact force jumps where a wheel crosses a node (w'' of the Hermite
    interpolation jumps there, and ÿ contains V²w''); the steps are aligned with those
    crossings and the power is taken as its left limit at each step's end (t − ε) and its
    right limit at the start, so that the trapezoidal rule stays second order.
    """
    eps = 1e-7 * (states[1][0] - states[0][0])
    p_prev, e0 = _power_and_energy(model, ev, tm, *states[0][:3])
    work, worst, top = 0.0, 0.0, 0.0
    for k in range(1, len(states)):
        t, X, Xd = states[k][:3]
        p_left, _ = _power_and_energy(model, ev, tm, t - eps, X, Xd)
        p_prev_next, e = _power_and_energy(model, ev, tm, t, X, Xd)
        work += 0.5 * (p_prev + p_left) * (t - states[k - 1][0])
        worst = max(worst, abs(e - e0 - work))
        top = max(top, abs(e - e0))
        p_prev = p_prev_next
    return worst / top


def test_energy_balance_moving_forces_is_exact_for_newmark(beam_model) -> None:
    _, model = beam_model
    train = Train.moving_forces([60822.0, 40e3], spacing=6.0)
    loads = np.array([60822.0, 40e3])
    closure = {}
    for n in (100, 200):
        T1 = 2 * np.pi / model.modes.omega[0]
        ev, tm, states = _drive(model, train, 100 / 3.6, T1 / n, 1.2)
        M, K = model.system.M, model.system.K
        f, energy = [], []
        for t, X, Xd, _ in states:
            x = ev.kinematics(t).x
            on = (x >= 0) & (x <= L)
            f.append(deck_load_vector(model.deck, ev.n_s, list(zip(x[on], loads[on]))))
            energy.append(0.5 * Xd @ (M @ Xd) + 0.5 * X @ (K @ X))
        energy = np.array(energy)
        # Average acceleration conserves the discrete energy exactly: E_{n+1} − E_n = Δuᵀ(f_n + f_{n+1})/2.
        discrete = np.concatenate([[0.0], np.cumsum([(states[k + 1][1] - states[k][1]) @ (0.5 * (f[k] + f[k + 1]))
                                                     for k in range(len(states) - 1)])])
        assert np.max(np.abs(energy - discrete)) < 1e-9 * energy.max()  # round-off (measured 2e-12)
        # The continuous work ∫ fᵀu̇ dt (force × material velocity at the load) by the trapezoid
        # rule: closes to O(dt²).
        power = np.array([fk @ s[2] for fk, s in zip(f, states)])
        t = np.array([s[0] for s in states])
        work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
        closure[n] = np.max(np.abs(energy - work)) / energy.max()
    # Measured 4.3e-5 at T1/100 and 1.1e-5 at T1/200: second order.
    assert closure[200] < 3e-5
    assert 3.2 < closure[100] / closure[200] < 4.8


@pytest.mark.parametrize(
    "train",
    [
        Train.of(SprungMass(5750.0, 1595e3, mw=450.0, length=6.0), 3),
        Train.of(TwoAxleCar(mv=12e3, Jv=6.25e5, mw=1000.0, k=375e3, c=0.0, d1=4.0, d2=4.0, Ld=2.0), 2),
        Train.of(_coach(mv=1.04e4, Jv=5.2e5, mb=760.0, Jb=982.0, mw=445.0, cp=0.0, cs=0.0, d1=5.0, d2=5.0,
                        Lb=1.0, Ld=2.0), 1),
    ],
    ids=["sprung-masses", "4dof-cars", "10dof-coach"],
)
def test_energy_balance_undamped_vehicles(train: Train) -> None:
    # A cantilever clamped at the entry end: w = w' = 0 where the wheels come on, so no wheel
    # meets a deck moving differently from the approach track (on a simply supported beam a
    # wheel entering behind another meets a rotated end, its velocity jumps and the
    # always-in-contact model has no impulse for it; energy then jumps by ½ m_w (V w'(0))²).
    # The run stops before the first wheel reaches the free end (at 22 of 25 m).
    beam = Cantilever(L, NEVES_SECTION, 1.0)
    model = StructureModel.build(beam)
    V = 25.0
    irr = Sinusoid(0.5e-3, 5.0)  # exercises r, r', r'' in the wheel kinematics
    closure = {}
    for k in (10, 20):  # dt = (element / V) / k: wheel spacings are whole elements, so node crossings fall on steps
        ev, tm, states = _drive(model, train, V, 1.0 / V / k, 0.88, irregularity=irr)
        closure[k] = _energy_closure(model, ev, tm, states)
    # Measured 2e-5 ... 7e-5 at k = 10 and a quarter of that at k = 20 (second order): any
    # inconsistency of the coupling (a wrong sign or a missing convective term 2V m_w N N'
    # or V² m_w N N'') would leave an O(1) imbalance instead.
    assert closure[20] < 5e-5, closure
    assert 3.2 < closure[10] / closure[20] < 4.8, closure


# --- Table 2.1 frames (§2.3.1.2, Fig. 2.9 and 2.10) -------------------------------------------


@pytest.mark.parametrize("bays", [2, 3, 4])
def test_loaded_bay_deflects_down_neighbour_up(bays: int) -> None:
    frame = small_frame(bays, element_size=0.125)
    outs = tuple(OutputPoint(f"bay{b + 1}", deck_x=b + 0.5) for b in range(bays))
    res = run_reference(Scenario(frame, Train.of(MovingForce(50.0), 1), 10.0, 2e-4, outputs=outs))
    x = 10.0 * res.t
    for b in range(bays):
        on_bay = (x > b + 0.25) & (x < b + 0.75)  # the force on the middle half of bay b + 1
        w_loaded = res.point(f"bay{b + 1}")[on_bay]
        # Thesis §2.3.1.2: "the displacements of the top beam on which the force moves are in the
        # direction of the force, but the displacements of the adjacent top beams are upwards".
        assert np.all(w_loaded < 0), b
        for nb in (b - 1, b + 1):
            if 0 <= nb < bays:
                w_adj = res.point(f"bay{nb + 1}")[on_bay]
                assert np.all(w_adj > 0), (b, nb)
                # the neighbour's lift is a fraction of the loaded bay's sag (measured ~0.3)
                assert 0.05 < np.max(w_adj) / np.max(-w_loaded) < 0.6


def test_ten_forces_give_ten_peaks_half_a_second_apart() -> None:
    frame = small_frame(1, element_size=0.125)
    dt = 5e-4
    res = run_reference(Scenario(frame, Train.moving_forces([50.0] * 10, spacing=1.0), 2.0, dt,
                                 outputs=(OutputPoint("p1", deck_x=0.5),), free_vibration=0.5))
    w = res.point("p1")
    idx, _ = find_peaks(-w, prominence=0.5 * np.max(-w))
    assert idx.size == 10
    # The 58.8 Hz ripple of mode 2 shifts the raw maxima by up to 2 ms; the vertex of a parabola
    # fitted over ±0.08 s (≈ 5 ripple periods) locates each hump's centre.
    t_peak = []
    for i in idx:
        m = np.abs(res.t - res.t[i]) < 0.08
        c = np.polyfit(res.t[m] - res.t[i], w[m], 2)
        t_peak.append(res.t[i] - c[1] / (2 * c[0]))
    spacing = np.diff(t_peak)
    assert np.all(np.abs(spacing - 0.5) < dt), spacing  # Lf / V = 0.5 s (Fig. 2.10)
    assert t_peak[0] == pytest.approx(0.25, abs=dt)  # first force at midspan
    # The humps are equal: the beam is free of the previous force by the time the next arrives.
    assert np.ptp(w[idx]) < 0.05 * np.max(-w)
