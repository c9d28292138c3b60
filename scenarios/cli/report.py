"""vsi report thesis: every study of the thesis through the sweep engine, and the report of our numbers beside its.

Runs the studies of ``vsi study`` (§2.3, §2.4, §4, §5.1, §5.2) in turn, each into
DIR/studies/NAME (resumable: a rerun reads the stored cases back), and writes
DIR/thesis_report.md — the measured run time and its slow parts, every number of the
thesis's ``responses`` beside ours with the difference, the explanation of every
disagreement, the figures, findings and assumptions — and DIR/thesis_report.json.
Every case runs on the Exudyn modal co-simulation unless ``--backend reference``.
"""

from __future__ import annotations

import argparse

from scenarios.backends import BACKENDS
from scenarios.thesis.report import run_report
from scenarios.thesis.studies import STUDIES

HELP = "run every thesis study and write the report of our numbers beside the thesis's"

#: Reports this command writes.
REPORTS = ("thesis",)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi report``."""
    parser.add_argument("report", choices=REPORTS, help="the report: thesis (every study of the thesis)")
    parser.add_argument("--backend", choices=BACKENDS, default="exudyn",
                        help="Exudyn modal co-simulation (default) or the full-FE reference")
    parser.add_argument("--quick", action="store_true", help="coarse grids (a smoke run, not the thesis comparison)")
    parser.add_argument("--out", metavar="DIR", default="out/report", help="output folder (default out/report)")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="local worker processes (default 2)")
    parser.add_argument("--studies", nargs="+", metavar="NAME", default=None,
                        help="run only these studies (default all: see vsi study --list)")
    parser.add_argument("--no-progress", dest="progress", action="store_false",
                        help="no progress bars (default: one over the studies and one per sweep, on stderr)")
    parser.add_argument("--progress", dest="progress", action="store_true", help=argparse.SUPPRESS)


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi report``; returns the exit code."""
    for name in args.studies or ():
        if name not in STUDIES:
            raise ValueError(f"--studies {name!r} is unknown; studies: {', '.join(STUDIES)}")
    md = run_report(args.out, backend=args.backend, quick=args.quick, workers=args.workers, progress=args.progress,
                    studies=args.studies)
    print(f"wrote {md}")
    return 0
