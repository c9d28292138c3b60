"""The full thesis report (every study at the thesis's resolution): run with ``pytest -m slow``.

About 15 minutes on 2 cores with the Exudyn back end. Checks that the report compares
every number of the thesis's ``responses``, states its run time, links figures that
exist, and that the physics the thesis rests on holds at full resolution: resonance
speeds V = f·Lf, the chain-mode cancellation speeds, the forced-phase impact-factor peak.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    pytest.importorskip("exudyn_models.backend")
    from scenarios.thesis.report import run_report

    out = tmp_path_factory.mktemp("full_report")
    md = run_report(out, backend="exudyn")
    return md, json.loads((out / "thesis_report.json").read_text(encoding="utf-8"))


def test_full_report_compares_every_thesis_number(report: tuple[Path, dict]) -> None:
    md, data = report
    assert data["uncovered"] == []
    text = md.read_text(encoding="utf-8")
    assert "Every number of `responses` is compared below." in text
    for link in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text):
        assert (md.parent / link).exists(), link
    for study in data["studies"]:
        for c in study["comparisons"]:
            if c["kind"] != "input":
                assert c["note"], c["label"]  # every number says how it was obtained
    assert data["wall_time_s"] > 0


def _numbers(data: dict, key: str) -> dict:
    return next(s for s in data["studies"] if s["key"] == key)["numbers"]


def test_full_2_3_resonance_and_cancellation_follow_the_formulas(report: tuple[Path, dict]) -> None:
    _, data = report
    n = _numbers(data, "2.3")
    for bays in (1, 2, 3):
        s = n["series"][f"{bays}_bay"]
        f2 = s["f_hz"][1]
        for key, v in s.items():
            if key.startswith("resonance_Lf_"):
                lf = float(key.split("_")[2])
                assert abs(v - f2 * lf) <= 0.04 * f2 * lf, key  # eq. 2.20 (k = 1) to a 1 m/s grid + 3 %
        sv = bays / (bays + 2.0)
        assert abs(s["cancellation_Sv"] - sv) <= 0.03, bays  # Sv = n/(n + 2) to the 1 m/s grid
    imp = n["impact_factor"]["1_bay_L1_1.0_point_1"]
    assert abs(imp["sv_at_max_on_beam"] - 0.58) <= 0.03


def test_full_5_critical_speeds_follow_f_times_lf(report: tuple[Path, dict]) -> None:
    _, data = report
    for bays in (1, 2, 3):
        m = _numbers(data, "5.1")[f"{bays}_bay"]
        assert abs(m["vc1_m_s"] - m["formula_m_s"][0]) <= 3.0
        assert abs(m["vc2_m_s"] - m["formula_m_s"][1]) <= 4.0
    for storeys in (1, 2, 3):
        m = _numbers(data, "5.2")[f"{storeys}_storey"]
        assert m["dmf_max"] > 1.5
