"""vsi run: one train passage on one back end; writes time histories and a summary.

SCENARIO.toml describes the run (format: scenarios/files/scenario_file.py and the README);
without one, the built-in default (5 coaches over the thesis's 3-bay viaduct at 50 m/s)
runs. Writes DIR/histories.csv (one column per channel headed "name [unit]", SI units; --format netcdf or
parquet instead, --record-every N every N-th step), DIR/summary.json (the
peak of every channel, loss-of-contact events, the wheel unloading ΔQ/Q0 with flights and
landing forces, the run's metadata) and DIR/histories.png. The contact models "linear"
and "hertz" ([contact] in the scenario) run on the exudyn back end only; ``--backend modal``
runs trains of moving forces on the exact modal recursion. ``--verify-step`` runs the passage
again at dt/2 and compares its peaks (`scenarios.validation.step_check`), warning about every
one that moves by more than `scenarios.validation.step_check.RUN_TOLERANCE`; the comparison
goes into summary.json (``step_check``).
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
import textwrap

import numpy as np

from fe_frame.fem.model_cache import structure_model
from fe_frame.post.plausibility import deck_vertical_points
from fe_frame.post.wheel_unloading import contact_summary
from fe_frame.result_tables import FORMATS, check_format, check_record_every
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.vehicles.train import train_matrices
from scenarios.backends import BACKENDS, simulate
from scenarios.cli.estimate import add_limit_arguments, check_run
from scenarios.cli.notes import motion_text, speed_warning
from scenarios.cli.output import claim, out_arg
from scenarios.cli.reduction_plan import reduction_plan
from scenarios.data import BUILTIN_DIR
from scenarios.files.scenario_file import load_scenario
from scenarios.validation.step_check import LANDING, RUN_TOLERANCE, StepCheck, check_step, passage_peaks

HELP = "simulate one train passage (reference or Exudyn back end)"

DEFAULT_SCENARIO = "coaches_3_bay_viaduct"
DEFAULT_OUT = "out/run"

_NAME = re.compile(r"[A-Za-z0-9_-]+")
#: ``--verify-step`` names at most this many changed peaks one per line, then their count.
VERIFY_LINES = 4


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi run``."""
    which = parser.add_mutually_exclusive_group()
    which.add_argument("scenario", nargs="?", metavar="SCENARIO.toml", help="scenario description")
    which.add_argument("--builtin", metavar="NAME", help=f"a built-in scenario (default {DEFAULT_SCENARIO})")
    which.add_argument("--list", action="store_true", help="list the built-in scenarios and exit")
    parser.add_argument("--backend", choices=BACKENDS, default="reference",
                        help="reference: full-FE direct integration (default); exudyn: the Exudyn modal "
                             "co-simulation (needed for the contact models linear and hertz); modal: the moving-load "
                             "fast path, exact modal recursion (trains of moving forces only)")
    parser.add_argument("--out", metavar="DIR", default=None, help=f"output folder (default {DEFAULT_OUT})")
    parser.add_argument("--no-plots", action="store_true", help="do not draw the histories")
    parser.add_argument("--record-every", type=int, default=None, metavar="N",
                        help="write every N-th time step to the histories file (default: [run] record_every, "
                             "else 1); the peaks use every step")
    parser.add_argument("--format", choices=FORMATS, default="csv",
                        help="histories file: csv (default), netcdf (histories.nc) or parquet (needs pyarrow)")
    add_limit_arguments(parser)
    parser.add_argument("--verify-step", action="store_true",
                        help=f"run again at dt/2 and compare every peak (landing forces, filtered deck accelerations, "
                             f"contact forces, ...); warn about each that changes by more than "
                             f"{100 * RUN_TOLERANCE:g} %%")


def builtin_names() -> list[str]:
    """The built-in scenarios' names: the stems of ``BUILTIN_DIR/*.toml`` made of letters, digits, ``_``, ``-``."""
    return sorted(p.stem for p in BUILTIN_DIR.glob("*.toml") if _NAME.fullmatch(p.stem))


def description(path) -> str:  # noqa: ANN001
    """The leading comment block of a scenario file as one paragraph (what ``--list`` prints, whole sentences)."""
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    return " ".join(x for x in lines if x)


def resolve(args: argparse.Namespace) -> Scenario:
    if args.scenario:
        return load_scenario(args.scenario)
    name = DEFAULT_SCENARIO if args.builtin is None else args.builtin
    if name not in builtin_names():  # a name, never a path: "../examples/my_frame" is refused
        raise ValueError(f"--builtin {name!r} is unknown; built-in scenarios: {', '.join(builtin_names())}")
    return load_scenario(BUILTIN_DIR / f"{name}.toml")


def _print_unloading(model: str, s: dict) -> None:
    """The wheel-unloading lines of the console report (fe_frame.post.wheel_unloading.contact_summary)."""
    line = f"  wheel unloading ({model} contact): max ΔQ/Q0 = {s['max_unloading']:.3f}"
    if s["max_unloading_wheel"] is not None:
        line += f" ({s['max_unloading_wheel']})"
    print(line)
    if s["n_flights"]:
        text = f"  {s['n_flights']} flights of {s['n_flying_wheels']} wheels"
        longest, most = s["longest_flight"], s["most_time_in_air"]
        if longest is not None:
            text += (f"; longest single flight {longest['duration_s'] * 1e3:.2f} ms ({longest['wheel']}, lift-off at "
                     f"t = {longest['lift_off_s']:.3f} s); most time in the air {most['wheel']}, "
                     f"{most['flight_time_s'] * 1e3:.2f} ms in total over {most['n_landed']} landed flights")
        landing = s["max_landing_force_N"]
        print(text + (f"; max landing force {landing / 1e3:.1f} kN" if landing is not None else ""))


def _verify_step(scenario: Scenario, backend: str, result: Result, loads: np.ndarray) -> StepCheck:
    """Run ``scenario`` again at dt/2 on ``backend`` and compare the passage's peaks (`passage_peaks`)."""
    exponent = scenario.contact.exponent
    print(f"  verify step: running again at dt/2 = {scenario.dt / 2:g} s ...", flush=True)
    runs: dict[float, Result] = {}

    def peaks_at(dt: float) -> dict[str, float]:
        runs[dt] = simulate(dataclasses.replace(scenario, dt=dt), backend)
        return passage_peaks(runs[dt], loads, exponent)

    check = check_step(peaks_at, scenario.dt, passage_peaks(result, loads, exponent), tolerance=RUN_TOLERANCE)
    print(f"  {check.summary()}")
    half = runs[scenario.dt / 2].metadata.backend
    if half != result.metadata.backend:
        print(f"  note: the dt/2 run kept another structure model ({half} against {result.metadata.backend}): "
              "its changes include those of the modes, not only of the step")
    beyond = check.beyond()  # the landing force first, then the largest changes
    beyond.sort(key=lambda kv: kv[0] != LANDING)
    for name, change in beyond[:VERIFY_LINES]:
        what = f"{100 * change:.1f} %" if np.isfinite(change) else "from a non-zero value to 0"
        print(f"WARNING: {scenario.name}: halving dt = {scenario.dt:g} s changes {name} by {what} "
              f"({check.coarse[name]:.4g} at dt, {check.fine[name]:.4g} at dt/2)", file=sys.stderr)
    if len(beyond) > VERIFY_LINES:
        print(f"WARNING: {scenario.name}: {len(beyond) - VERIFY_LINES} more peaks change by more than "
              f"{100 * RUN_TOLERANCE:g} % (summary.json: step_check)", file=sys.stderr)
    return check


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi run``; returns the exit code."""
    if args.list:
        for n in builtin_names():
            text = textwrap.fill(description(BUILTIN_DIR / f"{n}.toml"), 100, initial_indent=f"{n:<32} ",
                                 subsequent_indent=" " * 33)
            print(text)
        return 0
    scenario = resolve(args)
    warning = speed_warning(max(scenario.speed, scenario.max_speed), field="run.speed")
    if warning:
        print(warning, file=sys.stderr)
    every = check_record_every(scenario.record_every if args.record_every is None else args.record_every,
                               "--record-every")
    histories = f"histories{FORMATS[check_format(args.format)]}"  # refused before the run, not after it
    out = claim(out_arg(args.out, DEFAULT_OUT), (histories, "summary.json", "histories.png",
                                                  "profile.png"))  # refuse at once
    check_run(scenario, args.backend, max_memory_gib=args.max_memory)  # refused or announced before it runs
    model = structure_model(scenario.structure, scenario.damping)
    options, plan = reduction_plan(scenario, args.backend, model)  # the reduced structure, said before the run
    if plan:
        print(textwrap.fill(plan, 100, subsequent_indent="  "))
    result = simulate(scenario, args.backend, model=model, **options)
    loads = train_matrices(scenario.train).static_loads
    unloading = contact_summary(result, loads, scenario.contact.exponent)
    peaks = result.peaks()
    print(f"{scenario.name}: {args.backend} back end, {result.metadata.n_steps} steps, "
          f"{result.metadata.wall_time_s:.2f} s; {motion_text(scenario)}", flush=True)
    plaus = result.metadata.plausibility
    filtered = plaus.filtered_peaks
    en_points = deck_vertical_points(scenario, model)
    for name in result.force_names:
        print(f"  {name:<28} max |F| = {peaks[f'{name}.force'] / 1e3:9.3f} kN (member end force)")
    for name in result.point_names:
        key = f"{name}.acceleration"
        flt = f"   ≤ f_EN: {filtered[key]:8.4f} m/s²" if key in filtered and name in en_points else ""
        print(f"  {name:<28} max |u| = {peaks[f'{name}.displacement'] * 1e3:9.4f} mm   "
              f"max |a| raw = {peaks[key]:8.4f} m/s²{flt}")
    if filtered and en_points:
        print(f"  deck accelerations ≤ f_EN = {plaus.cutoff_hz:.1f} Hz (vertical points on the deck) are the ones to "
              "check against EN 1990 (3.5 / 5 m/s²); the raw ones include higher modes")
    for line in plaus.notes:
        print(textwrap.fill(f"note: {line}", 100, initial_indent="  ", subsequent_indent="    "))
    for w in plaus.warnings:
        print(f"WARNING: {scenario.name}: {w}", file=sys.stderr)
    bodies = [n for n in result.vehicle_dof_names if n.endswith("body.y")]
    if bodies:
        worst = max(bodies, key=lambda n: peaks[f"{n}.acceleration"])
        print(f"  car bodies: max |a| = {peaks[f'{worst}.acceleration']:.4f} m/s² ({worst})")
    lost = sorted(result.loss_of_contact(), key=lambda x: x[1])
    print(f"  contact force min {result.contact_force.min() / 1e3:.2f} kN"
          + (f"; LOSS OF CONTACT of {len(lost)} wheel(s), first {lost[0][0]} at t = {lost[0][1]:.3f} s" if lost
             else ""))
    _print_unloading(scenario.contact.model, unloading)
    extra = {"contact_model": scenario.contact.model, "wheel_unloading": unloading}
    if args.verify_step:
        extra["step_check"] = _verify_step(scenario, args.backend, result, loads).record()
    out = result.write(out, extra=extra, record_every=every, format=args.format)
    if not args.no_plots:
        from scenarios.plotting.histories import plot_histories

        png = plot_histories(result, out / "histories.png", title=f"{scenario.name} ({args.backend})",
                             outputs=scenario.outputs)
        print(f"  plot: {png}")
        if scenario.irregularity is not None or scenario.varying_speed:
            from scenarios.plotting.rail_profile import plot_rail_profile

            print(f"  rail profile and speed: {plot_rail_profile(scenario, out / 'profile.png')}")
    print(f"  wrote {out / histories} and {out / 'summary.json'}")
    return 0
