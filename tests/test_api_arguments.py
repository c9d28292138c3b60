"""The Python API refuses a bad argument where it is given, naming the argument and the value.

Each call below used to fail deep inside (a TypeError of pathlib, an AttributeError of a string, numpy's
"zero-size array") or not at all (a name None, a rail profile "sinusoid", deck_x = True, n_modes = 2.5).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import fe_frame
from fe_frame.codes.en1991_settings import CheckSettings
from fe_frame.fem.model_cache import structure_model
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import PlaneFrame
from fe_frame.vehicles.models import SprungMass
from fe_frame.vehicles.train import Train
from scenarios import check_scenario, load_scenario, simulate
from scenarios.data import BUILTIN_DIR
from scenarios.files.structure_file import load_structure
from scenarios.files.sweep_file import load_sweep

BEAM = structure_by_name("neves_beam")
SMALL = Scenario(BEAM, Train.of(SprungMass(5750.0, 1595e3, mw=450.0), 1), speed=30.0, dt=1e-3, free_vibration=0.05)
SETTINGS = CheckSettings(200.0, "prestressed-concrete", "ballasted")
BUILTIN = BUILTIN_DIR / "coaches_3_bay_viaduct.toml"

CALLS = {
    "load_scenario(None)": (lambda: load_scenario(None), "load_scenario: path: the file must be given as a path"),
    "load_scenario(bytes)": (lambda: load_scenario(bytes(BUILTIN)), "load_scenario: path: the file must be given"),
    "load_structure(3)": (lambda: load_structure(3), "load_structure: path: the file must be given as a path"),
    "load_sweep(None)": (lambda: load_sweep(None), "load_sweep: path: the file must be given as a path"),
    "Scenario.name None": (lambda: dataclasses.replace(SMALL, name=None), "Scenario.name must be a non-empty text"),
    "Scenario.structure str": (lambda: dataclasses.replace(SMALL, structure="neves_beam"),
                               "Scenario.structure must be a PlaneFrame, SimplySupportedBeam or Cantilever, got "
                               "'neves_beam'"),
    "Scenario.irregularity str": (lambda: dataclasses.replace(SMALL, irregularity="sinusoid"),
                                  "Scenario.irregularity must be a rail profile r(x, derivative)"),
    "Train.of(name)": (lambda: Train.of("lou2005_coach", 2),
                       "Train.of: vehicle must be a vehicle (e.g. fe_frame.vehicles.models.SprungMass), got "
                       "'lou2005_coach' (a vehicle's name: fe_frame.vehicle_by_name)"),
    "Train.coupled(str)": (lambda: Train.coupled("ab"), "Train.coupled: vehicles must be a sequence of vehicles"),
    "OutputPoint deck_x True": (lambda: fe_frame.OutputPoint("a", deck_x=True),
                                "OutputPoint 'a': deck_x must be a finite number >= 0 m, got True"),
    "OutputPoint xi str": (lambda: fe_frame.OutputPoint("a", member=0, xi="0.5"),
                           "OutputPoint 'a': xi must lie in [0, 1] along the member, got '0.5'"),
    "PlaneFrame bay True": (lambda: PlaneFrame((True,), (10.0,), BEAM.section, BEAM.section, 1.0),
                            "PlaneFrame.bay_lengths[0] must be a length [m], got True"),
    "PlaneFrame bays str": (lambda: PlaneFrame(("25",), (10.0,), BEAM.section, BEAM.section, 1.0),
                            "PlaneFrame.bay_lengths[0] must be a length [m], got '25'"),
    "PlaneFrame section": (lambda: PlaneFrame((25.0,), (10.0,), "steel", BEAM.section, 1.0),
                           "PlaneFrame.beam_section must be a fe_frame.Section, got 'steel'"),
    "beam cracks": (lambda: dataclasses.replace(BEAM, cracks=(3,)), "SimplySupportedBeam.cracks[0] must be a "
                    "fe_frame.Crack, got 3"),
    "structure_model(None)": (lambda: structure_model(None), "structure must be a PlaneFrame, SimplySupportedBeam or "
                              "Cantilever"),
    "StructureModel.reduced(0)": (lambda: structure_model(BEAM).reduced(0),
                                  "StructureModel.reduced: n_modes must be an integer in [1, 30], got 0"),
    "StructureModel.reduced(2.5)": (lambda: structure_model(BEAM).reduced(2.5),
                                    "StructureModel.reduced: n_modes must be an integer in [1, 30], got 2.5"),
    "exudyn n_modes 0": (lambda: simulate(SMALL, "exudyn", n_modes=0), "n_modes must be an integer >= 1, got 0"),
    "exudyn n_modes nan": (lambda: simulate(SMALL, "exudyn", n_modes=float("nan")),
                           "n_modes must be an integer >= 1, got nan"),
    "simulate(None)": (lambda: simulate(None), "scenario must be a fe_frame.Scenario"),
    "simulate(model=str)": (lambda: simulate(SMALL, model="neves_beam"),
                            "model must be a fe_frame.fem.model.StructureModel of the scenario's structure or None"),
    "run_reference(None)": (lambda: fe_frame.run_reference(None), "scenario must be a fe_frame.Scenario"),
    "check_scenario(None)": (lambda: check_scenario(None, SETTINGS),
                             "check_scenario: scenario must be a fe_frame.Scenario, got None"),
    "check_scenario(settings None)": (lambda: check_scenario(SMALL, None),
                                      "check_scenario: settings must be a fe_frame.codes.en1991_settings."),
    "check_scenario(nan line speed)": (lambda: check_scenario(SMALL, CheckSettings(float("nan"), "prestressed-concrete",
                                                                                   "ballasted")),
                                       "line_speed_kmh must be a finite number > 0, got nan"),
}


@pytest.mark.parametrize("call", CALLS, ids=list(CALLS))
def test_a_bad_argument_is_refused_by_name(call: str) -> None:
    f, message = CALLS[call]
    with pytest.raises(ValueError) as exc:
        f()
    assert message in str(exc.value)


def test_result_methods_name_a_bad_argument(tmp_path: Path) -> None:
    r = simulate(SMALL)
    with pytest.raises(ValueError, match="Result.write: directory must be a folder path .*got None"):
        r.write(None)
    f = tmp_path / "a_file"
    f.write_text("x")
    with pytest.raises(ValueError, match="Result.write: directory = .* is a file, not a folder"):
        r.write(f)
    with pytest.raises(ValueError, match="quantity must be one of 'displacement', 'velocity', 'acceleration', "
                                         "got 'jerk'"):
        r.vehicle("car1.body.y", "jerk")
