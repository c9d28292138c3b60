"""The Exudyn back end: a scenario as one Exudyn system (structure bodies + train + contact), run.

`run_exudyn` builds a fresh system per call; `ExudynSystem` builds it once for a
scenario template and re-runs it at other speeds (only the kinematics x_i(t), the static start
and the wheels' initial velocities depend on V). Both return `fe_frame.results.Result` with the
reference back end's channels and conventions (fe_frame.solver.coupled): vehicle DOFs from
static equilibrium on a level track, the structure undeformed at rest at t = 0 (on its static
deflection when a vehicle wheel is on the deck then) and loaded by the static wheel loads plus
the dynamic part, contact force = upward rail force on the wheel including the static load.

The parts: the structure (`modal_body`: one body, or one per substructure of a
component-mode model), the train (`train_body`: every vehicle built from its own description,
`multibody_train`, or the one-matrix option, `one_matrix_train`), the contact component of the
scenario's contact law (`contact_models`: `contact.ConstraintContact`, the wheel–rail
constraints with re-seating, or `penalty_contact.PenaltyContact`, free wheels on a contact
spring), the moving forces (`deck_loads`), the static start (`static_start`, Exudyn's static
solve of the assembled system), the solver settings (`settings`). The Jacobian is renewed every
step: the constraint rows change every step, and with the Jacobian kept Exudyn's modified
Newton needs ≈5 iterations per step and leaves 0.3 % of the peak in deck-acceleration
histories, against 1 iteration and 0.006 %. A failed solve raises `SimulationError` naming the scenario."""

from __future__ import annotations

import dataclasses
import time

import exudyn as exu
import numpy as np

from exudyn_models.constraint_route import ConstraintMode
from exudyn_models.contact_models import ContactComponent, ContactSetup, component_for
from exudyn_models.deck_loads import MovingLoads
from exudyn_models.deck_rows import DeckRows
from exudyn_models.modal_body import StructureBodies, add_modal_body, add_substructures, check_reduced
from exudyn_models.multibody_train import add_multibody_train
from exudyn_models.one_matrix_train import add_one_matrix_train
from exudyn_models.run_info import ExudynExtras, exudyn_timers
from exudyn_models.sensor_histories import dof_histories, node_sensors, stored_times, structure_histories
from exudyn_models.settings import SPECTRAL_RADIUS, simulation_settings
from exudyn_models.static_start import static_start
from exudyn_models.train_longitudinal import train_dynamics
from fe_frame.backend import check_run_arguments, finish
from fe_frame.errors import SimulationError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.ranges import integer
from fe_frame.reduction.component_modes import ComponentModes
from fe_frame.reduction.selection_result import ModeSelection
from fe_frame.results import Result
from fe_frame.run_metadata import RunMetadata
from fe_frame.scenario import TRAIN_MODELS, Scenario, check_element_crossing, check_time_step
from fe_frame.time_grid import step_count, step_times


class ExudynSystem:
    """One assembled Exudyn system for a scenario, re-run at any speed.

    Parameters
    ----------
    scenario : Scenario
        Template: structure, train, damping, irregularity, entry, dt, outputs, name. Its
        speed is only the default of `run`.
    model : StructureModel, optional
        Pre-built structure; built from the scenario if None.
    reduced : ReducedModel, optional
        The reduced structure as one body; if None (and no ``substructures``),
        ``model.reduced(n)`` with n from ``n_modes``, else ``scenario.n_modes``, else what
        ``scenario.reduction`` asks for or the automatic rule, built and estimated by
        `fe_frame.reduction.choose.reduce_structure` (a "cms" choice becomes one body per substructure).
    n_modes : int, optional
        Normal modes to keep when ``reduced`` is None.
    substructures : ComponentModes, optional
        A component-mode model (`fe_frame.reduction.component_modes`), built as one body
        per substructure sharing interface nodes; excludes ``reduced`` and ``n_modes``.
    selection : ModeSelection, optional
        A reduced structure already chosen for this scenario
        (`fe_frame.reduction.choose.reduce_structure`, e.g. by the command line before the run):
        its model (its substructures for "cms") is run and its rule and estimates are the
        metadata's; excludes ``reduced``, ``n_modes`` and ``substructures``.
    jacobian_per_step : bool
        Renew the Newton Jacobian every step (``modifiedNewtonJacUpdatePerStep``; module notes).
    spectral_radius : float
        Generalised-α ρ∞ in [0, 1].
    constraint : {"auto", "scaling", "user-function"}
        How the wheel–rail constraint rows reach Exudyn (`exudyn_models.contact`).
    reseat_every_node : bool
        Re-seat wheels at every deck node, not only where the rail jumps (always when the speed changes).
    train_model : {"multibody", "one-matrix"}, optional
        How the train is built (`fe_frame.scenario.TRAIN_MODELS`; default the scenario's): every vehicle
        in Exudyn items, or linear built-in vehicles as one body of the reference's matrices (cheaper).
    contact_bodies : tuple of int, optional
        Several bodies: those whose deck the wheels reach in the runs, the only ones with contact and deck rows.

    Raises
    ------
    UnsupportedScenarioError
        If the scenario's contact law has no Exudyn component (`exudyn_models.contact_models`), or
        the one-matrix train is asked for a plug-in vehicle.
    SimulationError
        If a vehicle's Exudyn assembly fails or it has no static equilibrium (naming the vehicle).
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        model: StructureModel | None = None,
        reduced: ReducedModel | None = None,
        n_modes: int | None = None,
        substructures: ComponentModes | None = None,
        selection: ModeSelection | None = None,
        jacobian_per_step: bool = True,
        spectral_radius: float = SPECTRAL_RADIUS,
        constraint: ConstraintMode = "auto",
        reseat_every_node: bool = False,
        train_model: str | None = None,
        contact_bodies: tuple[int, ...] | None = None,
    ) -> None:
        check_run_arguments(scenario, model)
        train_model = scenario.train_model if train_model is None else train_model
        if train_model not in TRAIN_MODELS:
            raise ValueError(f"train_model must be one of {', '.join(map(repr, TRAIN_MODELS))}, got {train_model!r}")
        if not 0.0 <= spectral_radius <= 1.0:
            raise ValueError(f"spectral_radius must lie in [0, 1], got {spectral_radius!r}")
        if substructures is not None and (reduced is not None or n_modes is not None):
            raise ValueError("give substructures or reduced/n_modes, not both")
        if selection is not None and (reduced is not None or n_modes is not None or substructures is not None):
            raise ValueError("give selection or reduced/n_modes/substructures, not both")
        component = component_for(scenario.contact)
        if model is None:
            model = StructureModel.build(scenario.structure, scenario.damping)
        self.selection = selection
        if selection is not None:
            reduced, substructures = selection.reduced_model, selection.component_modes
        elif substructures is not None:
            reduced = substructures.reduced
        elif reduced is None:
            if n_modes is not None or (scenario.reduction is None and scenario.n_modes is not None):
                n = n_modes if n_modes is not None else scenario.n_modes
                reduced = model.reduced(integer("n_modes", n))  # 2.5, 0, NaN refused by name
            else:
                # The scenario's [reduction], else the automatic rule (normal modes within what dt resolves,
                # static-correction if they cannot reach the tolerance there): its rule and per-quantity
                # error estimates go into the result's metadata.
                from fe_frame.reduction.choose import reduce_structure

                self.selection = reduce_structure(model, scenario)
                reduced = self.selection.reduced_model
                substructures = self.selection.component_modes
        check_reduced(reduced, scenario.name)
        if reduced.basis.shape[0] != model.system.dofs.n_free:
            raise ValueError(
                f"Scenario {scenario.name!r}: reduced model has {reduced.basis.shape[0]} free DOFs, "
                f"the structure {model.system.dofs.n_free}"
            )
        self.template = scenario
        self.model = model
        self.reduced = reduced
        self.substructures = substructures
        self.jacobian_per_step = bool(jacobian_per_step)
        self.spectral_radius = float(spectral_radius)
        self.train_model = train_model
        self.output_rows = np.asarray(model.output_matrix(scenario.outputs) @ reduced.basis)  # (p, r)
        self.force_rows = np.asarray(model.force_matrix(scenario.member_forces) @ reduced.basis)  # member end forces

        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        n_e = model.deck.elements.size
        if substructures is None:
            self.structure: StructureBodies = add_modal_body(mbs, reduced)
            element_body = np.zeros(n_e, dtype=int)
        else:
            self.structure = add_substructures(mbs, substructures)
            element_body = np.asarray(substructures.deck_component, dtype=int)
        st = self.structure
        # Deck rows only on ``contact_bodies`` (a moving window's superelements would widen every wheel's rows).
        with_rows = range(st.n_bodies) if contact_bodies is None else contact_bodies
        element_coords = np.full((n_e, max(st.body_coords[b].size for b in with_rows)), -1, dtype=int)
        for e, b in ((e, b) for e, b in enumerate(element_body) if b in with_rows):
            element_coords[e, : st.body_coords[b].size] = st.body_coords[b]
        rows = DeckRows(reduced, element_coords)
        setup = ContactSetup(mbs, st, rows, element_body, scenario, model, reduced, constraint, reseat_every_node,
                             contact_bodies)
        add_train = add_multibody_train if train_model == "multibody" else add_one_matrix_train
        self.train = add_train(mbs, scenario.train, separate_wheels=component.separate_wheels(setup))
        self.rows = rows
        self.contact: ContactComponent = component.build(setup, self.train)
        dynamics = train_dynamics(mbs, st, rows, element_body, self.train, scenario)  # None: prescribed forces or none
        self.loads = MovingLoads(mbs, st, rows, element_body, self.train, scenario.longitudinal is not None, dynamics)
        self._q_sensors = node_sensors(mbs, st.nodes)
        # The vehicle DOFs: one sensor per node and quantity, the DOFs' coordinates picked from them.
        z_nodes = list(dict.fromkeys(n for n, _ in self.train.z_coordinates))
        self._z_sensors = node_sensors(mbs, z_nodes)
        self._z_pick = [(z_nodes.index(n), j) for n, j in self.train.z_coordinates]
        # Only the parts with work per step (a train of cars has no moving forces, a train of forces no contact).
        self._step_work = [f for f, used in ((self.loads.apply, self.loads.active),
                                             (self.contact.apply, self.contact.n_c)) if used]
        mbs.SetPreStepUserFunction(self._pre_step)
        self._static = False  # the PreStep idles while Exudyn solves the static start
        self._assembled = False
        self.error: BaseException | None = None
        self._dt, self._n = 1.0, 0

    def _pre_step(self, mbs: exu.MainSystem, t: float) -> bool:
        """Exudyn PreStep user function: ``t`` is the end of the coming step (global step k, whatever the start).

        True continues (False, or None, stops); an exception stops the run, kept in ``error`` (Exudyn reports
        user-function errors only as text)."""
        if self._static:
            return True
        try:
            k = int(round(t / self._dt))
            if abs(t - k * self._dt) > 1e-6 * self._dt or not 1 <= k <= self._n:
                raise RuntimeError(f"PreStep at t = {t!r} s is off the time grid k·{self._dt} s, k = 1 … {self._n}")
            for apply in self._step_work:
                apply(mbs, k)
            return True
        except Exception as exc:  # noqa: BLE001 - re-raised by the back end after the solver returns
            self.error = exc
            return False

    def scenario(self, speed: float, dt: float | None = None) -> Scenario:
        """The template at ``speed`` [m/s] (and step ``dt`` [s] if given)."""
        return dataclasses.replace(self.template, speed=float(speed), dt=self.template.dt if dt is None else float(dt))

    @property
    def n_unknowns(self) -> int:
        """Unknowns of the Newton system: ODE2 coordinates plus constraint equations (after `Assemble`)."""
        if not self._assembled:
            self.mbs.Assemble()
            self.contact.after_assemble()
            self._assembled = True
        data = self.mbs.systemData
        return len(data.GetODE2Coordinates()) + len(data.GetAECoordinates())

    def settings(self, n: int, dt: float, record_every: int, timers: bool = False) -> exu.SimulationSettings:
        """Exudyn settings of a run of ``n`` steps of ``dt`` [s] (``timers``: Exudyn's CPU timers on)."""
        return simulation_settings(n, dt, record_every, spectral_radius=self.spectral_radius,
                                   jacobian_per_step=self.jacobian_per_step, n_unknowns=self.n_unknowns, timers=timers)

    def run(self, speed: float | None = None, *, dt: float | None = None, record_every: int = 1,
            timers: bool = False) -> Result:
        """Run the template at ``speed`` [m/s] (default: the template's) and return its `Result`.

        ``timers``: Exudyn's CPU timers on, their shares [s] in ``metadata.extras.exudyn_timers_s`` (benchmarks).

        Raises
        ------
        SimulationError
            If Exudyn's solver fails (`solve`), returns non-finite values or a result no linear model can
            mean (`fe_frame.backend.finish`); the message names the scenario.
        ValueError
            If dt is too coarse for the highest mode kept or lets an axle skip a deck element.
        """
        t_wall = time.perf_counter()
        sc = self.scenario(self.template.speed if speed is None else speed, dt)
        n = self.prepare(sc, record_every)
        self.start_static(sc)
        solver = self.solve(sc, self.settings(n, sc.dt, record_every, timers))
        return finish(self._result(sc, n, record_every, solver, sc.leave_time(self.model.deck.length),
                                   time.perf_counter() - t_wall), sc, self.model, self.reduced)

    def prepare(self, sc: Scenario, record_every: int = 1) -> int:
        """Check ``sc`` (this system's template at a speed) and set up its run: loads and contact configured
        on the run's whole time grid, the system assembled, the nodes at their initial values. Returns the
        run's number of steps n; `solve` then runs it, or a part of it (`exudyn_models.moving_window`)."""
        if record_every < 1 or int(record_every) != record_every:
            raise ValueError(f"record_every must be an integer >= 1, got {record_every!r}")
        check_time_step(sc.dt, self.reduced.step_frequency_hz, "the highest mode kept")
        check_element_crossing(sc, self.model.min_deck_element())
        n = step_count(sc.duration(self.model.deck.length), sc.dt)
        self._dt, self._n, self.error = sc.dt, n, None
        prescribed = sc.longitudinal_loads(self.model.deck) if self.loads.horizontal else None
        self.loads.configure(sc.motion, sc.dt, n, prescribed)
        self.contact.configure(sc.motion, sc.dt, n)
        if self._assembled:
            self.mbs.AssembleInitializeSystemCoordinates()
        else:
            self.n_unknowns  # noqa: B018 - its first call assembles the system
        return n

    def start_static(self, sc: Scenario) -> None:
        """After `prepare`: the run's start in Exudyn's static equilibrium at t = 0 (`exudyn_models.static_start`)."""
        if not self.contact.starts_static:  # free wheels (penalty, Hertz) start by their own rule (PenaltyContact)
            return
        self._static = True
        try:
            with self.loads.vertical_only():  # the start under the weights; braking acts from t = 0
                static_start(self.mbs, self.structure, self.train, self.rows, sc, self.n_unknowns)
        finally:
            self._static = False

    def solve(self, sc: Scenario, settings: exu.SimulationSettings):  # noqa: ANN201 (Exudyn's dynamic solver)
        """Exudyn's dynamic solve with ``settings`` (after `prepare`); returns Exudyn's solver object. Raises
        `SimulationError` naming the scenario if it fails (Newton divergence, singular Jacobian, user function)."""
        t_solve, cpu_solve = time.perf_counter(), time.process_time()
        try:
            ok = self.mbs.SolveDynamic(settings)
        except (exu.ExudynError, RuntimeError, ValueError) as exc:
            raise SimulationError(self._failure(sc, exc)) from exc
        if self.error is not None:
            raise SimulationError(self._failure(sc, self.error)) from self.error
        if not ok:
            raise SimulationError(self._failure(sc, "SolveDynamic returned False"))
        self._solve_wall = time.perf_counter() - t_solve
        self._solve_cpu = time.process_time() - cpu_solve
        return self.mbs.sys["dynamicSolver"]

    def histories(self, keep: slice) -> tuple[np.ndarray, np.ndarray]:
        """The stored samples ``keep`` of the reduced coordinates, (3, r, n_keep), and of the vehicle DOFs
        from the nodes' initial values, (3, n_z, n_keep) (`exudyn_models.sensor_histories`)."""
        return (structure_histories(self.mbs, self.structure, self._q_sensors, keep),
                dof_histories(self.mbs, self._z_sensors, self._z_pick, keep))

    def _failure(self, sc: Scenario, cause: object) -> str:
        solver = self.mbs.sys.get("dynamicSolver")
        t = f" at t = {solver.it.currentTime:.6g} s (step {solver.it.currentStepIndex})" if solver is not None else ""
        return f"scenario {sc.name!r}: Exudyn solve failed{t}: {cause}"

    def _result(self, sc: Scenario, n: int, record_every: int, solver, t_leave: float,  # noqa: ANN001
                wall: float) -> Result:
        st = self.structure
        expected = n // record_every + 1
        keep = slice(0, expected)  # Exudyn also stores the last step; the reference keeps multiples of record_every
        t = stored_times(self.mbs, self._q_sensors[0][0])
        if t.size == expected + 1 and n % record_every:
            t = t[keep]
        if t.size != expected or not np.allclose(t, np.arange(expected) * record_every * sc.dt, rtol=0, atol=1e-9):
            raise SimulationError(f"scenario {sc.name!r}: Exudyn stored {t.size} samples, expected {expected} "
                                  f"at k·{record_every}·{sc.dt} s")
        t = step_times(n, sc.dt, record_every)  # exact grid, as the reference
        q, z = self.histories(keep)
        R, b = self.output_rows, self.train
        z[0] -= b.z_level[:, None]  # from the level-track equilibrium
        cf = self.contact.contact_force(np.arange(expected) * record_every)
        wx = self.contact.wheel_x(t).T
        out = (R @ q[0], R @ q[1], R @ q[2], z, cf)
        if not all(np.all(np.isfinite(a)) for a in out):
            raise SimulationError(f"scenario {sc.name!r}: Exudyn produced non-finite values")
        extras = ExudynExtras(self.spectral_radius, int(solver.it.newtonStepsCount), float(solver.timer.total),
                              self.contact.info(), st.n_bodies, self.n_unknowns, self._solve_wall, self._solve_cpu,
                              exudyn_timers(solver.timer), self.train_model)
        return Result(
            t=t, point_names=tuple(p.name for p in sc.outputs),
            displacement=out[0], velocity=out[1], acceleration=out[2],
            vehicle_dof_names=b.z_names,
            vehicle_displacement=z[0], vehicle_velocity=z[1], vehicle_acceleration=z[2],
            wheel_names=b.wheel_names, wheel_x=wx, contact_force=cf,
            t_leave=t_leave, force_names=tuple(f.name for f in sc.member_forces), member_force=self.force_rows @ q[0],
            metadata=RunMetadata(
                backend=f"exudyn-{self.reduced.kind}-{self.reduced.n}", scenario=sc.name,
                integrator="generalized-alpha", dt_s=sc.dt, speed_m_s=sc.speed, n_structure_dofs=self.reduced.n,
                n_vehicle_dofs=b.n_z, n_wheels=b.n_w, n_steps=n, wall_time_s=wall, contact_model=sc.contact.model,
                mode_selection=None if self.selection is None else self.selection.info(), extras=extras,
            ),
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
    constraint: ConstraintMode = "auto",
    substructures: ComponentModes | None = None,
    train_model: str | None = None,
    selection: ModeSelection | None = None,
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
        Normal modes kept when ``reduced`` is None (default: the scenario's reduction, built by
        `fe_frame.reduction.choose.reduce_structure`).
    record_every : int
        Keep every k-th step in the histories.
    jacobian_per_step, spectral_radius, constraint, substructures, train_model, selection
        See `ExudynSystem` (``train_model``: "multibody" or "one-matrix"; default the scenario's).

    Returns
    -------
    Result
        Same channels as `fe_frame.solver.reference.run_reference`; its metadata's ``extras`` an
        `exudyn_models.run_info.ExudynExtras`, its plausibility checked (`fe_frame.backend.finish`).
    """
    sweep = ExudynSystem(scenario, model=model, reduced=reduced, n_modes=n_modes, jacobian_per_step=jacobian_per_step,
                        spectral_radius=spectral_radius, constraint=constraint, substructures=substructures,
                        train_model=train_model, selection=selection)
    return sweep.run(record_every=record_every)

