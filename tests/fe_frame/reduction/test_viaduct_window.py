"""The window of a run on a component-mode viaduct (fe_frame.reduction.viaduct_window) against the full model.

Checks against what the condensation must keep by construction, independent of how it is coded:

* it is a Galerkin projection of the full component-mode model: static responses to loads inside
  the window are the full model's (to round-off), the matrices stay symmetric positive definite,
  and the highest frequency does not exceed the full model's (Rayleigh–Ritz on a subspace);
* the bays a wheel reaches follow from the train's span and travel;
* points outside the window and bad arguments are refused, naming them.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import VIADUCT_SECTION
from fe_frame.reduction.component_modes import component_modes
from fe_frame.reduction.viaduct_window import reached_components, run_window, window_modes
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import PlaneFrame
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train


@pytest.fixture(scope="module")
def viaduct() -> tuple[StructureModel, object]:
    """8 bays of 25 m on 25 m piers (the thesis's viaduct section, 2.5 m elements), CMS ≤ 30 Hz per bay."""
    st = PlaneFrame.regular(bays=8, storeys=1, bay_length=25.0, storey_height=25.0, section=VIADUCT_SECTION,
                            element_size=2.5)
    model = StructureModel.build(st, Rayleigh(0.02), n_modes=2)
    return model, component_modes(model, max_frequency_hz=30.0)


def _scenario(model: StructureModel, t_end: float, outputs: tuple[OutputPoint, ...] = ()) -> Scenario:
    return Scenario(model.structure, Train.of(vehicle_by_name("lou2005_coach"), 2), speed=50.0, dt=1e-3,
                    damping=Rayleigh(0.02), outputs=outputs, t_end=t_end, name="window")


def test_static_response_inside_the_window_is_the_full_models(viaduct) -> None:  # noqa: ANN001
    model, cms = viaduct
    w = window_modes(cms, 2, 4)  # bays 3-5 kept, 1-2 and 6-8 condensed
    assert [c.name for c in w.components] == ["bays1-2 condensed", "bay3", "bay4", "bay5", "bays6-8 condensed"]
    for x in (55.0, 62.5, 100.0, 112.5):  # unit loads on bays 3-5
        F = model.deck.point_loads(x, 1.0)
        u_full = cms.reduced.basis @ np.linalg.solve(cms.reduced.K, cms.reduced.basis.T @ F)
        u_win = w.reduced.basis @ np.linalg.solve(w.reduced.K, w.reduced.basis.T @ F)
        np.testing.assert_allclose(u_win, u_full, rtol=0, atol=1e-9 * np.abs(u_full).max())
    for A in (w.reduced.M, w.reduced.K, w.reduced.D):
        np.testing.assert_allclose(A, A.T, rtol=0, atol=1e-12 * np.abs(A).max())
    np.linalg.cholesky(w.reduced.M)
    assert w.reduced.omega.max() <= cms.reduced.omega.max() * (1 + 1e-9)
    assert w.reduced.omega.min() >= cms.reduced.omega.min() * (1 - 1e-9)
    # The bodies' matrices assemble to the window model (what Exudyn adds on shared coordinates).
    K = np.zeros_like(w.reduced.K)
    for c in w.components:
        K[np.ix_(c.coords, c.coords)] += c.K
    np.testing.assert_allclose(K, w.reduced.K, rtol=0, atol=1e-9 * np.abs(K).max())


def test_the_bays_reached_follow_the_trains_span_and_travel(viaduct) -> None:  # noqa: ANN001
    model, cms = viaduct
    sc = _scenario(model, 1.0)  # front from 0 to 50 m, the rear still off the deck
    assert reached_components(cms, sc) == (0, 2)  # up to the element starting at 50 m, in bay 3
    w = run_window(model, cms, sc, lead_bays=2)
    assert [c.name for c in w.components][-1] == "bays6-8 condensed"
    assert run_window(model, cms, _scenario(model, 4.0), lead_bays=2) is cms  # 200 m: every bay


def test_refuses_points_outside_the_window_and_bad_arguments(viaduct) -> None:  # noqa: ANN001
    model, cms = viaduct
    inside = _scenario(model, 1.0, (OutputPoint("bay2", deck_x=37.5), OutputPoint("joint5", deck_x=125.0)))
    run_window(model, cms, inside, lead_bays=2)  # bay 2 and the window's edge joint are read exactly
    outside = dataclasses.replace(inside, outputs=(OutputPoint("bay7", deck_x=162.5),))
    with pytest.raises(ValueError, match="output point 'bay7' lies outside the window of bays 1-5"):
        run_window(model, cms, outside, lead_bays=2)
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="lead_bays must be an integer >= 1"):
            run_window(model, cms, inside, lead_bays=bad)
    with pytest.raises(ValueError, match="window bays first = 3, last = 2"):
        window_modes(cms, 3, 2)
