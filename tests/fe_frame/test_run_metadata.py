"""Typed run metadata (`fe_frame.run_metadata`) of the fe_frame back ends, the plausibility every one of them
carries when called directly, and the shared exceptions (`fe_frame.errors`) they raise."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import fe_frame
from fe_frame.errors import SimulationError, UnsupportedScenarioError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.post.filters import lowpass
from fe_frame.post.plausibility import assess
from fe_frame.results import Result
from fe_frame.run_metadata import ModeSelectionInfo, Plausibility, RunMetadata, UntypedExtras
from fe_frame.scenario import Scenario
from fe_frame.solver.moving_load_run import ModalExtras, run_moving_load
from fe_frame.solver.reference import ReferenceExtras, run_reference
from fe_frame.track.contact import Hertz
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.models import MovingForce
from fe_frame.vehicles.train import Train

BEAM = structure_by_name("lou_beam")  # L = 32 m
MID = (OutputPoint("mid", deck_x=16.0),)

#: The keys summary.json's "metadata" held before the metadata was typed, per back end (readers rely on
#: them), and the keys the typed metadata adds: every back end now names its integrator and contact law.
KEYS = {
    "reference": {"backend", "integrator", "scenario", "dt_s", "speed_m_s", "n_structure_dofs", "n_vehicle_dofs",
                  "n_wheels", "n_steps", "n_column_solves", "wall_time_s", "plausibility"},
    "modal": {"backend", "route", "scenario", "dt_s", "speed_m_s", "n_modes", "static_correction", "n_structure_dofs",
              "n_vehicle_dofs", "n_wheels", "n_steps", "wall_time_s", "mode_selection_rule", "plausibility"},
}
NEW_KEYS = {"reference": {"contact_model"}, "modal": {"integrator", "contact_model"}}


def _scenario(load: float = 1e5, **kw) -> Scenario:  # noqa: ANN003
    return Scenario(BEAM, Train.of(MovingForce(load), 1), speed=30.0, dt=0.002, free_vibration=0.1, outputs=MID,
                    n_modes=4, name="force", **kw)


@pytest.fixture(scope="module")
def model() -> StructureModel:
    return StructureModel.build(BEAM)


def _summary(result: Result, tmp_path: Path) -> dict:
    result.write(tmp_path)
    return json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))["metadata"]


@pytest.mark.parametrize(("name", "run", "extras"), [("reference", run_reference, ReferenceExtras),
                                                     ("modal", run_moving_load, ModalExtras)])
def test_metadata_is_typed_and_round_trips_through_summary_json(name, run, extras, model, tmp_path) -> None:  # noqa: ANN001
    r = run(_scenario(), model=model)
    m = r.metadata
    assert isinstance(m, RunMetadata) and isinstance(m.extras, extras)
    assert (m.scenario, m.dt_s, m.speed_m_s, m.n_wheels, m.n_vehicle_dofs, m.contact_model) == \
        ("force", 0.002, 30.0, 1, 0, "constraint")
    assert m.n_steps == r.t.size - 1 and m.wall_time_s > 0
    d = _summary(r, tmp_path)
    assert set(d) == KEYS[name] | NEW_KEYS[name]
    assert RunMetadata.from_dict(d, extras) == m
    untyped = RunMetadata.from_dict(d)  # the back end's own keys kept as written
    assert isinstance(untyped.extras, UntypedExtras) and untyped.to_dict() == d


def test_mode_selection_is_typed() -> None:
    sel = ModeSelectionInfo("scenario.n_modes = 4")
    assert sel.to_dict() == {"mode_selection_rule": "scenario.n_modes = 4"}
    auto = ModeSelectionInfo("f_cut = 30 Hz", 0.004, False)
    assert set(auto.to_dict()) == {"mode_selection_rule", "mode_selection_estimated_error",
                                   "mode_selection_limited_by_time_step"}
    meta = RunMetadata("exudyn-modal-5", "s", "generalized-alpha", 0.01, 50.0, 5, 0, 1, 10, 0.1, "constraint",
                       mode_selection=auto, plausibility=Plausibility(30.0, {"p.acceleration": 1.0}, ["w"]))
    assert RunMetadata.from_dict(json.loads(json.dumps(meta.to_dict()))) == meta


def test_a_back_end_key_may_not_shadow_a_common_one() -> None:
    class Clash:
        def to_dict(self) -> dict:
            return {"dt_s": 1.0}

    meta = RunMetadata("x", "s", "i", 0.01, 1.0, 1, 0, 1, 1, 0.0, "constraint", extras=Clash())
    with pytest.raises(ValueError, match="repeats the metadata key 'dt_s'"):
        meta.to_dict()


@pytest.mark.parametrize("run", [run_reference, run_moving_load], ids=["run_reference", "run_moving_load"])
def test_direct_calls_carry_the_plausibility_check(run, model) -> None:  # noqa: ANN001
    """The filtered peak is the EN low-pass of the run's own history at the check's f_EN."""
    sc = _scenario()
    r = run(sc, model=model)
    p = r.metadata.plausibility
    assert isinstance(p, Plausibility) and p == assess(r, sc, model)
    expected = np.max(np.abs(lowpass(r.point("mid", "acceleration"), sc.dt, p.cutoff_hz)))
    assert p.filtered_peaks["mid.acceleration"] == pytest.approx(expected, rel=1e-12)


#: The Lou beam with E and m divided by 10⁴: the same frequencies, 10⁴ times the static deflection.
SOFT_BEAM = replace(BEAM, section=replace(BEAM.section, E=BEAM.section.E / 1e4,
                                          mass_per_length=BEAM.section.mass_per_length / 1e4))


@pytest.mark.parametrize("run", [run_reference, run_moving_load], ids=["run_reference", "run_moving_load"])
def test_a_deflection_beyond_the_span_fails_in_every_back_end(run) -> None:  # noqa: ANN001
    """1.2e6 N on the softened Lou beam: 87 m per MN at midspan, 104 m > L = 32 m."""
    sc = replace(_scenario(1.2e6), structure=SOFT_BEAM)
    with pytest.raises(SimulationError, match=r"scenario 'force': implausible result: point 'mid': max \|u\|"):
        run(sc, model=StructureModel.build(SOFT_BEAM))


def test_scenarios_a_back_end_does_not_model_are_refused_with_one_exception(model) -> None:  # noqa: ANN001
    coach = Scenario(BEAM, Train.of(vehicle_by_name("lou2005_coach"), 1), speed=30.0, dt=0.002, outputs=MID)
    with pytest.raises(UnsupportedScenarioError, match="the modal fast path needs a train of moving forces"):
        run_moving_load(coach, model=model)
    with pytest.raises(UnsupportedScenarioError, match="contact model 'hertz' is not run by the reference"):
        run_reference(_scenario(contact=Hertz(1e11)), model=model)
    assert issubclass(UnsupportedScenarioError, ValueError)  # reported as bad input (vsi: exit code 2)
    assert fe_frame.SimulationError is SimulationError and fe_frame.UnsupportedScenarioError is UnsupportedScenarioError
