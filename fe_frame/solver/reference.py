"""The reference back end: direct Newmark / Wilson-θ integration of the full coupled FE system."""

from __future__ import annotations

import time

import numpy as np

from fe_frame.fem.model import StructureModel
from fe_frame.reduction.reduced_model import ReducedModel
from fe_frame.results import Result
from fe_frame.scenario import Scenario, check_element_crossing, check_time_step
from fe_frame.solver.coupled import CoupledSystem
from fe_frame.solver.integrators import INTEGRATORS
from fe_frame.solver.structure_operator import FullStructure, ReducedStructure
from fe_frame.vehicles.train import train_matrices


class SimulationError(RuntimeError):
    """A run that failed; the message names the scenario and the step."""


def run_reference(
    scenario: Scenario,
    *,
    model: StructureModel | None = None,
    reduced: ReducedModel | None = None,
    record_every: int = 1,
    keep_coordinates: bool = False,
) -> Result:
    """Integrate ``scenario`` on the full FE model (or on ``reduced``, if given).

    Parameters
    ----------
    scenario : Scenario
    model : StructureModel, optional
        Pre-built structure (re-used across a sweep); built from the scenario if None.
    reduced : ReducedModel, optional
        Integrate this reduced structure instead of the full FE model (same equations).
    record_every : int
        Keep every k-th step in the histories (peaks are still taken from what is kept).
    keep_coordinates : bool
        Also return the structure's own coordinates at the kept steps: the reduced
        coordinates q (modal, or the reduced basis's) of ``reduced``, or the free DOFs u of
        the full model, as ``metadata["coordinates"]`` and their accelerations as
        ``metadata["coordinate_accelerations"]``, shape (n_structure_dofs, n_t) each [m, rad
        or the basis's units; per s²]. For modal contributions, which points cannot give.
    """
    t_wall = time.perf_counter()
    if scenario.contact.model != "constraint":
        # The reference is the linear check where wheels stay on: a free wheel on a contact
        # spring (and a unilateral one above all) is the Exudyn back end's.
        raise ValueError(
            f"Scenario {scenario.name!r}: contact model {scenario.contact.model!r} is not run by the reference back "
            "end, which holds every wheel on the rail (contact model 'constraint'); run it on the exudyn back end "
            "(vsi run --backend exudyn)"
        )
    if model is None:
        model = StructureModel.build(scenario.structure, scenario.damping)
    check_element_crossing(scenario, model.min_deck_element())
    if reduced is not None:
        check_time_step(scenario.dt, float(reduced.omega.max()) / (2 * np.pi), "the highest mode kept")
        op = ReducedStructure(reduced)
        basis = reduced.basis
    else:
        op = FullStructure(model.system.M, model.system.K, model.damping, model.deck)
        basis = None
    tm = train_matrices(scenario.train)
    system = CoupledSystem(op, tm, scenario.motion, scenario.irregularity)
    t_end = scenario.duration(model.deck.length)
    n = system.n
    # Vehicle wheels on the deck at t = 0 start on its static deflection (CoupledSystem.initial_state).
    X0 = system.initial_state(0.0)
    solver = INTEGRATORS[scenario.integrator](system, 0.0, X0, np.zeros(n), t_end, scenario.dt)

    R = model.output_matrix(scenario.outputs)
    if basis is not None:
        R = np.asarray(R @ basis)
    ns = system.n_s
    n_keep = solver.n_total // record_every + 1
    t_hist = np.empty(n_keep)
    hist = {k: np.empty((R.shape[0], n_keep)) for k in ("d", "v", "a")}
    vz = {k: np.empty((tm.n_z, n_keep)) for k in ("d", "v", "a")}
    cf = np.empty((tm.n_w, n_keep))
    coords = {k: np.empty((ns, n_keep)) for k in ("d", "a")} if keep_coordinates else None
    wx = np.empty((tm.n_w, n_keep))

    def record(j: int) -> None:
        X, Xd, Xdd = solver.X, solver.Xd, solver.Xdd
        u, v, a = X[:ns], Xd[:ns], Xdd[:ns]
        t_hist[j] = solver.t
        hist["d"][:, j], hist["v"][:, j], hist["a"][:, j] = (R @ np.column_stack([u, v, a])).T
        vz["d"][:, j], vz["v"][:, j], vz["a"][:, j] = X[ns:], Xd[ns:], Xdd[ns:]
        kin = system.kinematics(solver.t)
        y, yd, ydd = system.wheel_motion(kin, u, v, a)
        cf[:, j] = system.contact_forces(kin, y, yd, ydd, X[ns:], Xd[ns:])
        wx[:, j] = kin.x
        if coords is not None:
            coords["d"][:, j], coords["a"][:, j] = u, a

    record(0)
    j = 1
    while solver.status == "running":
        msg = solver.step()
        if msg is not None:
            raise SimulationError(f"scenario {scenario.name!r}: {msg}")
        if solver.n_steps % record_every == 0:
            record(j)
            j += 1
    keep = slice(0, j)
    extra = {} if coords is None else {"coordinates": coords["d"][:, keep],
                                       "coordinate_accelerations": coords["a"][:, keep]}
    return Result(
        t=t_hist[keep],
        point_names=tuple(p.name for p in scenario.outputs),
        displacement=hist["d"][:, keep], velocity=hist["v"][:, keep], acceleration=hist["a"][:, keep],
        vehicle_dof_names=tm.z_names,
        vehicle_displacement=vz["d"][:, keep], vehicle_velocity=vz["v"][:, keep], vehicle_acceleration=vz["a"][:, keep],
        wheel_names=tm.wheel_names, wheel_x=wx[:, keep], contact_force=cf[:, keep],
        t_leave=scenario.leave_time(model.deck.length),
        metadata={
            "backend": "reference" if reduced is None else f"reference-reduced-{reduced.kind}-{reduced.n}",
            "integrator": scenario.integrator, "scenario": scenario.name, "dt_s": scenario.dt,
            "speed_m_s": scenario.speed, "n_structure_dofs": ns, "n_vehicle_dofs": tm.n_z, "n_wheels": tm.n_w,
            "n_steps": solver.n_steps, "n_column_solves": system.n_column_solves,
            "wall_time_s": time.perf_counter() - t_wall, **extra,
        },
    )
