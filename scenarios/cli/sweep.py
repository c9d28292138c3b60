"""vsi sweep: run a scenario over a grid of parameters, resumably, in parallel or on a Dask cluster.

SWEEP.toml is a scenario file with a [sweep] table (format: scenarios/files/sweep_file.py and
the README): lists or ranges are axes, single values constants; the cases are the product
of the axes. Every finished case is stored at once in DIR/cases/; rerunning the same
command skips them, so an interrupted sweep (Ctrl-C, a lost machine) resumes where it
stopped. A failing case is stored with its error and the sweep goes on. Before any case runs,
the sweep's cost is estimated: beyond its limits (--max-cases, --max-memory, --max-disk,
--max-cpu-hours) it is refused with the numbers; a long one is announced. Ctrl-C, SIGTERM and
SIGHUP stop it keeping every finished batch; a case still running past its time limit (a frozen
worker) is recorded as failed and the sweep goes on.

Writes DIR/sweep.csv and DIR/sweep.nc (one row / grid cell per case: parameters, every
peak, DMF, impact factor, Sv, dominant free-vibration frequency and mode, comfort class),
DIR/speeds.csv and DIR/mean_dmf.csv for speed sweeps, DIR/sweep.toml and
DIR/manifest.json (software version, git commit). `vsi plot DIR` draws the maps.
"""

from __future__ import annotations

import argparse
import sys

from scenarios.backends import BACKENDS
from scenarios.cli.notes import speed_range_text, speed_warning
from scenarios.cli.output import claim, default_out, out_arg
from scenarios.files.sweep_file import MAX_CASES, SweepFile, load_sweep
from scenarios.files.sweep_params import SPEED_AXES
from scenarios.sweep.plan import SweepLimits

HELP = "run a scenario over a grid of parameters (resumable; local processes or Dask)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi sweep``."""
    parser.add_argument("sweep", metavar="SWEEP.toml", help="scenario file with a [sweep] table")
    parser.add_argument("--out", metavar="DIR", default=None, help="output folder (default out/sweep/<name>)")
    parser.add_argument("--workers", type=int, default=2, metavar="N",
                        help="local worker processes (default 2; 1 runs serially in this process)")
    parser.add_argument("--scheduler", metavar="ADDR", default=None,
                        help="run on the Dask cluster whose scheduler listens at ADDR (e.g. tcp://host:8786)")
    parser.add_argument("--backend", choices=BACKENDS, default=None,
                        help="back end of every case (overrides the sweep's constant; not with a backend axis)")
    parser.add_argument("--retry-failed", action="store_true", help="run again the cases stored with an error")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    limits = SweepLimits()
    parser.add_argument("--max-cases", type=int, default=MAX_CASES, metavar="N",
                        help=f"refuse a sweep of more cases (default {MAX_CASES})")
    parser.add_argument("--max-memory", type=float, default=limits.memory_gib, metavar="GIB",
                        help=f"refuse a case that would hold more memory [GiB] (default {limits.memory_gib:g})")
    parser.add_argument("--max-disk", type=float, default=limits.disk_gib, metavar="GIB",
                        help=f"refuse kept arrays (spectra, histories) beyond this [GiB] (default {limits.disk_gib:g})")
    parser.add_argument("--max-cpu-hours", type=float, default=limits.cpu_hours, metavar="H",
                        help=f"refuse a sweep estimated to take longer [CPU hours] (default {limits.cpu_hours:g})")
    parser.add_argument("--case-time-limit", type=float, default=None, metavar="S",
                        help="record a case still running after S seconds as failed (default: 20 × its estimate, "
                             "at least 120 s; 0: no limit)")


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi sweep``; returns the exit code (130 when interrupted by Ctrl-C, 128 + the signal's number
    by SIGTERM or SIGHUP)."""
    from scenarios.sweep.engine import SWEEP_FILES, SweepInterrupted, run_sweep

    limits = SweepLimits(memory_gib=args.max_memory, disk_gib=args.max_disk, cpu_hours=args.max_cpu_hours,
                         case_time_limit_s=args.case_time_limit)
    sweep = load_sweep(args.sweep, max_cases=args.max_cases)
    if args.backend is not None:
        sweep = sweep.with_constant("backend", args.backend)
    out = claim(out_arg(args.out, default_out("sweep", sweep.scenario.name)), SWEEP_FILES)  # refused at once
    axes = " × ".join(f"{a.name}[{len(a.values)}]" for a in sweep.axes) or "one case"
    where = f"Dask scheduler {args.scheduler}" if args.scheduler else f"{args.workers} local worker(s)"
    print(f"{sweep.scenario.name}: {sweep.n_cases} cases ({axes}) on {where} -> {out}")
    speed_axis = next((a for a in sweep.axes if a.name in SPEED_AXES), None)
    speeds = ([float(v) * SPEED_AXES[speed_axis.name] for v in speed_axis.values] if speed_axis
              else [float(sweep.case_scenario({}).speed)])
    print(f"  {speed_range_text(speeds)}")
    print(f"  {backend_text(sweep)}")
    warning = speed_warning(max(speeds), field=f"sweep.{speed_axis.name}" if speed_axis else "run.speed")
    if warning:
        print(warning, file=sys.stderr)
    try:
        summary = run_sweep(sweep, out, workers=args.workers, scheduler=args.scheduler,
                            progress=not args.no_progress, retry_failed=args.retry_failed, limits=limits)
    except KeyboardInterrupt as exc:
        by = f" by {exc}" if isinstance(exc, SweepInterrupted) else ""
        print(f"\ninterrupted{by}: finished cases are stored in {out}/cases; run the same command to resume",
              file=sys.stderr)
        return 128 + exc.signum if isinstance(exc, SweepInterrupted) else 130
    except RuntimeError as exc:  # a worker died or no Dask worker is left: the stored cases are kept
        print(f"vsi sweep: stopped: {exc}", file=sys.stderr)
        return 1
    for line in summary.damaged:
        print(f"  DAMAGED case file recomputed: {line}", file=sys.stderr)
    print(f"  {summary.n_run} case(s) run in {summary.wall_time_s:.1f} s; {summary.n_ok} ok, "
          f"{summary.n_failed} failed, {summary.n_cases - summary.n_ok - summary.n_failed} missing")
    if summary.n_failed:
        import numpy as np

        from scenarios.sweep.table import collect

        cols, _ = collect(sweep, summary.out)
        for i in np.flatnonzero(cols["status"] == "error")[:5]:
            params = ", ".join(f"{a.name}={cols[a.name][i]}" for a in sweep.axes)
            print(f"  FAILED {cols['case_id'][i]} ({params}): {cols['error'][i]}")
    for key in ("csv", "netcdf", "index", "speeds", "mean_dmf"):
        if key in summary.table:
            print(f"  wrote {summary.table[key]}")
    if "speeds" in summary.table:
        _print_speeds(summary.table["speeds"])
    return 0 if summary.n_failed == 0 else 1


def backend_text(sweep: SweepFile) -> str:
    """Which back end the cases of ``sweep`` run on, and why (`SweepFile.case_backend`)."""
    if "backend" in sweep.axis_names:
        return "back end: the backend axis of the sweep file"
    chosen = sweep.backend_of({})
    why = ("the sweep's backend" if "backend" in sweep.constants else
           "the default; --backend or backend in [sweep] chooses another")
    text = f"back end: {chosen} ({why})"
    if sweep.case_backend(sweep.scenario, {}) == "modal" and chosen != "modal":
        text += ("; trains of moving forces run on the modal fast path (exact modal recursion), "
                 "[sweep.options] superposition = \"off\" keeps them on " + chosen)
    return text


def _print_speeds(path) -> None:  # noqa: ANN001
    import csv

    with open(path, encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        return
    print("  critical speeds f·Lf/k and cancellation speeds beside the numerical DMF peaks [m/s]:")
    for r in rows[:12]:
        label = ", ".join(f"{k}={r[k]}" for k in r if k not in _SPEED_FIELDS and not k.startswith(_SPEED_PREFIX))
        crit = " ".join(f"{float(r[k]):.1f}" for k in ("critical_k1", "critical_k2") if r.get(k))
        canc = " ".join(f"{float(r[k]):.1f}" for k in ("cancellation_i1", "cancellation_i2") if r.get(k))
        peak = f"{float(r['speed_at_max_dmf']):.1f} (DMF {float(r['max_dmf']):.3f})"
        print(f"    {label or 'all'} {r['point']}: max at {peak}; mode {r['mode']} f = {float(r['f_hz']):.4g} Hz: "
              f"critical {crit or '-'}; cancellation {canc or '-'}")
        if r.get("fft_outliers"):
            print(f"      free vibration dominated by another mode at {r['fft_outliers']}")


_SPEED_FIELDS = {"point", "mode", "f_hz", "Lf_m", "L_m", "max_dmf", "speed_at_max_dmf", "fft_outliers"}
_SPEED_PREFIX = ("peak", "trough", "critical", "cancellation")
