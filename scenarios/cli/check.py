"""vsi check: EN 1991-2 dynamic check of a bridge under HSLM-A and the scenario's own train.

Runs every train at every speed from --start to 1.2 × --line-speed (steps of --step km/h)
on the scenario's structure with the damping of EN 1991-2 Table 6.6 (+ Δζ, eq. 6.13, for
moving forces), normal modes up to max(30 Hz, 1.5 f1, f3), and writes a one-page report:
DIR/report.md, DIR/acceleration.png (peak deck acceleration vs speed per train, the HSLM
envelope, the 3.5 or 5 m/s² limit), DIR/dynamic_factor.png and DIR/check.json.

The scenario's damping, speed and time step are not used: the check sets its own. Without
SCENARIO.toml the built-in default runs (the thesis viaduct); --builtin NAME picks another
(--list shows them) with its own line speed, bridge type and track unless overridden.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from fe_frame.codes.en1991 import BridgeType, TrackForm
from fe_frame.codes.en1991_settings import CheckSettings
from fe_frame.dynamic_check.en1991_sweep import required_profile_range
from fe_frame.vehicles.real_trains import real_trains
from fe_frame.vehicles.train import Train
from scenarios.check.en1991_check import BUILTIN_CHECKS, DEFAULT_CHECK, check_scenario, select_trains, write_report
from scenarios.cli.output import claim, default_out, out_arg
from scenarios.files.scenario_file import load_scenario

HELP = "EN 1991-2 dynamic check (HSLM-A, deck acceleration, dynamic factor, comfort) with a report"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi check``."""
    which = parser.add_mutually_exclusive_group()
    which.add_argument("scenario", nargs="?", metavar="SCENARIO.toml", help="scenario description (its structure "
                       "and train are checked)")
    which.add_argument("--builtin", metavar="NAME", help=f"a built-in check (default {DEFAULT_CHECK})")
    which.add_argument("--list", action="store_true", help="list the built-in checks and exit")
    parser.add_argument("--line-speed", type=float, metavar="V", help="maximum line speed [km/h] (required with "
                        "SCENARIO.toml); the sweep ends at 1.2 V")
    parser.add_argument("--start", type=float, metavar="V0", help="first speed [km/h] (default 140, or the builtin's)")
    parser.add_argument("--step", type=float, metavar="DV", help="speed step [km/h] (default 5, or the builtin's)")
    parser.add_argument("--bridge-type", choices=[b.value for b in BridgeType],
                        help="for the damping of EN 1991-2 Table 6.6 (default prestressed-concrete, or the builtin's)")
    parser.add_argument("--track", choices=[t.value for t in TrackForm],
                        help="deck-acceleration limit 3.5 (ballasted) or 5 m/s² (default ballasted, or the builtin's)")
    parser.add_argument("--span", type=float, metavar="L", help="span for the damping rules [m] (default: the longest)")
    parser.add_argument("--trains", choices=("hslm", "own", "all"), default="all",
                        help="HSLM-A1…A10, the scenario's own train, or both (default all)")
    parser.add_argument("--train", action="append", default=[], metavar="FILE|NAME",
                        help="an extra train: a CSV/TOML train file or one of " + ", ".join(real_trains())
                        + " (repeatable)")
    parser.add_argument("--irregularity", metavar="SPECTRUM",
                        help="random rail profile for every run: fra1…fra6, german-low, german-high, iso-a…iso-h")
    parser.add_argument("--seed", type=int, default=1, help="seed of the random profile (default 1)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, metavar="N",
                        help="parallel runs (default: all cores)")
    parser.add_argument("--out", metavar="DIR", help="output folder (default out/check/<name>)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def _extra_trains(items: list[str]) -> dict[str, Train]:
    from fe_frame.vehicles.train_file import load_train

    known = real_trains()
    out: dict[str, Train] = {}
    for item in items:
        if item in known:
            out[item] = known[item]
        elif Path(item).suffix.lower() in (".csv", ".toml"):
            name, train = load_train(item)
            out[name] = train
        else:
            raise ValueError(f"--train {item!r} is neither a .csv/.toml train file nor one of {', '.join(known)}")
    return out


def _settings(args: argparse.Namespace, base: CheckSettings | None) -> CheckSettings:
    line = args.line_speed if args.line_speed is not None else (base.line_speed_kmh if base else None)
    if line is None:
        raise ValueError("--line-speed is required with a SCENARIO.toml (maximum line speed in km/h)")

    def pick(value, default, fallback):  # noqa: ANN001, ANN202
        return value if value is not None else (default if base is not None else fallback)

    return CheckSettings(
        line_speed_kmh=line,
        bridge_type=pick(args.bridge_type, base.bridge_type if base else None, "prestressed-concrete"),
        track=pick(args.track, base.track if base else None, "ballasted"),
        start_kmh=pick(args.start, base.start_kmh if base else None, 140.0),
        step_kmh=pick(args.step, base.step_kmh if base else None, 5.0),
        span=args.span,
    )


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi check``; returns the exit code."""
    if args.list:
        for name, b in BUILTIN_CHECKS.items():
            s = b.settings
            print(f"{name:<16} {b.description}; line speed {s.line_speed_kmh:g} km/h, {s.bridge_type.value}, "
                  f"{s.track.value}")
        return 0
    if args.jobs < 1:
        raise ValueError(f"--jobs must be an integer >= 1, got {args.jobs}")
    if args.scenario:
        scenario = load_scenario(args.scenario)
        settings = _settings(args, None)
        description = f"Scenario file {args.scenario}"
    else:
        name = args.builtin or DEFAULT_CHECK
        if name not in BUILTIN_CHECKS:
            raise ValueError(f"--builtin {name!r} is unknown; built-in checks: {', '.join(BUILTIN_CHECKS)}")
        b = BUILTIN_CHECKS[name]
        scenario = load_scenario(b.scenario)
        settings = _settings(args, b.settings)
        description = f"Built-in check {name!r}: {b.description}"
    extra = _extra_trains(args.train)
    irregularity = None
    if args.irregularity:
        from fe_frame.track.profiles import random_profile
        from fe_frame.track.spectra import spectrum_by_name

        spectrum = spectrum_by_name(args.irregularity)
        lo, hi = required_profile_range(scenario.structure, select_trains(scenario, args.trains, extra), settings)
        irregularity = random_profile(spectrum, lo, hi, seed=args.seed)
        description += f"; rail profile {spectrum.name}, seed {args.seed}"
    if scenario.damping is not None:
        description += " (the scenario's own damping is replaced by EN 1991-2's)"
    out = claim(out_arg(args.out, default_out("check", scenario.name)),
                ("report.md", "check.json", "acceleration.png", "dynamic_factor.png"))
    print(f"vsi check {scenario.name}: speeds {settings.speeds_kmh[0]:g} … {settings.speeds_kmh[-1]:g} km/h, "
          f"{settings.bridge_type.value}, {settings.track.value} track (limit {settings.acceleration_limit:g} m/s²)",
          flush=True)  # at once, before the runs: a piped stdout would hold it until they end
    # The figures are drawn by the plotting process `vsi` started first (it has matplotlib by now), else
    # matplotlib is imported in a thread here while the runs go on.
    plotting = getattr(args, "plotting", None)
    result = check_scenario(scenario, settings, trains=args.trains, extra=extra, workers=args.jobs,
                            progress_bar=not args.no_progress, irregularity=irregularity,
                            preload_plotting=plotting is None)
    report = write_report(result, out, title=scenario.name, description=description,
                          structure=scenario.structure, plotting=plotting)
    a_max, env_i, v_max, _ = result.max_acceleration()  # over the grid and the speeds refined around the peaks
    print(f"  f1 = {result.basis.f1_hz:.3f} Hz, cut-off {result.basis.cutoff_hz:.2f} Hz, {result.basis.n_keep} modes, "
          f"ζ = {result.damping_moving_forces * 100:.3f} % (moving forces), {result.damping_vehicles * 100:.3f} %")
    print(f"  max deck acceleration {a_max:.3f} m/s² ({result.train_names[env_i]} at "
          f"{v_max:g} km/h): {'PASS' if result.passes_acceleration() else 'FAIL'}")
    dyn = max(result.curve_dynamic_factor(i).max() for i in range(len(result.train_names)))
    print(f"  max dynamic factor {dyn:.3f}")
    print(f"  wrote {report}, {out / 'acceleration.png'}, {out / 'dynamic_factor.png'}, {out / 'check.json'}")
    return 0
