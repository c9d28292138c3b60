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
import importlib
from collections.abc import Sequence
from pathlib import Path

from scenarios.simulate import BACKENDS
from scenarios.thesis.compare import StudyResult

HELP = "run one study of the thesis (§2.3, §2.4, §4, §5.1, §5.2) and compare with its numbers"

#: Study name -> (module, one-line description). Each module provides ``run(out_dir, *, backend, quick, ...)``.
STUDIES: dict[str, tuple[str, str]] = {
    "2.3": ("scenarios.thesis.section_2_3_bay_frames",
            "multi-bay frames under a moving force and ten forces (Figs 2.8-2.22)"),
    "2.4": ("scenarios.thesis.section_2_4_storey_frames", "multi-storey frames under moving forces (Figs 2.26-2.34)"),
    "4": ("scenarios.thesis.section_4_train_modes", "4-DOF cars and 10-DOF coaches on 1-3-bay frames (Figs 4.3-4.12)"),
    "5.1": ("scenarios.thesis.section_5_1_cracked_bay_frames",
            "cracked 1-3-bay frames under ten oscillators (Figs 5.3-5.18)"),
    "5.2": ("scenarios.thesis.section_5_2_cracked_storey_frames", "cracked 1-3-storey frames under five coaches "
            "(Figs 5.22-5.25)"),
}


def study_module(name: str):  # noqa: ANN201 (a module)
    """The module of study ``name`` (a `STUDIES` key)."""
    if name not in STUDIES:
        raise ValueError(f"study {name!r} is unknown; studies: {', '.join(STUDIES)}")
    return importlib.import_module(STUDIES[name][0])


def _common_arguments(parser: argparse.ArgumentParser, default_out: str) -> None:
    parser.add_argument("--backend", choices=BACKENDS, default="exudyn",
                        help="Exudyn modal co-simulation (default) or the full-FE reference")
    parser.add_argument("--quick", action="store_true", help="coarse grids (a smoke run, not the thesis's)")
    parser.add_argument("--out", metavar="DIR", default=None, help=f"output folder (default {default_out})")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="local worker processes (default 2)")
    parser.add_argument("--progress", action="store_true", help="progress bars of the sweeps")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi study``."""
    parser.add_argument("name", nargs="?", metavar="NAME", help=f"the study: {', '.join(STUDIES)}")
    parser.add_argument("--list", action="store_true", help="list the studies and exit")
    _common_arguments(parser, "out/study/NAME")


def run_study(name: str, out: str | Path, *, backend: str = "exudyn", quick: bool = False, workers: int = 2,
              progress: bool = False) -> StudyResult:
    """Run study ``name`` into ``out`` and write its ``study.md`` and ``result.json``."""
    from scenarios.thesis.report import write_study

    result = study_module(name).run(Path(out), backend=backend, quick=quick, workers=workers, progress=progress)
    write_study(result, Path(out))
    return result


def _print(result: StudyResult, out: Path) -> None:
    print(f"{result.title}: {result.backend} back end, {result.wall_time_s:.1f} s")
    for c in result.comparisons:
        if c.kind == "input":
            continue
        print(f"  {c.label:<58} thesis {c.thesis:10.4g} ours {c.ours:10.4g} {c.unit:<4} {c.status}")
    print(f"  wrote {out / 'study.md'}, {out / 'result.json'} and {len(result.figures)} figure(s) in {out / 'figures'}")


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi study``; returns the exit code."""
    if args.list or not args.name:
        for k, (_, text) in STUDIES.items():
            print(f"{k:<5} {text}")
        return 0
    out = Path(args.out or f"out/study/{args.name}")
    result = run_study(args.name, out, backend=args.backend, quick=args.quick, workers=args.workers,
                       progress=args.progress)
    _print(result, out)
    return 0


def study_main(name: str, argv: Sequence[str] | None = None) -> int:
    """The command line of a study script (``python -m scenarios.thesis_...``); returns the exit code."""
    module = study_module(name)
    parser = argparse.ArgumentParser(prog=f"python -m {STUDIES[name][0]}", description=module.__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    _common_arguments(parser, f"out/study/{name}")
    args = parser.parse_args(argv)
    out = Path(args.out or f"out/study/{name}")
    result = run_study(name, out, backend=args.backend, quick=args.quick, workers=args.workers,
                       progress=args.progress)
    _print(result, out)
    return 0
