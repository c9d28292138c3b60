"""Line styles that keep many curves apart: the ten tab10 colours, each with its own dash pattern.

Ten HSLM-A trains (or ten sweep lines) get ten distinct colours; the dash patterns keep
neighbours apart in print and for colour-blind readers, and a second set of ten reuses the
colours with other dashes.
"""

from __future__ import annotations

from typing import Any

import matplotlib

#: Dash patterns: solid, dashed, dash-dot, dotted, long dash.
DASHES: tuple[Any, ...] = ("-", "--", "-.", ":", (0, (6, 2)))


def line_style(k: int) -> dict[str, Any]:
    """``color`` and ``linestyle`` of the k-th (0-based) curve of a plot."""
    colours = matplotlib.colormaps["tab10"].colors
    return {"color": colours[k % 10], "linestyle": DASHES[(k + k // 10) % len(DASHES)]}
