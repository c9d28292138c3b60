"""The README's example of a chosen reduction (component-mode synthesis) runs as written and its estimate holds."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def reduction_block() -> str:
    """The ```python block of the README's "## Reducing the structure" section."""
    text = README.read_text(encoding="utf-8")
    section = text.split("\n## Reducing the structure", 1)[1].split("\n## ", 1)[0]
    m = re.search(r"```python\n(.*?)```", section, flags=re.S)
    assert m, "README.md: no ```python block in the Reducing the structure section"
    return m.group(1)


def test_readme_reduction_example_runs_and_its_estimate_holds(capsys: pytest.CaptureFixture) -> None:
    pytest.importorskip("exudyn")
    ns: dict = {}
    exec(compile(reduction_block(), str(README), "exec"), ns)  # noqa: S102 (the README's own example)
    cms, full, sel = ns["cms"], ns["full"], ns["sel"]
    assert sel.method == "cms" and cms.metadata.extras.n_bodies == 3  # one Exudyn body per bay
    assert "cms: 3 substructures" in capsys.readouterr().out
    # Within the tolerance by its own estimate; the filtered deck accelerations against the full FE model are
    # within that bound, relative to their largest peak over the spans (measured 0.27 % at most, bound 0.32 %).
    assert sel.estimated_error <= sel.tolerance
    peaks = {k: [r.metadata.plausibility.filtered_peaks[f"{p.name}.acceleration"] for p in ns["spans"]]
             for k, r in (("cms", cms), ("full", full))}
    worst = max(abs(a - b) for a, b in zip(peaks["cms"], peaks["full"])) / max(peaks["full"])
    assert worst <= sel.estimates["deck_acceleration"]
