"""Figures handed to the command's workers: written by the end of the block, errors raised there, drawn in place
without a pool."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from scenarios.plotting.figure_jobs import figures_in_workers
from scenarios.plotting.thesis_figures import Line, Panel, line_panels
from scenarios.sweep.executors import shared_workers

PANEL = Panel("a sine", "t [s]", "y [m]", [Line(np.linspace(0, 1, 50), np.sin(np.linspace(0, 6, 50)), "sin")])


def test_figures_drawn_by_the_workers_are_written_by_the_end_of_the_block(tmp_path: Path) -> None:
    paths = [tmp_path / f"f{k}.png" for k in range(3)]
    with shared_workers(2), figures_in_workers():
        got = [line_panels([PANEL], p, title=f"figure {k}") for k, p in enumerate(paths)]
        assert got == paths  # the paths at once, as the figure functions return them
    assert all(p.stat().st_size > 1000 for p in paths)  # PNGs written


def test_a_failing_figure_is_raised_at_the_end_of_the_block(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="at least one panel"):
        with shared_workers(2), figures_in_workers():
            line_panels([], tmp_path / "none.png")  # refused in the worker


def test_without_a_pool_the_figure_is_drawn_in_place(tmp_path: Path) -> None:
    with figures_in_workers():
        path = line_panels([PANEL], tmp_path / "here.png")
        assert path.exists() and os.path.getsize(path) > 1000
