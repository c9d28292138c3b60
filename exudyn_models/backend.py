"""The Exudyn back end: a scenario as one Exudyn system (modal body + train + contact), run.

`run_exudyn` builds a fresh system per call; `ExudynSweep` builds it once for a
scenario template and re-runs it at other speeds (only the kinematics x_i(t) and the
wheels' initial velocities depend on V). Both return `fe_frame.results.Result` with the
reference back end's channels and conventions (fe_frame.solver.coupled): vehicle DOFs from
static equilibrium on a level track, the structure undeformed at rest at t = 0 and
loaded by the static wheel loads plus the dynamic part, contact force = upward rail force
on the wheel including the static load.

Time integration is Exudyn's generalised-α with ρ∞ = 0.9 (DESIGN: 1.0 and plain Newmark
diverged once an axle left the deck), fixed step ``scenario.dt`` (no adaptive step: a
failed Newton step must fail, not shrink the step off the time grid), ``endTime = n·dt``
exactly, Newton tolerances at Exudyn's defaults (DESIGN: loosened ones gave 250 % errors)
and the Jacobian renewed every step: the constraint rows change every step, and with the
Jacobian kept Exudyn's modified Newton needs ≈5 iterations per step and leaves 0.3 % of
the peak in deck-acceleration histories, against 1 iteration and 0.006 %. A failed solve
raises `fe_frame.solver.reference.SimulationError` naming the scenario.
"""

from __future__ import annotations

import dataclasses
import time

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.contact import ConstraintMode, WheelRailContact
from exudyn_models.modal_body import add_modal_body
from exudyn_models.penalty_contact import PenaltyContact
from exudyn_models.vehicles import add_train
from fe_frame.fem.model import StructureModel
from fe_frame.reduction.reduced_model import ReducedModel
from fe_frame.results import Result
from fe_frame.scenario import Scenario, check_time_step
from fe_frame.solver.reference import SimulationError

#: Normal modes kept when neither the scenario nor the caller says how many.
DEFAULT_N_MODES = 20

#: Generalised-α spectral radius at infinite frequency (DESIGN: 1.0 diverged).
SPECTRAL_RADIUS = 0.9

#: Exudyn's sparse LU: the Newton matrix is a diagonal modal block bordered by the n_c
#: constraint rows, which a sparse factorisation handles in O(r·n_c²) instead of the dense
#: O((r + n_c + n_z)³); measured 5–10 % faster than EXUdense at r = 10, 1.3× at r = 100.
LINEAR_SOLVER = exu.LinearSolverType.EigenSparse


def n_steps(t_end: float, dt: float) -> int:
    """Number of steps of a run to ``t_end`` [s] with step ``dt`` [s], as the reference integrators count."""
    n = int(round(t_end / dt))
    if abs(n * dt - t_end) > 1e-9 * max(1.0, t_end):
        n = int(np.ceil(t_end / dt - 1e-9))
    return n


def check_reduced(reduced: ReducedModel, name: str) -> None:
    """Refuse a reduced model Exudyn would integrate into nonsense without failing.

    A mass matrix that is not symmetric positive definite (e.g. a negative entry) lets the
    solve run to the end with displacements of 1e12 m; non-finite entries fail inside Exudyn
    with a less helpful message.

    Raises
    ------
    ValueError
        Naming the scenario and the offending matrix.
    """
    for label in ("M", "K", "D"):
        A = getattr(reduced, label)
        if A.shape != (reduced.n, reduced.n) or not np.all(np.isfinite(A)):
            raise ValueError(f"Scenario {name!r}: ReducedModel.{label} must be a finite {reduced.n}×{reduced.n} matrix")
        if not np.allclose(A, A.T, rtol=1e-10, atol=1e-12 * max(float(np.max(np.abs(A))), 1e-300)):
            raise ValueError(f"Scenario {name!r}: ReducedModel.{label} is not symmetric")
    try:
        np.linalg.cholesky(reduced.M)
    except np.linalg.LinAlgError:
        raise ValueError(f"Scenario {name!r}: ReducedModel.M is not positive definite") from None


def _sensor(mbs: exu.MainSystem, item: eii.SensorNode | eii.SensorObject) -> int:
    item.storeInternal = True
    item.writeToFile = False
    return mbs.AddSensor(item)


class ExudynSweep:
    """One assembled Exudyn system for a scenario, re-run at any speed.

    Parameters
    ----------
    scenario : Scenario
        Template: structure, train, damping, irregularity, entry, dt, outputs, name. Its
        speed is only the default of `run`.
    model : StructureModel, optional
        Pre-built structure; built from the scenario if None.
    reduced : ReducedModel, optional
        The reduced structure to use; if None, ``model.reduced(n)`` with n from
        ``n_modes``, else ``scenario.n_modes``, else the automatic rule
        `fe_frame.reduction.mode_selection.select` (normal modes, capped at what dt resolves).
    n_modes : int, optional
        Normal modes to keep when ``reduced`` is None.
    jacobian_per_step : bool
        Recompute the Newton Jacobian every step (Exudyn's ``modifiedNewtonJacUpdatePerStep``);
        the constraint rows change every step, so a reused Jacobian costs extra iterations.
    spectral_radius : float
        Generalised-α ρ∞ in [0, 1].
    constraint : {"user-function", "scaling"}
        How the wheel–rail constraint rows reach Exudyn (`exudyn_models.contact.ConstraintMode`);
        both solve the same equations, the user function is faster for every r measured.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        model: StructureModel | None = None,
        reduced: ReducedModel | None = None,
        n_modes: int | None = None,
        jacobian_per_step: bool = True,
        spectral_radius: float = SPECTRAL_RADIUS,
        constraint: ConstraintMode = "user-function",
    ) -> None:
        if not 0.0 <= spectral_radius <= 1.0:
            raise ValueError(f"spectral_radius must lie in [0, 1], got {spectral_radius!r}")
        if model is None:
            model = StructureModel.build(scenario.structure, scenario.damping)
        self.selection = None
        if reduced is None:
            n = n_modes if n_modes is not None else scenario.n_modes
            if n is None:
                # No mode count given: the automatic rule of fe_frame.reduction.mode_selection picks the
                # modes (normal modes, capped at what dt resolves; its rule and error estimate
                # go into the result's metadata).
                from fe_frame.reduction.mode_selection import select

                self.selection = select(model, scenario, method="modal", on_time_step_limit="cap")
                reduced = self.selection.reduced_model
            else:
                reduced = model.reduced(int(n))
        check_reduced(reduced, scenario.name)
        if reduced.basis.shape[0] != model.system.dofs.n_free:
            raise ValueError(
                f"Scenario {scenario.name!r}: reduced model has {reduced.basis.shape[0]} free DOFs, "
                f"the structure {model.system.dofs.n_free}"
            )
        self.template = scenario
        self.model = model
        self.reduced = reduced
        self.jacobian_per_step = bool(jacobian_per_step)
        self.spectral_radius = float(spectral_radius)
        self.output_rows = np.asarray(model.output_matrix(scenario.outputs) @ reduced.basis)  # (p, r)

        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        self.modal = add_modal_body(mbs, reduced)
        self.bodies = add_train(mbs, scenario.train)
        if scenario.contact.model == "constraint":
            self.contact = WheelRailContact(mbs, self.modal, reduced, self.bodies, scenario.irregularity,
                                            constraint=constraint)
        else:  # free wheels on contact springs (issue 16)
            self.contact = PenaltyContact(mbs, self.modal, reduced, self.bodies, scenario.irregularity,
                                          scenario.contact)
        ovt = exu.OutputVariableType
        quantities = (ovt.Coordinates, ovt.Coordinates_t, ovt.Coordinates_tt)
        self._q_sensors = [_sensor(mbs, eii.SensorNode(nodeNumber=self.modal.node, outputVariableType=v))
                           for v in quantities]
        self._body_sensors = {node: [_sensor(mbs, eii.SensorNode(nodeNumber=node, outputVariableType=v))
                                     for v in quantities] for node in self.bodies.body_nodes}
        self._force_sensor = (_sensor(mbs, eii.SensorObject(objectNumber=self.contact.connector,
                                                            outputVariableType=ovt.Force))
                              if self.contact.n_c else -1)
        self._wheel_sensors = ([[_sensor(mbs, eii.SensorNode(nodeNumber=int(n), outputVariableType=v))
                                 for v in quantities[:2]] for n in self.bodies.wheel_node[self.contact.wheels]]
                               if isinstance(self.contact, PenaltyContact) else [])
        mbs.SetPreStepUserFunction(self.contact.pre_step)
        self._assembled = False

    def scenario(self, speed: float, dt: float | None = None) -> Scenario:
        """The template at ``speed`` [m/s] (and step ``dt`` [s] if given)."""
        return dataclasses.replace(self.template, speed=float(speed), dt=self.template.dt if dt is None else float(dt))

    def settings(self, n: int, dt: float, record_every: int, timers: bool = False) -> exu.SimulationSettings:
        """Exudyn settings of a run of ``n`` steps of ``dt`` [s] (``timers``: Exudyn's CPU timers on)."""
        s = exu.SimulationSettings()
        ti = s.timeIntegration
        ti.startTime = 0.0
        ti.endTime = n * dt
        ti.numberOfSteps = n
        ti.adaptiveStep = False  # a failed Newton step must fail, not shrink the step off the time grid
        ti.automaticStepSize = False
        ti.verboseMode = 0
        ti.generalizedAlpha.spectralRadius = self.spectral_radius
        ti.generalizedAlpha.computeInitialAccelerations = True
        ti.newton.modifiedNewtonJacUpdatePerStep = self.jacobian_per_step
        s.linearSolver.solverType = LINEAR_SOLVER
        s.solution.file.write = False
        s.solution.file.writeInitialValues = True  # also gates the t = 0 sensor sample
        # Exudyn stores a sample when t ≥ t_last − 1e-10 and then advances t_last to
        # max(t_last + period, t). Half a step makes every step a sample whatever the round-off
        # in t; for every k-th step the period must be k·dt exactly (t_last accumulates it, and
        # k·dt − dt/2 would drift by half a step per sample); `_result` checks the times.
        s.solution.sensors.writePeriod = 0.5 * dt if record_every == 1 else record_every * dt
        s.show.statistics = False
        s.show.computationTime = bool(timers)  # with verboseMode 0 this fills solver.timer silently
        return s

    def run(self, speed: float | None = None, *, dt: float | None = None, record_every: int = 1,
            timers: bool = False) -> Result:
        """Run the template at ``speed`` [m/s] (default: the template's) and return its `Result`.

        ``timers`` switches Exudyn's CPU timers on; their shares [s] go to
        ``metadata["exudyn_timers_s"]`` (where the time goes, for the benchmarks).

        Raises
        ------
        SimulationError
            If Exudyn's solver fails (Newton divergence, singular Jacobian, user-function error)
            or returns non-finite values; the message names the scenario.
        ValueError
            If dt is too coarse for the highest mode kept or lets an axle skip a deck element.
        """
        t_wall = time.perf_counter()
        sc = self.scenario(self.template.speed if speed is None else speed, dt)
        if record_every < 1 or int(record_every) != record_every:
            raise ValueError(f"record_every must be an integer >= 1, got {record_every!r}")
        check_time_step(sc.dt, float(self.reduced.omega.max()) / (2 * np.pi), "the highest mode kept")
        h_min = self.model.min_deck_element()
        if sc.speed * sc.dt > h_min * (1 + 1e-9):
            raise ValueError(
                f"Scenario {sc.name!r}: dt = {sc.dt} s lets an axle at V = {sc.speed} m/s cross more than one "
                f"deck element ({h_min:.4g} m) per step; use dt <= {h_min / sc.speed:.3g} s"
            )
        t_end = sc.duration(self.model.deck.length)
        n = n_steps(t_end, sc.dt)
        mbs = self.mbs
        self.contact.configure(sc.speed, sc.x_lead0, sc.dt, n)
        if not self._assembled:
            mbs.Assemble()
            self.contact.after_assemble()
            self._assembled = True
        else:
            mbs.AssembleInitializeSystemCoordinates()
        settings = self.settings(n, sc.dt, record_every, timers)
        try:
            ok = mbs.SolveDynamic(settings)
        except (exu.ExudynError, RuntimeError, ValueError) as exc:
            raise SimulationError(self._failure(sc, exc)) from exc
        if self.contact.error is not None:
            raise SimulationError(self._failure(sc, self.contact.error)) from self.contact.error
        if not ok:
            raise SimulationError(self._failure(sc, "SolveDynamic returned False"))
        solver = mbs.sys["dynamicSolver"]
        return self._result(sc, n, record_every, solver, time.perf_counter() - t_wall)

    def _wheel_states(self, keep: slice) -> tuple[np.ndarray, np.ndarray]:
        """Recorded (y, ẏ) of the free contact wheels, each (n, n_t) [m, m/s]."""
        data = [[np.asarray(self.mbs.GetSensorStoredData(s))[keep, 1] for s in pair] for pair in self._wheel_sensors]
        return np.array([d[0] for d in data]), np.array([d[1] for d in data])

    def _failure(self, sc: Scenario, cause: object) -> str:
        solver = self.mbs.sys.get("dynamicSolver")
        t = f" at t = {solver.it.currentTime:.6g} s (step {solver.it.currentStepIndex})" if solver is not None else ""
        return f"scenario {sc.name!r}: Exudyn solve failed{t}: {cause}"

    def _result(self, sc: Scenario, n: int, record_every: int, solver, wall: float) -> Result:  # noqa: ANN001
        mbs = self.mbs
        q = [np.asarray(mbs.GetSensorStoredData(s)) for s in self._q_sensors]
        t = q[0][:, 0]
        expected = n // record_every + 1
        # Exudyn also stores the last step; the reference keeps only multiples of record_every.
        keep = slice(0, expected)
        if t.size == expected + 1 and n % record_every:
            t = t[keep]
        if t.size != expected or not np.allclose(t, np.arange(expected) * record_every * sc.dt, rtol=0, atol=1e-9):
            raise SimulationError(f"scenario {sc.name!r}: Exudyn stored {t.size} samples, expected {expected} "
                                  f"at k·{record_every}·{sc.dt} s")
        t = np.arange(expected) * record_every * sc.dt  # exact grid, as the reference
        qd, qv, qa = (h[keep, 1:].T for h in q)  # (r, n_t)
        R = self.output_rows
        b = self.bodies
        z = np.zeros((3, b.n_z, t.size))
        for node, sensors in self._body_sensors.items():
            data = [np.asarray(mbs.GetSensorStoredData(s))[keep, 1:].T for s in sensors]
            for i in np.flatnonzero(b.z_node == node):
                for j in range(3):
                    z[j, i] = data[j][b.z_coordinate[i]]
        cf = np.tile(b.static_loads[:, None], (1, t.size))
        if isinstance(self.contact, PenaltyContact):
            cf[self.contact.wheels] = self.contact.contact_forces(t, qd, qv, *self._wheel_states(keep))
        elif self.contact.n_c:
            lam = np.asarray(mbs.GetSensorStoredData(self._force_sensor))[keep, 1:].T  # (n_c, n_t)
            lam = lam.reshape(self.contact.n_c, t.size)
            cf[self.contact.wheels] -= lam
            cf[self.contact.wheels, 0] += self.contact.initial_force_correction
        wx = self.contact.wheel_x(t).T
        out = (R @ qd, R @ qv, R @ qa, z, cf)
        if not all(np.all(np.isfinite(a)) for a in out):
            raise SimulationError(f"scenario {sc.name!r}: Exudyn produced non-finite values")
        timer = solver.timer
        meta_timers = {}
        if timer.useTimer:
            meta_timers = {k: float(getattr(timer, k)) for k in (
                "total", "factorization", "newtonIncrement", "integrationFormula", "ODE2RHS", "AERHS", "totalJacobian",
                "jacobianODE2", "jacobianAE", "massMatrix", "reactionForces", "python", "writeSolution", "overhead")}
        return Result(
            t=t, point_names=tuple(p.name for p in sc.outputs),
            displacement=out[0], velocity=out[1], acceleration=out[2],
            vehicle_dof_names=b.z_names,
            vehicle_displacement=z[0], vehicle_velocity=z[1], vehicle_acceleration=z[2],
            wheel_names=b.wheel_names, wheel_x=wx, contact_force=cf,
            t_leave=sc.leave_time(self.model.deck.length),
            metadata={
                "backend": f"exudyn-{self.reduced.kind}-{self.reduced.n}", "integrator": "generalized-alpha",
                "spectral_radius": self.spectral_radius, "scenario": sc.name, "dt_s": sc.dt, "speed_m_s": sc.speed,
                "n_structure_dofs": self.reduced.n, "n_vehicle_dofs": b.n_z, "n_wheels": b.n_w,
                "n_steps": n, "newton_iterations": int(solver.it.newtonStepsCount),
                "n_reseats": self.contact.n_reseats, "solver_time_s": float(timer.total),
                "python_s": {k: float(v) for k, v in self.contact.timers.items()}, "exudyn_timers_s": meta_timers,
                "constraint": self.contact.constraint, "contact_model": sc.contact.model, "wall_time_s": wall,
                **({} if self.selection is None else {
                    "mode_selection_rule": self.selection.rule,
                    "mode_selection_estimated_error": float(self.selection.estimated_error),
                    "mode_selection_limited_by_time_step": bool(self.selection.limited_by_time_step),
                }),
            },
        )


def run_exudyn(
    scenario: Scenario,
    *,
    model: StructureModel | None = None,
    reduced: ReducedModel | None = None,
    n_modes: int | None = None,
    record_every: int = 1,
    jacobian_per_step: bool = True,
    spectral_radius: float = SPECTRAL_RADIUS,
    constraint: ConstraintMode = "user-function",
) -> Result:
    """Run ``scenario`` on a freshly built Exudyn system of its reduced structure.

    Parameters
    ----------
    scenario : Scenario
    model : StructureModel, optional
        Pre-built structure (built from the scenario if None).
    reduced : ReducedModel, optional
        The reduced structure (normal modes or Craig–Bampton); by default ``model.reduced(n)``.
    n_modes : int, optional
        Normal modes kept when ``reduced`` is None (default ``scenario.n_modes``, else 20).
    record_every : int
        Keep every k-th step in the histories.
    jacobian_per_step : bool
        See `ExudynSweep`.

    Returns
    -------
    Result
        Same channels as `fe_frame.solver.reference.run_reference`.
    """
    sweep = ExudynSweep(scenario, model=model, reduced=reduced, n_modes=n_modes, jacobian_per_step=jacobian_per_step,
                        spectral_radius=spectral_radius, constraint=constraint)
    return sweep.run(record_every=record_every)
