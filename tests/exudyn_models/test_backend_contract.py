"""The Exudyn back end keeps the back-end contract: typed metadata that round-trips through summary.json,
the plausibility check on direct calls, and the shared exceptions of `fe_frame.errors`."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from exudyn_models.backend import ExudynSystem, run_exudyn
from exudyn_models.contact_models import ContactInfo
from exudyn_models.run_info import ExudynExtras
from fe_frame.errors import SimulationError, UnsupportedScenarioError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.post.filters import lowpass
from fe_frame.run_metadata import RunMetadata
from fe_frame.scenario import Scenario
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.models import MovingForce
from fe_frame.vehicles.train import Train

BEAM = structure_by_name("lou_beam")  # L = 32 m
MID = (OutputPoint("mid", deck_x=16.0),)
#: summary.json's "metadata" keys of an Exudyn run with the modes chosen by the rule: those before the metadata
#: was typed, the train model, and the reduction's per-quantity estimates, the step it needs and what the rule
#: tried (`fe_frame.run_metadata.ModeSelectionInfo`; at dt = 2 ms the band is capped: "wanted").
KEYS = {"backend", "integrator", "spectral_radius", "scenario", "dt_s", "speed_m_s", "n_structure_dofs",
        "n_vehicle_dofs", "n_wheels", "n_steps", "newton_iterations", "solver_time_s", "exudyn_timers_s", "contact",
        "constraint", "n_reseats", "python_s", "contact_model", "n_bodies", "n_unknowns", "wall_time_s",
        "solve_wall_s", "solve_cpu_s", "mode_selection_rule", "mode_selection_estimated_error",
        "mode_selection_limited_by_time_step", "mode_selection_method", "mode_selection_estimates",
        "mode_selection_likely_errors", "mode_selection_tolerance", "mode_selection_n_coordinates",
        "mode_selection_max_frequency_hz", "mode_selection_wanted_frequency_hz", "mode_selection_max_time_step_s",
        "mode_selection_alternatives", "plausibility", "train_model"}


@pytest.fixture(scope="module")
def model() -> StructureModel:
    return StructureModel.build(BEAM)


def _coach(**kw) -> Scenario:  # noqa: ANN003
    return Scenario(BEAM, Train.of(vehicle_by_name("lou2005_coach"), 1), speed=30.0, dt=0.002, free_vibration=0.1,
                    outputs=MID, name="coach", **kw)


def test_metadata_is_typed_and_round_trips_through_summary_json(model: StructureModel, tmp_path: Path) -> None:
    r = run_exudyn(_coach(), model=model)
    m = r.metadata
    assert isinstance(m.extras, ExudynExtras) and isinstance(m.extras.contact, ContactInfo)
    assert m.mode_selection is not None and m.mode_selection.rule  # no n_modes: the automatic rule
    assert (m.integrator, m.contact_model, m.extras.contact.contact, m.extras.n_bodies) == \
        ("generalized-alpha", "constraint", "constraint", 1)
    assert m.extras.newton_iterations == m.n_steps  # the full Newton: one iteration per step
    r.write(tmp_path)
    d = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))["metadata"]
    assert set(d) == KEYS
    assert RunMetadata.from_dict(d, ExudynExtras) == m


def test_direct_calls_carry_the_plausibility_check(model: StructureModel) -> None:
    """run_exudyn and a re-used ExudynSystem alike; the filtered peak is the EN low-pass of the run's history."""
    sc = _coach(n_modes=4)
    sweep = ExudynSystem(sc, model=model)
    for r in (run_exudyn(sc, model=model), sweep.run(), sweep.run(25.0)):
        p = r.metadata.plausibility
        assert p is not None and p.warnings == []
        expected = np.max(np.abs(lowpass(r.point("mid", "acceleration"), sc.dt, p.cutoff_hz)))
        assert p.filtered_peaks["mid.acceleration"] == pytest.approx(expected, rel=1e-12)


def test_failing_cases_raise_the_shared_exceptions(model: StructureModel) -> None:
    """A deflection beyond the span (1.2e6 N on the beam with E and m divided by 10⁴: 104 m on L = 32 m)
    fails as SimulationError; a contact law without an Exudyn component is a scenario the back end does
    not model."""
    soft = replace(BEAM, section=replace(BEAM.section, E=BEAM.section.E / 1e4,
                                         mass_per_length=BEAM.section.mass_per_length / 1e4))
    huge = Scenario(soft, Train.of(MovingForce(1.2e6), 1), speed=30.0, dt=0.002, outputs=MID, n_modes=4, name="f")
    with pytest.raises(SimulationError, match=r"scenario 'f': implausible result: point 'mid'"):
        run_exudyn(huge, model=StructureModel.build(soft))

    @dataclasses.dataclass(frozen=True)
    class Glue:
        """A law registered without a component."""

        model = "glue"
        exponent = 1.0

        @classmethod
        def from_fields(cls, **fields: float) -> Glue:
            return cls()

    from fe_frame.track.contact_law import CONTACT_LAWS

    CONTACT_LAWS.register("glue", Glue)
    try:
        with pytest.raises(UnsupportedScenarioError, match="contact model 'glue' has no Exudyn component"):
            run_exudyn(_coach(contact=Glue(), n_modes=4), model=model)
    finally:
        CONTACT_LAWS.unregister("glue")
