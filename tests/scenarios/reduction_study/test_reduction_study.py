"""The reduction study (scenarios.reduction_study.study): its quick run, its files, and the thesis's N + 1 claim."""

import csv
import json

import numpy as np
import pytest
from conftest import assert_pins, at_path

from fe_frame import Scenario, StructureModel, Train, structure_by_name
from fe_frame.reduction.error import passage_metrics
from fe_frame.reduction.mode_selection import select
from fe_frame.reduction.static_vectors import StaticLoadCases
from fe_frame.solver.moving_load_run import run_moving_load
from fe_frame.vehicles.train import train_matrices
from scenarios.data import thesis_numbers
from scenarios.reduction_study.cases import build_train
from scenarios.reduction_study.result import KAPPA, TARGET
from scenarios.reduction_study.study import CASES, QUICK_KEYS, case_by_key, main, run
from scenarios.reduction_study.variants import prepare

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
        # The reference at dt/2 moves the peak deflection by far less than the 0.5 % target.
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


# --- the numbers: thesis tables, closed forms, invariants, the other back end; the rest pinned ------

#: Per quick case: the thesis table of the frame's frequencies (thesis.json ``frequencies_hz``), the
#: member length L [m] (5 m elements, Tables 2.3, 4.3, §5.1) and the train's DOFs off the rail: none
#: for forces, the body of each of the five §5.1 oscillators, body and two bogies in bounce and
#: pitch for each of the three 10-DOF coaches (§4.2).
THESIS_FRAMES = {
    "storey2_forces": ("table_2_4_storey_frames/2_storey/present", 30.0, 0),
    "cracked1bay_oscillators": ("section_5_1_cracked_frames_crack_at_point_11/1_bay", 35.0, 5 * 1),
    "viaduct1bay_coaches": ("table_4_3_viaduct_bay_frames/1_bay/present", 30.0, 3 * 6),
}


def test_quick_cases_are_the_thesis_frames_at_their_resonance(quick):
    study, _ = quick
    for c in study.cases:
        key, storeys, lf = c["case"]["key"], c["case"]["storeys"], c["case"]["resonance_length"]
        table, member, train_dofs = THESIS_FRAMES[key]
        f = np.asarray(c["frequencies_hz"])
        thesis = np.asarray(at_path(thesis_numbers()["frequencies_hz"], table), dtype=float)
        assert np.abs(f[: thesis.size] - thesis).max() <= 1e-4, key  # one unit of the 4th decimal printed
        # A 1-bay frame of N storeys: 3N members of L/5 m elements, 2N + 2 joints, two fixed bases.
        nodes = 2 * storeys + 2 + 3 * storeys * (round(member / 5.0) - 1)
        assert (c["n_free"], c["n_train_dofs"]) == (3 * (nodes - 2), train_dofs), key
        band = c["band"]
        # The deck mode of an N-storey frame is mode N + 1 (thesis §2.4.4); the case runs at its
        # resonance V = f·Lf (eq. 2.20, k = 1), at the thesis's frequency within its digits.
        assert band["dominant_mode"] == storeys + 1, key
        assert band["dominant_hz"] == f[storeys]
        assert c["speed_m_s"] == pytest.approx(thesis[storeys] * lf, abs=1e-4 * lf), key
        axles = np.sort(train_matrices(build_train(case_by_key(key))).wheel_s)
        v = c["speed_m_s"]
        assert band["axle_hz"] == pytest.approx(v / np.diff(axles).min() if axles.size > 1 else v / lf, rel=1e-12)
        assert band["element_hz"] == pytest.approx(v / 5.0, rel=1e-12)
        # f_EN = max(30 Hz, 1.5·f₁, f₃) (EN 1990 A2.4.4.2.1(4)P) and the rule's cut-off (`KAPPA`).
        assert band["filter_hz"] == max(30.0, 1.5 * f[0], f[2])
        assert band["cutoff_hz"] == pytest.approx(max(KAPPA * band["filter_hz"], 1.5 * band["dominant_hz"],
                                                      1.5 * band["axle_hz"], 1.5 * band["element_hz"]), rel=1e-12)
        # The step moves at most one element and resolves f_top with 10 steps a period.
        assert c["dt_s"] <= 5.0 / v * (1 + 1e-12) and c["dt_s"] <= 1 / (10 * c["f_top_hz"]) * (1 + 1e-12)
        # The rule starts from every mode up to the cut-off and adds the next ones while its estimate
        # exceeds the tolerance, within what the step resolves: consecutive modes from the first.
        modal = c["selections"]["modal"]
        n0, n = int(np.count_nonzero(f <= band["cutoff_hz"])), modal["n"]
        assert n >= n0 and modal["mode_numbers"] == list(range(1, n + 1)), key
        assert f[n0 - 1] <= modal["max_frequency_hz"] <= 1 / (10 * c["dt_s"]) * (1 + 1e-12), key
        assert max(c["modal_contributions"], key=lambda d: d["deflection_share"])["mode"] == storeys + 1


def _row(case: dict, label: str) -> dict:
    return next(r for r in case["rows"] if r["label"] == label)


def test_quick_study_rows_that_run_the_same_structure_agree(quick):
    study, _ = quick
    for c in study.cases:
        errors = [k for k in c["rows"][0] if k.startswith("err_")]
        # The rule's row runs the rule's selection (which grows past the κ·f_EN cut-off while its
        # estimate exceeds the tolerance, so it is no longer one of the cut-off rows).
        assert _row(c, "select(modal)")["n"] == c["selections"]["modal"]["n"], c["case"]["key"]
        # One substructure without an interface: its fixed-interface modes are the frame's modes.
        same = [("component-modes", r["label"], "cut-off", "f <= f_EN" if "f_EN = " in r["label"] else
                  f"f <= {KAPPA:.4g} f_EN") for r in c["rows"] if r["family"] == "component-modes"
                 and "0 interfaces" in r["label"]]
        for fam_a, a, fam_b, b in same:
            ra, rb = _row(c, a), _row(c, b)
            assert (ra["family"], rb["family"], ra["n"]) == (fam_a, fam_b, rb["n"]), (c["case"]["key"], a)
            for k in errors:  # the same run up to rounding (errors are differences of peaks)
                assert ra[k] == pytest.approx(rb[k], abs=1e-9, nan_ok=True), (c["case"]["key"], a, k)
        for r in c["rows"]:
            if r["family"] == "rule":
                assert r["worst"] < TARGET, (c["case"]["key"], r["label"])


@pytest.mark.parametrize("key", QUICK_KEYS)
def test_quick_study_reference_agrees_with_the_exudyn_back_end(quick, key):
    # The other back end (its own vehicles, contact and generalised-α integrator) on the rule's
    # modal selection: deflection, filtered accelerations and contact force within 0.1 % of the
    # study's full-FE reference (measured ≤ 5.1e-4: the rule's truncation, ≤ 4.6e-4 here, plus the
    # integrators). Raw deck accelerations differ by up to 65 %: their peaks are set by modes
    # above f_EN that the two integrators damp differently, which is why the metrics filter them.
    backend = pytest.importorskip("exudyn_models.backend")
    study, _ = quick
    ref = next(c for c in study.cases if c["case"]["key"] == key)["reference"]["metrics"]
    p = prepare(case_by_key(key), quick=True)
    sel = p.selections["modal"]
    res = backend.run_exudyn(p.scenario, model=p.model, reduced=sel.reduced_model)
    ours = passage_metrics(res, p.static_loads, filter_hz=sel.band.filter_hz).as_dict()
    for k in ("deck_deflection", "deck_acceleration", "car_body_acceleration", "contact_force"):
        assert ours[k] == pytest.approx(ref[k], rel=1e-3, nan_ok=True), k
    if key == "storey2_forces":
        # Moving forces: the exact modal recursion of the fast path (static correction for the
        # modes above the cut-off) against Newmark's full-FE run: measured 1.9e-4 and 5.2e-5.
        fast = run_moving_load(p.scenario, model=p.model, reduced=sel.reduced_model)
        m = passage_metrics(fast, p.static_loads, filter_hz=sel.band.filter_hz).as_dict()
        assert m["deck_deflection"] == pytest.approx(ref["deck_deflection"], rel=5e-4)
        assert m["deck_acceleration"] == pytest.approx(ref["deck_acceleration"], rel=5e-4)


#: Regression pins: the full-FE reference's peaks of each quick case, the numbers every error of the
#: study is relative to, so that a change that moves them is seen (the checks above hold them to
#: 0.1 % only). Tolerances from their spread over the BLAS kernels (OPENBLAS_CORETYPE = Haswell,
#: Sandybridge, Nehalem) and the machine these values were written on: deflections and car-body
#: accelerations ≤ 9.3e-12, contact forces ≤ 7.3e-11, filtered deck accelerations ≤ 3.5e-9, raw
#: deck accelerations ≤ 6.2e-9 (a raw peak is set by the modes near the step's limit, whose
#: amplitudes are small and whose sums the order of arithmetic moves most).
PIN_TOLERANCE = {"deck_deflection": 1e-9, "car_body_acceleration": 1e-9, "contact_force": 1e-8,
                 "contact_force_raw": 1e-8, "deck_acceleration": 1e-7, "deck_acceleration_raw": 1e-6}
PINNED_REFERENCE = {
    "storey2_forces": {"deck_deflection": 0.005212371580014167, "deck_acceleration": 2.7232596613000872,
                       "deck_acceleration_raw": 9.38429932258763},
    "cracked1bay_oscillators": {"deck_deflection": 0.008692987428449298, "deck_acceleration": 4.324207662691816,
                                "car_body_acceleration": 3.506431121214941, "contact_force": 20136.114493948622,
                                "deck_acceleration_raw": 8.051047600168193, "contact_force_raw": 20161.978946985902},
    "viaduct1bay_coaches": {"deck_deflection": 0.025922241384644096, "deck_acceleration": 1.9020843484287997,
                            "car_body_acceleration": 0.49119559908661004, "contact_force": 11415.828866069309,
                            "deck_acceleration_raw": 1.9075653713928644, "contact_force_raw": 11451.877621655818},
}


def test_quick_study_reference_peaks_are_pinned(quick):
    study, _ = quick
    for c in study.cases:
        key = c["case"]["key"]
        pins = {k: (v, PIN_TOLERANCE[k]) for k, v in PINNED_REFERENCE[key].items()}
        assert_pins(c["reference"]["metrics"], pins, key)
