"""The moving-load fast path as a back end: one `Result` per scenario, or a batch of them.

`run_moving_load` runs a scenario whose train is made of moving forces (no mass, no
spring: `is_moving_force_train`) on normal modes with the exact modal recursion
(`fe_frame.solver.moving_load`) and returns the `fe_frame.results.Result` of the reference
back end's conventions: t = 0 when the first axle is at ``scenario.entry``, samples
t_k = k·dt up to the run's end (`fe_frame.time_grid`), upward positive, histories at
the scenario's output points, each force's position and its constant contact force.

`moving_load_results` runs a batch of scenarios of one structure together (the sweep engine);
`fe_frame.solver.moving_load_peaks.sweep_peaks` gives the peaks of many trains at many speeds in
arrays, without building a `Result` per run (the EN 1991-2 check), at constant
speeds. A scenario whose speed changes runs here too: its loads are computed step by step from its
motion, so the recursion stays exact for a load linear over each step.

Modes: ``scenario.n_modes`` if set, else the scenario's ``[reduction]`` (normal modes only,
`fe_frame.reduction.choose.reduce_structure`), else the band and static residual of the automatic
rule (`fe_frame.reduction.mode_selection.select` without its error-driven growth, capped at what
dt resolves) — plus the static correction of the rest.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from fe_frame.backend import check_run_arguments, finish, refuse_window
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.results import Result
from fe_frame.run_metadata import ModeSelectionInfo, RunMetadata
from fe_frame.scenario import Scenario
from fe_frame.solver.moving_load import AxleSet, MovingLoadModel
from fe_frame.time_grid import sample_times, step_count
from fe_frame.vehicles.train import TRAIN_CACHE_SIZE, Train, TrainMatrices, static_axle_loads, train_matrices
from fe_frame.vehicles.wheel_kinematics import WheelKinematics

#: The name of this back end in metadata and on the command line.
BACKEND = "modal"


@dataclass(frozen=True)
class ModalExtras:
    """The modal fast path's own metadata (`fe_frame.run_metadata.RunMetadata.extras`).

    Attributes
    ----------
    route : str
        The method in words.
    n_modes : int
        Normal modes integrated.
    static_correction : bool
        Whether the truncated modes' static response was added.
    """

    route: str
    n_modes: int
    static_correction: bool

    def to_dict(self) -> dict[str, Any]:
        return {"route": self.route, "n_modes": self.n_modes, "static_correction": self.static_correction}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> ModalExtras:
        return cls(str(values["route"]), int(values["n_modes"]), bool(values["static_correction"]))


def is_moving_force_train(train: Train | TrainMatrices) -> bool:
    """True when no wheel of ``train`` has mass, spring or damper, no car has a body DOF and none is a plug-in's."""
    if isinstance(train, TrainMatrices):
        return _forces_only(train)
    try:  # asked several times per case by a sweep's checks, its back-end choice and its row
        return _is_moving_force_train(train)
    except TypeError:  # a vehicle with an unhashable field
        return _forces_only(train_matrices(train))


@lru_cache(maxsize=TRAIN_CACHE_SIZE)
def _is_moving_force_train(train: Train) -> bool:
    return _forces_only(train_matrices(train))


def _forces_only(tm: TrainMatrices) -> bool:
    return tm.n_z == 0 and not (np.any(tm.m_w) or np.any(tm.c_w) or np.any(tm.k_w) or tm.plugins)


def not_applicable_reason(scenario: Scenario, train: TrainMatrices | None = None) -> str | None:
    """Why the fast path cannot run ``scenario`` (None when it can); ``train``: its train's matrices, if at hand."""
    tm = train_matrices(scenario.train) if train is None else train
    if not is_moving_force_train(tm):
        kinds = sorted({type(v).__name__ for v in scenario.train.vehicles})
        others = "exudyn" if tm.plugins else "reference or exudyn"  # a plug-in's vehicle runs on Exudyn only
        return (f"scenario {scenario.name!r}: the modal fast path needs a train of moving forces only (no mass, "
                f"spring or damper), got vehicles {', '.join(kinds)}; use --backend {others}")
    if scenario.longitudinal is not None:
        # Its loads are the vertical axle forces on the deck's bending DOFs, and its static correction
        # is built on those DOFs alone: a horizontal force along the deck has no place in it.
        return (f"scenario {scenario.name!r}: longitudinal = {scenario.longitudinal!r} (braking or traction forces "
                "along the deck) cannot be represented on the modal fast path, which carries vertical axle forces "
                "only; use --backend reference or exudyn")
    if scenario.member_forces:
        return (f"scenario {scenario.name!r}: member_forces = {[f.name for f in scenario.member_forces]} (member end "
                "forces) are not computed by the modal fast path, which records output points only; use --backend "
                "reference or exudyn")
    return None


def axle_set(train: Train | TrainMatrices) -> AxleSet:
    """The axles (positions behind the front [m], downward loads [N]) of a moving-force train (`static_axle_loads`)."""
    return AxleSet(*static_axle_loads(train))


def modal_model(
    scenario: Scenario, model: StructureModel, reduced: ReducedModel | None = None, *, static_correction: bool = True,
    built: dict[tuple, MovingLoadModel] | None = None,
) -> tuple[MovingLoadModel, ModeSelectionInfo | None]:
    """The `MovingLoadModel` for ``scenario`` and how its modes were chosen (None: ``reduced`` given).

    ``built`` (a dict the caller keeps) holds the models made so far by their modes and outputs:
    scenarios that keep the same modes get the same model (`moving_load_results` batches them).
    """
    info = None
    if reduced is None:
        if scenario.n_modes is not None:
            reduced = model.reduced(scenario.n_modes)
            info = ModeSelectionInfo(f"scenario.n_modes = {scenario.n_modes}")
        elif scenario.reduction is not None:
            from fe_frame.reduction.choose import reduce_structure

            if scenario.reduction.method != "modes":
                raise UnsupportedScenarioError(
                    f"scenario {scenario.name!r}: the modal fast path integrates normal modes; [reduction] method = "
                    f"{scenario.reduction.method!r} runs on the reference or exudyn back end")
            sel = reduce_structure(model, scenario)
            reduced, info = sel.reduced_model, sel.info()
        else:
            from fe_frame.reduction.mode_selection import select

            # Steps 1-2 of the rule (band and static residual), not its error-driven growth: every truncated
            # mode's static response is added to the displacements here, and the EN check and the sweeps of
            # moving forces keep the numbers and the speed of this choice.
            sel = select(model, scenario, method="modal", on_time_step_limit="cap", estimate=False)
            reduced = sel.reduced_model
            info = sel.info()
    if built is None:
        return MovingLoadModel(model, reduced, scenario.outputs, static_correction=static_correction), info
    key = (reduced.kind, tuple(np.asarray(reduced.mode_numbers).tolist()), scenario.outputs, bool(static_correction))
    if key not in built:
        built[key] = MovingLoadModel(model, reduced, scenario.outputs, static_correction=static_correction)
    return built[key], info


def run_moving_load(
    scenario: Scenario,
    *,
    model: StructureModel | None = None,
    reduced: ReducedModel | None = None,
    static_correction: bool = True,
    modal: MovingLoadModel | None = None,
) -> Result:
    """Run the moving-force ``scenario`` on the modal fast path.

    Parameters
    ----------
    scenario : Scenario
        Its train must be made of moving forces; its damping must be diagonal on the modes.
    model : StructureModel, optional
        Pre-built structure; built from the scenario if None.
    reduced : ReducedModel, optional
        The normal modes to use; default: module notes.
    static_correction : bool
        Add the truncated modes' static response to the displacements.
    modal : MovingLoadModel, optional
        A model already built for these outputs (a sweep's cache); overrides ``reduced`` and
        ``static_correction``, and its structure stands for ``model`` when that is None.

    What does not depend on the speed is built once per process and reused by the next call
    (`moving_load_results`): the output operators with the factorised stiffness and the modal
    recursion's coefficients.

    Returns
    -------
    Result
        Its metadata's ``extras`` a `ModalExtras`, its plausibility checked (`fe_frame.backend.finish`).

    Raises
    ------
    UnsupportedScenarioError
        If the train has mass or springs (`not_applicable_reason`).
    ValueError
        If the damping couples modes.
    SimulationError
        If the result is implausible beyond any linear model.
    """
    check_run_arguments(scenario, model)
    refuse_window(scenario, "modal")
    for _, result in moving_load_results((scenario,), model=model, reduced=reduced,
                                         static_correction=static_correction, modal=modal):
        if isinstance(result, Exception):
            raise result
        return result
    raise AssertionError("moving_load_results yields one result per scenario")  # pragma: no cover


def moving_load_results(
    scenarios: Sequence[Scenario],
    *,
    model: StructureModel | None = None,
    reduced: ReducedModel | None = None,
    static_correction: bool = True,
    modal: MovingLoadModel | None = None,
) -> Iterator[tuple[int, Result | Exception]]:
    """`run_moving_load` of every scenario of ``scenarios`` on one structure, the passages batched.

    The scenarios share ``model`` (their structure and damping; built from the first if None) and
    may differ in speed, train, time step, run length and outputs. Those with the same modes,
    outputs and step are integrated together (`MovingLoadModel.histories`: one recursion call per
    mode for the whole batch), so that a speed sweep costs what `sweep_peaks` costs per passage
    plus its `Result`s. Results come one at a time, as their batch finishes, never all held.

    Yields
    ------
    (i, result) : int, Result or Exception
        Index into ``scenarios`` and its `Result`, or the exception that scenario raised
        (`run_moving_load` lists them): one failing scenario does not stop the others.
    """
    scenarios = tuple(scenarios)
    if model is None and scenarios:
        model = modal.model if modal is not None else StructureModel.build(scenarios[0].structure,
                                                                           scenarios[0].damping)
    groups: dict[tuple[int, float], list[tuple[int, MovingLoadModel, ModeSelectionInfo | None, TrainMatrices]]] = {}
    models: dict[tuple, MovingLoadModel] = {}
    for i, sc in enumerate(scenarios):
        try:
            tm = train_matrices(sc.train)
            reason = not_applicable_reason(sc, tm)
            if reason is not None:
                raise UnsupportedScenarioError(reason)
            m, info = (modal, None) if modal is not None else modal_model(sc, model, reduced,
                                                                           static_correction=static_correction,
                                                                           built=models)
        except Exception as exc:  # noqa: BLE001 - handed to the caller with its scenario
            yield i, exc
            continue
        groups.setdefault((id(m), float(sc.dt)), []).append((i, m, info, tm))
    for (_, dt), members in groups.items():
        m = members[0][1]
        runs = []
        for i, _, _, tm in members:
            sc = scenarios[i]
            runs.append((axle_set(tm), sc.motion, step_count(sc.duration(m.deck.length), dt) + 1))
        t_wall = time.perf_counter()
        steps = max(sum(r[2] for r in runs), 1)
        for k, u, v, a, _ in m.histories(runs, dt):
            i, _, info, tm = members[k]
            # The batch's time is shared out by steps: what the passage's own recursion costs.
            wall = (time.perf_counter() - t_wall) * runs[k][2] / steps
            try:
                yield i, _result(scenarios[i], model, m, info, tm, u, v, a, wall)
            except Exception as exc:  # noqa: BLE001 - an implausible result fails its scenario only
                yield i, exc


def _result(scenario: Scenario, model: StructureModel, modal: MovingLoadModel, info: ModeSelectionInfo | None,
            tm: TrainMatrices, u: np.ndarray, v: np.ndarray, a: np.ndarray, wall: float) -> Result:
    """The `Result` of one passage from its output histories (`moving_load_results`)."""
    t_wall = time.perf_counter()
    L = modal.deck.length
    t = sample_times(scenario.duration(L), scenario.dt)
    n_t = t.size
    wheel_x = WheelKinematics(modal.deck, scenario.motion, tm.wheel_s).positions(t).T
    empty = np.zeros((0, n_t))
    result = Result(
        t=t, point_names=tuple(p.name for p in scenario.outputs), displacement=u, velocity=v, acceleration=a,
        vehicle_dof_names=(), vehicle_displacement=empty, vehicle_velocity=empty, vehicle_acceleration=empty,
        # A moving force's contact force is its load at every step: one row per force, broadcast (read-only).
        wheel_names=tm.wheel_names, wheel_x=wheel_x, contact_force=np.broadcast_to(tm.static_loads[:, None],
                                                                                   (tm.n_w, n_t)),
        t_leave=scenario.leave_time(L),
        metadata=RunMetadata(
            backend=f"{BACKEND}-{modal.n_modes}", scenario=scenario.name, integrator="modal-recursion",
            dt_s=scenario.dt, speed_m_s=scenario.speed, n_structure_dofs=modal.n_modes, n_vehicle_dofs=0,
            n_wheels=tm.n_w, n_steps=n_t - 1, wall_time_s=wall + time.perf_counter() - t_wall,
            contact_model=scenario.contact.model, mode_selection=info,
            extras=ModalExtras("moving-load fast path: exact modal recursion (load linear over each step)"
                               + (", static correction of the truncated modes" if modal.static_correction else ""),
                               modal.n_modes, modal.static_correction),
        ),
    )
    # With the static correction the truncated modes' quasi-static deck response is kept: the kept modes'
    # shares do not matter then.
    return finish(result, scenario, model, None if modal.static_correction else modal.reduced)


class ModalBackend:
    """The modal fast path in the back-end registry (`scenarios.backends`): `run_moving_load`, and
    `moving_load_results` for a batch."""

    name = BACKEND
    run = staticmethod(run_moving_load)
    run_many = staticmethod(moving_load_results)
