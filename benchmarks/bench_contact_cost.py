"""Cost per passage of Hertz contact against the constraint model at the same accuracy (target: at most 2×).

Case: the thesis's §4.2 passage, five 10-DOF coaches over the 3-bay viaduct at 50 m/s
(built-in scenario ``coaches_3_bay_viaduct``: Rayleigh 2 %, 20 modes, 3 s free vibration)
on a 0.5 mm / 5 m sinusoidal irregularity, where the wheels stay on. Hertz: C_H from a
0.46 m wheel on a 0.30 m crown (9.4e10 N/m^1.5), 2 m rail transition at the deck ends;
undamped, and with Hunt–Crossley damping for ζ = 10 % of the wheelset on its contact spring.

Accuracy of each model is measured against itself at dt_ref = 125 µs (its own converged
passage: the two models are different physics, so each is compared with its own limit):
max |Δ| over the history relative to the peak for deck displacement, deck acceleration and
car-body acceleration, and relative to the peak of the dynamic part (Q − Q₀) for the contact
force. For a target accuracy the cheapest step of each model meeting it on every metric is
taken and the CPU times per passage (best of two, one process, Exudyn system re-used as a
sweep) are compared.

    PYTHONPATH=. python benchmarks/bench_contact_cost.py [--targets 0.05 0.02 0.01]

Measured (Exudyn 1.13.6, 2 cores shared with other jobs; CPU s per passage; errors as above):

    model        dt [ms]  CPU   Newton  deck u   deck a   body a   force
    constraint   4        0.30  1.00    3.0e-3   1.7e-2   1.1e-2   1.6e-2
                 2        0.40  1.00    7.7e-4   6.9e-3   4.4e-3   6.6e-3
                 1        0.80  1.00    2.0e-4   3.2e-3   2.1e-3   3.5e-3
                 0.5      1.59  1.00    5.9e-5   1.4e-3   9.1e-4   3.9e-3
    hertz        4        0.34  5.35    3.0e-3   1.8e-2   2.6e-3   0.61
                 2        0.55  3.73    7.4e-4   1.3e-2   6.8e-4   0.37
                 1        0.99  2.81    1.8e-4   7.2e-3   3.5e-4   0.27
                 0.5      1.94  2.00    4.4e-5   2.8e-3   1.1e-4   0.12
                 0.25     4.20  2.00    8.7e-6   7.3e-4   2.2e-5   0.025
    hertz ζ 10 % 2        0.80  4.03    7.4e-4   2.9e-3   6.5e-4   0.17
                 1        1.34  3.00    1.8e-4   8.2e-4   1.6e-4   0.050
                 0.5      2.46  2.02    4.4e-5   2.0e-4   3.9e-5   0.012

At equal dt Hertz costs 1.12–1.38× the constraint (ζ = 10 %: 1.55–2.05×) and is as accurate in
deck displacement and more accurate in car-body acceleration. Its contact force carries the
wheelset's oscillation on its Hertz spring (≈ 130 Hz at the static load), which the constraint
model does not have and which, undamped, rings through the whole passage: resolving it in phase
to 2.5 % takes dt = 0.25 ms (14× the constraint's cost at its 1.6 % at 4 ms); with ζ = 10 %
it decays and 5 % takes 1 ms (4.5×), 1.2 % takes 0.5 ms (8×).
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from exudyn_models.backend import ExudynSystem
from fe_frame.results import Result
from fe_frame.track.contact import Constraint, Hertz
from fe_frame.track.irregularity import Sinusoid
from scenarios.data import BUILTIN_DIR
from scenarios.files.scenario_file import load_scenario

HERTZ = Hertz.from_geometry(wheel_radius=0.46, rail_profile_radius=0.3, young_modulus=2.1e11, poisson_ratio=0.3,
                            rail_transition=2.0)
#: The same with Hunt–Crossley damping giving ζ = 10 % to a Lou (2005) wheelset (1780 kg) at its static load.
W_COACH = 134764.875  # [N], train_matrices of lou2005_coach
HERTZ_DAMPED = dataclasses.replace(HERTZ, damping=HERTZ.damping_for_ratio(0.1, W_COACH, 1780.0))
STEPS = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)
DT_REF = 1.25e-4


def errors(r: Result, ref: Result, every: int) -> dict[str, float]:
    """Max differences on the common time grid (``ref`` sampled every ``every`` steps)."""
    def rel(a: np.ndarray, b: np.ndarray, scale: float) -> float:
        return float(np.max(np.abs(a - b)) / scale)

    sub = slice(0, None, every)
    body = [i for i, n in enumerate(ref.vehicle_dof_names) if n.endswith("body.y")]
    W = ref.contact_force[:, :1]
    n = min(r.t.size, ref.t[sub].size)
    return {
        "deck u": rel(r.displacement[:, :n], ref.displacement[:, sub][:, :n], np.max(np.abs(ref.displacement))),
        "deck a": rel(r.acceleration[:, :n], ref.acceleration[:, sub][:, :n], np.max(np.abs(ref.acceleration))),
        "body a": rel(r.vehicle_acceleration[body, :n], ref.vehicle_acceleration[body][:, sub][:, :n],
                      np.max(np.abs(ref.vehicle_acceleration[body]))),
        "force": rel(r.contact_force[:, :n], ref.contact_force[:, sub][:, :n], np.max(np.abs(ref.contact_force - W))),
    }


def cpu_passage(sweep: ExudynSystem, dt: float, repeat: int = 2) -> tuple[float, Result]:
    best, result = np.inf, None
    for _ in range(repeat):
        t0 = time.process_time()
        result = sweep.run(dt=dt)
        best = min(best, time.process_time() - t0)
    return best, result


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", type=float, nargs="+", default=[0.05, 0.02, 0.01])
    args = ap.parse_args(argv)
    base = load_scenario(BUILTIN_DIR / "coaches_3_bay_viaduct.toml")
    base = dataclasses.replace(base, irregularity=Sinusoid(0.5e-3, 5.0))
    table: dict[str, dict[float, tuple[float, dict[str, float], float]]] = {}
    for name, law in (("constraint", Constraint()), ("hertz", HERTZ), ("hertz-ζ10%", HERTZ_DAMPED)):
        sweep = ExudynSystem(dataclasses.replace(base, contact=law))
        ref = sweep.run(dt=DT_REF)
        table[name] = {}
        for dt in STEPS:
            cpu, r = cpu_passage(sweep, dt)
            table[name][dt] = (cpu, errors(r, ref, int(round(dt / DT_REF))),
                               r.metadata.extras.newton_iterations / r.metadata.n_steps)
    keys = ("deck u", "deck a", "body a", "force")
    print(f"{'model':<11}{'dt [ms]':>8}{'CPU [s]':>9}{'Newton':>8}" + "".join(f"{k:>10}" for k in keys))
    for name, rows in table.items():
        for dt, (cpu, e, it) in rows.items():
            print(f"{name:<11}{dt * 1e3:8.3g}{cpu:9.2f}{it:8.2f}" + "".join(f"{e[k]:10.2e}" for k in keys))
    for target in args.targets:
        pick = {}
        for name, rows in table.items():
            ok = [(dt, cpu) for dt, (cpu, e, _) in rows.items() if max(e.values()) <= target]
            pick[name] = min(ok, key=lambda p: p[1]) if ok else None
        for name in ("hertz", "hertz-ζ10%"):
            if pick["constraint"] and pick[name]:
                (dc, cc), (dh, ch) = pick["constraint"], pick[name]
                print(f"target {target:.0%}: constraint dt {dc * 1e3:g} ms {cc:.2f} s, "
                      f"{name} dt {dh * 1e3:g} ms {ch:.2f} s: ratio {ch / cc:.2f}")
            else:
                missing = [k for k in ("constraint", name) if pick[k] is None]
                print(f"target {target:.0%}: not reached by {missing} within the steps tried")
    for name in ("hertz", "hertz-ζ10%"):
        same = [table[name][dt][0] / table["constraint"][dt][0] for dt in STEPS]
        print(f"cost ratio {name}/constraint at equal dt:",
              " ".join(f"{dt * 1e3:g} ms: {x:.2f}" for dt, x in zip(STEPS, same)))


if __name__ == "__main__":
    main()
