"""Automatic mode selection (fe_frame.reduction.mode_selection) and the passage metrics it is judged on."""

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import (
    Scenario,
    StructureModel,
    Train,
    modal_reduction,
    run_reference,
    solve_modes,
    structure_by_name,
    vehicle_by_name,
)
from fe_frame.reduction.error import passage_metrics, peak_errors, relative_errors
from fe_frame.reduction.mode_selection import BAND_FACTOR, DEFAULT_METHOD, STEPS_PER_PERIOD, select
from fe_frame.reduction.static_vectors import StaticLoadCases, static_correction
from scenarios.reduction_study.study import CASES, QUICK_KEYS, case_by_key, prepare

TARGET = 0.005  # every metric within 0.5 % of the full-FE reference


# --- static residual and static correction ----------------------------------------------


@pytest.fixture(scope="module")
def viaduct():
    frame = structure_by_name("table_4_2_viaduct_1_bay")
    model = StructureModel.build(frame, None, n_modes=20)
    sc = Scenario(frame, Train.of(vehicle_by_name("lou2005_coach"), 2), speed=40.0, dt=1e-3, name="viaduct")
    return model, sc, StaticLoadCases(model, sc)


def test_static_residual_falls_with_nested_modes_and_vanishes_with_all(viaduct):
    model, sc, cases = viaduct
    modes = solve_modes(model.system, model.system.dofs.n_free)
    eps = [cases.residual(modal_reduction(model.system, model.deck, modes, np.arange(n), model.damping))
           for n in (2, 5, 10, 20, modes.n_modes)]
    # Galerkin on nested bases: the static error norm falls; its max along the deck nearly so
    # (measured strictly falling here).
    assert all(b <= a for a, b in zip(eps, eps[1:]))
    assert eps[-1] < 1e-9  # all modes: K⁻¹F exactly (round-off)
    assert eps[0] > 0.1  # mode 1 is a sway mode: two modes miss most of the deck


def test_static_correction_is_m_orthonormal_and_recovers_the_static_deflection(viaduct):
    model, sc, cases = viaduct
    base = model.reduced(4)
    red = static_correction(model, base, cases, 40)
    T = red.basis
    assert np.allclose(T.T @ (model.system.M @ T), np.eye(red.n), atol=1e-9)
    KT = T.T @ (model.system.K @ T)
    assert np.allclose(KT, np.diag(red.omega**2), rtol=0, atol=1e-8 * np.abs(KT).max())
    # The kept modes are untouched and come first.
    assert np.allclose(T[:, :4], base.basis)
    # The residual of the load cases has rank ≤ 40 here in practice: ε_s falls to round-off.
    assert cases.residual(base) > 1e-2
    assert cases.residual(red) < 1e-6


# --- the rule ---------------------------------------------------------------------------


def test_select_keeps_the_band_and_meets_its_own_estimate(viaduct):
    model, sc, _ = viaduct
    s = select(model, sc, method="modal", max_frequency_hz=np.inf)
    f = s.reduced_model.omega / (2 * np.pi)
    assert s.n_modes == s.reduced_model.n == s.mode_numbers.size
    # Every computed mode up to the cut-off is in (step 1), sway modes included.
    assert np.all(np.isin(np.flatnonzero(model.modes.frequencies_hz <= s.band.cutoff_hz) + 1, s.mode_numbers))
    assert f.max() == pytest.approx(s.max_frequency_hz)
    assert s.band.cutoff_hz == pytest.approx(max(BAND_FACTOR * s.band.filter_hz,
                                                 1.5 * s.band.dominant_hz, 1.5 * s.band.axle_hz,
                                                 1.5 * s.band.element_hz))
    assert s.static_residual <= TARGET and s.estimated_error <= TARGET
    assert not s.limited_by_time_step
    assert "modal" in s.rule


def test_select_refuses_or_caps_a_coarse_time_step(viaduct):
    model, sc, _ = viaduct
    coarse = replace(sc, dt=0.01)  # resolves 10 Hz: far below the 58 Hz band
    with pytest.raises(ValueError, match=r"Scenario.dt = 0.01 s .* use dt <="):
        select(model, coarse)
    s = select(model, coarse, on_time_step_limit="cap")
    assert s.limited_by_time_step
    # The normal modes stay within what the step resolves; the static vectors above are static shapes
    # the step need not resolve (ReducedModel.dynamic_hz).
    assert s.step_frequency_hz <= 1 / (STEPS_PER_PERIOD * coarse.dt) < s.max_frequency_hz
    assert s.max_time_step >= coarse.dt
    assert np.all(s.reduced_model.omega[: s.mode_numbers.size] / (2 * np.pi) <= 1 / (STEPS_PER_PERIOD * coarse.dt))
    with pytest.raises(ValueError, match="method"):
        select(model, sc, method="guess")
    with pytest.raises(ValueError, match="tolerance"):
        select(model, sc, tolerance=0.0)


@pytest.mark.parametrize("method", ["static-correction", "craig-bampton"])
def test_other_methods_meet_the_static_tolerance(viaduct, method):
    model, sc, cases = viaduct
    s = select(model, sc, method=method, max_frequency_hz=np.inf)
    assert s.method == method and s.n_extra > 0
    assert cases.residual(s.reduced_model) == pytest.approx(s.static_residual)
    assert s.static_residual <= TARGET


# --- against the full-FE reference ------------------------------------------------------


def _errors(key: str, method: str) -> tuple[dict, object, dict]:
    p = prepare(case_by_key(key), quick=True)
    s = p.selections[method]
    f_en = s.band.filter_hz
    full = run_reference(p.scenario, model=p.model)
    reduced = run_reference(p.scenario, model=p.model, reduced=s.reduced_model)
    ref = passage_metrics(full, p.static_loads, filter_hz=f_en)
    red = passage_metrics(reduced, p.static_loads, filter_hz=f_en)
    return relative_errors(red, ref), s, peak_errors(reduced, full, p.static_loads, filter_hz=f_en)


def _assert_within_target(errors: dict, s, key: str) -> None:  # noqa: ANN001
    for metric in ("deck_deflection", "deck_acceleration", "car_body_acceleration", "contact_force"):
        e = errors[metric]
        assert np.isnan(e) or e < TARGET, f"{key}: {metric} error {e:.3%} with {s.n_modes} coordinates ({s.rule})"


@pytest.mark.parametrize("key", QUICK_KEYS)
def test_default_rule_meets_half_a_percent_on_representative_cases(key):
    # Moving forces on the 2-storey frame (undamped), oscillators on the cracked 1-bay frame
    # (undamped), 10-DOF coaches on the 1-bay viaduct (Rayleigh 2 %).
    errors, s, measured = _errors(key, DEFAULT_METHOD)
    _assert_within_target(errors, s, key)
    # Each quantity's estimate bounds its measured error (the peak changes at any output point).
    for q, e in s.estimates.items():
        assert np.isnan(measured[q]) or e.relative >= measured[q], (key, q, e.relative, measured[q])
    # The rule's own estimate is within the target, or the study's step kept it from growing further (and
    # the selection says so): cracked1bay_oscillators estimates 0.79 % on its deck acceleration with the
    # modes its step of 0.55 ms resolves (up to 182 Hz), where 0.5 % is met.
    assert s.estimated_error <= TARGET or s.limited_by_time_step


@pytest.mark.slow
@pytest.mark.parametrize("key", [c.key for c in CASES])
def test_default_rule_meets_half_a_percent_on_every_case(key):
    errors, s, _ = _errors(key, DEFAULT_METHOD)
    _assert_within_target(errors, s, key)
