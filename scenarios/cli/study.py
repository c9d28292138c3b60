"""vsi study NAME: one study of the thesis, run through the sweep engine, its numbers beside the thesis's.

NAME is a thesis section (``vsi study --list``): 2.3 (multi-bay frames under moving
forces), 2.4 (multi-storey frames), 4 (vehicle trains on 1–3-bay viaduct frames), 5.1
(cracked bay frames under oscillators), 5.2 (cracked storey frames under coaches).
Every case runs on the Exudyn modal co-simulation unless ``--backend reference`` (the
full-FE direct integration). Writes into DIR (default out/study/NAME): the sweeps
(``sweeps/<name>/``, resumable: rerunning skips finished cases), the figures
(``figures/*.png``), ``study.md`` (the comparison table, figures, findings and
assumptions) and ``result.json`` (the same numbers). ``--quick`` runs coarse grids.
The same studies run as scripts: ``python -m scenarios.thesis.section_2_3_bay_frames`` etc.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from scenarios.thesis.studies import STUDIES, add_common_arguments, print_study, run_study

HELP = "run one study of the thesis (§2.3, §2.4, §4, §5.1, §5.2) and compare with its numbers"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi study``."""
    parser.add_argument("name", nargs="?", metavar="NAME", help=f"the study: {', '.join(STUDIES)}")
    parser.add_argument("--list", action="store_true", help="list the studies and exit")
    add_common_arguments(parser, "out/study/NAME")


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi study``; returns the exit code."""
    if args.list or not args.name:
        for k, (_, text) in STUDIES.items():
            print(f"{k:<5} {text}")
        return 0
    out = Path(args.out or f"out/study/{args.name}")
    result = run_study(args.name, out, backend=args.backend, quick=args.quick, workers=args.workers,
                       progress=args.progress)
    print_study(result, out)
    return 0
