"""The thesis figures are laid out once and drawn once: the same PNG, byte for byte, as matplotlib's own
save with the constrained layout engine on (which draws each figure twice: once without output to lay it out)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure

from fe_frame.io_safety import save_figure
from scenarios.plotting import thesis_figures as tf

T = np.linspace(0.0, 1.0, 2000)
X, Y = np.linspace(0.0, 1.0, 12), np.linspace(0.0, 2.0, 9)
Z = np.sin(3 * X)[None, :] * np.cos(2 * Y)[:, None]
FIGURES = {
    "lines": lambda p: tf.line_panels.__wrapped__(
        [tf.Panel(f"panel {i}", "t [s]", "u [m]", [tf.Line(T, np.sin(20 * T * (i + 1)), "u"),
                                                   tf.Line(T, np.cos(9 * T), "v", "--")],
                  [tf.Mark("resonance", x=0.3), tf.Mark("peak", x=0.5, y=0.2)], shade_from=0.7) for i in range(3)],
        p, ncols=2, title="three panels"),
    "surface": lambda p: tf.surface_contour.__wrapped__(X, Y, Z, p, xlabel="V [m/s]", ylabel="Lf [m]", zlabel="DMF [-]",
                                                        title="surface", marks=[tf.Mark("m", 0.5, 1.0)]),
    "maps": lambda p: tf.map_panels.__wrapped__(
        [tf.MapPanel("map", X, Y, Z, "V [m/s]", "f [Hz]", "A [mm]", hlines=((0.5, "f1"),))] * 2, p, title="maps"),
}


def _saved_with_the_layout_engine(fig: Figure, path: Path) -> Path:
    save_figure(fig, path, dpi=tf.DPI)
    plt.close(fig)
    return path


@pytest.mark.parametrize("kind", sorted(FIGURES))
def test_one_layout_pass_and_one_draw_give_matplotlibs_png(kind: str, tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    draws: list[int] = []
    real = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: draws.append(1) or real(self, renderer))
    once = FIGURES[kind](tmp_path / "once.png")
    assert draws == [1]
    monkeypatch.setattr(tf, "_finish", _saved_with_the_layout_engine)
    twice = FIGURES[kind](tmp_path / "twice.png")
    assert len(draws) == 3
    assert once.read_bytes() == twice.read_bytes()
