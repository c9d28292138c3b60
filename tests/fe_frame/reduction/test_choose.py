"""Reductions a scenario chooses (fe_frame.reduction_choice.Reduction) built by fe_frame.reduction.choose."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import (
    OutputPoint,
    Rayleigh,
    Reduction,
    Scenario,
    StructureModel,
    Train,
    reduce_structure,
    structure_by_name,
    vehicle_by_name,
)
from fe_frame.fem.damping import Modal
from fe_frame.reduction.bands import modes_up_to
from fe_frame.reduction.truncation import QUANTITIES

FRAME = structure_by_name("table_4_2_viaduct_3_bay")


@pytest.fixture(scope="module")
def coaches():
    model = StructureModel.build(FRAME, Rayleigh(0.02), n_modes=20)
    sc = Scenario(FRAME, Train.of(vehicle_by_name("lou2005_coach"), 2), speed=40.0, dt=1e-3, free_vibration=0.2,
                  damping=Rayleigh(0.02), outputs=(OutputPoint("bay2", deck_x=45.0),), name="coaches")
    return model, sc


@pytest.mark.parametrize(("kw", "message"), [
    ({"method": "guess"}, r"reduction.method must be one of 'modes'.*got 'guess'"),
    ({"n_modes": 0}, r"reduction.n_modes must be an integer >= 1, got 0"),
    ({"n_modes": True}, r"reduction.n_modes must be an integer"),
    ({"cutoff_hz": -5.0}, r"reduction.cutoff_hz must be a finite number > 0"),
    ({"cutoff_hz": "high"}, r"reduction.cutoff_hz must be a frequency \[Hz\] > 0 or 'auto', got 'high'"),
    ({"n_modes": 4, "cutoff_hz": 30.0}, r"give reduction.n_modes or reduction.cutoff_hz, not both"),
    ({"interfaces": (30.0,)}, r"reduction.interfaces = \(30.0,\) belongs to method 'cms', not 'modes'"),
    ({"method": "cms", "interfaces": ()}, r"reduction.interfaces = \[\] names no interface"),
    ({"method": "craig-bampton", "boundary_nodes": 1}, r"reduction.boundary_nodes must be >= 2"),
    ({"tolerance": 0.0}, r"reduction.tolerance must lie in \(0, 1\)"),
])
def test_a_bad_reduction_is_refused_by_field(kw, message):
    with pytest.raises(ValueError, match=message):
        Reduction(**kw)


def test_auto_is_the_rule_and_n_modes_of_a_scenario_cannot_be_given_twice(coaches):
    _, sc = coaches
    assert Reduction(n_modes="auto").automatic and Reduction(cutoff_hz="auto").automatic
    assert not Reduction(cutoff_hz=40.0).automatic
    with pytest.raises(ValueError, match="give Scenario.n_modes = 5 or Scenario.reduction, not both"):
        replace(sc, n_modes=5, reduction=Reduction())


def test_a_size_given_is_kept_and_estimated(coaches):
    model, sc = coaches
    sel = reduce_structure(model, replace(sc, reduction=Reduction("modes", n_modes=12)))
    assert (sel.method, sel.n_modes, list(sel.mode_numbers)) == ("modal", 12, list(range(1, 13)))
    assert np.allclose(sel.reduced_model.basis, model.reduced(12).basis)  # exactly the first 12 modes
    assert set(sel.estimates) == set(QUANTITIES) and all(np.isfinite(sel.estimates[q].relative) for q in QUANTITIES)
    f = modes_up_to(model, 40.0).frequencies_hz
    sel = reduce_structure(model, replace(sc, reduction=Reduction("modes", cutoff_hz=40.0)))
    assert sel.n_modes == int(np.count_nonzero(f <= 40.0))
    sel = reduce_structure(model, replace(sc, reduction=Reduction("static-correction", cutoff_hz=40.0, n_static=4)))
    assert sel.n_modes == int(np.count_nonzero(f <= 40.0)) + 4 and sel.n_extra == 4
    # Static vectors are static shapes: the step must resolve the modes only (ReducedModel.dynamic_hz).
    assert sel.step_frequency_hz <= 40.0 < sel.max_frequency_hz
    sel = reduce_structure(model, replace(sc, reduction=Reduction("craig-bampton", cutoff_hz=40.0, boundary_nodes=5)))
    assert sel.n_extra == 5 and sel.method == "craig-bampton"


def test_component_modes_are_one_substructure_per_bay_or_cut_where_asked(coaches):
    model, sc = coaches
    sel = reduce_structure(model, replace(sc, reduction=Reduction("cms", cutoff_hz=40.0)))
    cms = sel.component_modes
    assert sel.method == "cms" and len(cms.components) == 3 and cms.interface_nodes.size == 2
    assert sel.reduced_model is cms.reduced or np.allclose(sel.reduced_model.K, cms.reduced.K)
    assert all(c.fixed_interface_hz.max() <= 40.0 for c in cms.components)
    sel = reduce_structure(model, replace(sc, reduction=Reduction("cms", cutoff_hz=40.0, interfaces=(30.0,))))
    assert len(sel.component_modes.components) == 2  # cut at the first pier only
    sel = reduce_structure(model, replace(sc, reduction=Reduction("cms", n_modes=3)))
    assert [c.n_modes for c in sel.component_modes.components] == [3, 3, 3]
    modal_damping = replace(sc, damping=Modal(0.02, 10), reduction=Reduction("cms"))
    with pytest.raises(ValueError, match="component-mode synthesis needs Rayleigh damping"):
        reduce_structure(StructureModel.build(FRAME, Modal(0.02, 10)), modal_damping)


def test_a_size_the_step_cannot_run_is_refused_with_the_step_it_needs(coaches):
    model, sc = coaches
    with pytest.raises(ValueError, match=r"keeps modes up to .* Hz, which dt = 0.01 s does not resolve .* use dt <= "
                                         r".* or method 'static-correction'"):
        reduce_structure(model, replace(sc, dt=0.01, reduction=Reduction("modes", cutoff_hz=40.0)))


def test_the_rule_grows_cms_until_its_estimates_hold(coaches):
    model, sc = coaches
    sel = reduce_structure(model, replace(sc, reduction=Reduction("cms")))
    assert sel.within_tolerance and sel.estimated_error == max(
        e.relative for e in sel.estimates.values() if np.isfinite(e.relative))
    assert sel.max_time_step >= sc.dt
