"""Implausible results warn or fail; f_EN-filtered deck accelerations beside raw ones."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fe_frame.errors import SimulationError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.post.filters import lowpass
from fe_frame.post.plausibility import CONTACT_FACTOR, assess, without_filtered_peaks
from fe_frame.scenario import Scenario
from fe_frame.track.irregularity import Sinusoid
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.models import MovingForce, SprungMass
from fe_frame.vehicles.train import Train
from scenarios.backends import simulate
from scenarios.cli.main import main

MID = (OutputPoint("mid", deck_x=16.0),)


def _scenario(train: Train, **kw) -> Scenario:  # noqa: ANN003
    base = {"structure": structure_by_name("lou_beam"), "train": train, "speed": 30.0, "dt": 0.002,
            "free_vibration": 0.3, "outputs": MID}
    return Scenario(**{**base, **kw})


def test_a_plausible_run_has_no_warning_and_filtered_accelerations() -> None:
    sc = _scenario(Train.of(vehicle_by_name("lou2005_coach"), 1))
    r = simulate(sc)
    p = r.metadata.plausibility
    assert p.warnings == [] and 30.0 <= p.cutoff_hz
    model = StructureModel.build(sc.structure)
    f_en = assess(r, sc, model).cutoff_hz
    expected = np.max(np.abs(lowpass(r.point("mid", "acceleration"), sc.dt, f_en)))
    assert p.filtered_peaks["mid.acceleration"] == pytest.approx(expected, rel=1e-12)
    assert p.filtered_peaks["mid.acceleration"] <= r.peaks()["mid.acceleration"] * (1 + 1e-9)
    assert "filtered" in p.to_dict()["read"]


def test_an_undamped_frame_rings_raw_but_not_filtered() -> None:
    """ζ = 0 on the full FE model: the raw deck acceleration holds the high modes, the f_EN one does not."""
    sc = Scenario(structure=structure_by_name("table_4_2_viaduct_1_bay"),
                  train=Train.of(vehicle_by_name("lou2005_coach"), 1), speed=50.0, dt=0.001, free_vibration=0.5,
                  outputs=(OutputPoint("mid", deck_x=15.0),))
    r = simulate(sc)
    raw = r.peaks()["mid.acceleration"]
    flt = r.metadata.plausibility.filtered_peaks["mid.acceleration"]
    assert flt < raw


@pytest.mark.parametrize(("softer", "verdict"), [(1.0, "none"), (5.0, "warn"), (1200.0, "fail")])
def test_a_large_deflection_warns_and_one_beyond_the_span_fails(softer: float, verdict: str) -> None:
    """The Lou beam (L = 32 m) under one moving force of 10 MN (the largest axle load accepted): 8.7 mm
    per MN at midspan, so 87 mm; with E and m 5 and 1200 times smaller (the same frequencies, so the
    same dynamic amplification) 0.43 m > L/100 and 104 m > L."""
    beam = structure_by_name("lou_beam")
    sec = beam.section
    beam = replace(beam, section=replace(sec, E=sec.E / softer, mass_per_length=sec.mass_per_length / softer))
    sc = _scenario(Train.of(MovingForce(1.0e7), 1), structure=beam)
    model = StructureModel.build(sc.structure)
    if verdict == "fail":
        with pytest.raises(SimulationError, match=r"implausible result: point 'mid': max \|u\| = .* exceeds the span"):
            simulate(sc, model=model)
        return
    w = simulate(sc, model=model).metadata.plausibility.warnings
    assert w == [] if verdict == "none" else ("span/100 = 0.32 m" in w[0] and len(w) == 1)


def test_contact_force_and_short_wavelength_warn(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    """A stiff oscillator on a 0.05 m, 5 mm rail wave: contact force many times W, wavelength unresolved."""
    sc = _scenario(Train.of(SprungMass(Mv=1000.0, kv=1e9, mw=500.0), 1), irregularity=Sinusoid(5e-3, 0.05))
    r = simulate(sc)
    w = r.metadata.plausibility.warnings
    assert any(f"exceeds {CONTACT_FACTOR:g} × its static load" in x for x in w)
    assert any("irregularity.wavelength = 0.05 m is passed in" in x for x in w)
    assert any("shorter than 2 deck elements" in x for x in w)
    r.write(tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert summary["metadata"]["plausibility"]["warnings"] == w


def test_vsi_run_prints_raw_and_filtered_and_warnings(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    toml = tmp_path / "w.toml"
    toml.write_text("""name = "w"
[structure]
name = "lou_beam"
[train]
vehicle = { type = "SprungMass", Mv = 1000.0, kv = 1e9, mw = 500.0 }
[run]
speed = 30.0
dt = 0.002
free_vibration = 0.2
[irregularity]
type = "sinusoid"
amplitude = 5e-3
wavelength = 0.05
[[outputs]]
name = "mid"
deck_x = 16.0
""", encoding="utf-8")
    assert main(["run", str(toml), "--no-plots", "--out", str(tmp_path / "o")]) == 0
    cap = capsys.readouterr()
    assert "max |a| raw" in cap.out and "≤ f_EN" in cap.out and "ones to check against EN 1990" in cap.out
    assert "WARNING: w: wheel" in cap.err and "WARNING: w: irregularity.wavelength" in cap.err


def test_contact_forces_beyond_five_times_the_static_load_are_one_line() -> None:
    """Three stiff oscillators on the 0.05 m, 5 mm wave all exceed 5 W: one line, the worst wheel, the count."""
    sc = _scenario(Train.of(SprungMass(Mv=1000.0, kv=1e9, mw=500.0, length=5.0), 3), irregularity=Sinusoid(5e-3, 0.05))
    r = simulate(sc)
    lines = [w for w in r.metadata.plausibility.warnings if f"exceeds {CONTACT_FACTOR:g} × its static load" in w]
    W = 1500.0 * 9.81
    ratio = np.max(np.abs(r.contact_force), axis=1) / W
    assert np.all(ratio > CONTACT_FACTOR)
    worst = r.wheel_names[int(np.argmax(ratio))]
    assert len(lines) == 1 and lines[0].startswith(f"wheel {worst!r}") and "(3 of 3 wheels exceed" in lines[0]


def test_a_filtered_peak_above_the_raw_one_gets_a_note(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    """Two 100 kN forces over the Yang beam at 20 m/s on the modal fast path, dt = 5 ms: the f_EN low-pass raises the
    midspan acceleration peak by 0.26 %, although its gain is at most 1 at every frequency."""
    from fe_frame.post.filters import filter_gain

    beam = structure_by_name("yang_beam")
    sc = Scenario(beam, Train.of(MovingForce(1e5, length=10.0), 2), speed=20.0, dt=5e-3, free_vibration=0.5,
                  outputs=(OutputPoint("mid", deck_x=15.0),), name="yang")
    r = simulate(sc, "modal")
    p = r.metadata.plausibility
    raw = float(np.max(np.abs(r.point("mid", "acceleration"))))
    flt = float(np.max(np.abs(lowpass(r.point("mid", "acceleration"), sc.dt, p.cutoff_hz))))
    assert flt > raw * 1.001
    assert np.max(filter_gain(np.linspace(0.0, 0.5 / sc.dt, 1001), p.cutoff_hz)) <= 1.0
    (note,) = p.notes
    assert f"peaks at {flt:.4g} m/s², {100 * (flt / raw - 1):.2g} % above the raw {raw:.4g} m/s²" in note
    assert "not a peak-reducing operation" in note
    r.write(tmp_path)
    assert json.loads((tmp_path / "summary.json").read_text())["metadata"]["plausibility"]["notes"] == [note]
    toml = tmp_path / "y.toml"
    toml.write_text('name = "yang"\n[structure]\nname = "yang_beam"\n[train]\nloads = [1e5, 1e5]\nspacing = 10.0\n'
                    '[run]\nspeed = 20.0\ndt = 5e-3\nfree_vibration = 0.5\n[[outputs]]\nname = "mid"\ndeck_x = 15.0\n',
                    encoding="utf-8")
    assert main(["run", str(toml), "--backend", "modal", "--no-plots", "--out", str(tmp_path / "o")]) == 0
    assert "note: point 'mid': the acceleration filtered at f_EN" in capsys.readouterr().out


def test_without_filtered_peaks_leaves_out_only_the_filtered_accelerations() -> None:
    """Inside the block: no filtered peaks (and no note about them), the same cut-off, warnings and fatal list;
    outside it and after it, the filtered peaks as before."""
    sc = _scenario(Train.of(vehicle_by_name("lou2005_coach"), 1), dt=0.02)  # a coarse step: a warning to keep
    r = simulate(sc)
    model = StructureModel.build(sc.structure)
    full = assess(r, sc, model)
    with without_filtered_peaks():
        bare = assess(r, sc, model)
    assert full.filtered_peaks and bare.filtered_peaks == {} and bare.notes == []
    assert full.warnings and (bare.cutoff_hz, bare.warnings, bare.fatal) == (full.cutoff_hz, full.warnings, full.fatal)
    assert assess(r, sc, model) == full
