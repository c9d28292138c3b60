"""Benchmark: the Exudyn back end's speed, four parts printed in one run.

1. Overhead per step. The back end (`ExudynSystem`, its one-matrix train) against a *bare*
   Exudyn model of the same equations built here with plain Exudyn calls: the same reduced
   M, K, D as one body, the same train matrices as one body, one connector whose ``scalingMarker0`` a
   PreStep copies from rows computed before the run, no re-seating, no result
   post-processing. One 10-DOF coach (Lou et al. 2005) on the 32 m Table 3.3 beam with
   5 and 10 modes, and 5 coaches. Printed: µs per step of each, their ratio, and how far
   the two agree (deck deflection peak; contact force, which differs where the back end
   re-seats at the deck ends).
2. Reference / Exudyn (multibody train) at equal accuracy. 5 coaches at 50 m/s over the thesis 3-bay
   viaduct (5 m elements) and the 20-bay frame of 25 m members with 1 m elements. The
   full-FE reference runs once; Exudyn runs a ladder of global-mode counts and of
   component-mode models (one Craig–Bampton substructure per bay, fixed-interface modes
   up to a cut-off). "Equal accuracy": peak deck deflection, car-body displacement and
   car-body acceleration within 0.5 % of the reference's. A CMS model's interface
   constraint modes have high Ritz frequencies; it runs at the largest dt/k the
   one-mode-per-10-steps rule admits (printed); global-mode models are also run at 2 and 4
   times the reference's dt where their highest mode and the deck elements allow it (equal
   accuracy is judged on the peaks, not on the step). Times: the passage (``run``), and
   separately the build (eigensolution or CMS reduction + the Exudyn system); the fastest model at
   equal accuracy is run again with the one-matrix train.
3. Scaling with the viaduct's length. Time per simulated second (2 s of a 5-coach passage)
   against the number of bays, 1–40, 1 m elements, CMS with modes ≤ 30 Hz per bay.
4. The train models. The multibody train (every vehicle built from its layout in Exudyn items,
   the default) against the one-matrix train (the reference's stacked matrices as one body) on
   the thesis 3-bay viaduct with 25 modes, dt = 2 ms, 1 and 5 Lou et al. coaches: CPU µs per
   step of ``SolveDynamic`` (the two systems built once, run alternately, the best of
   ``--repeat`` + 2 runs each), their ratio, the whole ``run()`` of each, Exudyn's CPU timers
   per step of one more run of each (where the extra time goes; the timers add their own
   overhead), and the largest difference of the two on the deck deflection and the car-body
   displacement (relative to the peak).

Times are CPU times of this process (`time.process_time`; everything here runs on one
thread), the best of ``--repeat`` runs: on the shared machine wall times varied 2–4× with
the other users' load. BLAS is limited to one
thread (threadpoolctl): on a shared 2-core machine multi-threaded BLAS made a 225 × 225
eigenproblem 20× slower, which would distort every ratio.

    PYTHONPATH=. python benchmarks/bench_exudyn_speed.py [--quick] [--parts 1,2,3,4] [--repeat 3]

The load average of the machine is printed with every part (times on a shared machine are only
comparable within one part).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import time

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

from exudyn_models.backend import ExudynSystem
from exudyn_models.settings import simulation_settings
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.modal import solve_modes
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.reduced_model import modal_reduction
from fe_frame.fem.structure_library import VIADUCT_SECTION, structure_by_name
from fe_frame.reduction.component_modes import component_modes
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.structure.frames import PlaneFrame
from fe_frame.time_grid import step_times
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train, train_matrices
from fe_frame.vehicles.wheel_kinematics import WheelKinematics

SPEED = 50.0  # m/s
DAMPING = Rayleigh(0.02)
TOLERANCE = 0.005
EQUAL_ACCURACY = ("deck deflection", "car-body displacement", "car-body acceleration")


# --- 1. the bare model -----------------------------------------------------------------


def _mc(A: np.ndarray) -> exu.MatrixContainer:
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrix(sp.csr_matrix(A), useDenseMatrix=False)
    return mc


def bare_run(sc: Scenario, model: StructureModel, n_modes: int, n: int, n_unknowns: int) -> tuple[float, np.ndarray]:
    """The same equations in plain Exudyn; returns (seconds of SolveDynamic, deck-point deflections (p, n+1))."""
    red = model.reduced(n_modes)
    tm = train_matrices(sc.train)
    r, nz, nw = red.n, tm.n_z, tm.n_w
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()

    def zero(k: int):  # noqa: ANN202
        z = _mc(np.zeros((k, k)))
        return lambda mbs, t, i, q, qt, f0, f1: z

    nq = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * r, initialCoordinates=[0.0] * r,
                                         initialCoordinates_t=[0.0] * r, numberOfODE2Coordinates=r))
    mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[nq], massMatrix=_mc(red.M), stiffnessMatrix=_mc(red.K),
                                        dampingMatrix=_mc(np.diag(np.diag(red.D))), jacobianUserFunction=zero(r)))
    nzn = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * nz, initialCoordinates=[0.0] * nz,
                                          initialCoordinates_t=[0.0] * nz, numberOfODE2Coordinates=nz))
    nwn = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * nw, initialCoordinates=[0.0] * nw,
                                          initialCoordinates_t=[0.0] * nw, numberOfODE2Coordinates=nw))
    M = sp.block_diag([tm.Mzz, np.diag(tm.m_w)]).toarray()
    K = np.block([[tm.Kzz, tm.Kwz.T], [tm.Kwz, np.diag(tm.k_w)]])
    C = np.block([[tm.Czz, tm.Cwz.T], [tm.Cwz, np.diag(tm.c_w)]])
    mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[nzn, nwn], massMatrix=_mc(M), stiffnessMatrix=_mc(K),
                                        dampingMatrix=_mc(C), forceVector=np.r_[np.zeros(nz), -tm.static_loads],
                                        jacobianUserFunction=zero(nz + nw)))
    mq = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=nq))
    mw = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=nwn))
    # Rows of every step before the run: G(x_i(t_k)) on the deck, 0 off it.
    wheels = WheelKinematics(model.deck, sc.motion, tm.wheel_s).block(step_times(n, sc.dt), derivatives=0)
    G = np.zeros(wheels.x.shape + (r,))
    G[wheels.on] = red.rows(wheels.points)[0]
    con = mbs.AddObject(eii.ObjectConnectorCoordinateVector(markerNumbers=[mq, mw], scalingMarker0=G[0],
                                                            scalingMarker1=np.eye(nw), offset=np.zeros(nw)))
    dt = sc.dt

    def pre_step(mbs, t):  # noqa: ANN001, ANN202
        mbs.SetObjectParameter(con, "scalingMarker0", G[int(round(t / dt))])
        return True

    mbs.SetPreStepUserFunction(pre_step)
    sensor = mbs.AddSensor(eii.SensorNode(nodeNumber=nq, outputVariableType=exu.OutputVariableType.Coordinates,
                                          storeInternal=True, writeToFile=False))
    mbs.Assemble()
    s = simulation_settings(n, dt, 1, spectral_radius=0.9, jacobian_per_step=True, n_unknowns=n_unknowns)
    t0 = time.process_time()
    mbs.SolveDynamic(s)
    wall = time.process_time() - t0
    q = np.asarray(mbs.GetSensorStoredData(sensor))[:, 1:].T
    R = np.asarray(model.output_matrix(sc.outputs) @ red.basis)
    return wall, R @ q


def load_average() -> str:
    return "load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def overhead(quick: bool) -> None:
    print("\n== 1. back end (one-matrix train) vs a bare Exudyn model of the same equations (µs per step, best of 3; "
          f"{load_average()})")
    structure = structure_by_name("lou_beam")
    model = StructureModel.build(structure, DAMPING, n_modes=12)
    points = tuple(OutputPoint(f"p{i}", deck_x=x) for i, x in enumerate((8.0, 16.0, 24.0)))
    print(f"  {'case':<33} {'bare':>8} {'solve':>9} {'ratio':>6} {'run':>9} {'ratio':>6}   peak deflection Δ")
    for coaches, n_modes in ((1, 5), (1, 10), (5, 10)):
        t_end = 1.0 if quick else None
        f_max = float(model.reduced(n_modes).omega.max()) / (2 * np.pi)
        dt = 0.001 / math.ceil(0.001 * 10.0 * f_max)  # 10 steps per period of the highest mode
        sc = Scenario(structure, Train.of(vehicle_by_name("lou2005_coach"), coaches), speed=SPEED, dt=dt,
                      damping=DAMPING, outputs=points, t_end=t_end, name="overhead")
        sweep = ExudynSystem(sc, model=model, n_modes=n_modes, train_model="one-matrix")
        sweep.run()
        best_b, best_e, best_s = math.inf, math.inf, math.inf
        for _ in range(3):
            t0 = time.process_time()
            res = sweep.run()
            best_e = min(best_e, time.process_time() - t0)
            best_s = min(best_s, res.metadata.extras.solve_cpu_s)
            n = res.metadata.n_steps
            wall, w = bare_run(sc, model, n_modes, n, res.metadata.extras.n_unknowns)
            best_b = min(best_b, wall)
        diff = np.max(np.abs(w - res.displacement)) / np.max(np.abs(res.displacement))
        print(f"  {coaches} coach(es), {n_modes:>2} modes, dt {dt * 1e3:.2g} ms {best_b / n * 1e6:8.1f} "
              f"{best_s / n * 1e6:9.1f} {best_s / best_b:6.2f} {best_e / n * 1e6:9.1f} {best_e / best_b:6.2f}   "
              f"{diff:.1e} of the peak, {res.metadata.extras.contact.n_reseats} re-seats")
    print("  (solve: SolveDynamic of each; run: the back end's whole run() incl. set-up, rows and the Result)")


# --- 2. equal accuracy -----------------------------------------------------------------


def twenty_bay(bays: int = 20, element: float = 1.0) -> PlaneFrame:
    return PlaneFrame.regular(bays=bays, storeys=1, bay_length=25.0, storey_height=25.0, section=VIADUCT_SECTION,
                              element_size=element)


def scenario(structure, model: StructureModel, coaches: int, dt: float, t_end: float | None,  # noqa: ANN001
             train_model: str = "multibody") -> Scenario:
    L = model.deck.length
    bays = max(1, int(round(L / 25.0)))
    points = tuple(OutputPoint(f"bay{i + 1}", deck_x=(i + 0.5) * L / bays) for i in range(bays))
    return Scenario(structure, Train.of(vehicle_by_name("lou2005_coach"), coaches), speed=SPEED, dt=dt,
                    damping=DAMPING, outputs=points, t_end=t_end, name="speed", train_model=train_model)


def peaks(r: Result) -> dict[str, float]:
    body = [i for i, n in enumerate(r.vehicle_dof_names) if n.endswith(".body.y")]
    return {"deck deflection": float(np.max(np.abs(r.displacement))),
            "car-body displacement": float(np.max(np.abs(r.vehicle_displacement[body]))),
            "car-body acceleration": float(np.max(np.abs(r.vehicle_acceleration[body])))}


def cms_dt(dt: float, cms) -> float:  # noqa: ANN001
    """The largest dt/k (k integer) that resolves the CMS model's highest frequency with 10 steps."""
    f = float(cms.reduced.omega.max()) / (2 * np.pi)
    return dt / max(1, math.ceil(dt * 10.0 * f * (1 + 1e-9)))


def best_of(repeat: int, fn):  # noqa: ANN001, ANN201
    """(best CPU time [s], last result) of ``repeat`` calls of ``fn``."""
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t0)
    return best, out


def equal_accuracy(label: str, structure, dt: float, t_end: float | None, ladder: list[int],  # noqa: ANN001
                   cuts: list[float], repeat: int) -> None:
    model = StructureModel.build(structure, DAMPING, n_modes=max(ladder) + 5)
    sc = scenario(structure, model, 5, dt, t_end)
    print(f"\n== 2. {label}: {model.system.dofs.n_free} DOFs, 5 coaches at {SPEED} m/s, dt = {dt} s "
          f"(multibody train; {load_average()})")
    t_ref, ref = best_of(repeat, lambda: run_reference(sc, model=model))
    p_ref = peaks(ref)
    print(f"  reference (full FE): {t_ref:.2f} s, {ref.metadata.n_steps} steps")
    print(f"  {'model':<26} {'r':>4} {'dt':>7} {'build':>7} {'run':>7} {'ref/run':>8} {'ref/(b+r)':>9}  "
          + "  ".join(f"{k[:21]:>21}" for k in EQUAL_ACCURACY))
    found = {}

    def report(kind: str, name: str, make) -> None:  # noqa: ANN001
        t0 = time.process_time()
        sweep, dt_run = make()
        t_build = time.process_time() - t0
        t_run, res = best_of(repeat, lambda: sweep.run(dt=dt_run, timers=True))
        err = {k: abs(v / p_ref[k] - 1) for k, v in peaks(res).items()}
        ok = all(e <= TOLERANCE for e in err.values())
        if ok and (kind not in found or t_run < found[kind][1]):  # the fastest at equal accuracy
            found[kind] = (name, t_run, t_build, res, sweep, dt_run)
        print(f"  {name:<26} {sweep.reduced.n:>4} {dt_run:7.5f} {t_build:6.2f}s {t_run:6.2f}s {t_ref / t_run:7.2f}x "
              f"{t_ref / (t_build + t_run):8.2f}x  "
              + "  ".join(f"{err[k]:>20.3%}{' ' if err[k] <= TOLERANCE else '*'}" for k in EQUAL_ACCURACY))

    def global_modes(n: int, k: int):  # noqa: ANN202
        # The build includes the eigensolution (the reference needs none), at dt·k when the modes allow it.
        red = modal_reduction(model.system, model.deck, solve_modes(model.system, n), np.arange(n), model.damping)
        return ExudynSystem(scenario(structure, model, 5, k * dt, t_end), model=model, reduced=red), k * dt

    for n in ladder:
        f_max = float(model.modes.omega[n - 1]) / (2 * np.pi)
        for k in (1, 2, 4):
            if k == 1 or (10 * f_max * k * dt <= 1 and SPEED * k * dt <= model.min_deck_element()):
                report("modes", f"{n} global modes, dt×{k}", lambda n=n, k=k: global_modes(n, k))
    def cms_model(f: float, bodies: bool):  # noqa: ANN202
        cms = component_modes(model, max_frequency_hz=f)
        d = cms_dt(dt, cms)
        kw = {"substructures": cms} if bodies else {"reduced": cms.reduced}
        return ExudynSystem(scenario(structure, model, 5, d, t_end), model=model, **kw), d

    for f in cuts:
        report("CMS", f"CMS per bay, ≤ {f:g} Hz", lambda f=f: cms_model(f, True))
        report("CMS as one body", f"CMS ≤ {f:g} Hz, one body", lambda f=f: cms_model(f, False))
    for kind, (name, t_run, t_build, res, sweep, dt_run) in found.items():
        m, x = res.metadata, res.metadata.extras
        ex = x.exudyn_timers_s
        print(f"  => equal accuracy with {kind}: {name}: reference/Exudyn = {t_ref / t_run:.2f} (run), "
              f"{t_ref / (t_run + t_build):.2f} (build + run); {t_run / m.n_steps * 1e6:.0f} µs/step, "
              f"{x.n_unknowns} unknowns, {x.newton_iterations / m.n_steps:.2f} Newton it./step, "
              f"{x.contact.n_reseats} re-seats ({x.contact.python_s['reseat']:.2f} s)"
              + (", Exudyn timers [µs/step] " + ", ".join(f"{k} {v / m.n_steps * 1e6:.0f}" for k, v in ex.items()
                                                        if v > 0) if ex else ""))
        # The same structure model with the one-matrix train (the reference's matrices as one body).
        body = {"substructures": sweep.substructures} if sweep.substructures is not None else {"reduced": sweep.reduced}
        one = ExudynSystem(dataclasses.replace(sweep.template, train_model="one-matrix"), model=model, **body)
        t_one, _ = best_of(repeat, lambda one=one, dt_run=dt_run: one.run(dt=dt_run))
        print(f"     the same with the one-matrix train: reference/Exudyn = {t_ref / t_one:.2f} (run), "
              f"multibody/one-matrix = {t_run / t_one:.2f}")
    if not found:
        print("  no model of the ladders reached equal accuracy (* marks metrics outside 0.5 %)")


# --- 3. scaling with the number of bays --------------------------------------------------


def scaling(quick: bool, repeat: int) -> None:
    print("\n== 3. time per simulated second vs number of bays (5 coaches, 1 m elements, CMS ≤ 30 Hz per bay; "
          f"{load_average()})")
    print(f"  {'bays':>4} {'DOFs':>6} {'r':>5} {'bodies':>6} {'coupled':>7} {'dt':>7} {'s per sim. s':>12} "
          f"{'µs/step':>8} {'build':>7}")
    for bays in ((1, 2, 5, 10) if quick else (1, 2, 5, 10, 20, 40)):
        structure = twenty_bay(bays)
        t0 = time.process_time()
        model = StructureModel.build(structure, DAMPING, n_modes=2)
        cms = component_modes(model, max_frequency_hz=30.0)
        dt = cms_dt(0.002, cms)
        sc = scenario(structure, model, 5, dt, 2.0)
        sweep = ExudynSystem(sc, model=model, substructures=cms)
        t_build = time.process_time() - t0
        t, res = best_of(repeat, sweep.run)
        n = res.metadata.n_steps
        coupled = max(c.size for c in sweep.structure.body_coords)
        print(f"  {bays:>4} {model.system.dofs.n_free:>6} {cms.reduced.n:>5} {sweep.structure.n_bodies:>6} "
              f"{coupled:>7} {dt:7.4f} {t / 2.0:12.2f} {t / n * 1e6:8.0f} {t_build:6.1f}s")


# --- 4. the train models ----------------------------------------------------------------------


def train_models(quick: bool, repeat: int) -> None:
    print(f"\n== 4. multibody vs one-matrix train, thesis 3-bay viaduct, 25 modes, dt = 2 ms ({load_average()})")
    structure = structure_by_name("table_4_2_viaduct_3_bay")
    model = StructureModel.build(structure, DAMPING, n_modes=30)
    print(f"  {'coaches':>7} {'one-matrix':>10} {'multibody':>10} {'ratio':>6} {'run ratio':>9} {'unknowns':>9}  "
          "deck / car-body difference")
    for coaches in (1, 5):
        sc = scenario(structure, model, coaches, 0.002, 3.0 if quick else None)
        systems = {m: ExudynSystem(sc, model=model, n_modes=25, train_model=m) for m in ("one-matrix", "multibody")}
        solve = {m: math.inf for m in systems}
        whole = {m: math.inf for m in systems}
        last = {}
        for _ in range(repeat + 2):  # alternately, so that both see the same load
            for m, system in systems.items():
                t0 = time.process_time()
                last[m] = system.run()
                whole[m] = min(whole[m], time.process_time() - t0)
                solve[m] = min(solve[m], last[m].metadata.extras.solve_cpu_s)
        n = last["multibody"].metadata.n_steps
        a, b = last["multibody"], last["one-matrix"]
        body = [i for i, name in enumerate(b.vehicle_dof_names) if name.endswith(".body.y")]
        d_deck = np.max(np.abs(a.displacement - b.displacement)) / np.max(np.abs(b.displacement))
        d_body = (np.max(np.abs(a.vehicle_displacement[body] - b.vehicle_displacement[body]))
                  / np.max(np.abs(b.vehicle_displacement[body])))
        print(f"  {coaches:>7} {solve['one-matrix'] / n * 1e6:9.1f}µ {solve['multibody'] / n * 1e6:9.1f}µ "
              f"{solve['multibody'] / solve['one-matrix']:6.2f} {whole['multibody'] / whole['one-matrix']:9.2f} "
              f"{b.metadata.extras.n_unknowns:>4}/{a.metadata.extras.n_unknowns:<4}  {d_deck:.1e} / {d_body:.1e}")
        for m, system in systems.items():
            ex = system.run(timers=True).metadata.extras.exudyn_timers_s
            print(f"      {m:<10} timers [µs/step]: " + ", ".join(f"{k} {v / n * 1e6:.1f}" for k, v in ex.items()
                                                                 if v > 0 and k != "total"))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="shorter runs (first 3 s of each passage, fewer bays)")
    ap.add_argument("--parts", default="1,2,3,4", help="which parts to run, e.g. 1,3")
    ap.add_argument("--repeat", type=int, default=3, help="runs per timing of parts 2 and 3 (the best is kept)")
    args = ap.parse_args(argv)
    parts = {int(p) for p in args.parts.split(",")}
    t_end = 3.0 if args.quick else None
    with threadpool_limits(1):
        if 1 in parts:
            overhead(args.quick)
        if 2 in parts:
            equal_accuracy("thesis 3-bay viaduct, 5 m elements", structure_by_name("table_4_2_viaduct_3_bay"),
                           0.002, t_end, [20, 25, 30, 40], [30.0, 45.0], args.repeat)
            equal_accuracy("20-bay frame, 1 m elements", twenty_bay(), 0.002, t_end, [100, 150], [30.0],
                           args.repeat)
        if 3 in parts:
            scaling(args.quick, args.repeat)
        if 4 in parts:
            train_models(args.quick, args.repeat)


if __name__ == "__main__":
    main()
