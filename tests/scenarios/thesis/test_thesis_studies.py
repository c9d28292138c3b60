"""The thesis studies on coarse grids, and the pieces they are built from.

Each study runs once per session with ``quick=True`` on the reference back end (full-FE
direct integration: always available) into one folder; the quick report then reads the
stored sweeps back. The checks are physics a coarse grid can resolve: resonance peaks
where V = f·Lf/k puts them, cancellation where the free vibration a load leaves
vanishes, the impact factor's peak near Sv ≈ 0.58. One study also runs on the Exudyn
co-simulation when it is importable. The full runs are in test_thesis_report_slow.py.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_pins, at_path

from fe_frame import cancellation_speeds
from fe_frame.fem.structure_library import small_frame, storey_frame
from scenarios.cli.main import main
from scenarios.data import thesis_numbers
from scenarios.thesis.bay_frames_force_series import chain_cancellation_sv
from scenarios.thesis.bay_frames_impact_factor import small_effect_limit
from scenarios.thesis.compare import (
    RELATIVE_TOLERANCE,
    SPEED_TOLERANCE_M_S,
    THESIS_RESPONSES,
    Comparison,
    numeric_leaves,
    thesis_number,
    uncovered,
)
from scenarios.thesis.curve_readings import plateau, window_peak, windowed_extremum
from scenarios.thesis.studies import STUDIES, run_study
from scenarios.thesis.sweeps import mode_frequencies_hz, modes_for_time_step, static_truncation, toml_text

BACKEND = "reference"


@pytest.fixture(scope="session")
def report_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("thesis_report")


@pytest.fixture(scope="session")
def study(report_dir: Path):  # noqa: ANN201 (a getter)
    cache: dict = {}

    def get(name: str):  # noqa: ANN202
        if name not in cache:
            cache[name] = run_study(name, report_dir / "studies" / name, backend=BACKEND, quick=True, workers=2)
        return cache[name]

    return get


def _comparison(result, label_part: str) -> Comparison:  # noqa: ANN001
    hits = [c for c in result.comparisons if label_part in c.label]
    assert hits, f"no comparison labelled {label_part!r}; have {[c.label for c in result.comparisons]}"
    return hits[0]


# --- the pieces ------------------------------------------------------------------------------


def test_builtin_responses_equal_the_shared_thesis_json(shared_thesis_json: dict) -> None:
    assert shared_thesis_json["responses"] == THESIS_RESPONSES


def test_toml_text_round_trips_the_sweep_layout() -> None:
    data = {"name": 'a "quoted" name', "structure": {"name": "x", "element_size": 0.125},
            "train": {"loads": [50.0, 50.0], "spacing": 1e-5},
            "run": {"speed": 0.1 + 0.2, "n_modes": 7, "flag": True},
            "outputs": [{"name": "p1", "deck_x": 0.5}, {"name": "p2", "point": 4, "direction": "horizontal"}],
            "sweep": {"speed": [1.0, 2.5], "options": {"histories": ["p1.displacement"]}}}
    assert tomllib.loads(toml_text(data)) == data  # floats exactly, nesting and order of tables
    with pytest.raises(ValueError, match="run.speed must be finite"):
        toml_text({"run": {"speed": math.nan}})


@pytest.mark.parametrize(("bays", "expected"), [(1, 1 / 3), (2, 1 / 2), (3, 3 / 5)])
def test_chain_mode_cancellation_leaves_no_free_vibration(bays: int, expected: float) -> None:
    # Mode shape: alternating half-sines over n spans, sin(πx/L); a unit force crossing the
    # whole chain in T = nL/V drives the mode with sin(Ωt), Ω = πV/L. Its free vibration
    # after leaving is ∝ |∫₀ᵀ sin(Ωt)·e^{-iωt} dt|, which must vanish at Sv = n/(n + 2).
    sv = chain_cancellation_sv(bays)
    assert sv == pytest.approx(expected, rel=1e-14)
    L, omega = 1.0, 2 * np.pi * 50.0
    V = sv * omega * L / np.pi
    T = bays * L / V
    t = np.linspace(0.0, T, 200_001)
    integrand = np.sin(np.pi * V / L * t) * np.exp(-1j * omega * t)
    residual = abs(np.trapezoid(integrand, t))
    scale = abs(np.trapezoid(np.sin(np.pi * V / L * t) * np.exp(-1j * omega * t * 0.8), t))
    assert residual < 1e-8 * scale  # trapezoid error O(h²) with 2e5 intervals
    if bays == 1:  # one span: the simple beam's cancellation V = 2fL/(2i − 1) with i = 2
        v_ss = cancellation_speeds(omega / (2 * np.pi), L, 2)[1]
        assert np.pi * v_ss / (omega * L) == pytest.approx(sv, rel=1e-12)


def test_window_peak_plateau_and_limits_on_closed_forms() -> None:
    t = np.linspace(0.0, 2.0, 2001)
    u = np.sin(np.pi * t)  # |u| = 1 at t = 0.5 and 1.5
    assert window_peak(t, u, 0.0, 1.0) == pytest.approx(1.0, abs=1e-12)
    assert window_peak(t, u, 0.0, 0.25) == pytest.approx(np.sin(np.pi / 4), abs=1e-12)
    x = np.linspace(0.0, 1.0, 101)
    y = 1.0 - (x - 0.6) ** 2  # within 2 % of the max 1 for |x − 0.6| ≤ √0.02 = 0.1414
    lo, hi = plateau(x, y)
    assert (lo, hi) == pytest.approx((0.46, 0.74), abs=1e-9)  # grid points inside 0.6 ± 0.1414
    lo, hi = plateau(x, 1.0 + (x - 0.3) ** 2, kind="min")
    assert (lo, hi) == pytest.approx((0.16, 0.44), abs=1e-9)
    assert small_effect_limit(np.array([0.1, 0.2, 0.3, 0.4]), np.array([0.01, -0.04, 0.06, 0.02])) == 0.2
    assert math.isnan(small_effect_limit(np.array([0.1, 0.2]), np.array([0.2, 0.0])))
    speeds = np.arange(30.0, 91.0)
    dmf = np.exp(-((speeds - 40.0) / 3) ** 2) + 2 * np.exp(-((speeds - 85.0) / 3) ** 2)
    assert windowed_extremum(speeds, dmf, 42.0, 0.15, kind="max") == 40.0  # not the larger peak at 85
    assert math.isnan(windowed_extremum(speeds, dmf, 200.0, 0.1, kind="max"))


def test_comparison_status_follows_the_stated_tolerances() -> None:
    key = "section_5_2_dmf_maxima/1_storey/V_m_s"  # 58 m/s, read off a plot
    assert Comparison(key, "", 58.0, 58.0 + SPEED_TOLERANCE_M_S, "m/s", "speed_read").status == "agrees"
    assert Comparison(key, "", 58.0, 58.0 + SPEED_TOLERANCE_M_S + 0.1, "m/s", "speed_read").status == "differs"
    key = "section_5_2_dmf_maxima/1_storey/dmf_max"
    assert Comparison(key, "", 2.91, 2.91 * (1 + RELATIVE_TOLERANCE * 0.99), "-", "value").status == "agrees"
    assert Comparison(key, "", 2.91, 2.91 * (1 - RELATIVE_TOLERANCE * 1.01), "-", "value").status == "differs"
    assert Comparison(key, "", 8.0, 9.0, "", "exact").status == "differs"
    assert Comparison(key, "", 8.0, math.nan, "", "exact").status == "not determined"
    assert Comparison(key, "", 8.0, 8.0, "", "input").status == "input"
    with pytest.raises(ValueError, match="kind"):
        Comparison(key, "", 1.0, 1.0, "", "guess")


def test_every_thesis_response_number_is_addressable() -> None:
    leaves = list(numeric_leaves())
    assert len(leaves) == 132  # the numbers of thesis.json `responses` (booleans and strings excluded)
    for key, value in leaves:
        assert thesis_number(key) == value
    fake = [Comparison(k, "", v, v, "", "input") for k, v in leaves]
    assert uncovered(fake) == []
    assert uncovered(fake[1:]) == [leaves[0][0]]
    with pytest.raises(KeyError):
        thesis_number("section_2_3_impact_factor_peaks/definition")


def test_modal_path_keeps_every_mode_the_step_resolves() -> None:
    frame = storey_frame(2)
    f = mode_frequencies_hz(frame)
    n = modes_for_time_step(frame, 0.005)
    assert f[n - 1] <= 20.0 < f[n]  # 1/(10·dt) = 20 Hz
    with pytest.raises(ValueError, match="resolves no mode"):
        modes_for_time_step(frame, 1.0)


def test_static_truncation_is_one_with_every_mode_and_grows_with_the_modes() -> None:
    frame = small_frame(1)  # 33 free DOFs
    shares = [static_truncation(frame, n, 0.5) for n in (1, 2, 6, 33)]
    assert shares[-1] == pytest.approx(1.0, abs=1e-9)  # the full modal sum is the FE flexibility
    assert all(a <= b + 1e-12 for a, b in zip(shares, shares[1:]))  # each mode adds φ²/ω² ≥ 0
    assert shares[0] == pytest.approx(0.0, abs=1e-6)  # mode 1 sways the columns: no deck deflection


# --- the studies, coarse -------------------------------------------------------------------------


def _png_ok(result) -> None:  # noqa: ANN001
    assert result.figures
    for fig in result.figures:
        assert fig.path.exists() and fig.path.stat().st_size > 10_000, fig.path  # a drawn figure, not a stub


def test_study_2_3_impact_factor_resonance_and_cancellation(study) -> None:  # noqa: ANN001
    r = study("2.3")
    _png_ok(r)
    imp = r.numbers["impact_factor"]["1_bay_L1_1.0_point_1"]
    # Quick grid: Sv = 0.1, 0.3, 0.5, 0.6, … 0.9; the peak of I while the force is on the beam
    # (the thesis: 0.58) must be the grid point next to it, the whole-run one not below it.
    assert abs(imp["sv_at_max_on_beam"] - 0.58) <= 0.1
    assert imp["sv_at_max_whole"] >= imp["sv_at_max_on_beam"]
    series = r.numbers["series"]["1_bay"]
    f2 = series["f_hz"][1]
    # Ten forces at Lf = 1 m resonate at V = f₂·Lf (eq. 2.20, k = 1): within the 5 m/s grid step.
    assert abs(series["resonance_Lf_1.0_V_m_s"] - f2 * 1.0) <= 5.0
    # One force leaves mode 2 at rest at Sv = 1/3 (V = 2f₂L1/3): within the grid step.
    assert abs(series["cancellation_V_m_s"] - 2 * f2 / 3) <= 5.0
    assert _comparison(r, "1-bay: cancellation speed").status == "agrees"


def test_study_2_4_peak_point_p1_is_the_deck_mode_resonance(study) -> None:  # noqa: ANN001
    r = study("2.4")
    _png_ok(r)
    p1 = r.numbers["1_storey"]["points"][0]
    f2 = r.numbers["1_storey"]["f_hz"][1]
    assert p1["mode"] == 2  # the first mode with vertical motion of the top beam
    assert abs(p1["v"] - f2 * 15.0) <= 5.0  # V = f₂·Lf at Lf = 15 m, on a 5 m/s grid
    assert _comparison(r, "1-storey P1: dominant mode").status == "agrees"


def test_study_4_coaches_excite_mode_2_at_f2_times_the_coach_length(study) -> None:  # noqa: ANN001
    r = study("4")
    _png_ok(r)
    crit = {c["mode"]: c for c in r.numbers["10dof_1bay"]}
    c2 = crit[2]
    # Five coaches 23.5 m long: the peak of mode 2's free vibration within 3 m/s of f₂·Lf
    # (a 2 m/s grid; five damped multi-axle vehicles shift the peak by less than a step).
    assert abs(c2["v"] - c2["formula_v"]) <= 3.0
    assert c2["f_hz"] == pytest.approx(1.8477, rel=2e-3)  # Table 4.3, 30 m members


def test_study_5_1_critical_speeds_are_f_times_lf(study) -> None:  # noqa: ANN001
    r = study("5.1")
    _png_ok(r)
    n = r.numbers["1_bay"]
    for v, formula in ((n["vc1_m_s"], n["formula_m_s"][0]), (n["vc2_m_s"], n["formula_m_s"][1])):
        assert abs(v - formula) <= 3.0  # eq. 5.1, k = 1, on the ±3 m/s window of the quick grid
    assert n["f_hz"][0] == pytest.approx(0.7909, rel=1e-3)  # §5.1, crack at point 11
    assert n["f_hz"][1] == pytest.approx(2.9726, rel=1e-3)
    hist = [f for f in r.findings if "sprung mass peak acceleration" in f]
    a = [float(re.search(r"acceleration ([0-9.]+) m/s²", f).group(1)) for f in hist]
    assert len(a) == 2 and a[1] > a[0]  # comfort is worse at the vertical resonance Vc2 (thesis §5.1.3)


def test_study_5_2_dmf_peaks_at_the_cracked_deck_mode_resonance(study) -> None:  # noqa: ANN001
    r = study("5.2")
    _png_ok(r)
    n = r.numbers["1_storey"]
    assert n["dmf_max"] > 1.5  # a resonance of the deck under five coaches, not a static passage
    # Resonance of the cracked frame's deck mode (≈ 2.50 Hz) with the 23.5 m coaches: 58.8 m/s,
    # on the quick grid's 2 m/s steps.
    assert abs(n["V_dmf_max"] - 2.50 * 23.5) <= 2.0


def test_quick_report_lists_every_study_and_links_existing_figures(study, report_dir: Path) -> None:  # noqa: ANN001
    from scenarios.thesis.report import run_report

    for name in STUDIES:
        study(name)  # the report reads their stored sweeps back
    md = run_report(report_dir, backend=BACKEND, quick=True)
    text = md.read_text(encoding="utf-8")
    for name in STUDIES:
        assert study(name).title in text
    assert "Total run time" in text and "Slowest sweeps" in text
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(links) == sum(len(study(n).figures) for n in STUDIES)
    for link in links:
        assert (md.parent / link).exists(), link
    data = json.loads((report_dir / "thesis_report.json").read_text(encoding="utf-8"))
    assert [s["key"] for s in data["studies"]] == list(STUDIES)
    rows = [ln for ln in text.splitlines() if ln.startswith("| `")]
    assert len(rows) >= sum(len(study(n).comparisons) for n in STUDIES)


def test_study_5_2_on_exudyn_matches_the_reference(study, tmp_path: Path) -> None:  # noqa: ANN001
    pytest.importorskip("exudyn_models.backend")
    ref = study("5.2").numbers["1_storey"]
    exu = run_study("5.2", tmp_path / "5.2", backend="exudyn", quick=True, workers=2).numbers["1_storey"]
    assert exu["V_dmf_max"] == pytest.approx(ref["V_dmf_max"], abs=2.0)  # one step of the quick grid
    # The modal path keeps 5 modes (97.5 % of the static deflection, the DMF's reference is the
    # full model's): its DMF is lower by about that, plus integrator differences.
    assert exu["dmf_max"] == pytest.approx(ref["dmf_max"], rel=0.05)


def test_vsi_study_lists_and_refuses_unknown_names(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["study", "--list"]) == 0
    out = capsys.readouterr().out
    for name in STUDIES:
        assert name in out
    assert main(["study", "9.9", "--out", "/nonexistent"]) == 2
    assert "study '9.9' is unknown" in capsys.readouterr().err
    assert main(["report", "thesis", "--studies", "7", "--out", "/nonexistent"]) == 2
    assert "--studies '7' is unknown" in capsys.readouterr().err


# --- the numbers: thesis tables, closed forms and invariants; the rest pinned --------------------

#: Frequencies a quick study reports, beside the thesis table that prints them: (study, path in its
#: numbers, path in thesis.json ``frequencies_hz``).
FREQUENCY_TABLES = [
    ("2.3", "series/1_bay/f_hz", "table_2_2_bay_frames_L1_1m/1_bay/present"),  # Table 2.2
    ("2.4", "1_storey/f_hz", "table_2_4_storey_frames/1_storey/present"),  # Table 2.4
    ("4", "10dof_1bay", "table_4_3_viaduct_bay_frames/1_bay/present"),  # Table 4.3
    ("5.1", "1_bay/f_hz", "section_5_1_cracked_frames_crack_at_point_11/1_bay"),  # §5.1
]


@pytest.mark.parametrize(("name", "path", "table"), FREQUENCY_TABLES)
def test_quick_study_frequencies_are_the_thesis_tables(study, name: str, path: str, table: str) -> None:  # noqa: ANN001
    ours = at_path(study(name).numbers, path)
    if name == "4":
        ours = [c["f_hz"] for c in ours]
    thesis = np.asarray(at_path(thesis_numbers()["frequencies_hz"], table), dtype=float)
    # The thesis prints 4 decimals and at times truncates (Table 4.3: 0.4714 for 0.47147): within one
    # unit of the last printed digit (measured ≤ 7.1e-5 Hz).
    assert np.abs(np.asarray(ours[: thesis.size]) - thesis).max() <= 1e-4


def test_quick_study_speeds_follow_their_definitions(study) -> None:  # noqa: ANN001
    series = study("2.3").numbers["series"]["1_bay"]
    f2 = series["f_hz"][1]
    # Sv = πV/(ω₂L1) = V/(2f₂L1) (thesis.json's definition), L1 = 1 m.
    assert series["cancellation_Sv"] == pytest.approx(series["cancellation_V_m_s"] / (2 * f2), rel=1e-12)
    comparisons = {c.label: c.ours for c in study("2.3").comparisons}
    impact = study("2.3").numbers["impact_factor"]
    assert comparisons["1-bay, L1 = 1.0 m, point 1: V at max I"] == pytest.approx(  # V = 2f₂L1·Sv, kept to 6 decimals
        impact["1_bay_L1_1.0_point_1"]["sv_at_max_on_beam"] * 2 * f2, abs=5e-7)
    for c in impact.values():
        if isinstance(c, dict):
            # The reading windows nest (the point's beam within the frame within the whole run).
            assert c["I_max_on_beam"] <= c["I_max_on_frame"] <= c["I_max_whole"]
            lo, hi = c["sv_within_2pc_of_max"]
            assert lo <= c["sv_at_max_on_beam"] <= hi
    p1 = study("2.4").numbers["1_storey"]["points"][0]
    assert p1["mode_hz"] == study("2.4").numbers["1_storey"]["f_hz"][p1["mode"] - 1]
    for c in study("4").numbers["10dof_1bay"]:  # eq. 2.20, k = 1: V = f·Lf, Lf = 23.5 m coaches (Table 4.2)
        assert c["formula_v"] == pytest.approx(c["f_hz"] * 23.5, rel=1e-12)
    n = study("5.1").numbers["1_bay"]  # eq. 5.1: V = f·Lf, Lf = 26 m between the §5.1 oscillators
    assert n["formula_m_s"] == pytest.approx([f * 26.0 for f in n["f_hz"][:2]], rel=1e-12)


#: The verdicts of each quick study against the thesis's response numbers (thesis.json
#: ``responses``, at `SPEED_TOLERANCE_M_S` and `RELATIVE_TOLERANCE`). What differs on the coarse
#: grids: §2.3's 2-bay point 2 peaks at Sv = 0.8 (thesis 0.73, V 91 vs 83.1 m/s) and the least mean
#: DMF at Lf/L1 = 0.6; §5.2's largest coach-3 body displacement is 7.63 mm (thesis 7.14 mm, 7 %).
VERDICTS = {
    "2.3": {"agrees": 7, "differs": 3, "not determined": 2, "input": 3},
    "2.4": {"agrees": 2, "not determined": 1, "input": 2},
    "4": {"agrees": 5, "not determined": 3, "input": 2},
    "5.1": {"agrees": 4, "input": 3},
    "5.2": {"agrees": 3, "differs": 1, "not determined": 1},
}

#: Regression pins: the quick studies' response peaks on the reference back end that no thesis
#: table, closed form or invariant fixes (impact factors, DMFs, amplitudes, the static deflection),
#: so that a change that moves them is seen. Each is a peak of displacements from direct
#: integration; their spread over BLAS kernels (OPENBLAS_CORETYPE = Haswell, Sandybridge,
#: Nehalem) and over the machines these pins were written on was at most 5e-11 relative: 1e-9.
#: Speeds read on the quick grids are grid values: exact.
PINNED: dict[str, dict[str, tuple[float, float]]] = {
    "2.3": {
        "impact_factor/1_bay_L1_1.0_point_1/I_max_on_beam": (0.5634539412003892, 1e-9),
        "impact_factor/1_bay_L1_1.0_point_1/I_max_whole": (0.5935263567577691, 1e-9),
        "impact_factor/2_bay_L1_1.0_point_1/I_max_on_beam": (0.5463532500193404, 1e-9),
        "impact_factor/2_bay_L1_1.0_point_1/I_max_whole": (1.4986833771861634, 1e-9),
        "impact_factor/2_bay_L1_1.0_point_2/I_max_on_beam": (1.457892471212599, 1e-9),
        "impact_factor/2_bay_L1_1.0_point_2/I_max_whole": (1.5795325416898005, 1e-9),
        "impact_factor/1_bay_L1_1.0_point_1/sv_at_max_whole": (0.8, 0.0),
        "series/1_bay/p1_min_mean_dmf": (0.17938585747866995, 1e-9),
    },
    "2.4": {"1_storey/points/0/dmf": (3.4156602404805403, 1e-9)},
    "4": {
        "10dof_1bay/1/amplitude": (0.003172607031938412, 1e-9),
        **{f"10dof_1bay/{i}/v_global": (v, 0.0) for i, v in enumerate((39.0, 45.0, 41.0, 39.0))},
    },
    "5.2": {
        "1_storey/static_m": (-0.011558629832578857, 1e-9),
        "1_storey/dmf_max": (2.9000776709844565, 1e-9),
        "1_storey/body_max_m": (0.0076254363231759445, 1e-9),
    },
}


@pytest.mark.parametrize("name", ["2.3", "2.4", "4", "5.1", "5.2"])
def test_quick_study_verdicts_and_pinned_peaks(study, name: str) -> None:  # noqa: ANN001
    r = study(name)
    assert dict(Counter(c.status for c in r.comparisons)) == VERDICTS[name]
    assert_pins(r.numbers, PINNED.get(name, {}), name)
