"""The reduction's error estimates on frames no rule was tuned to: random frames against the full FE model.

Each case is drawn by `scenarios.reduction_study.random_frames.random_case` (1–4 bays, 1–3 storeys,
0–2 cracks, coaches, cars, oscillators or axle loads, 20–85 m/s, smooth or sinusoidal rails) and run
on the full FE model and on each reduction with the same integrator and step, so that every
difference is the reduction's. The estimate is an upper bound by design (the decoupled passage on the
full modal set against the basis, `fe_frame.reduction.truncation`): it must hold for every quantity of
every case that ran, within the noise floor the statistics allow (both below `NOISE` of the tolerance,
where the integrators' own differences live), and a selection that says it is within its tolerance
must be.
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
        assert s["held"] == s["n"], s  # every estimate at least the measured error (or both in the noise)
        assert s["claimed_but_missed"] == 0, s
    for r in rows:
        if r["status"] != "ok":  # a refusal names its reason (e.g. the step the modes would need)
            assert r["reason"], r
