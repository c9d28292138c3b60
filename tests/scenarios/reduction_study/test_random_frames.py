"""The reduction's error estimates on frames no rule was tuned to: random frames against the full FE model.

Each case is drawn by `scenarios.reduction_study.random_frames.random_case` (1–4 bays, 1–3 storeys,
0–2 cracks, coaches, cars, oscillators or axle loads, 20–85 m/s, smooth or sinusoidal rails) and run
on the full FE model and on each reduction with the same integrator and step, so that every
difference is the reduction's. The estimate is an upper bound by design (the decoupled passage on the
full modal set against the basis, `fe_frame.reduction.truncation`). For the automatic rule and the
static-correction method it must hold for every quantity of every case that ran, within the noise floor
the statistics allow (both below `NOISE` of the tolerance, where the integrators' own differences live);
for CMS it held in 95 of 96 quantities of the 24-frame study (README; the miss 0.495 % against 0.37 %,
inside the tolerance), so here only its claims are held to: a selection of any method that says it is
within its tolerance must be.
"""

from __future__ import annotations

import pytest

from scenarios.reduction_study.random_frames import run

pytestmark = pytest.mark.slow


def test_estimates_bound_the_measured_errors_on_random_frames() -> None:
    rows, stats = run(4, seed=7)
    ok = [r for r in rows if r["status"] == "ok"]
    assert ok, "no reduction ran on any random frame"
    for s in stats:
        if s["method"] in ("default", "static-correction"):
            assert s["held"] == s["n"], s  # every estimate at least the measured error (or both in the noise)
        assert s["claimed_but_missed"] == 0, s
    for r in rows:
        if r["status"] != "ok":  # a refusal names its reason (e.g. the step the modes would need)
            assert r["reason"], r


def test_the_estimate_holds_on_a_cracked_three_span_viaduct_at_250_kmh() -> None:
    # A 3-span continuous frame viaduct with monolithic piers and one crack, 5 coaches at 250 km/h on a
    # 1 mm rail sinusoid, dt = 1 ms: where a rule of normal modes up to a fixed band once kept 16 modes,
    # estimated 0.5 % and left 3.5 % and 6.3 % on the filtered deck accelerations of spans 2 and 3.
    from fe_frame import (
        Crack,
        OutputPoint,
        PlaneFrame,
        Rayleigh,
        Scenario,
        Sinusoid,
        Train,
        structure_by_name,
        vehicle_by_name,
    )
    from scenarios.reduction_study.random_frames import evaluate

    section = structure_by_name("table_4_2_viaduct_3_bay").beam_section  # the thesis viaduct's concrete
    frame = PlaneFrame.regular(bays=3, storeys=1, bay_length=30.0, storey_height=15.0, section=section,
                               element_size=2.5, cracks=(Crack(member=3, position=12.5, depth_ratio=0.3),))  # span 2
    spans = tuple(OutputPoint(f"span{i + 1}", deck_x=15.0 + 30.0 * i) for i in range(3))
    sc = Scenario(frame, Train.of(vehicle_by_name("lou2005_coach"), 5), speed=250 / 3.6, dt=1e-3,
                  damping=Rayleigh(0.02), irregularity=Sinusoid(1e-3, 20.0), outputs=spans, free_vibration=0.5,
                  name="cracked 3-span viaduct")
    rows = evaluate(sc, {"case": 0}, reductions=(("default", None),))
    ok = [r for r in rows if r["status"] == "ok"]
    assert {r["quantity"] for r in ok} >= {"deck_deflection", "deck_acceleration", "contact_force"}
    for r in ok:
        assert r["measured"] <= max(r["estimate"], 0.1 * r["tolerance"]), r
        assert r["measured"] <= r["tolerance"], r  # the rule keeps growing until its estimates are within it
