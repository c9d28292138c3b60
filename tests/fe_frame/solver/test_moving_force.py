"""A moving force on a simply supported beam: closed forms and time-step convergence.

Beam of thesis Table 3.1 (Neves et al. 2012): L = 25 m, EI = 2.87e9·2.9 N·m², m = 2303 kg/m,
F = 60822 N. References:

* Frýba (1999, §1.3) modal series of the continuous Euler–Bernoulli beam, for the FE
  model's spatial accuracy;
* the exact (closed-form) solution of the *same* FE model's equations, mode by mode with
  the load vector's cubic variation inside each element, for the integrators' time-step
  error alone.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from fe_frame import (
    Modal,
    MovingForce,
    OutputPoint,
    Rayleigh,
    Scenario,
    SimplySupportedBeam,
    StructureModel,
    Train,
    run_reference,
)
from fe_frame.fem.static import deck_load_vector
from fe_frame.fem.structure_library import NEVES_SECTION

L = 25.0
P = 60822.0
SEC = NEVES_SECTION
MID = (OutputPoint("mid", deck_x=L / 2),)


def fryba_series(x: float, t: np.ndarray, speed: float, n_terms: int = 200) -> np.ndarray:
    """Deflection w(x, t) [m] (upward +) of a SS beam under a force P moving at V, 0 ≤ t ≤ L/V.

    Frýba's modal series for the undamped beam, zero initial state:
    w = −(2P/(mL)) Σ_j sin(jπx/L) [sin Ω_j t − (Ω_j/ω_j) sin ω_j t] / (ω_j² − Ω_j²),
    ω_j = (jπ/L)² √(EI/m), Ω_j = jπV/L. Terms fall off as 1/j⁴.
    """
    m, EI = SEC.mass_per_length, SEC.E * SEC.I
    j = np.arange(1, n_terms + 1)[:, None]
    om = (j * np.pi / L) ** 2 * np.sqrt(EI / m)
    Om = j * np.pi * speed / L
    t = np.asarray(t)[None, :]
    q = (np.sin(Om * t) - (Om / om) * np.sin(om * t)) / (om**2 - Om**2)
    return -(2 * P / (m * L)) * np.sum(np.sin(j * np.pi * x / L) * q, axis=0)


def fe_exact_moving_force(model: StructureModel, load: float, speed: float, t: float, row: np.ndarray) -> float:
    """Exact value of row·u(t) for M ü + C u̇ + K u = −P N(Vt)ᵀ on ``model`` (C Rayleigh, modal or 0).

    Every mode q̈ + 2ζω q̇ + ω² q = φᵀ f(t) is solved in closed form element by element:
    while the force crosses an element, φᵀ f is a cubic in time (Hermite shape functions),
    whose particular solution is a cubic too; the homogeneous part (complex exponentials,
    valid for any ζ, including the overdamped top of a Rayleigh spectrum) carries the state
    across element boundaries. Valid for 0 ≤ t ≤ L/V.
    """
    K, M = model.system.K.toarray(), model.system.M.toarray()
    lam, phi = sla.eigh(K, M)
    # Rayleigh and modal damping are diagonal in the mode shapes: 2ζω = φᵀCφ.
    C = model.damping.matrix(model.system.M, model.system.K)
    Cm = phi.T @ (C.toarray() if sp.issparse(C) else np.asarray(C)) @ phi
    assert np.allclose(Cm, np.diag(np.diag(Cm)), atol=1e-9 * max(1.0, np.abs(Cm).max()))
    zw = 0.5 * np.diag(Cm)  # ζω of each mode
    disc = np.sqrt((zw**2 - lam).astype(complex))
    s1, s2 = -zw + disc, -zw - disc
    xs = model.deck.x_start
    q = np.zeros(lam.size)
    qd = np.zeros(lam.size)
    n = M.shape[0]
    for e in range(xs.size - 1):
        ta, tb = xs[e] / speed, xs[e + 1] / speed
        tau_end = min(t, tb) - ta
        # Modal force at 4 instants inside the element -> exact cubic coefficients in τ = t − ta.
        xi = np.array([0.0, 1 / 3, 2 / 3, 1.0 - 1e-12])
        f = np.array([deck_load_vector(model.deck, n, [(xs[e] + z * (xs[e + 1] - xs[e]), load)]) for z in xi])
        c0, c1, c2, c3 = np.linalg.solve(np.vander(xi * (tb - ta), 4, increasing=True), f @ phi)
        d3 = c3 / lam
        d2 = (c2 - 6 * zw * d3) / lam
        d1 = (c1 - 4 * zw * d2 - 6 * d3) / lam
        d0 = (c0 - 2 * zw * d1 - 2 * d2) / lam
        A = ((qd - d1) - s2 * (q - d0)) / (s1 - s2)
        B = (q - d0) - A
        e1, e2 = np.exp(s1 * tau_end), np.exp(s2 * tau_end)
        q, qd = (
            (A * e1 + B * e2).real + d0 + d1 * tau_end + d2 * tau_end**2 + d3 * tau_end**3,
            (A * s1 * e1 + B * s2 * e2).real + d1 + 2 * d2 * tau_end + 3 * d3 * tau_end**2,
        )
        if t <= tb:
            break
    return float(row @ (phi @ q))


def _beam(element_size: float) -> SimplySupportedBeam:
    return SimplySupportedBeam(L, SEC, element_size)


@pytest.mark.parametrize("speed", [100 / 3.6, 119.5])
def test_fryba_max_deflection(speed: float) -> None:
    # 119.5 m/s is the speed parameter α = V/(2 f1 L) = 0.5, where the dynamic part is large.
    beam = _beam(0.5)
    model = StructureModel.build(beam)
    T1 = 2 * np.pi / model.modes.omega[0]
    t_cross = L / speed
    sc = Scenario(beam, Train.of(MovingForce(P), 1), speed, T1 / 400, t_end=t_cross, outputs=MID)
    res = run_reference(sc, model=model)
    w_fe = res.point("mid")
    w_ex = fryba_series(L / 2, res.t, speed)
    t_fine = np.linspace(0.0, t_cross, 40001)
    peak_ex = np.max(np.abs(fryba_series(L / 2, t_fine, speed)))
    err = abs(np.max(np.abs(w_fe)) - peak_ex) / peak_ex
    # Target: < 0.2 %. 0.5 m elements make the FE part ~1e-5; T1/400 keeps the phase error of
    # mode 1 over the crossing ~1e-4 rad. Measured 0.004 % (100 km/h) and 0.016 % (α = 0.5).
    assert err < 2e-3, f"max deflection off Frýba's series by {err:.2e}"
    # The whole forced history, not only its peak: within 0.1 % of the peak (same error sources,
    # plus the higher modes' phase drift that the peak does not see; measured 0.025 %).
    assert np.max(np.abs(w_fe - w_ex)) < 1e-3 * peak_ex
    # Sanity of the reference itself: the static limit PL³/(48EI) is below the dynamic peak here.
    assert peak_ex > P * L**3 / (48 * SEC.E * SEC.I)


def test_fe_exact_solution_matches_fryba() -> None:
    # The closed form of the FE equations and Frýba's series describe the same beam: they
    # must agree to the FE model's spatial error (0.5 m Hermite elements: < 1e-4 of the peak).
    model = StructureModel.build(_beam(0.5))
    row = model.output_matrix(MID).toarray()[0]
    V = 100 / 3.6
    for t in (0.2, 0.45, 0.8):
        fe = fe_exact_moving_force(model, P, V, t, row)
        fr = float(fryba_series(L / 2, np.array([t]), V)[0])
        assert abs(fe - fr) < 1e-4 * 2.5e-3, (t, fe, fr)


T_STAR = 0.45  # s; the force is near midspan (x = 12.5 m)
DT_DIVISORS = (40, 80, 160, 320)  # dt = T1 / n, adjusted so that T_STAR is a whole number of steps


@pytest.fixture(scope="module")
def convergence_runs() -> dict:
    # Rayleigh ζ = 0.02 (modes 1, 2): without damping, modes 3, 5, ... carry free vibrations
    # whose Newmark phase error (ω dt)²·ωt/12 saturates at O(1) rad for dt ≳ T1/600 and masks
    # the asymptotic rate (measured: local slopes 2.8, 2.2, 1.4, −0.1 for T1/20 ... T1/320).
    # Damping those transients leaves the error of the forced response, the one that matters.
    beam = _beam(0.5)
    damping = Rayleigh(0.02)
    model = StructureModel.build(beam, damping)
    T1 = 2 * np.pi / model.modes.omega[0]
    row = model.output_matrix(MID).toarray()[0]
    exact = fe_exact_moving_force(model, P, 100 / 3.6, T_STAR, row)
    out: dict = {"exact": exact, "dt": [], "newmark": [], "wilson": []}
    for n in DT_DIVISORS:
        dt = T_STAR / round(T_STAR / (T1 / n))
        out["dt"].append(dt)
        for integ in ("newmark", "wilson"):
            sc = Scenario(beam, Train.of(MovingForce(P), 1), 100 / 3.6, dt, damping=damping, t_end=T_STAR,
                          outputs=MID, integrator=integ)
            res = run_reference(sc, model=model)
            assert res.t[-1] == pytest.approx(T_STAR, abs=1e-12)
            out[integ].append(res.point("mid")[-1])
    return out


def _order(dts: list[float], errs: np.ndarray) -> float:
    return float(np.polyfit(np.log(dts), np.log(errs), 1)[0])


def test_newmark_time_step_order(convergence_runs: dict) -> None:
    r = convergence_runs
    err = np.abs(np.array(r["newmark"]) - r["exact"])
    p = _order(r["dt"], err)
    # Average acceleration is second order; measured 1.99 (local slopes 2.03, 1.98, 1.96).
    assert 1.8 <= p <= 2.2, f"Newmark observed order {p:.3f}, errors {err}"
    # And it converges to the exact FE solution, not just at some rate: T1/320 is within 1e-4.
    assert err[-1] < 1e-4 * abs(r["exact"])


def test_wilson_theta_time_step_order(convergence_runs: dict) -> None:
    r = convergence_runs
    err = np.abs(np.array(r["wilson"]) - r["exact"])
    p = _order(r["dt"], err)
    # Wilson-θ (θ = 1.4) is second-order accurate in displacement (Hughes 1987, §9.3; its
    # algorithmic damping enters at third order). Measured 2.06 (local slopes 2.12, 2.10, 1.94);
    # the band is the same as Newmark's, widened by 0.1 above for the O(dt³) damping term.
    assert 1.8 <= p <= 2.3, f"Wilson-theta observed order {p:.3f}, errors {err}"
    assert err[-1] < 2e-4 * abs(r["exact"])
    # Its error constant is larger than Newmark's (θ·dt is its effective step): at every dt.
    err_n = np.abs(np.array(r["newmark"]) - r["exact"])
    assert np.all(err > err_n)


def test_newmark_and_wilson_agree_within_their_errors(convergence_runs: dict) -> None:
    r = convergence_runs
    dts = np.array(r["dt"])
    for integ in ("newmark", "wilson"):
        r[f"{integ}_C"] = np.mean(np.abs(np.array(r[integ]) - r["exact"]) / dts**2)
    # Predicted errors C·dt² from the fits; the two results may differ by at most their sum,
    # with 25 % slack for the spread of C across dt (max/min of C is 1.2 here).
    for k, dt in enumerate(dts):
        gap = abs(r["newmark"][k] - r["wilson"][k])
        bound = 1.25 * (r["newmark_C"] + r["wilson_C"]) * dt**2
        assert gap <= bound, (dt, gap, bound)
    # They converge to each other at second order as well.
    gaps = np.abs(np.array(r["newmark"]) - np.array(r["wilson"]))
    assert 1.8 <= _order(list(dts), gaps) <= 2.3


def test_modal_damping_against_exact_solution() -> None:
    # Modal damping (ζ = 5 % on the first 5 modes) enters the full FE run as a low-rank term
    # factorised with the constant part; the exact modal solution damps the same modes.
    beam = _beam(0.5)
    model = StructureModel.build(beam, Modal(0.05, 5))
    undamped = StructureModel.build(beam)
    T1 = 2 * np.pi / model.modes.omega[0]
    row = model.output_matrix(MID).toarray()[0]
    t_end = T_STAR
    dt = t_end / round(t_end / (T1 / 320))
    sc = Scenario(beam, Train.of(MovingForce(P), 1), 100 / 3.6, dt, damping=Modal(0.05, 5), t_end=t_end,
                  outputs=MID)
    w = run_reference(sc, model=model).point("mid")[-1]
    exact = fe_exact_moving_force(model, P, 100 / 3.6, t_end, row)
    free = fe_exact_moving_force(undamped, P, 100 / 3.6, t_end, row)
    # Newmark at T1/320: measured 1.3e-5 relative (as in the convergence study above); bound
    # 1e-4. The damping itself moves the result by 5 %, so the check sees it.
    assert abs(w - exact) < 1e-4 * abs(exact)
    assert abs(free - exact) > 50 * abs(w - exact)
