"""Which Exudyn mechanism carries a unilateral Hertz wheel–rail contact: accuracy and cost on one wheel.

The problem: a wheel (1 t) under a body (5 t on 1 MN/m) runs at 40 m/s over a rigid rail that
steps down 2 mm (it flies ≈ 8 ms, lands, bounces), F = C_H·δ^{3/2}, C_H = 1e11 N/m^1.5. The
reference is the independent solve_ivp model (scenarios.validation.wheel_flight). Three ways
to put the contact into Exudyn, each in a minimal system of its own (Node1D wheel and body,
a linear CoordinateSpringDamper suspension, the weight as a LoadCoordinate on the wheel):

* ``contact-coordinate``: `ObjectContactCoordinate` (C++ law, ``contactStiffnessExponent`` 1.5)
  between a ground coordinate and the wheel, the rail height in its ``offset`` written by
  the PreStep; Exudyn's discontinuous iteration (active set in a `NodeGenericData`) switches
  contact and flight;
* ``spring-user-function``: `ObjectConnectorCoordinateSpringDamper` with a Python
  ``springForceUserFunction`` returning the Hertz force (Exudyn differentiates it numerically);
* ``generic-ode2``: an `ObjectGenericODE2` on the wheel with a Python force user function and
  its analytic Jacobian — the form `exudyn_models.penalty_contact` uses (it also carries the
  deck rows).

For each: the first flight time and landing force against solve_ivp, Newton iterations per
step, and CPU time per step, at dt = 200, 100 and 50 µs.

    PYTHONPATH=. python benchmarks/bench_contact_mechanisms.py

Measured (Exudyn 1.13.6, 2 shared cores; solve_ivp: flight 8.1199 ms, landing 825.60 kN):

    mechanism              dt [µs]  flight err  landing err  Newton/step  µs/step
    contact-coordinate     200/100/50  aborted at the first landing (t = 33.1 ms)
    spring-user-function   200      -1.28 %     -0.95 %      1.16         9–16
                           100      -0.62 %     -0.23 %      1.10
                            50      -0.31 %     -0.06 %      1.10
    generic-ode2           200      -1.28 %     -0.95 %      1.16         12–15
                           100      -0.62 %     -0.23 %      1.10
                            50      -0.31 %     -0.06 %      1.10

`ObjectContactCoordinate` lifted off correctly but its solve aborted at the landing with
exponent 1.5 and with 1.0 alike, at fixed steps, with adaptive step reduction down to 1e-8 s,
with the default discontinuous iteration (tolerance 1, 5 iterations, ignoreMaxIterations) and
with tolerance 1e3 / 20 iterations (not investigated further). The two Python routes solve the
same equations to the same digits; the costs per step are equal within the noise of a shared
machine (both dominated by one or two Python calls per Newton iteration). Neither needs the
discontinuous iteration: the Hertz law is C¹ at δ = 0, so Newton crosses lift-off and landing in
1.1 iterations per step. The back end takes the generic-ODE2 form: a coordinate spring joins two
scalar coordinates, while the wheel–deck contact acts on all r modal coordinates through G(x(t)),
which would need an extra rail coordinate held by the constraint rows per wheel.
"""

from __future__ import annotations

import time

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from fe_frame.post.wheel_unloading import wheel_contacts
from fe_frame.results import Result
from fe_frame.track.contact import Hertz
from fe_frame.track.joints import RailStep
from fe_frame.vehicles.models import GRAVITY, SprungMass
from scenarios.validation.wheel_flight import wheel_flight

WHEEL = SprungMass(Mv=5000.0, kv=1e6, mw=1000.0)
LAW = Hertz(1e11)
V, T_END = 40.0, 0.1
STEP = RailStep(1.0, -2e-3)
W = (WHEEL.Mv + WHEEL.mw) * GRAVITY
D0 = float(LAW.static_compression(W))


def build(kind: str, dt: float):  # noqa: ANN201
    """(mbs, wheel node, force function of the state) of one mechanism."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    nodes = [mbs.AddNode(eii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.0], initialVelocities=[0.0]))
             for _ in range(2)]
    wheel, body = nodes
    mbs.AddObject(eii.ObjectMass1D(nodeNumber=wheel, mass=WHEEL.mw))
    mbs.AddObject(eii.ObjectMass1D(nodeNumber=body, mass=WHEEL.Mv))
    mw, mb = (mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n, coordinate=0)) for n in nodes)
    mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(markerNumbers=[mw, mb], stiffness=WHEEL.kv))
    mbs.AddLoad(eii.LoadCoordinate(markerNumber=mw, load=-W))
    ground = mbs.AddNode(eii.NodePointGround())
    mg = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    rail = {"r": 0.0}

    def rail_at(t: float) -> float:
        return float(STEP(np.array(V * t), 0))

    if kind == "contact-coordinate":
        data = mbs.AddNode(eii.NodeGenericData(initialCoordinates=[-D0], numberOfDataCoordinates=1))
        # gap = wheel − ground − offset; penetration −gap = δ = δ₀ + r − y.
        obj = mbs.AddObject(eii.ObjectContactCoordinate(markerNumbers=[mg, mw], nodeNumber=data,
                                                        contactStiffness=LAW.coefficient, contactStiffnessExponent=1.5,
                                                        offset=rail["r"] + D0))

        def pre_step(mbs, t):  # noqa: ANN001, ANN202
            mbs.SetObjectParameter(obj, "offset", rail_at(t) + D0)
            return True
    elif kind == "spring-user-function":
        def hertz(mbs, t, item, u, v, k, d, offset):  # noqa: ANN001, ANN202
            delta = -(u - offset)  # u = wheel − ground
            return -LAW.coefficient * max(delta, 0.0) ** 1.5  # force of the connector on its elongation

        obj = mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[mg, mw], stiffness=0.0, offset=rail["r"] + D0, springForceUserFunction=hertz))

        def pre_step(mbs, t):  # noqa: ANN001, ANN202
            mbs.SetObjectParameter(obj, "offset", rail_at(t) + D0)
            return True
    elif kind == "generic-ode2":
        state = {"off": D0}

        def force(mbs, t, item, q, q_t):  # noqa: ANN001, ANN202
            return [LAW.coefficient * max(state["off"] - q[0], 0.0) ** 1.5]

        def jac(mbs, t, item, q, q_t, fq, fv):  # noqa: ANN001, ANN202
            return np.array([[fq * 1.5 * LAW.coefficient * max(state["off"] - q[0], 0.0) ** 0.5]])

        zero = exu.MatrixContainer()
        zero.SetWithDenseMatrix(np.zeros((1, 1)), useDenseMatrix=True)
        mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[wheel], massMatrix=zero, forceUserFunction=force,
                                            jacobianUserFunction=jac))

        def pre_step(mbs, t):  # noqa: ANN001, ANN202
            state["off"] = D0 + rail_at(t)
            return True

    else:
        raise ValueError(kind)
    mbs.SetPreStepUserFunction(pre_step)
    sensors = [mbs.AddSensor(eii.SensorNode(nodeNumber=wheel, storeInternal=True, writeToFile=False,
                                            outputVariableType=exu.OutputVariableType.Coordinates))]
    mbs.Assemble()
    s = exu.SimulationSettings()
    n = int(round(T_END / dt))
    ti = s.timeIntegration
    ti.endTime, ti.numberOfSteps = n * dt, n
    ti.adaptiveStep = False
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = 0.9
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.newton.modifiedNewtonJacUpdatePerStep = True
    s.solution.file.write = False
    s.solution.file.writeInitialValues = True
    s.solution.sensors.writePeriod = 0.5 * dt
    return mbs, s, sensors, n


def contact_force(kind: str, y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The law on the recorded wheel heights (the same law in every mechanism)."""
    return LAW.force(D0 + STEP(V * t, 0) - y)


def run(kind: str, dt: float) -> dict:
    mbs, s, sensors, n = build(kind, dt)
    t0 = time.process_time()
    mbs.SolveDynamic(s)
    cpu = time.process_time() - t0
    data = np.asarray(mbs.GetSensorStoredData(sensors[0]))[: n + 1]
    t, y = data[:, 0], data[:, 1]
    F = contact_force(kind, y, t)
    one = np.zeros((0, t.size))
    r = Result(t=t, point_names=(), displacement=one, velocity=one, acceleration=one, vehicle_dof_names=(),
               vehicle_displacement=one, vehicle_velocity=one, vehicle_acceleration=one, wheel_names=("w",),
               wheel_x=(V * t)[None], contact_force=F[None], t_leave=T_END)
    w = wheel_contacts(r, np.array([W]), 1.5)[0]
    solver = mbs.sys["dynamicSolver"]
    return {"flight": w.flights[0][1] - w.flights[0][0] if w.flights else np.nan,
            "landing": w.landing_forces[0] if w.landing_forces else np.nan,
            "iterations": solver.it.newtonStepsCount / n, "us_per_step": 1e6 * cpu / n}


def main() -> None:
    ref = wheel_flight(WHEEL, LAW, STEP, speed=V, x0=0.0, t_end=T_END, kinks=STEP.kinks())
    t_ref, f_ref = ref.landing[0] - ref.lift_off[0], ref.landing_forces[0]
    print(f"solve_ivp: first flight {t_ref * 1e3:.4f} ms, landing force {f_ref / 1e3:.2f} kN")
    print(f"{'mechanism':<22} {'dt [µs]':>8} {'flight err':>11} {'landing err':>12} {'Newton/step':>12} {'µs/step':>9}")
    for kind in ("contact-coordinate", "spring-user-function", "generic-ode2"):
        for dt in (2e-4, 1e-4, 5e-5):
            try:
                r = run(kind, dt)
            except (exu.ExudynError, RuntimeError, ValueError) as exc:  # a mechanism that fails is reported
                print(f"{kind:<22} {dt * 1e6:8.0f}  failed: {str(exc)[:60]}")
                continue
            print(f"{kind:<22} {dt * 1e6:8.0f} {r['flight'] / t_ref - 1:+11.2%} {r['landing'] / f_ref - 1:+12.2%} "
                  f"{r['iterations']:12.2f} {r['us_per_step']:9.1f}")


if __name__ == "__main__":
    main()
