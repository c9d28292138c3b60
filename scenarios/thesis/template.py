"""The template every thesis study follows: settings in, one `ThesisStudyResult` out, timed; one command line.

A study module keeps only its science, a *body* ``body(settings, result)`` that runs its
sweeps (`scenarios.thesis.sweeps.run_study_sweep`) and fills ``result`` (comparisons,
numbers, figures, findings, assumptions, sweep timings). `study_runner` wraps it into the
``run(out_dir, *, backend, quick, workers, progress)`` of `scenarios.thesis.studies`
(building the settings and the empty result, stamping the wall time), and `study_command`
gives the module its ``main(argv)`` (``python -m scenarios.thesis.<module>``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Protocol

from scenarios.plotting.figure_jobs import figures_in_workers
from scenarios.thesis.compare import ThesisStudyResult
from scenarios.thesis.sweeps import StudySettings

#: A study's science: runs with ``settings`` and fills the ``result`` it is given.
StudyBody = Callable[[StudySettings, ThesisStudyResult], None]


class StudyRun(Protocol):
    """The ``run`` of a study module."""

    def __call__(self, out_dir: str | Path, *, backend: str = "exudyn", quick: bool = False, workers: int = 2,
                 progress: bool = False) -> ThesisStudyResult: ...


def study_runner(key: str, title: str, body: StudyBody) -> StudyRun:
    """The ``run`` function of study ``key`` whose science is ``body``.

    Parameters
    ----------
    key : str
        Study name (a `scenarios.thesis.studies.STUDIES` key), e.g. "2.3".
    title : str
        The study's title in its files and the report.
    body : callable
        ``body(settings, result)``: runs the study and fills ``result``; its docstring says
        what ``quick`` coarsens.

    Returns
    -------
    callable
        ``run(out_dir, *, backend="exudyn", quick=False, workers=2, progress=False) -> ThesisStudyResult``,
        with ``wall_time_s`` the wall time of the whole study [s].
    """

    def run(out_dir: str | Path, *, backend: str = "exudyn", quick: bool = False, workers: int = 2,
            progress: bool = False) -> ThesisStudyResult:
        t0 = time.perf_counter()
        settings = StudySettings(Path(out_dir), backend, quick, workers, progress)
        result = ThesisStudyResult(key, title, backend)
        with figures_in_workers():  # drawn by the idle workers while the next sweeps are set up
            body(settings, result)
        return replace(result, wall_time_s=time.perf_counter() - t0)

    run.__doc__ = f"""Run study {key} ({title}) into ``out_dir`` and return its numbers beside the thesis's.

    {(body.__doc__ or "").strip()}

    Parameters
    ----------
    out_dir : str or Path
        Study folder (sweeps under ``sweeps/``, PNGs under ``figures/``).
    backend : {{"exudyn", "reference"}}
        Back end of every case.
    quick : bool
        Coarse grids (smoke tests; see above).
    workers : int
        Local worker processes of the sweep engine.
    progress : bool
        Show progress bars.

    Returns
    -------
    ThesisStudyResult
    """
    run.__name__ = run.__qualname__ = "run"
    return run


def study_command(key: str) -> Callable[[Sequence[str] | None], int]:
    """The ``main(argv=None) -> int`` of study ``key``'s module: its command line.

    See `scenarios.thesis.studies.study_main`.
    """

    def main(argv: Sequence[str] | None = None) -> int:
        # Imported when run: the registry imports the study modules (by name) and so sits above them.
        from scenarios.thesis.studies import study_main

        return study_main(key, argv)

    main.__doc__ = f"Command line of study {key}: ``python -m`` its module; returns the exit code."
    return main
