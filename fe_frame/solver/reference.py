"""The reference back end: direct Newmark / Wilson-θ integration of the full coupled FE system."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from fe_frame.backend import check_run_arguments, finish, refuse_window
from fe_frame.errors import SimulationError, UnsupportedScenarioError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.results import Result
from fe_frame.run_metadata import RunMetadata
from fe_frame.scenario import Scenario, check_element_crossing, check_time_step
from fe_frame.solver.coupled import CoupledSystem
from fe_frame.solver.integrators import INTEGRATORS
from fe_frame.solver.structure_operator import FullStructure, ReducedStructure
from fe_frame.vehicles.longitudinal import refuse_train_dynamics
from fe_frame.vehicles.plugin import refuse_plugins
from fe_frame.vehicles.train import train_matrices


@dataclass(frozen=True)
class ReferenceExtras:
    """The reference back end's own metadata (`fe_frame.run_metadata.RunMetadata.extras`).

    Attributes
    ----------
    n_column_solves : int
        Solves of the structure for the wheels' deck columns (`CoupledSystem.n_column_solves`).
    coordinates, coordinate_accelerations : ndarray, shape (n_structure_dofs, n_t), or None
        The structure's own coordinates and their accelerations at the kept steps, with
        ``keep_coordinates`` (`run_reference`); not written to summary.json.
    """

    n_column_solves: int
    coordinates: np.ndarray | None = None
    coordinate_accelerations: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"n_column_solves": self.n_column_solves}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> ReferenceExtras:
        return cls(int(values["n_column_solves"]))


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
        the full model, as ``metadata.extras.coordinates`` and their accelerations as
        ``metadata.extras.coordinate_accelerations``, shape (n_structure_dofs, n_t) each [m, rad
        or the basis's units; per s²]. For modal contributions, which points cannot give.

    Returns
    -------
    Result
        Its metadata's ``extras`` a `ReferenceExtras`, its plausibility checked (`fe_frame.backend.finish`).

    Raises
    ------
    SimulationError
        If a step fails or the result is implausible beyond any linear model.
    UnsupportedScenarioError
        For a contact law other than the constraint, or a vehicle an Exudyn plug-in builds.
    """
    check_run_arguments(scenario, model)
    refuse_window(scenario, "reference")
    t_wall = time.perf_counter()
    refuse_plugins(train_matrices(scenario.train), f"Scenario {scenario.name!r}")
    refuse_train_dynamics(scenario.longitudinal, f"Scenario {scenario.name!r}")
    if scenario.contact.model != "constraint":
        # The reference is the linear check where wheels stay on: a free wheel on a contact
        # spring (and a unilateral one above all) is the Exudyn back end's.
        raise UnsupportedScenarioError(
            f"Scenario {scenario.name!r}: contact model {scenario.contact.model!r} is not run by the reference back "
            "end, which holds every wheel on the rail (contact model 'constraint'); run it on the exudyn back end "
            "(vsi run --backend exudyn)"
        )
    if model is None:
        model = StructureModel.build(scenario.structure, scenario.damping)
    check_element_crossing(scenario, model.min_deck_element())
    if reduced is not None:
        check_time_step(scenario.dt, reduced.step_frequency_hz, "the highest mode kept")
        op = ReducedStructure(reduced)
        basis = reduced.basis
    else:
        op = FullStructure(model.system.M, model.system.K, model.damping, model.deck)
        basis = None
    tm = train_matrices(scenario.train)
    system = CoupledSystem(op, tm, scenario.motion, scenario.irregularity, scenario.longitudinal_loads(model.deck))
    t_end = scenario.duration(model.deck.length)
    n = system.n
    # Vehicle wheels on the deck at t = 0 start on its static deflection (CoupledSystem.initial_state).
    X0 = system.initial_state(0.0)
    solver = INTEGRATORS[scenario.integrator](system, 0.0, X0, np.zeros(n), t_end, scenario.dt)

    R = model.output_matrix(scenario.outputs)
    RF = model.force_matrix(scenario.member_forces)  # member end forces, linear in u
    if basis is not None:
        R, RF = np.asarray(R @ basis), np.asarray(RF @ basis)
    ns = system.n_s
    n_keep = solver.n_total // record_every + 1
    t_hist = np.empty(n_keep)
    hist = {k: np.empty((R.shape[0], n_keep)) for k in ("d", "v", "a")}
    vz = {k: np.empty((tm.n_z, n_keep)) for k in ("d", "v", "a")}
    cf = np.empty((tm.n_w, n_keep))
    mf = np.empty((RF.shape[0], n_keep))
    coords = {k: np.empty((ns, n_keep)) for k in ("d", "a")} if keep_coordinates else None
    wx = np.empty((tm.n_w, n_keep))

    def record(j: int) -> None:
        X, Xd, Xdd = solver.X, solver.Xd, solver.Xdd
        u, v, a = X[:ns], Xd[:ns], Xdd[:ns]
        t_hist[j] = solver.t
        hist["d"][:, j], hist["v"][:, j], hist["a"][:, j] = (R @ np.column_stack([u, v, a])).T
        mf[:, j] = RF @ u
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
    extras = ReferenceExtras(system.n_column_solves, *((None, None) if coords is None else
                                                        (coords["d"][:, keep], coords["a"][:, keep])))
    result = Result(
        t=t_hist[keep],
        point_names=tuple(p.name for p in scenario.outputs),
        displacement=hist["d"][:, keep], velocity=hist["v"][:, keep], acceleration=hist["a"][:, keep],
        vehicle_dof_names=tm.z_names,
        vehicle_displacement=vz["d"][:, keep], vehicle_velocity=vz["v"][:, keep], vehicle_acceleration=vz["a"][:, keep],
        wheel_names=tm.wheel_names, wheel_x=wx[:, keep], contact_force=cf[:, keep],
        t_leave=scenario.leave_time(model.deck.length),
        force_names=tuple(f.name for f in scenario.member_forces), member_force=mf[:, keep],
        metadata=RunMetadata(
            backend="reference" if reduced is None else f"reference-reduced-{reduced.kind}-{reduced.n}",
            scenario=scenario.name, integrator=scenario.integrator, dt_s=scenario.dt, speed_m_s=scenario.speed,
            n_structure_dofs=ns, n_vehicle_dofs=tm.n_z, n_wheels=tm.n_w, n_steps=solver.n_steps,
            wall_time_s=time.perf_counter() - t_wall, contact_model=scenario.contact.model, extras=extras,
        ),
    )
    return finish(result, scenario, model, reduced)


class ReferenceBackend:
    """The reference back end in the registry (`scenarios.backends`): `run_reference`."""

    name = "reference"
    run = staticmethod(run_reference)
