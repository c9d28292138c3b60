"""fe_frame: plane-frame finite elements, cracked members, modal reduction and the reference solver.

The data flow (each step a subpackage)::

    structure description ─► FE model ─► reduction ─► reference solver ─► Result ─► post-processing
    fe_frame.structure       fe_frame.fem  fe_frame.reduction  fe_frame.solver   fe_frame.results  fe_frame.post
    (trains: fe_frame.vehicles; rail irregularity: fe_frame.track; EN 1990/1991-2 and HSLM: fe_frame.codes)

A passage in a few lines::

    from fe_frame import Crack, OutputPoint, Scenario, Train, run_reference, structure_by_name, vehicle_by_name
    from dataclasses import replace

    frame = replace(structure_by_name("table_4_2_viaduct_3_bay"), cracks=(Crack(1, 15.0, 0.3),))
    scenario = Scenario(frame, Train.of(vehicle_by_name("lou2005_coach"), 5), speed=50.0, dt=2e-3,
                        outputs=(OutputPoint("bay1_mid", deck_x=15.0),))
    result = run_reference(scenario)

Everything here is pure numpy/scipy: the Exudyn back end is `exudyn_models`, the studies,
files and command line are `scenarios`.

The public names below are imported on first use (a module ``__getattr__``): ``import fe_frame``
loads no submodule, so the ``vsi`` command and worker processes start in a fraction of a second and
load only what they run.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

#: Public name -> the module that defines it, or (module, its name there).
_EXPORTS: dict[str, str | tuple[str, str]] = {
    "acceleration_cutoff_hz": "fe_frame.codes.en1990",
    "comfort_level": "fe_frame.codes.en1990",
    "CheckResult": "fe_frame.codes.en1991_settings",
    "CheckSettings": "fe_frame.codes.en1991_settings",
    "HSLM_A": "fe_frame.codes.hslm",
    "hslm_trains": "fe_frame.codes.hslm",
    "run_check": "fe_frame.dynamic_check.en1991_sweep",
    "SimulationError": "fe_frame.errors",
    "UnsupportedScenarioError": "fe_frame.errors",
    "Modal": "fe_frame.fem.damping",
    "Rayleigh": "fe_frame.fem.damping",
    "MemberForce": "fe_frame.fem.member_forces",
    "mesh_structure": "fe_frame.fem.mesh",
    "Modes": "fe_frame.fem.modal",
    "participation": "fe_frame.fem.modal",
    "solve_modes": "fe_frame.fem.modal",
    "StructureModel": "fe_frame.fem.model",
    "OutputPoint": "fe_frame.fem.points",
    "ReducedModel": "fe_frame.fem.reduced_model",
    "craig_bampton": "fe_frame.fem.reduced_model",
    "modal_reduction": "fe_frame.fem.reduced_model",
    "STRUCTURE_NAMES": ("fe_frame.fem.structure_library", "NAMES"),
    "crack_at_point": "fe_frame.fem.structure_library",
    "structure_by_name": "fe_frame.fem.structure_library",
    "lowpass": "fe_frame.post.filters",
    "cancellation_speeds": "fe_frame.post.passage_measures",
    "critical_speeds": "fe_frame.post.passage_measures",
    "dynamic_magnification_factor": "fe_frame.post.passage_measures",
    "free_vibration_spectrum": "fe_frame.post.passage_measures",
    "impact_factor": "fe_frame.post.passage_measures",
    "max_static_response": "fe_frame.post.passage_measures",
    "reduce_structure": "fe_frame.reduction.choose",
    "peak_errors": "fe_frame.reduction.error",
    "ModeSelection": "fe_frame.reduction.mode_selection",
    "select_reduced_model": ("fe_frame.reduction.mode_selection", "select"),
    "Reduction": "fe_frame.reduction_choice",
    "Result": "fe_frame.results",
    "RunMetadata": "fe_frame.run_metadata",
    "Scenario": "fe_frame.scenario",
    "run_reference": "fe_frame.solver.reference",
    "Cantilever": "fe_frame.structure.frames",
    "Crack": "fe_frame.structure.frames",
    "PlaneFrame": "fe_frame.structure.frames",
    "SimplySupportedBeam": "fe_frame.structure.frames",
    "Structure": "fe_frame.structure.frames",
    "Section": "fe_frame.structure.section",
    "Sinusoid": "fe_frame.track.irregularity",
    "PointsProfile": "fe_frame.track.points_profile",
    "DippedJoint": "fe_frame.track.profiles",
    "Ramp": "fe_frame.track.profiles",
    "Step": "fe_frame.track.profiles",
    "random_profile": "fe_frame.track.profiles",
    "spectrum_by_name": "fe_frame.track.spectra",
    "VEHICLE_NAMES": "fe_frame.vehicles.library",
    "train_by_names": "fe_frame.vehicles.library",
    "vehicle_by_name": "fe_frame.vehicles.library",
    "AxleBraking": "fe_frame.vehicles.longitudinal",
    "EN1991Longitudinal": "fe_frame.vehicles.longitudinal",
    "TrainDynamics": "fe_frame.vehicles.longitudinal",
    "TrainInertia": "fe_frame.vehicles.longitudinal",
    "BogieCoach": "fe_frame.vehicles.models",
    "MovingForce": "fe_frame.vehicles.models",
    "SprungMass": "fe_frame.vehicles.models",
    "TwoAxleCar": "fe_frame.vehicles.models",
    "ConstantAcceleration": "fe_frame.vehicles.motion",
    "ConstantSpeed": "fe_frame.vehicles.motion",
    "SpeedProfile": "fe_frame.vehicles.motion",
    "real_trains": "fe_frame.vehicles.real_trains",
    "Train": "fe_frame.vehicles.train",
    "load_train": "fe_frame.vehicles.train_file",
}

__all__ = ["__version__", *_EXPORTS]  # every name of the table, and the version


def __getattr__(name: str) -> Any:
    if name == "__version__":
        from fe_frame._version import package_version

        value: Any = package_version()  # the installed frame-vsi distribution's version, e.g. "0.1.0"
    elif name in _EXPORTS:
        where = _EXPORTS[name]
        module, attr = (where, name) if isinstance(where, str) else where
        value = getattr(import_module(module), attr)
    else:
        raise AttributeError(f"module 'fe_frame' has no attribute {name!r}")
    globals()[name] = value  # resolved once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
