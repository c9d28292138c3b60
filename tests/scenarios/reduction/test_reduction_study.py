"""The reduction study (scenarios.reduction.study): its quick run, its files, and the thesis's N + 1 claim."""

import csv
import json

import numpy as np
import pytest

from fe_frame import Scenario, StructureModel, Train, structure_by_name
from fe_frame.reduction.mode_selection import select
from fe_frame.reduction.static_vectors import StaticLoadCases
from scenarios.reduction.cases import build_train
from scenarios.reduction.study import CASES, QUICK_KEYS, case_by_key, main, run

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("reduction_study")
    return run(out, quick=True), out


def test_quick_study_writes_its_report_tables_and_figures(quick):
    study, out = quick
    assert [c["case"]["key"] for c in study.cases] == list(QUICK_KEYS)
    for name in ("report.md", "errors.csv", "cases.json", "fronts_dofs.png", "fronts_time.png",
                 "metric_convergence.png", "storey_modes.png"):
        assert (out / name).stat().st_size > 0, name
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == PNG
    report = (out / "report.md").read_text()
    for heading in ("## Cases", "## The selection rule", "## How well the reference itself has converged",
                    "## Error–cost fronts", "### An N-storey frame needs at least N + 1 modes", "## Findings"):
        assert heading in report
    for png in ("fronts_dofs.png", "fronts_time.png", "metric_convergence.png", "storey_modes.png"):
        assert f"]({png})" in report
    with open(out / "errors.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == sum(len(c["rows"]) for c in study.cases)
    assert {r["family"] for r in rows} >= {"first-n", "deck-share", "cut-off", "craig-bampton", "static-correction",
                                          "rule"}
    assert json.loads((out / "cases.json").read_text())[0]["case"]["key"] == QUICK_KEYS[0]


def test_quick_study_errors_behave(quick):
    study, _ = quick
    for c in study.cases:
        first = sorted((r for r in c["rows"] if r["family"] == "first-n"), key=lambda r: r["n"])
        # One mode is the sway mode of every frame here: it misses most of the deck response.
        assert first[0]["err_deck_deflection"] > 0.5, c["case"]["key"]
        # All modes the step resolves: the deflection within 0.5 %.
        assert first[-1]["err_deck_deflection"] < 0.005, c["case"]["key"]
        # The reference at dt/2 moves the peak deflection by far less than the target.
        assert c["reference"]["dt_sensitivity"]["deck_deflection"] < 1e-3, c["case"]["key"]
        shares = [d["deflection_share"] for d in c["modal_contributions"]]
        assert max(shares) > 0.5  # one mode dominates the resonant passage


def test_n_plus_one_claim_in_the_quick_study(quick):
    # Thesis §2.4.4: the 2-storey frame's first two modes are sway modes; the third is the
    # deck mode that resonates (thesis.json dominant_mode_at_P1: 3).
    study, _ = quick
    c = next(c for c in study.cases if c["case"]["key"] == "storey2_forces")
    assert c["band"]["dominant_mode"] == 3
    first = {r["n"]: r for r in c["rows"] if r["family"] == "first-n"}
    assert first[2]["err_deck_deflection"] > 0.9  # measured 98.9 %
    assert first[3]["err_deck_deflection"] < first[2]["err_deck_deflection"] / 3  # measured 23 %
    dominant = max(c["modal_contributions"], key=lambda d: d["deflection_share"])
    assert dominant["mode"] == 3


@pytest.mark.parametrize("storeys", [1, 2, 3, 4])
def test_n_storey_frame_deck_lives_in_mode_n_plus_one(storeys):
    # Thesis §2.4.4 and thesis.json section_2_4 dominant_mode_at_P1 = N + 1 for N = 1..4: the
    # first N modes sway the columns and carry none of the static deck deflection under the
    # §2.4 train; mode N + 1 is the one carrying most of it. N + 1 modes are necessary, not
    # sufficient: they still miss 15–65 % of the static deflection (measured 14.7, 41.5,
    # 56.7, 64.6 %).
    frame = structure_by_name(f"table_2_3_storey_frame_{storeys}")
    model = StructureModel.build(frame, None, n_modes=20)
    sc = Scenario(frame, Train.moving_forces([60822.0] * 5, spacing=15.0), speed=50.0, dt=1e-3)
    s = select(model, sc, method="modal", max_frequency_hz=np.inf)
    assert s.band.dominant_mode == storeys + 1
    cases = StaticLoadCases(model, sc)
    assert cases.residual(model.reduced(storeys)) > 0.99
    assert 0.1 < cases.residual(model.reduced(storeys + 1)) < 0.7


def test_cases_are_well_formed():
    keys = [c.key for c in CASES]
    assert len(set(keys)) == len(keys)
    for c in CASES:
        structure_by_name(c.structure)
        assert build_train(c).length > 0
    with pytest.raises(ValueError, match="unknown"):
        case_by_key("no_such_case")


def test_cli_lists_the_cases(capsys):
    assert main(["--list"]) == 0
    listing = capsys.readouterr().out
    assert all(c.key in listing for c in CASES)


#: The quick study's cases (cases.json without its CPU times) as written before the study was
#: reorganised (issue 13): errors, selections, modal contributions must stay as they are.
PINNED = __import__("pathlib").Path(__file__).with_name("data") / "quick_cases.json"
TIMING = {"cpu_time_s", "time_ratio", "prepare_time_s", "wall_time_s"}


def _without_timing(x):
    if isinstance(x, dict):
        return {k: _without_timing(v) for k, v in x.items() if k not in TIMING}
    if isinstance(x, list):
        return [_without_timing(v) for v in x]
    return x


def _assert_same(ours, pinned, where):
    if isinstance(pinned, dict):
        assert sorted(ours) == sorted(pinned), where
        for k in pinned:
            _assert_same(ours[k], pinned[k], f"{where}/{k}")
    elif isinstance(pinned, list):
        assert len(ours) == len(pinned), where
        for i, (a, b) in enumerate(zip(ours, pinned)):
            _assert_same(a, b, f"{where}[{i}]")
    elif isinstance(pinned, float):
        assert (np.isnan(pinned) and np.isnan(ours)) or ours == pytest.approx(pinned, rel=1e-9, abs=1e-15), where
    else:
        assert ours == pinned, where


def test_quick_study_numbers_are_pinned(quick):
    _, out = quick
    ours = _without_timing(json.loads((out / "cases.json").read_text()))
    _assert_same(ours, json.loads(PINNED.read_text()), "cases")
