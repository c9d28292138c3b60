"""The moving-load fast path as a back end: one `Result` per scenario, or peaks of a whole sweep.

`run_moving_load` runs a scenario whose train is made of moving forces (no mass, no
spring: `is_moving_force_train`) on normal modes with the exact modal recursion
(`fe_frame.solver.moving_load`) and returns the `fe_frame.results.Result` of the reference
back end's conventions: t = 0 when the first axle is at ``scenario.entry``, samples
t_k = k·dt up to the run's end (`fe_frame.solver.time_grid`), upward positive, histories at
the scenario's output points, each force's position and its constant contact force.

`sweep_peaks` gives the peaks of many trains at many speeds in arrays, without building a
`Result` per run (the EN 1991-2 check, sweeps of force series).

Modes: ``scenario.n_modes`` if set, else the automatic rule of
`fe_frame.reduction.mode_selection.select` (normal modes, capped at what dt resolves) — the
rule the Exudyn back end uses — plus the static correction of the rest.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fe_frame.backend import check_run_arguments, finish
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.parallel import process_pool
from fe_frame.results import Result
from fe_frame.run_metadata import ModeSelectionInfo, RunMetadata
from fe_frame.scenario import Scenario
from fe_frame.solver.moving_load import AxleSet, MovingLoadModel
from fe_frame.solver.time_grid import sample_times, step_count
from fe_frame.vehicles.motion import ConstantSpeed, run_duration
from fe_frame.vehicles.train import Train, TrainMatrices, static_axle_loads, train_matrices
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
    """True when no wheel of ``train`` has mass, spring or damper and no car has a body DOF."""
    tm = train if isinstance(train, TrainMatrices) else train_matrices(train)
    return tm.n_z == 0 and not (np.any(tm.m_w) or np.any(tm.c_w) or np.any(tm.k_w))


def not_applicable_reason(scenario: Scenario, train: TrainMatrices | None = None) -> str | None:
    """Why the fast path cannot run ``scenario`` (None when it can); ``train``: its train's matrices, if at hand."""
    tm = train_matrices(scenario.train) if train is None else train
    if not is_moving_force_train(tm):
        kinds = sorted({type(v).__name__ for v in scenario.train.vehicles})
        return (f"scenario {scenario.name!r}: the modal fast path needs a train of moving forces only (no mass, "
                f"spring or damper), got vehicles {', '.join(kinds)}; use --backend reference or exudyn")
    return None


def axle_set(train: Train | TrainMatrices) -> AxleSet:
    """The axles (positions behind the front [m], downward loads [N]) of a moving-force train (`static_axle_loads`)."""
    return AxleSet(*static_axle_loads(train))


def modal_model(
    scenario: Scenario, model: StructureModel, reduced: ReducedModel | None = None, *, static_correction: bool = True
) -> tuple[MovingLoadModel, ModeSelectionInfo | None]:
    """The `MovingLoadModel` for ``scenario`` and how its modes were chosen (None: ``reduced`` given)."""
    info = None
    if reduced is None:
        if scenario.n_modes is not None:
            reduced = model.reduced(scenario.n_modes)
            info = ModeSelectionInfo(f"scenario.n_modes = {scenario.n_modes}")
        else:
            from fe_frame.reduction.mode_selection import select

            sel = select(model, scenario, method="modal", on_time_step_limit="cap")
            reduced = sel.reduced_model
            info = sel.info()
    return MovingLoadModel(model, reduced, scenario.outputs, static_correction=static_correction), info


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
    t_wall = time.perf_counter()
    tm = train_matrices(scenario.train)
    reason = not_applicable_reason(scenario, tm)
    if reason is not None:
        raise UnsupportedScenarioError(reason)
    info = None
    if model is None:
        model = modal.model if modal is not None else StructureModel.build(scenario.structure, scenario.damping)
    if modal is None:
        modal, info = modal_model(scenario, model, reduced, static_correction=static_correction)
    L = modal.deck.length
    t = sample_times(scenario.duration(L), scenario.dt)
    n_t = t.size
    _, u, v, a, _ = next(modal.histories([(axle_set(tm), scenario.motion, n_t)], scenario.dt))
    wheel_x = WheelKinematics(modal.deck, scenario.motion, tm.wheel_s).positions(t).T
    empty = np.zeros((0, n_t))
    result = Result(
        t=t, point_names=tuple(p.name for p in scenario.outputs), displacement=u, velocity=v, acceleration=a,
        vehicle_dof_names=(), vehicle_displacement=empty, vehicle_velocity=empty, vehicle_acceleration=empty,
        wheel_names=tm.wheel_names, wheel_x=wheel_x, contact_force=np.repeat(tm.static_loads[:, None], n_t, axis=1),
        t_leave=scenario.leave_time(L),
        metadata=RunMetadata(
            backend=f"{BACKEND}-{modal.n_modes}", scenario=scenario.name, integrator="modal-recursion",
            dt_s=scenario.dt, speed_m_s=scenario.speed, n_structure_dofs=modal.n_modes, n_vehicle_dofs=0,
            n_wheels=tm.n_w, n_steps=n_t - 1, wall_time_s=time.perf_counter() - t_wall,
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
    """The modal fast path in the back-end registry (`scenarios.backends`): `run_moving_load`."""

    name = BACKEND
    run = staticmethod(run_moving_load)


@dataclass(frozen=True)
class SweepPeaks:
    """Peaks of moving-force runs over trains × speeds (`sweep_peaks`).

    Attributes
    ----------
    displacement, velocity, acceleration : ndarray, shape (n_tr, n_v, n_p)
        max |·| over each run at each output point [m, m/s, m/s²].
    acceleration_filtered : ndarray, shape (n_tr, n_v, n_p)
        max |lowpass(a)| (`fe_frame.post.filters.lowpass` at ``f_cut``; = acceleration when None).
    n_steps : ndarray of int, shape (n_tr, n_v)
        Steps of each run.
    """

    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    acceleration_filtered: np.ndarray
    n_steps: np.ndarray


def sweep_peaks(
    modal: MovingLoadModel,
    trains: Sequence[AxleSet],
    speeds: np.ndarray,
    dt: float,
    *,
    free_vibration: float = 0.0,
    entry: float = 0.0,
    f_cut: float | None = None,
    filtered_points: np.ndarray | None = None,
    displacement_points: np.ndarray | None = None,
    velocity_points: np.ndarray | None = None,
    acceleration_points: np.ndarray | None = None,
    workers: int = 1,
) -> SweepPeaks:
    """Peaks at ``modal``'s output points of every train of ``trains`` at every speed of ``speeds`` [m/s].

    Each run is a `Scenario` with this train, speed, ``dt``, ``entry`` and ``free_vibration``
    (t = 0 with the first axle at ``entry``; the run ends ``free_vibration`` s after the
    last axle has left the deck). ``filtered_points`` (indices of output points, default
    all) are the points whose accelerations are low-pass filtered (elsewhere NaN);
    ``displacement_points``, ``velocity_points`` and ``acceleration_points`` (default all)
    those whose peaks of that quantity are computed (elsewhere NaN): only what a caller reads
    is computed. ``workers`` > 1 shares the runs among that many processes (each run's
    peaks are the same whichever process computes them).
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if np.any(speeds <= 0) or not np.all(np.isfinite(speeds)):
        raise ValueError(f"speeds must be finite and > 0 m/s, got {speeds[~(speeds > 0)][:3]}")
    if entry > 0:
        raise ValueError(f"entry must be <= 0 m, got {entry!r}")
    if int(workers) != workers or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    L = modal.deck.length
    n_p = len(modal.outputs)
    pts = tuple(np.arange(n_p) if k is None else np.asarray(k, dtype=int).ravel()
                for k in (filtered_points, displacement_points, velocity_points, acceleration_points))
    runs, where = [], []
    for i, ax in enumerate(trains):
        for j, V in enumerate(speeds):
            motion = ConstantSpeed(entry + float(ax.s.min()), float(V))  # the first axle at ``entry`` at t = 0
            t_end = run_duration(motion, L, entry, ax.length, free_vibration=free_vibration)
            runs.append((ax, motion, step_count(t_end, dt) + 1))
            where.append((i, j))
    n_w = min(int(workers), os.cpu_count() or 1, len(runs))
    if n_w <= 1:
        peaks = _run_peaks(modal, runs, dt, f_cut, pts)
    else:
        # Interleaved by length, so every process gets as many long runs as short ones.
        order = np.argsort([run[2] for run in runs], kind="stable")
        shares = [order[w::n_w] for w in range(n_w)]
        peaks = np.full((4, len(runs), n_p), np.nan)
        with process_pool(n_w, initializer=_init_worker, initargs=(modal,)) as pool:
            futures = [pool.submit(_worker_peaks, [runs[k] for k in share], dt, f_cut, pts) for share in shares]
            for share, fut in zip(shares, futures):
                peaks[:, share] = fut.result()
    shape = (len(trains), speeds.size, n_p)
    ij = tuple(np.array(where, dtype=int).reshape(-1, 2).T)
    u, v, a, a_f = (np.full(shape, np.nan) for _ in range(4))
    for arr, pk in zip((u, v, a, a_f), peaks):
        arr[ij] = pk
    steps = np.zeros(shape[:2], dtype=int)
    steps[ij] = [run[2] - 1 for run in runs]
    return SweepPeaks(u, v, a, a_f, steps)


# One model per worker process of `sweep_peaks`, sent once by the pool initializer.
_WORKER: dict = {}


def _init_worker(modal: MovingLoadModel) -> None:
    _WORKER["modal"] = modal


def _worker_peaks(runs: list, dt: float, f_cut: float | None, pts: tuple[np.ndarray, ...]) -> np.ndarray:
    return _run_peaks(_WORKER["modal"], runs, dt, f_cut, pts)


def _run_peaks(modal: MovingLoadModel, runs: list, dt: float, f_cut: float | None,
               pts: tuple[np.ndarray, ...]) -> np.ndarray:
    """Peaks (u, v, a, filtered a) of ``runs``, shape (4, n_runs, n_p), NaN where not asked (`sweep_peaks`)."""
    filt, iu, iv, ia = pts
    out = np.full((4, len(runs), len(modal.outputs)), np.nan)
    # Without a filter the "filtered" accelerations are the raw ones, at the filtered points too.
    ia_all = ia if f_cut is not None else np.union1d(ia, filt)
    at_filt = np.searchsorted(ia_all, filt)
    for k, u, v, a, af in modal.histories(runs, dt, f_cut=f_cut, filtered=filt, displacement=iu, velocity=iv,
                                          acceleration=ia_all):
        for m, idx, h in ((0, iu, u), (1, iv, v), (2, ia_all, a)):
            if idx.size:
                out[m, k, idx] = np.max(np.abs(h), axis=1)
        out[3, k, filt] = np.max(np.abs(a[at_filt] if af is None else af), axis=1)
    if f_cut is None:
        out[2][:, np.setdiff1d(ia_all, ia)] = np.nan
    return out
