"""The registry of the thesis's studies: their names, modules, runner and shared command line.

`STUDIES` maps a thesis section (2.3, 2.4, 4, 5.1, 5.2) to the module of its study; every
module provides ``run(out_dir, *, backend, quick, workers, progress)`` (built by
`scenarios.thesis.template.study_runner`). `run_study` runs one and writes its
``study.md`` and ``result.json``; `study_main` is the command line of a study script
(``python -m scenarios.thesis.section_2_3_bay_frames`` etc.). ``vsi study`` and
``vsi report thesis`` (`scenarios.cli`) are built on these.
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

from scenarios.backends import BACKENDS
from scenarios.sweep.executors import shared_workers
from scenarios.thesis.compare import ThesisStudyResult
from scenarios.thesis.study_files import write_study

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


def study_module(name: str) -> ModuleType:
    """The module of study ``name`` (a `STUDIES` key).

    Imported by name, so that this registry does not depend on the studies (they use it for their command line).

    Raises
    ------
    ValueError
        If ``name`` is not a study.
    """
    if name not in STUDIES:
        raise ValueError(f"study {name!r} is unknown; studies: {', '.join(STUDIES)}")
    return importlib.import_module(STUDIES[name][0])


def add_common_arguments(parser: argparse.ArgumentParser, default_out: str) -> None:
    """The options every study shares (``vsi study`` and the study scripts): back end, grids, output, workers."""
    parser.add_argument("--backend", choices=BACKENDS, default="exudyn",
                        help="Exudyn modal co-simulation (default) or the full-FE reference")
    parser.add_argument("--quick", action="store_true", help="coarse grids (a smoke run, not the thesis's)")
    parser.add_argument("--out", metavar="DIR", default=None, help=f"output folder (default {default_out})")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="local worker processes (default 2)")
    parser.add_argument("--progress", action="store_true", help="progress bars of the sweeps")


def run_study(name: str, out: str | Path, *, backend: str = "exudyn", quick: bool = False, workers: int = 2,
              progress: bool = False) -> ThesisStudyResult:
    """Run study ``name`` into ``out`` and write its ``study.md`` and ``result.json``.

    Parameters
    ----------
    name : str
        A `STUDIES` key.
    out : str or Path
        The study's folder (sweeps, figures, ``study.md``, ``result.json``).
    backend : {"exudyn", "reference"}
        Back end of every case.
    quick : bool
        Coarse grids (a smoke run).
    workers : int
        Local worker processes of the sweep engine.
    progress : bool
        Show the sweeps' progress bars.

    Returns
    -------
    ThesisStudyResult
    """
    with shared_workers(workers):  # the study's sweeps share one pool: its workers start once
        result = study_module(name).run(Path(out), backend=backend, quick=quick, workers=workers, progress=progress)
    write_study(result, Path(out))
    return result


def print_study(result: ThesisStudyResult, out: Path) -> None:
    """One line per compared number of ``result`` and the files written into ``out``, on stdout."""
    print(f"{result.title}: {result.backend} back end, {result.wall_time_s:.1f} s")
    for c in result.comparisons:
        if c.kind == "input":
            continue
        print(f"  {c.label:<58} thesis {c.thesis:10.4g} ours {c.ours:10.4g} {c.unit:<4} {c.status}")
    print(f"  wrote {out / 'study.md'}, {out / 'result.json'} and {len(result.figures)} figure(s) in {out / 'figures'}")


def study_main(name: str, argv: Sequence[str] | None = None) -> int:
    """The command line of a study script (``python -m scenarios.thesis.section_...``); returns the exit code."""
    module = study_module(name)
    parser = argparse.ArgumentParser(prog=f"python -m {STUDIES[name][0]}", description=module.__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_common_arguments(parser, f"out/study/{name}")
    args = parser.parse_args(argv)
    out = Path(args.out or f"out/study/{name}")
    result = run_study(name, out, backend=args.backend, quick=args.quick, workers=args.workers,
                       progress=args.progress)
    print_study(result, out)
    return 0
