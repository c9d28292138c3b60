"""The README's "Python API" example runs as written (the block is read from README.md, not copied)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def api_block() -> str:
    """The first ```python block of the README's "## Python API" section."""
    text = README.read_text(encoding="utf-8")
    section = text.split("\n## Python API\n", 1)[1].split("\n## ", 1)[0]
    m = re.search(r"```python\n(.*?)```", section, flags=re.S)
    assert m, "README.md: no ```python block in the Python API section"
    return m.group(1)


def test_readme_python_api_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    code = api_block()
    assert len(code.splitlines()) <= 22, "the example should stay short"
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    exec(compile(code, str(README), "exec"), ns)  # noqa: S102 (the README's own example)
    plt.close("all")
    assert (tmp_path / "api.png").stat().st_size > 10_000
    df, ds, runs = ns["df"], ns["ds"], ns["runs"]
    assert df.index.name == "t" and df.attrs["units"]["bay1_mid.displacement"] == "m"
    assert ds["displacement"].attrs["units"] == "m" and ds["t"].attrs["units"] == "s"
    # The two back ends agree on the cracked span's peak deflection within 1 %.
    ref = df["bay1_mid.displacement"].abs().max()
    assert float(abs(ds.displacement.sel(point="bay1_mid")).max()) == pytest.approx(ref, rel=0.01)
    # The DataFrame and the Dataset hold what the Result holds.
    assert df["bay1_mid.acceleration"].to_numpy() == pytest.approx(runs["reference"].point("bay1_mid", "acceleration"))
    assert ds.sizes["wheel"] == len(runs["exudyn"].wheel_names) == 8
