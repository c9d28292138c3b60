"""A whole passage on a moving window (exudyn_models.moving_window) against the full component-mode run.

The same scenario on the Exudyn back end, once with every bay as its own Craig–Bampton body for
the whole passage, once in segments on windows of the bays the wheels reach plus ``lead_bays`` each
side, the stretches outside as superelements on their edges, the state handed over in between and
what a window cannot take carried by the whole model's free vibration. What the moving window must
keep, within 0.5 % of each quantity's peak (the accuracy asked of a reduction in this project): the
peak deck deflection, the deflection and the EN 1990 low-passed acceleration histories at every bay
over the whole passage, every wheel's contact force and the train's DOFs.

Invariants, independent of the window's physics: with ρ∞ = 1 (α_m = α_f: generalised-α's algorithmic
acceleration is the acceleration itself, so that Exudyn's restart from the handed-over q, q̇, q̈ is
exact) and windows of every bay, several segments reproduce the one-segment run to Exudyn's Newton
tolerance; with static stretches and windows of every bay the quasi-static restarts plus the free
vibration are exact superposition, as accurate as the single run against a run at a quarter of its
step; the projection and its inverse (P R = I) hand a window's state over unchanged. The free
vibration itself is checked against the matrix exponential in tests/fe_frame/reduction/test_free_vibration.py.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from exudyn_models.backend import ExudynSystem
from exudyn_models.moving_window import MovingWindow
from fe_frame.errors import SimulationError
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import VIADUCT_SECTION
from fe_frame.post.filters import lowpass
from fe_frame.reduction.component_modes import component_modes
from fe_frame.reduction.passage_segments import TRAIL_EXTRA_BAYS, Segment, plan_segments
from fe_frame.reduction.viaduct_window import window_projection
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import PlaneFrame
from fe_frame.track.contact import LinearPenalty
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train

#: EN 1990 A2.4.4.2.1 low-pass for deck accelerations: max(30 Hz, 1.5 f1, f3) is 30 Hz for these viaducts.
F_EN_HZ = 30.0
#: Each quantity within this fraction of its peak (the project's reduction tolerance).
TOLERANCE = 5e-3


def _viaduct(bays: int, element_size: float) -> tuple[StructureModel, object, float]:
    """Bays of 25 m on 25 m piers (the thesis's viaduct section), Rayleigh 2 %, CMS ≤ 30 Hz per bay, and the
    largest step of 1 or 2 ms with 10 steps per period of the model's highest frequency."""
    st = PlaneFrame.regular(bays=bays, storeys=1, bay_length=25.0, storey_height=25.0, section=VIADUCT_SECTION,
                            element_size=element_size)
    model = StructureModel.build(st, Rayleigh(0.02), n_modes=2)
    cms = component_modes(model, max_frequency_hz=30.0)
    f_top = float(cms.reduced.omega.max()) / (2 * np.pi)
    return model, cms, 0.002 / max(1, math.ceil(0.002 * 10.0 * f_top))


def _scenario(model: StructureModel, dt: float, coaches: int, t_end: float | None = None, **kw) -> Scenario:
    L = model.deck.length
    points = tuple(OutputPoint(f"bay{b + 1}.{q}", deck_x=25.0 * (b + q / 4))
                   for b in range(int(round(L / 25.0))) for q in (1, 2, 3))
    return Scenario(model.structure, Train.of(vehicle_by_name("lou2005_coach"), coaches), speed=50.0, dt=dt,
                    damping=Rayleigh(0.02), outputs=points, t_end=t_end, name="moving window", **kw)


def _errors(win, full, dt: float) -> dict[str, float]:  # noqa: ANN001
    """Errors of the moving window over each quantity's peak [-] (histories at every bay, the whole passage)."""
    a_full, a_win = (lowpass(r.acceleration, dt, F_EN_HZ) for r in (full, win))
    w_peak = np.abs(full.displacement).max()
    z = [np.abs(win.vehicle_displacement[i] - full.vehicle_displacement[i]).max()
         / np.abs(full.vehicle_displacement[i]).max() for i in range(full.vehicle_displacement.shape[0])]
    return {
        "peak deflection": abs(np.abs(win.displacement).max() - w_peak) / w_peak,
        "deflection": np.abs(win.displacement - full.displacement).max() / w_peak,
        "acceleration": np.abs(a_win - a_full).max() / np.abs(a_full).max(),
        "contact": np.abs(win.contact_force - full.contact_force).max() / np.abs(full.contact_force).max(),
        "train DOFs": max(z),
    }


def _compare(bays: int, element_size: float, coaches: int, lead_bays: int) -> tuple[dict[str, float], object]:
    model, cms, dt = _viaduct(bays, element_size)
    sc = _scenario(model, dt, coaches)
    runner = MovingWindow(sc, cms, model=model, lead_bays=lead_bays, segment_bays=1)
    assert len(runner.segments) >= 4 and any(s.first > 0 for s in runner.segments)  # real hand-overs, bays left
    full = ExudynSystem(sc, model=model, substructures=cms).run()
    win = runner.run()
    np.testing.assert_array_equal(win.t, full.t)
    return _errors(win, full, dt), win


def test_a_whole_passage_on_the_moving_window_matches_the_full_viaduct() -> None:
    errors, win = _compare(6, 5.0, 1, lead_bays=1)
    assert max(errors.values()) < TOLERANCE, errors
    extras = win.metadata.extras
    assert extras.lead_bays == 1 and len(extras.segments) >= 4
    assert win.metadata.plausibility is not None  # fe_frame.backend.finish ran on the whole passage


@pytest.mark.slow
def test_a_whole_passage_over_twenty_four_bays() -> None:
    errors, win = _compare(24, 2.5, 5, lead_bays=4)
    assert max(errors.values()) < TOLERANCE, errors


def test_windows_of_every_bay_reproduce_the_single_run_to_round_off() -> None:
    model, cms, _ = _viaduct(4, 5.0)
    sc = _scenario(model, 1e-3, 1, t_end=1.2)  # the train on the deck throughout (ρ∞ = 1 tolerates no deck exit)
    one = MovingWindow(sc, cms, model=model, spectral_radius=1.0, segments=[Segment(0, 1200, 0, 3)]).run()
    # Three hand-overs, one to a window whose rear bay is a superelement of all its modes (exactly the same model).
    cuts = [Segment(0, 300, 0, 3), Segment(300, 700, 0, 3), Segment(700, 1000, 0, 3), Segment(1000, 1200, 1, 3)]
    many = MovingWindow(sc, cms, model=model, spectral_radius=1.0, stretch_modes_hz=1e6, segments=cuts).run()
    # To Exudyn's Newton tolerance, not to the last bit: a restart starts Newton from λ = 0 (Exudyn's start
    # value), and ρ∞ = 1 damps nothing (measured: 7e-9 of the peak acceleration, 1e-9 elsewhere; with ρ∞ = 0.9
    # the restarted algorithmic acceleration leaves 1.3e-4).
    for name in ("displacement", "velocity", "acceleration", "vehicle_displacement", "vehicle_acceleration",
                 "contact_force"):
        a, b = getattr(many, name), getattr(one, name)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-7 * np.abs(b).max(), err_msg=name)


def test_the_superposition_is_as_accurate_as_the_single_run() -> None:
    """Windows of every bay, static condensation (no stretch modes): at each hand-over the window restarts from its
    quasi-static state and the full model's free vibration takes the rest, exactly. Superposition on a linear
    structure: the passage is the single run's, up to time-step error (the free vibration is advanced exactly, the
    single run by generalised-α), so against a run at dt/4 it must be as accurate as the single run."""
    model, cms, dt = _viaduct(6, 5.0)
    sc = _scenario(model, dt, 1)
    one = ExudynSystem(sc, model=model, substructures=cms).run()
    fine = ExudynSystem(dataclasses.replace(sc, dt=dt / 4), model=model, substructures=cms).run()
    n = one.t.size - 1
    cuts = [*range(0, n, 500), n]
    split = MovingWindow(sc, cms, model=model, stretch_modes_hz=0.0,
                         segments=[Segment(a, b, 0, 5) for a, b in zip(cuts[:-1], cuts[1:])]).run()
    a_fine = lowpass(fine.acceleration, dt / 4, F_EN_HZ)[:, ::4]
    for name, ref in (("displacement", fine.displacement[:, ::4]), ("acceleration", a_fine),
                      ("contact_force", fine.contact_force[:, ::4])):
        err = {}
        for label, r in (("single", one), ("split", split)):
            x = lowpass(r.acceleration, dt, F_EN_HZ) if name == "acceleration" else getattr(r, name)
            err[label] = np.abs(x - ref).max() / np.abs(ref).max()
        assert err["split"] < 1.25 * err["single"], (name, err)


def test_the_hand_over_projection_is_exact_on_the_window() -> None:
    _, cms, _ = _viaduct(6, 5.0)
    win = window_projection(cms, 2, 3, stretch_modes_hz=15.0)
    np.testing.assert_allclose(win.P @ win.R, np.eye(win.R.shape[1]), rtol=0, atol=1e-10)
    q_w = np.random.default_rng(1).standard_normal(win.R.shape[1])
    np.testing.assert_allclose(win.P @ (win.R @ q_w), q_w, rtol=0, atol=1e-10 * np.abs(q_w).max())
    # All fixed-edge modes: the window is the full model in another basis (same frequencies).
    exact = window_projection(cms, 2, 3, stretch_modes_hz=1e6)
    assert exact.R.shape == (cms.reduced.n, cms.reduced.n)
    np.testing.assert_allclose(exact.window.reduced.omega, np.sort(cms.reduced.omega), rtol=1e-8)


def test_segments_follow_the_train_and_never_move_back() -> None:
    model, cms, dt = _viaduct(8, 5.0)
    sc = _scenario(model, dt, 1)
    segs = plan_segments(cms, sc, lead_bays=2)
    assert segs[0].start == 0 and all(a.stop == b.start for a, b in zip(segs, segs[1:]))
    assert all(a.first <= b.first and a.last <= b.last for a, b in zip(segs, segs[1:]))
    assert (segs[0].first, segs[-1].last) == (0, 7)
    for s in segs:  # the bays the wheels reach lie lead_bays ahead and trail_bays behind inside the window
        lo, hi = s.reached  # (or at the viaduct's ends)
        assert s.first == max(0, lo - 2 - TRAIL_EXTRA_BAYS) and s.last == min(7, hi + 2)


def test_refuses_what_it_cannot_run_by_name() -> None:
    model, cms, dt = _viaduct(3, 5.0)
    sc = _scenario(model, dt, 1)
    for kw, field in (({"lead_bays": 0}, "lead_bays"), ({"segment_bays": 1.5}, "segment_bays"),
                      ({"stretch_modes_hz": -1.0}, "stretch_modes_hz"), ({"trail_bays": True}, "trail_bays")):
        with pytest.raises(ValueError, match=field):
            MovingWindow(sc, cms, model=model, **kw)
    with pytest.raises(ValueError, match=r"segments\[1\]"):
        MovingWindow(sc, cms, model=model, segments=[Segment(0, 100, 0, 2), Segment(120, 200, 0, 2)])
    one_bay, one_cms, one_dt = _viaduct(1, 5.0)
    with pytest.raises(ValueError, match="several bays, this one has 1"):
        MovingWindow(_scenario(one_bay, one_dt, 1), one_cms, model=one_bay)
    system = ExudynSystem(sc, model=model, substructures=cms)
    system.prepare(sc)
    with pytest.raises(ValueError, match="prescribed rail offsets"):
        system.contact.prescribe_offsets(0, np.zeros((10, system.contact.n_c + 1)))
    penalty = _scenario(model, dt, 1, contact=LinearPenalty(stiffness=1e10))
    with pytest.raises(ValueError, match="contact law 'constraint', not 'linear'"):
        MovingWindow(penalty, cms, model=model)


def test_a_wheel_beyond_the_contact_bodies_fails_the_run_by_name() -> None:
    model, cms, dt = _viaduct(3, 5.0)
    sc = _scenario(model, dt, 1, t_end=1.5)  # the front reaches bay 3 at 1 s
    system = ExudynSystem(sc, model=model, substructures=cms, contact_bodies=(0, 1))
    with pytest.raises(SimulationError, match=r"outside the contact's bodies \[0, 1\]"):
        system.run()
