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
"""

from fe_frame._version import package_version
from fe_frame.codes.en1990 import acceleration_cutoff_hz, comfort_level
from fe_frame.codes.en1991_settings import CheckResult, CheckSettings
from fe_frame.codes.hslm import HSLM_A, hslm_trains
from fe_frame.dynamic_check.en1991_sweep import run_check
from fe_frame.errors import SimulationError, UnsupportedScenarioError
from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.member_forces import MemberForce
from fe_frame.fem.mesh import mesh_structure
from fe_frame.fem.modal import Modes, participation, solve_modes
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.reduced_model import ReducedModel, craig_bampton, modal_reduction
from fe_frame.fem.structure_library import NAMES as STRUCTURE_NAMES
from fe_frame.fem.structure_library import crack_at_point, structure_by_name
from fe_frame.post.filters import lowpass
from fe_frame.post.passage_measures import (
    cancellation_speeds,
    critical_speeds,
    dynamic_magnification_factor,
    free_vibration_spectrum,
    impact_factor,
    max_static_response,
)
from fe_frame.reduction.choose import reduce_structure
from fe_frame.reduction.error import peak_errors
from fe_frame.reduction.mode_selection import ModeSelection
from fe_frame.reduction.mode_selection import select as select_reduced_model
from fe_frame.reduction_choice import Reduction
from fe_frame.results import Result
from fe_frame.run_metadata import RunMetadata
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.structure.frames import Cantilever, Crack, PlaneFrame, SimplySupportedBeam, Structure
from fe_frame.structure.section import Section
from fe_frame.track.irregularity import Sinusoid
from fe_frame.track.points_profile import PointsProfile
from fe_frame.track.profiles import DippedJoint, Ramp, Step, random_profile
from fe_frame.track.spectra import spectrum_by_name
from fe_frame.vehicles.library import VEHICLE_NAMES, train_by_names, vehicle_by_name
from fe_frame.vehicles.longitudinal import AxleBraking, EN1991Longitudinal, TrainDynamics, TrainInertia
from fe_frame.vehicles.models import BogieCoach, MovingForce, SprungMass, TwoAxleCar
from fe_frame.vehicles.motion import ConstantAcceleration, ConstantSpeed, SpeedProfile
from fe_frame.vehicles.real_trains import real_trains
from fe_frame.vehicles.train import Train
from fe_frame.vehicles.train_file import load_train

#: Version of the installed frame-vsi distribution (pyproject.toml), e.g. "0.1.0".
__version__ = package_version()

__all__ = [
    "__version__",
    "HSLM_A", "STRUCTURE_NAMES", "VEHICLE_NAMES",
    "AxleBraking", "BogieCoach", "Cantilever", "CheckResult", "CheckSettings", "ConstantAcceleration",
    "ConstantSpeed", "Crack", "DippedJoint", "EN1991Longitudinal", "MemberForce", "Modal", "ModeSelection", "Modes",
    "MovingForce", "OutputPoint", "PlaneFrame", "PointsProfile", "Ramp", "Rayleigh", "ReducedModel", "Reduction",
    "Result", "RunMetadata", "Scenario", "Section", "SimplySupportedBeam", "SimulationError", "Sinusoid",
    "SpeedProfile", "SprungMass", "Step", "Structure", "StructureModel", "Train", "TrainDynamics", "TrainInertia",
    "TwoAxleCar", "UnsupportedScenarioError",
    "acceleration_cutoff_hz", "cancellation_speeds", "comfort_level", "crack_at_point", "craig_bampton",
    "critical_speeds", "dynamic_magnification_factor", "free_vibration_spectrum", "hslm_trains", "impact_factor",
    "load_train", "lowpass", "max_static_response", "mesh_structure", "modal_reduction", "participation",
    "peak_errors", "random_profile", "real_trains", "reduce_structure", "run_check", "run_reference",
    "select_reduced_model", "solve_modes",
    "spectrum_by_name", "structure_by_name", "train_by_names", "vehicle_by_name",
]
