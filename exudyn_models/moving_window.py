"""A whole passage over a long component-mode viaduct, run in time segments on a window that moves with the train.

A passage keeps every bay of the viaduct busy only for the few seconds the train is over it; the
rest of the time a bay waits ahead of the train or rings down behind it. This runner splits the
passage into segments (`plan_segments`) and runs each as its own Exudyn system
(`exudyn_models.backend.ExudynSystem`) of the window of that segment
(`fe_frame.reduction.viaduct_window.window_projection`): the bays the wheels reach during the
segment plus ``lead_bays`` ahead and ``trail_bays`` behind kept with all their coordinates, each
stretch outside condensed onto its edge interface, statically, plus its own fixed-edge modes up to
``stretch_modes_hz`` (a Craig–Bampton superelement). The contact's rows span only the bays the
wheels reach (``contact_bodies``), so neither the stretches nor the lead bays enter the constraint
Jacobian.

The structure is linear, so its motion is split, u = u_A + u_B: u_A the window's, u_B the free
vibration of the whole component-mode model (`fe_frame.reduction.free_vibration`: its modes,
advanced exactly, no solve). At the end of segment k the window's state in full coordinates is
q = R_k q_w (and q̇, q̈); the next window takes what it can, the rest starts as free vibration on
top of u_B:

* superelement stretches (``stretch_modes_hz`` > 0, the default:
  `fe_frame.reduction.passage_segments.default_stretch_modes_hz`, the fixed-edge modes up to half the
  model's cut-off): q_w = P q, q̇_w = P q̇ (`WindowProjection.P`, P R = I, exact for any q of the last
  window where the stretches overlap), u_B takes the residual q − R P q, q̇ − R P q̇ (the modes
  above ``stretch_modes_hz``), and q̈_w is the mass projection (RᵀMR)⁻¹RᵀM of q̈ less the residual's
  own acceleration: the one that satisfies the new window's equations of motion;
* static stretches (``stretch_modes_hz`` = 0): the window restarts quasi-statically,
  q_w = K_w⁻¹ Rᵀ f and q̇_w = K_w⁻¹ Rᵀ ḟ under the load f the last window carried (its equations of
  motion at the last three samples) and q̈_w consistent with them; u_B takes all the dynamics,
  q − R q_w and q̇ − R q̇_w. A projection split there leaves the bays the train has left to the
  window's static follow of their edge and their ringing (≈10 % of the peak deflection at ζ = 2 %)
  is lost (measured 5 % of the peak deflection, 17 % of the peak 30 Hz acceleration, 10 bays).

The train feels u_B as a rail that moves (`exudyn_models.free_rail`: its deflection under each
wheel at each step in the contact's offsets, its jumps at the deck ends in the re-seats). Outputs
and member forces are the window's (R_k q_w through the basis) plus u_B's (its modes at the
points); contact forces and train DOFs are the window run's. The train's nodes keep their
coordinates, velocities and accelerations (Exudyn's ``SetODE2Coordinates…(configuration=Initial)``).

The stretches' modes above their cut-off answer the window's edge and are dropped; where that edge is
near the wheels they matter. The largest error a cut-off leaves is at the bay the window has just left
behind, right after that hand-over: its modes above the cut-off, which were following the edge through
their inertia coupling, go to the free vibration and ring at their own frequencies, in proportion to the
edge's acceleration at the hand-over. Hence the defaults: ``trail_bays`` = ``lead_bays`` + 2 (the bay
leaves the window further behind the wheels) and the stretches' modes to half the cut-off.

Measured against the full component-mode run (`benchmarks/bench_long_viaduct.py --moving 4`:
5 coaches, 25 m bays, 1 m elements, whole passages, errors at every bay over each quantity's peak):
superelements, 10–40 bays, with the defaults (modes to 15 Hz, ``trail_bays`` 6) within 0.3 % of the
peak 30 Hz acceleration and 1e-4 of every other peak; with every mode to the cut-off within 1e-4
everywhere, but the window then keeps a whole viaduct's worth of stretch modes at the start and the end
of the passage and grows with the viaduct; static stretches, the window no longer grows (264 unknowns at 20 and 40
bays) but the condensation reflects the waves the train sends along the deck at the window's
edges: 0.5–0.9 % of the peak deflection, 2.6–4.3 % of the peak 30 Hz acceleration, 0.1–0.4 % of the
contact force, 1 % of the train's DOFs (largest at the bays just outside the window). With windows
of every bay the split is exact superposition: within the single run's own time-step error.

The first segment starts as a full run does (Exudyn's static start); a later one starts at
``startTime`` = t_k from the handed-over state. Its accelerations are handed over too, with
Exudyn's computation of initial accelerations off: that computation (M q̈ = f with the constraint
at acceleration level but without its time terms) loses the wheels' rail curvature v²·w'' and
generalised-α carries the error in its filtered accelerations. Measured on one hand-over of a
full window (4 bays, 1 coach): computed, 1.3 % of the peak raw deck acceleration, 0.04 % of the
30 Hz low-passed one and 0.44 % of the contact force; handed over, 0.013 %, 0.007 % and
0.0025 %. What remains is generalised-α's algorithmic acceleration, which Exudyn restarts equal
to q̈ (it offers no way to set it), a perturbation ρ∞ damps within a few steps.

Segments: the time the train's front takes to advance ``segment_bays`` mean bay lengths; each costs
one system build (the window's condensation and modes, Exudyn's items, the contact rows), so
shorter segments trade a smaller window for more builds.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from typing import Any

import exudyn as exu
import numpy as np
import scipy.sparse as sp

from exudyn_models.backend import ExudynSystem
from exudyn_models.free_rail import FreeRail
from exudyn_models.moving_window_extras import MovingWindowExtras
from exudyn_models.run_info import exudyn_timers
from exudyn_models.static_start import structure_indices
from fe_frame.backend import check_run_arguments, finish
from fe_frame.errors import SimulationError
from fe_frame.fem.model import StructureModel
from fe_frame.reduction.component_modes import ComponentModes
from fe_frame.reduction.free_vibration import FreeVibration
from fe_frame.reduction.passage_segments import (
    LEAD_BAYS,
    SEGMENT_BAYS,
    Segment,
    check_segments,
    default_stretch_modes_hz,
    plan_segments,
)
from fe_frame.reduction.selection_result import ModeSelection
from fe_frame.reduction.viaduct_window import WindowProjection, window_projection
from fe_frame.results import Result
from fe_frame.run_metadata import RunMetadata
from fe_frame.scenario import Scenario
from fe_frame.time_grid import step_times


def check_moving_window(scenario: Scenario, cms: ComponentModes) -> None:
    """Refuse what a moving window cannot run, naming it: one bay, a contact law other than "constraint",
    the train's longitudinal dynamics (state the segments do not hand over)."""
    if len(cms.components) < 2:
        raise ValueError(f"scenario {scenario.name!r}: a moving window needs a component-mode model of several "
                         f"bays, this one has {len(cms.components)}")
    if scenario.contact.model != "constraint":
        raise ValueError(f"scenario {scenario.name!r}: a moving window runs the contact law 'constraint', "
                         f"not {scenario.contact.model!r}")
    if scenario.longitudinal is not None:
        raise ValueError(f"scenario {scenario.name!r}: a moving window does not hand over the train's "
                         "longitudinal dynamics; run the full model")


class MovingWindow:
    """A scenario's whole passage on a component-mode viaduct, in segments on moving windows (module notes).

    Parameters
    ----------
    scenario : Scenario
    cms : ComponentModes
        The full component-mode model of the scenario's structure (one substructure per bay).
    model : StructureModel, optional
        The structure ``cms`` reduces (built from the scenario if None).
    lead_bays, segment_bays : int
        Bays kept beyond those the wheels reach, each side; bays the train advances per segment (`plan_segments`).
    hand_over_accelerations : bool
        Start later segments from the handed-over accelerations (True), or let Exudyn compute them.
    segments : sequence of Segment, optional
        Segments to run instead of `plan_segments`'s: contiguous from step 0 to the run's last, windows moving
        forward (to check the hand-over, or to study a segment rule).
    trail_bays : int, optional
        Bays kept behind those the wheels reach (default ``lead_bays`` +
        `fe_frame.reduction.passage_segments.TRAIL_EXTRA_BAYS`).
    stretch_modes_hz : float, optional
        Fixed-edge modes each stretch outside the window keeps [Hz] (default
        `fe_frame.reduction.passage_segments.default_stretch_modes_hz`: half the model's fixed-interface
        cut-off with `LEAD_BAYS` lead bays or more, all of it below); 0: static condensations, the window
        restarted quasi-statically at each hand-over (module notes).
    spectral_radius, train_model
        As `ExudynSystem`.

    Raises
    ------
    ValueError
        As `check_moving_window`, for ``lead_bays`` / ``segment_bays`` not integers >= 1, or as
        `fe_frame.reduction.free_vibration.FreeVibration` (damping the modes do not decouple).
    """

    def __init__(self, scenario: Scenario, cms: ComponentModes, *, model: StructureModel | None = None,
                 lead_bays: int = LEAD_BAYS, segment_bays: int = SEGMENT_BAYS, hand_over_accelerations: bool = True,
                 segments: Sequence[Segment] | None = None, trail_bays: int | None = None,
                 stretch_modes_hz: float | None = None, **system_options: Any) -> None:
        check_run_arguments(scenario, model)
        check_moving_window(scenario, cms)
        self.scenario, self.cms = scenario, cms
        self.model = StructureModel.build(scenario.structure, scenario.damping) if model is None else model
        self.segments = plan_segments(cms, scenario, lead_bays=lead_bays, segment_bays=segment_bays,
                                      trail_bays=trail_bays)
        if segments is not None:
            self.segments = check_segments(tuple(segments), self.segments[-1].stop, len(cms.components))
        self.lead_bays, self.segment_bays = int(lead_bays), int(segment_bays)
        self.hand_over_accelerations = bool(hand_over_accelerations)
        self.system_options = system_options
        cut = max(float(np.max(c.fixed_interface_hz, initial=0.0)) for c in cms.components)
        self.stretch_modes_hz = (default_stretch_modes_hz(cut, self.lead_bays) if stretch_modes_hz is None
                                 else float(stretch_modes_hz))
        if not np.isfinite(self.stretch_modes_hz) or self.stretch_modes_hz < 0.0:
            raise ValueError(f"stretch_modes_hz must be a frequency >= 0 Hz, got {stretch_modes_hz!r}")
        self.free = FreeVibration(cms.reduced, scenario.dt)  # raises for damping that couples the modes
        basis = cms.reduced.basis
        self._sparse_basis = sp.csr_matrix(basis)  # each segment's window basis is this times its R
        # The segments' systems record no outputs of their own (the passage's are the window's plus the free
        # vibration's, below): their scenario without output points and member forces.
        self._segment_scenario = dataclasses.replace(scenario, outputs=(), member_forces=())
        self.output_rows = np.asarray(self.model.output_matrix(scenario.outputs) @ basis)  # (p, r)
        self.force_rows = np.asarray(self.model.force_matrix(scenario.member_forces) @ basis)
        # The free vibration's modes at the outputs, and under the wheels.
        self.output_modes, self.force_modes = self.output_rows @ self.free.modes, self.force_rows @ self.free.modes
        self.rail = FreeRail(cms, scenario, self.free)

    def run(self, timers: bool = False) -> Result:
        """The passage's `Result`: histories on the global time grid, checked by `fe_frame.backend.finish`.

        ``timers`` switches Exudyn's CPU timers on (their sums over the segments go to the metadata).

        Raises
        ------
        SimulationError
            If a segment's solve fails (naming the scenario and the time), or the result is implausible.
        """
        t_wall, cpu_start = time.perf_counter(), time.process_time()
        sc, cms, dt = self.scenario, self.cms, self.scenario.dt
        n = self.segments[-1].stop
        rec = _Record(n, self.output_rows.shape[0], self.force_rows.shape[0])
        # The window's q, q̇, q̈ (3, r) in full coordinates, its load f, ḟ (2, r) and the train's state.
        state: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        free = self.free
        free.eta = np.zeros_like(free.eta)
        for i, seg in enumerate(self.segments):
            cpu = time.process_time()
            win = window_projection(cms, seg.first, seg.last, stretch_modes_hz=self.stretch_modes_hz or None,
                                    sparse_basis=self._sparse_basis)
            system = ExudynSystem(self._segment_scenario, model=self.model, substructures=win.window,
                                  contact_bodies=_reached_bodies(seg, cms, win.window), **self.system_options)
            if system.prepare(sc) != n:
                raise SimulationError(f"scenario {sc.name!r}: a segment's system has another time grid")
            iq = structure_indices(system.mbs, system.structure)
            i_train = np.setdiff1d(np.arange(len(system.mbs.systemData.GetODE2Coordinates())), iq)
            if state is None:
                system.start_static(sc)
            else:
                _hand_over(system, iq, i_train, self._split(win, state[0], state[1]), state[2])
                system.loads.apply(system.mbs, seg.start)
            # The free vibration over the segment, and the rail it moves under the wheels.
            modal = None if free.at_rest else free.advance(seg.stop - seg.start)  # (3, n_modes, m)
            if modal is not None:
                system.contact.prescribe_offsets(seg.start, self.rail.offsets(system.contact.kinematics, seg.start,
                                                                              modal[0]),
                                                 self.rail.deck_part(seg.start, modal))
            if state is not None:
                system.contact.seek(seg.start)
            settings = system.settings(seg.stop - seg.start, dt, 1, timers)
            ti = settings.timeIntegration
            ti.startTime, ti.endTime = seg.start * dt, seg.stop * dt
            ti.generalizedAlpha.computeInitialAccelerations = state is None or not self.hand_over_accelerations
            rec.build_cpu += time.process_time() - cpu
            cpu = time.process_time()
            solver = system.solve(sc, settings)
            rec.solve_cpu += time.process_time() - cpu
            rec.add_solve(system, solver)
            q_w, z = system.histories(slice(None))
            m = seg.stop - seg.start + 1
            if q_w.shape[-1] != m:
                raise SimulationError(f"scenario {sc.name!r}: Exudyn stored {q_w.shape[-1]} samples of the segment "
                                      f"t = {seg.start * dt:.6g} … {seg.stop * dt:.6g} s, expected {m}")
            # A later segment's first sample is the hand-over itself: the previous segment's last.
            ks, keep = slice(seg.start + (i > 0), seg.stop + 1), slice(int(i > 0), None)
            rec.out[:, :, ks] = np.einsum("pr,art->apt", self.output_rows @ win.R, q_w[:, :, keep])
            rec.forces[:, ks] = (self.force_rows @ win.R) @ q_w[0, :, keep]
            if modal is not None:  # u = u_A + u_B at every point
                rec.out[:, :, ks] += np.einsum("pn,ant->apt", self.output_modes, modal[:, :, keep])
                rec.forces[:, ks] += self.force_modes @ modal[0, :, keep]
            if i == 0:
                rec.start_train(system)
            rec.z[:, :, ks] = z[:, :, keep]
            rec.cf[:, ks] = system.contact.contact_force(np.arange(m))[:, keep]
            data = system.mbs.systemData
            X = np.stack([np.asarray(f(configuration=exu.ConfigurationType.Current))
                          for f in (data.GetODE2Coordinates, data.GetODE2Coordinates_t, data.GetODE2Coordinates_tt)])
            # The window's part in full coordinates q = R q_w, and its load f (zero outside the kept coordinates).
            red = win.window.reduced
            loads = (red.M @ q_w[2, :, -3:] + red.D @ q_w[1, :, -3:] + red.K @ q_w[0, :, -3:])[: win.kept.size]
            f = np.zeros((2, cms.reduced.n))
            f[0, win.kept] = loads[:, -1]
            f[1, win.kept] = (3 * loads[:, -1] - 4 * loads[:, -2] + loads[:, -3]) / (2 * dt)
            state = (q_w[:, :, -1] @ win.R.T, f, X[:, i_train])
        rec.rest_cpu = time.process_time() - cpu_start - rec.build_cpu - rec.solve_cpu
        return finish(self._result(rec, time.perf_counter() - t_wall), sc, self.model, cms.reduced)

    def _split(self, win: WindowProjection, q: np.ndarray, f: np.ndarray) -> np.ndarray:
        """The next window's state q_w (3, r_w) from the last window's q (3, r) and its load f, ḟ (2, r); what the
        window does not take starts as free vibration (module notes: the split at a hand-over)."""
        red = win.window.reduced
        if self.stretch_modes_hz == 0.0:  # quasi-static: q_w = K_w⁻¹ Rᵀ f, q̇_w = K_w⁻¹ Rᵀ ḟ, q̈_w consistent
            q_w = np.zeros((3, win.R.shape[1]))
            q_w[:2] = np.linalg.solve(red.K, win.R.T @ f.T).T
            q_w[2] = -np.linalg.solve(red.M, red.D @ q_w[1])
            self.free.add(q[0] - win.R @ q_w[0], q[1] - win.R @ q_w[1])
            return q_w
        # Projection: q_w = P q, q̇_w = P q̇; q̈_w the mass projection of q̈ less the residual's own acceleration.
        q_w = win.P @ q[:2].T  # (r_w, 2)
        residual = q[:2] - (win.R @ q_w).T
        eta = self.free.add(residual[0], residual[1])
        qdd = q[2] - self.free.modes @ self.free.acceleration(eta)
        qdd_w = np.linalg.solve(red.M, win.R.T @ (self.cms.reduced.M @ qdd))
        return np.vstack([q_w.T, qdd_w])

    def _result(self, rec: _Record, wall: float) -> Result:
        sc, train = self.scenario, rec.train
        t = step_times(rec.n, sc.dt)
        z = rec.z.copy()
        z[0] -= train.z_level[:, None]  # from the level-track equilibrium
        if not all(np.all(np.isfinite(a)) for a in (rec.out, z, rec.cf)):
            raise SimulationError(f"scenario {sc.name!r}: Exudyn produced non-finite values")
        extras = MovingWindowExtras(
            self.lead_bays, self.segment_bays,
            [(s.start * sc.dt, s.stop * sc.dt, s.first + 1, s.last + 1) for s in self.segments],
            rec.build_cpu, rec.solve_cpu, rec.rest_cpu, rec.newton, rec.max_unknowns, rec.timers)
        return Result(
            t=t, point_names=tuple(p.name for p in sc.outputs),
            displacement=rec.out[0], velocity=rec.out[1], acceleration=rec.out[2],
            vehicle_dof_names=train.z_names,
            vehicle_displacement=z[0], vehicle_velocity=z[1], vehicle_acceleration=z[2],
            wheel_names=train.wheel_names, wheel_x=rec.wheel_x(t).T, contact_force=rec.cf,
            t_leave=sc.leave_time(self.model.deck.length), force_names=tuple(f.name for f in sc.member_forces),
            member_force=rec.forces,
            metadata=RunMetadata(
                backend=f"exudyn-{self.cms.reduced.kind}-{self.cms.reduced.n}-moving-window", scenario=sc.name,
                integrator="generalized-alpha", dt_s=sc.dt, speed_m_s=sc.speed, n_structure_dofs=self.cms.reduced.n,
                n_vehicle_dofs=train.n_z, n_wheels=train.n_w, n_steps=rec.n, wall_time_s=wall,
                contact_model=sc.contact.model, extras=extras),
        )


def _reached_bodies(seg: Segment, cms: ComponentModes, window: ComponentModes) -> tuple[int, ...] | None:
    """The window's bodies holding the deck of the components the segment's wheels reach (None: unknown)."""
    if seg.reached is None:
        return None
    lo, hi = seg.reached
    on = (cms.deck_component >= lo) & (cms.deck_component <= hi)
    return tuple(int(b) for b in np.unique(window.deck_component[on]))


def _hand_over(system: ExudynSystem, iq: np.ndarray, i_train: np.ndarray, q_w: np.ndarray, x_train: np.ndarray,
               ) -> None:
    """Make the window's state q_w (3, r_w) and the train's ODE2 state ``x_train`` (3, n_train) the initial state of
    ``system`` (global ODE2 indices ``iq`` of its q_w, ``i_train`` of the train's coordinates)."""
    if i_train.size != x_train.shape[1]:
        raise SimulationError(f"the train has {i_train.size} coordinates in this segment's system, "
                              f"{x_train.shape[1]} in the last")
    data = system.mbs.systemData
    initial = exu.ConfigurationType.Initial
    for j, set_values in enumerate((data.SetODE2Coordinates, data.SetODE2Coordinates_t, data.SetODE2Coordinates_tt)):
        X = np.zeros(iq.size + i_train.size)
        X[iq], X[i_train] = q_w[j], x_train[j]
        set_values(X.tolist(), configuration=initial)


class _Record:
    """The passage's histories and counters, filled segment by segment."""

    def __init__(self, n: int, n_points: int, n_forces: int) -> None:
        self.n = n
        self.out = np.zeros((3, n_points, n + 1))
        self.forces = np.zeros((n_forces, n + 1))
        self.build_cpu = self.solve_cpu = self.rest_cpu = 0.0
        self.newton = self.max_unknowns = 0
        self.timers: dict[str, float] = {}

    def start_train(self, system: ExudynSystem) -> None:
        self.train = system.train
        self.wheel_x = system.contact.wheel_x
        self.z = np.zeros((3, self.train.n_z, self.n + 1))
        self.cf = np.zeros((self.train.n_w, self.n + 1))

    def add_solve(self, system: ExudynSystem, solver: Any) -> None:  # noqa: ANN401 (Exudyn's solver)
        self.newton += int(solver.it.newtonStepsCount)
        self.max_unknowns = max(self.max_unknowns, system.n_unknowns)
        for k, v in exudyn_timers(solver.timer).items():
            self.timers[k] = self.timers.get(k, 0.0) + v


def wants_moving_window(scenario: Scenario) -> bool:
    """Whether ``scenario``'s ``[reduction]`` asks for a moving window (``window = "moving"``)."""
    return scenario.reduction is not None and scenario.reduction.window == "moving"


def run_moving_window(scenario: Scenario, *, model: StructureModel | None = None,
                      selection: ModeSelection | None = None, **system_options: Any) -> Result:
    """Run ``scenario`` on the moving window of the component-mode model its ``[reduction]`` asks for.

    ``selection``: that model already chosen (`fe_frame.reduction.choose.reduce_structure`); its rule and
    estimates are the result's metadata. ``system_options``: `ExudynSystem`'s ``spectral_radius``,
    ``jacobian_per_step``, ``train_model``.

    Raises
    ------
    ValueError
        If the reduction is not a component-mode model of several bays, or as `MovingWindow`.
    """
    check_run_arguments(scenario, model)
    model = StructureModel.build(scenario.structure, scenario.damping) if model is None else model
    if selection is None:
        from fe_frame.reduction.choose import reduce_structure

        selection = reduce_structure(model, scenario)
    if selection.component_modes is None:
        raise ValueError(f"scenario {scenario.name!r}: a moving window runs a component-mode model "
                         f"(reduction.method = 'cms'), not {selection.info().method!r}")
    unknown = set(system_options) - {"spectral_radius", "jacobian_per_step", "train_model"}
    if unknown:
        raise ValueError(f"scenario {scenario.name!r}: a moving window takes no option {sorted(unknown)[0]!r}")
    lead = scenario.reduction.lead_bays if scenario.reduction is not None and scenario.reduction.lead_bays else None
    result = MovingWindow(scenario, selection.component_modes, model=model, lead_bays=lead or LEAD_BAYS,
                          **system_options).run()
    return dataclasses.replace(result, metadata=dataclasses.replace(result.metadata,
                                                                    mode_selection=selection.info()))

