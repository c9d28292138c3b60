"""Benchmark: the moving-load fast path against the reference route, and `vsi check` end to end.

1. The HSLM case: HSLM-A1 on a 25 m simply supported beam (EI = 35e9 × 1.6961 N·m²,
   m = 15 t/m, 0.5 m elements), ζ = 1 % (modal), the 3 bending modes (5, 20, 45 Hz),
   Δt = 1 ms, 57 speeds 140 … 420 km/h, deck recorded at 7 points + midspan. The fast path
   runs all 57 speeds in one array call (`sweep_peaks`); the reference back end
   (`run_reference` on the same 3 modes, Newmark) runs ``--reference-speeds`` of them, one
   passage each, the route every passage took before. Printed: time per passage of each,
   the ratio, and the peaks' differences (midspan displacement, EN-filtered acceleration
   at 45 Hz) at the speeds both ran. The differences are Newmark's period error.
2. `vsi check` on the built-in scenario (the thesis's 3-bay viaduct, 36 modes up to 30 Hz,
   29 speeds): wall time of the command end to end (a subprocess, as a user runs it) with
   the ten HSLM trains (``--trains hslm``) and with the scenario's coach train too
   (``--trains all``: 29 passages of 5 coaches on the reference back end, which the fast
   path cannot take). If a ``check.json`` of the code before the fast path is given
   (``--golden``), the peaks of the ten HSLM trains are compared with it, with and without
   the static correction of the truncated modes.

    PYTHONPATH=. python benchmarks/bench_moving_load.py [--reference-speeds 3] [--golden /tmp/golden/check/check.json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fe_frame import HSLM_A, Modal, OutputPoint, Scenario, Section, SimplySupportedBeam, StructureModel
from fe_frame.dynamic_check.en1991_sweep import run_check
from fe_frame.fem.modal import participation
from fe_frame.fem.reduced_model import modal_reduction
from fe_frame.post.filters import lowpass
from fe_frame.solver.moving_load import MovingLoadModel
from fe_frame.solver.moving_load_peaks import sweep_peaks
from fe_frame.solver.moving_load_run import axle_set
from fe_frame.solver.reference import run_reference


def hslm_case(n_reference: int) -> None:
    beam = SimplySupportedBeam(25.0, Section(E=35e9, A=7.0, I=1.6961, mass_per_length=15000.0), element_size=0.5)
    zeta, n_modes, dt, f_cut = 0.01, 3, 1e-3, 45.0
    # The 3 bending modes are modes 1, 2 and 4 (mode 3, 40.4 Hz, is the beam's axial mode):
    # keep those with a vertical deck share, damp the first 4 so that all three get ζ.
    model = StructureModel.build(beam, Modal(zeta, 4), n_modes=6)
    share = participation(model.mesh, model.system, model.modes).deck_vertical
    keep = np.flatnonzero(share >= 0.5)[:n_modes]
    reduced = modal_reduction(model.system, model.deck, model.modes, keep, model.damping)
    xs = [25.0 * k / 8 for k in range(1, 8)]
    points = tuple(OutputPoint(f"a{k}", deck_x=x) for k, x in enumerate(xs))
    i_mid = 3
    train = HSLM_A["HSLM-A1"].train()
    speeds_kmh = np.arange(140.0, 420.0 + 1e-9, 5.0)
    print(f"1. HSLM-A1, 25 m SS beam, bending modes {keep + 1}, f = {np.round(reduced.omega / 2 / np.pi, 2)} Hz, "
          f"zeta = 1 %, dt = 1 ms, {speeds_kmh.size} speeds {speeds_kmh[0]:g}-{speeds_kmh[-1]:g} km/h")
    t0 = time.perf_counter()
    modal = MovingLoadModel(model, reduced, points, static_correction=False)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    pk = sweep_peaks(modal, [axle_set(train)], speeds_kmh / 3.6, dt, free_vibration=0.5, f_cut=f_cut)
    t_fast = (time.perf_counter() - t0) / speeds_kmh.size
    print(f"   fast path: {t_fast * 1e3:.2f} ms per passage ({speeds_kmh.size} passages in one call; model built "
          f"once in {t_build * 1e3:.0f} ms)")
    pick = np.unique(np.round(np.linspace(0, speeds_kmh.size - 1, n_reference)).astype(int))
    # The resonance of HSLM-A1 (D = 18 m) with f1 = 5 Hz is at 324 km/h: include the nearest speed.
    pick = np.unique(np.append(pick, np.argmin(np.abs(speeds_kmh - 325.0))))
    times, d_err, a_err = [], [], []
    for j in pick:
        sc = Scenario(beam, train, speed=speeds_kmh[j] / 3.6, dt=dt, damping=Modal(zeta, 4), outputs=points,
                      free_vibration=0.5)
        t0 = time.perf_counter()
        ref = run_reference(sc, model=model, reduced=reduced)
        times.append(time.perf_counter() - t0)
        d_ref = np.abs(ref.displacement[i_mid]).max()
        a_ref = np.abs(lowpass(ref.acceleration, dt, f_cut)).max()
        d_err.append(pk.displacement[0, j, i_mid] / d_ref - 1)
        a_err.append(pk.acceleration_filtered[0, j].max() / a_ref - 1)
        print(f"   {speeds_kmh[j]:5.0f} km/h: reference {times[-1]:.2f} s; fast/reference - 1: midspan u "
              f"{d_err[-1]:+.2e}, filtered a {a_err[-1]:+.2e}")
    t_ref = float(np.mean(times))
    print(f"   reference back end (same 3 modes, Newmark; every passage before): {t_ref:.2f} s per passage")
    print(f"   RATIO reference / fast path per passage: {t_ref / t_fast:.0f}x (target >= 500x)")
    print(f"   max |difference| at these speeds: displacement {np.max(np.abs(d_err)) * 100:.3f} %, "
          f"EN-filtered acceleration {np.max(np.abs(a_err)) * 100:.3f} % (Newmark's period error)")


def _vsi_check(trains: str, out: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]), MPLBACKEND="Agg")
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "scenarios.cli.main", "check", "--trains", trains, "--no-progress",
                    "--jobs", "2", "--out", str(out)], check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def builtin_check(golden: Path | None) -> None:
    print("2. vsi check on the built-in scenario (thesis 3-bay viaduct), wall time end to end, 2 jobs")
    with tempfile.TemporaryDirectory() as tmp:
        wall = _vsi_check("hslm", Path(tmp) / "hslm")
        print(f"   vsi check --trains hslm (10 HSLM trains x 29 speeds): {wall:.1f} s wall (target < 10 s)")
        wall = _vsi_check("all", Path(tmp) / "all")
        print(f"   vsi check --trains all (+ 29 coach passages on the reference back end): {wall:.1f} s wall")
    if golden is None or not golden.exists():
        print("   (no --golden check.json given: peaks not compared with the code before the fast path)")
        return
    from scenarios.check.en1991_check import BUILTIN_CHECKS, select_trains
    from scenarios.files.scenario_file import load_scenario

    old = json.loads(golden.read_text())
    b = BUILTIN_CHECKS["thesis_viaduct"]
    scenario = load_scenario(b.scenario)
    trains = select_trains(scenario, "hslm")
    rows = [old["trains"].index(n) for n in trains]
    a_old = np.array(old["peak_acceleration_m_s2"])[rows]
    dyn_old = np.array(old["dynamic_factor"])[rows]
    for corr in (False, True):
        from dataclasses import replace

        res = run_check(scenario.structure, trains, replace(b.settings, static_correction=corr))
        da = np.abs(res.peak_acceleration / a_old - 1).max()
        dd = np.abs(res.dynamic_factor / dyn_old - 1).max()
        print(f"   static correction {'on ' if corr else 'off'}: vs the code before, max over 10 trains x 29 speeds: "
              f"EN-filtered acceleration {da * 100:.3f} %, dynamic factor (displacement) {dd * 100:.3f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reference-speeds", type=int, default=3, help="speeds run on the reference back end")
    ap.add_argument("--golden", type=Path, default=Path("/tmp/golden/check/check.json"),
                    help="check.json of the built-in check from the code before the fast path")
    ap.add_argument("--skip-check", action="store_true", help="only part 1")
    args = ap.parse_args()
    hslm_case(args.reference_speeds)
    if not args.skip_check:
        builtin_check(args.golden)


if __name__ == "__main__":
    main()
