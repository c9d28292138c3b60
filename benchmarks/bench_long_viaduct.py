"""Benchmark: the cost of a passage per simulated second against the length of the viaduct (1–40 bays).

5 Lou et al. (2005) coaches at 50 m/s over regular viaducts of 25 m bays and 25 m piers (the thesis's
viaduct section, 1 m elements), Rayleigh ζ = 2 %, 2 s of the passage, one output point per bay; the
structure as component modes (one Craig–Bampton substructure per bay, fixed-interface modes up to
30 Hz; `fe_frame.reduction.component_modes`) on the Exudyn back end (`exudyn_models.backend`), at the
largest step dt = 2 ms / k that gives 10 steps per period of the model's highest frequency.

Printed per length: free DOFs, reduced coordinates r, bodies, the step, CPU seconds per simulated
second of `ExudynSystem.run` (the system built beforehand), µs per step, and Exudyn's own timers
(their shares of its total): where the time goes as the viaduct grows. The ratio 40 / 10 bays is the
figure of merit (the target: below 2).

``--window N`` runs each length a second time on the window of the run
(`fe_frame.reduction.viaduct_window.run_window`, ``lead_bays`` = N: the bays the wheels reach plus N each
side, the rest condensed onto the window's edges) and prints its cost, its 40 / 10 ratio and its errors
against the full run, each over its quantity's peak: the peak deflection, the deflection and 30 Hz low-passed
acceleration histories at the points of the bays the wheels reach, the contact forces.

``--moving N`` runs whole passages instead (the train from its entry until its last axle leaves the
deck), each once on the full model and once on the moving window (`exudyn_models.moving_window`,
``lead_bays`` = N), and prints the moving window's cost per simulated second (its system builds
included), where it goes (builds, solves, the rest), its 40 / 10 ratio, and its errors against the
full run over each quantity's peak: the peak deflection, the deflection and 30 Hz low-passed
acceleration histories at every bay (with the bay and the time of the largest), the contact forces and the
train's DOFs. ``--stretch-hz F`` keeps the stretches' fixed-edge modes up to F Hz (default
`fe_frame.reduction.passage_segments.default_stretch_modes_hz`: half the substructures' cut-off with 4 or more
lead bays); ``--stretch-hz 0`` runs static stretches, whose window does not grow with the viaduct, the rest
carried by the whole model's free vibration. ``--trail-bays N`` keeps N bays behind the wheels (default
``lead_bays`` + 2).

CPU time (`time.process_time`), BLAS on one thread, the best of ``--repeat`` runs; the load average
is printed (the machine is shared).

    PYTHONPATH=. python benchmarks/bench_long_viaduct.py [--bays 1,2,5,10,20,40] [--repeat 1] [--window 4]
    PYTHONPATH=. python benchmarks/bench_long_viaduct.py --moving 4 [--bays 2,5,10,20,40] [--stretch-hz 0]
        [--trail-bays 6] [--segment-bays 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import time

import numpy as np
from threadpoolctl import threadpool_limits

from exudyn_models.backend import ExudynSystem
from exudyn_models.moving_window import MovingWindow
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import VIADUCT_SECTION
from fe_frame.post.filters import lowpass
from fe_frame.reduction.component_modes import component_modes
from fe_frame.reduction.viaduct_window import reached_components, run_window
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import PlaneFrame
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train

DAMPING = Rayleigh(0.02)
#: Exudyn timers shown, in this order (the rest are folded into "other").
#: EN 1990 low-pass of deck accelerations [Hz]: max(30 Hz, 1.5 f1, f3) is 30 Hz on these viaducts.
F_EN_HZ = 30.0
TIMERS = ("factorization", "totalJacobian", "reactionForces", "AERHS", "ODE2RHS", "python", "writeSolution")


def _timed(system: ExudynSystem | MovingWindow, repeat: int):  # noqa: ANN202
    best, res = math.inf, None
    for _ in range(repeat):
        t = time.process_time()
        res = system.run(timers=True)
        best = min(best, time.process_time() - t)
    return best, res


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    """max |a − b| over the peak |b| [-]."""
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def _worst(a: np.ndarray, b: np.ndarray, dt: float) -> str:
    """max |a − b| over the peak |b| of histories (n_points, n_t), with the bay and the time where it is largest."""
    d = np.abs(a - b)
    bay, k = np.unravel_index(int(np.argmax(d)), d.shape)
    return f"{d.max() / max(np.abs(b).max(), 1e-300):.1e} (bay {bay + 1}, t {k * dt:.2f} s)"


def _passage_errors(moving, full, dt: float) -> str:  # noqa: ANN001
    """The moving window's errors against the full run over each quantity's peak, at every bay."""
    peak = np.abs(full.displacement).max()
    a_full, a_mov = (lowpass(r.acceleration, dt, F_EN_HZ) for r in (full, moving))
    dofs = max(_relative(moving.vehicle_displacement[i], full.vehicle_displacement[i])
               for i in range(full.vehicle_displacement.shape[0]))
    return (f"peak w {abs(np.abs(moving.displacement).max() - peak) / peak:.1e}, "
            f"w {_worst(moving.displacement, full.displacement, dt)}, "
            f"a{F_EN_HZ:g}Hz {_worst(a_mov, a_full, dt)}, "
            f"contact {_relative(moving.contact_force, full.contact_force):.1e}, train DOFs {dofs:.1e}")


def _errors(win, full, reached: np.ndarray, dt: float) -> str:  # noqa: ANN001
    """The windowed run's errors against the full one, over each quantity's peak."""
    w_full, w_win = full.displacement[reached], win.displacement[reached]
    a_full, a_win = (lowpass(r.acceleration[reached], dt, F_EN_HZ) for r in (full, win))
    peak = np.abs(full.displacement).max()
    return (f"peak w {abs(np.abs(win.displacement).max() - peak) / peak:.1e}, "
            f"w {np.abs(w_win - w_full).max() / np.abs(w_full).max():.1e}, "
            f"a{F_EN_HZ:g}Hz {np.abs(a_win - a_full).max() / np.abs(a_full).max():.1e}, "
            f"contact {np.abs(win.contact_force - full.contact_force).max() / np.abs(full.contact_force).max():.1e}")


def run(bays: int, repeat: int, window: int | None = None, moving: int | None = None,
        moving_options: dict | None = None) -> tuple[float, dict]:
    structure = PlaneFrame.regular(bays=bays, storeys=1, bay_length=25.0, storey_height=25.0,
                                   section=VIADUCT_SECTION, element_size=1.0)
    model = StructureModel.build(structure, DAMPING, n_modes=2)
    cms = component_modes(model, max_frequency_hz=30.0)
    f_top = float(cms.reduced.omega.max()) / (2 * np.pi)
    dt = 0.002 / max(1, math.ceil(0.002 * 10.0 * f_top * (1 + 1e-9)))
    L = model.deck.length
    points = tuple(OutputPoint(f"bay{i + 1}", deck_x=(i + 0.5) * L / bays) for i in range(bays))
    sc = Scenario(structure, Train.of(vehicle_by_name("lou2005_coach"), 5), speed=50.0, dt=dt, damping=DAMPING,
                  outputs=points, t_end=None if moving is not None else 2.0, name=f"{bays} bays")
    system = ExudynSystem(sc, model=model, substructures=cms)
    best, res = _timed(system, repeat)
    timers = res.metadata.extras.exudyn_timers_s
    info = {"dofs": model.system.dofs.n_free, "r": cms.reduced.n, "bodies": system.structure.n_bodies, "dt": dt,
            "steps": res.metadata.n_steps, "timers": timers, "simulated": float(res.t[-1])}
    if moving is not None and bays > 1:
        runner = MovingWindow(sc, cms, model=model, lead_bays=moving, **(moving_options or {}))
        t_m, res_m = _timed(runner, repeat)
        ex = res_m.metadata.extras
        info["moving"] = (t_m, len(ex.segments), ex.max_unknowns, ex.build_cpu_s, ex.solve_cpu_s, ex.rest_cpu_s,
                          _passage_errors(res_m, res, dt), ex.exudyn_timers_s)
    if window is not None:
        lo, hi = reached_components(cms, sc)
        reached = np.arange(lo, hi + 1)  # the points of the bays the wheels reach; the others are refused
        sc_w = dataclasses.replace(sc, outputs=tuple(points[i] for i in reached))
        win_system = ExudynSystem(sc_w, model=model, substructures=run_window(model, cms, sc_w, lead_bays=window))
        t_w, res_w = _timed(win_system, repeat)
        info["window"] = (t_w, win_system.reduced.n, win_system.structure.n_bodies, _errors(res_w, res, reached, dt))
    return best, info


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bays", default="1,2,5,10,20,40")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--window", type=int, default=None, help="also run the window of each run, lead_bays = N")
    ap.add_argument("--moving", type=int, default=None,
                    help="whole passages, also on the moving window with lead_bays = N")
    ap.add_argument("--segment-bays", type=int, default=None, help="moving window: bays advanced per segment")
    ap.add_argument("--trail-bays", type=int, default=None, help="moving window: bays kept behind those reached")
    ap.add_argument("--stretch-hz", type=float, default=None, help="moving window: stretch modes up to [Hz]")
    args = ap.parse_args()
    moving_options = {k: v for k, v in (("segment_bays", args.segment_bays), ("stretch_modes_hz", args.stretch_hz),
                                        ("trail_bays", args.trail_bays)) if v is not None}
    threadpool_limits(1)
    print(f"load average {os.getloadavg()[0]:.2f}")
    print(f"{'bays':>4} {'DOFs':>6} {'r':>5} {'bodies':>6} {'dt':>7} {'s/sim s':>8} {'µs/step':>8}   Exudyn timers "
          f"(share of their total): " + ", ".join(TIMERS))
    cost, cost_w, cost_m = {}, {}, {}
    for bays in (int(b) for b in args.bays.split(",")):
        t, info = run(bays, args.repeat, args.window, args.moving, moving_options)
        span = info["simulated"]
        cost[bays] = t / span
        tm = info["timers"]
        total = max(tm.get("total", 0.0), 1e-12)
        shares = " ".join(f"{tm.get(k, 0.0) / total:5.0%}" for k in TIMERS)
        print(f"{bays:>4} {info['dofs']:>6} {info['r']:>5} {info['bodies']:>6} {info['dt']:7.4f} {t / span:8.3f} "
              f"{t / info['steps'] * 1e6:8.0f}   {shares}")
        if "window" in info:
            t_w, r_w, bodies_w, errors = info["window"]
            cost_w[bays] = t_w / 2.0
            print(f"{'':>4} {'window':>6} {r_w:>5} {bodies_w:>6} {'':>7} {t_w / 2.0:8.3f} "
                  f"{t_w / info['steps'] * 1e6:8.0f}   against the full run: {errors}")
        if "moving" in info:
            t_m, n_seg, n_unk, build, solve, rest, errors, tm_m = info["moving"]
            cost_m[bays] = t_m / span
            total_m = max(tm_m.get("total", 0.0), 1e-12)
            shares_m = " ".join(f"{tm_m.get(k, 0.0) / total_m:5.0%}" for k in TIMERS)
            print(f"{'':>4} {'moving':>6} {n_unk:>5} {n_seg:>6} {'':>7} {t_m / span:8.3f} "
                  f"{t_m / info['steps'] * 1e6:8.0f}   {shares_m}\n{'':>13}({span:.1f} s simulated; max unknowns, "
                  f"segments; CPU: builds {build:.1f} s, solves {solve:.1f} s, rest {rest:.1f} s)\n{'':>13}"
                  f"against the full run: {errors}")
    if 10 in cost and 40 in cost:
        print(f"cost per simulated second, 40 / 10 bays: {cost[40] / cost[10]:.2f}")
        if cost_w:
            print(f"with the window (lead_bays = {args.window}): {cost_w[40] / cost_w[10]:.2f}")
        if cost_m:
            print(f"with the moving window (lead_bays = {args.moving}): {cost_m[40] / cost_m[10]:.2f}")
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
