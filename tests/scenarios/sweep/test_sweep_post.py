"""Sweep post-processing against closed forms: comfort, mode matching, extrema, characteristic speeds.

The last test runs a small speed sweep of the thesis's §2.3.1.3 problem (10 forces of
50 N at Lf = L₁ = 1 m on the Table 2.1 frame) and finds its resonance and cancellation
where V = f₂·Lf and V = 2f₂L₁/3 put them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fe_frame import free_vibration_spectrum
from fe_frame.codes.en1990 import worst_comfort
from scenarios.sweep.post import car_body_comfort, compare_speeds, frequency_outliers, local_extrema, match_mode


def test_comfort_of_every_car_body_and_the_worst() -> None:
    peaks = {"car1.body.y.acceleration": 0.4, "car1.bogie1.y.acceleration": 9.0,
             "car2.body.y.acceleration": 1.5, "p1.acceleration": 3.0}
    c = car_body_comfort(peaks)
    assert c == {"car1.body": (0.4, "very good"), "car2.body": (1.5, "acceptable")}  # bogies are not car bodies
    assert worst_comfort([lvl for _, lvl in c.values()]) == "acceptable"


def test_the_fft_peak_of_a_known_free_vibration_is_matched_to_its_mode() -> None:
    # Two damped modes at 2.9726 and 9.1 Hz (the §5.1 frame's second mode and a higher
    # one), the first 5× stronger: the spectrum's peak must be mode 2 of the list,
    # within the 4 s record's resolution (0.25 Hz bins, parabolic refinement).
    modes = np.array([0.7909, 2.9726, 9.1, 12.4])
    t = np.arange(0.0, 6.0, 0.002)
    t_leave = 2.0
    free = np.clip(t - t_leave, 0.0, None)
    y = np.where(t >= t_leave, 5e-3 * np.exp(-0.05 * free) * np.sin(2 * np.pi * modes[1] * free)
                 + 1e-3 * np.sin(2 * np.pi * modes[2] * free), 0.3e-3 * np.sin(7 * t))
    spec = free_vibration_spectrum(t, y, t_leave)
    assert spec.dominant_frequency == pytest.approx(modes[1], abs=0.05)
    m = match_mode(spec.dominant_frequency, modes)
    assert (m.mode, m.frequency_hz) == (2, modes[1])
    assert abs(m.relative_difference) < 0.02
    assert match_mode(10.9, modes).mode == 4  # nearer in ratio: 12.4/10.9 < 10.9/9.1
    with pytest.raises(ValueError, match="frequency_hz must be > 0"):
        match_mode(0.0, modes)


def test_local_extrema_are_interior_and_ordered() -> None:
    x = np.arange(10.0)
    y = np.array([5.0, 1.0, 3.0, 2.0, 4.0, np.nan, 6.0, 2.0, 7.0, 9.0])
    assert local_extrema(x, y) == [(6.0, 6.0), (2.0, 3.0)]  # 9 is an end point, NaN skipped
    assert local_extrema(x, y, kind="min")[0] == (1.0, 1.0)


def test_critical_and_cancellation_speeds_of_the_thesis_frame() -> None:
    # §2.3.1.3: f₂ = 58.8334 Hz, Lf = L₁ = 1 m: Vcr = f·Lf/k = 58.8, 29.4, 19.6 m/s (eq. 2.20),
    # cancellation 2fL/(2i − 1) = 117.7, 39.2, 23.5 m/s (thesis: 39 m/s, Sv = 0.3314).
    c = compare_speeds(np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 1.0]), frequency_hz=58.8334, spacing=1.0,
                       span=1.0)
    np.testing.assert_allclose(c.critical, [58.8334, 29.4167, 19.6111], rtol=1e-5)
    np.testing.assert_allclose(c.cancellation, [117.6668, 39.2223, 23.5334], rtol=1e-5)
    assert c.peaks == [(2.0, 2.0)]
    assert np.all(np.isnan(compare_speeds(np.arange(3.0), np.ones(3), frequency_hz=5.0, spacing=0.0,
                                          span=1.0).critical))


def test_a_speed_sweep_finds_resonance_and_cancellation_where_the_formulas_put_them(tmp_path: Path) -> None:
    from scenarios.files.sweep_file import parse_sweep
    from scenarios.sweep.engine import run_sweep
    from scenarios.sweep.table import collect

    text = """
name = "thesis_2_3_1_3"
[structure]
name = "table_2_1_frame_1_bay"
[train]
loads = [50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0]
spacing = 1.0
[run]
speed = 10.0
dt = 2e-4
free_vibration = 0.05
[[outputs]]
name = "p1"
point = 6
[sweep]
speed = {start = 34.0, stop = 64.0, step = 2.0}
spacing = [1.0]
[sweep.options]
spectrum_bins = 0
static = "lumped"
superposition = "on"
"""
    sw = parse_sweep(text)
    run_sweep(sw, tmp_path, workers=1, progress=False)
    cols, _ = collect(sw, tmp_path)
    v, dmf = cols["speed"], cols["p1.dmf"]
    f2 = cols["f2_hz"][0]
    assert f2 == pytest.approx(58.8334, rel=1e-4)  # Table 2.2
    # Resonance at f₂·Lf = 58.8 m/s: the largest DMF of the 2 m/s grid sits on 58 or 60 m/s.
    assert v[np.argmax(dmf)] in (58.0, 60.0)
    # Cancellation at 2f₂L₁/3 = 39.2 m/s: the deepest trough, 38 or 40 m/s on this grid.
    trough = local_extrema(v, dmf, kind="min", count=1)[0][0]
    assert trough in (38.0, 40.0)
    # The free vibration after the last force is mode 2's (Fig. 2.13 b), except near the
    # cancellation speed, where mode 2's free vibration is what cancels.
    far = np.abs(v - 2 * f2 / 3) > 4.0
    assert np.all(cols["fft.mode"][far] == 2)
    assert all(str(b).startswith("modal-") for b in cols["backend_run"])  # moving forces: the fast path


def test_a_dominant_frequency_of_another_mode_is_flagged_with_its_mode() -> None:
    speeds = np.array([10.0, 20.0, 30.0, 40.0])
    f = np.array([3.106, 19.714, 3.107, np.nan])
    modes = np.array([2.0, 8.0, 2.0, np.nan])  # the last case has no free vibration to read
    assert frequency_outliers(speeds, f, modes) == "V = 20 m/s: 19.71 Hz, mode 8 (the others: mode 2)"
    assert frequency_outliers(speeds, f, np.array([2.0, 2.0, 2.0, np.nan])) == ""
    assert frequency_outliers(speeds[:1], f[:1], modes[:1]) == ""  # one speed: nothing to compare


def test_the_example_sweep_flags_its_outlier_frequencies(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """my_sweep.toml: at 20 m/s (a/h = 0) and 60 m/s (a/h = 0.4) another mode than mode 2 dominates the free
    vibration; the speed summary names exactly the cases whose fft.mode differs, read here from sweep.csv."""
    from scenarios.cli.main import main
    from scenarios.data import EXAMPLES_DIR
    from scenarios.sweep.table import read_rows

    out = tmp_path / "o"
    assert main(["sweep", str(EXAMPLES_DIR / "my_sweep.toml"), "--out", str(out), "--workers", "1",
                 "--no-progress"]) == 0
    printed = capsys.readouterr().out
    cases = read_rows(out / "sweep.csv")  # by name: the headers carry their units
    summary = {r["crack_depth"]: r["fft_outliers"] for r in read_rows(out / "speeds.csv")}
    for depth, text in summary.items():
        group = [c for c in cases if c["crack_depth"] == depth]
        modes = [int(float(c["fft.mode"])) for c in group]
        common = max(set(modes), key=modes.count)
        odd = [c for c, m in zip(group, modes) if m != common]
        expected = "; ".join(f"V = {float(c['speed']):.4g} m/s: {float(c['fft.frequency_hz']):.4g} Hz, mode "
                             f"{int(float(c['fft.mode']))}" for c in odd)
        assert text == (f"{expected} (the others: mode {common})" if odd else ""), depth
        if odd:
            assert f"free vibration dominated by another mode at {text}" in printed
    assert sum(bool(t) for t in summary.values()) >= 1
