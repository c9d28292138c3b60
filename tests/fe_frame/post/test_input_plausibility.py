"""Absurd inputs that integrate without failing get a warning with the numbers (fe_frame.post.input_plausibility).

Each case is checked against an independent figure: the vehicles' mass from their parameters, a bogie's pitch
frequency from its springs, the deck deflection of the reference back end, the modes and deck shares of the model.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fe_frame.codes.en1990 import DECK_MODE_SHARE
from fe_frame.fem.modal import participation
from fe_frame.fem.model_cache import structure_model
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.post.input_plausibility import MASS_RATIO
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario
from fe_frame.structure.frames import SimplySupportedBeam
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train
from scenarios.backends import simulate

COACH = vehicle_by_name("lou2005_coach")


def _warnings(result) -> list[str]:  # noqa: ANN001
    return result.metadata.plausibility.warnings


def test_a_deck_lighter_than_its_train_warns() -> None:
    """m = 1e-3 kg/m under a 54.95 t coach (mv + 2 mb + 4 mw) on a 25 m span: 2.2e3 kg per metre against 1e-3."""
    lou = structure_by_name("lou_beam")
    beam = SimplySupportedBeam(25.0, dataclasses.replace(lou.section, mass_per_length=1e-3), 2.5)
    sc = Scenario(beam, Train.of(COACH, 1), speed=30.0, dt=1e-3, t_end=0.2, outputs=(OutputPoint("mid", deck_x=12.5),))
    mass = COACH.mv + 2 * COACH.mb + 4 * COACH.mw
    per_m = mass / 25.0  # the coach (23.5 m) is shorter than the deck: its mass over the deck
    (w,) = [w for w in _warnings(simulate(sc)) if "the vehicles weigh" in w]
    assert f"{per_m:.3g} kg per metre ({mass:.4g} kg over 25 m) against 0.001 kg/m of deck" in w
    assert f"{per_m / 1e-3:.3g} × the deck, beyond {MASS_RATIO:g} ×" in w


def test_a_thesis_train_on_its_deck_does_not_warn() -> None:
    """The built-in's coaches on the viaduct: 2.3 t/m against 12 t/m, nothing to say."""
    sc = Scenario(structure_by_name("table_4_2_viaduct_1_bay"), Train.of(COACH, 2), speed=50.0, dt=5e-3, t_end=0.3,
                  outputs=(OutputPoint("mid", deck_x=15.0),))
    assert not [w for w in _warnings(simulate(sc)) if "weigh" in w or "vehicle mode" in w]


def test_a_pitch_inertia_of_a_micro_gram_metre_squared_warns() -> None:
    """Jb = 1e-6 kg·m²: on a rigid track the bogie pitches at √(2·kp·Lb²/Jb)/2π (its two primary springs at ±Lb;
    the secondary spring sits at its centre), 3.1e5 Hz, far above the 50 Hz that dt = 2 ms resolves."""
    coach = dataclasses.replace(COACH, Jb=1e-6)
    sc = Scenario(structure_by_name("lou_beam"), Train.of(coach, 1), speed=30.0, dt=2e-3, t_end=0.2,
                  outputs=(OutputPoint("mid", deck_x=16.0),))
    f_pitch = math.sqrt(2 * coach.kp * coach.Lb**2 / coach.Jb) / (2 * math.pi)
    (w,) = [w for w in _warnings(simulate(sc)) if "vehicle mode" in w]
    assert f"the highest at {f_pitch:.3g} Hz moving car1.bogie" in w and ".theta (inertia 1e-06 kg·m²)" in w
    assert f"above the {1 / (STEPS_PER_PERIOD * sc.dt):.3g} Hz that dt = 0.002 s resolves" in w


def test_one_sway_mode_kept_warns_and_the_deck_deflection_is_missing() -> None:
    """n_modes = 1 on the 3-bay viaduct keeps its sway mode (deck share 0.001): the Exudyn midspan deflection is
    below 1 % of the reference's, and the run says which mode it kept and which deck mode it needs."""
    structure = structure_by_name("table_4_2_viaduct_3_bay")
    sc = Scenario(structure, Train.of(COACH, 1), speed=50.0, dt=5e-3, t_end=0.8, n_modes=1,
                  outputs=(OutputPoint("bay1_mid", deck_x=15.0),))
    model = structure_model(structure)
    share = participation(model.mesh, model.system, model.modes).deck_vertical
    first_deck = int(np.flatnonzero(share >= DECK_MODE_SHARE)[0])
    assert share[0] < DECK_MODE_SHARE  # mode 1 is not a deck mode
    r = simulate(sc, "exudyn")
    ref = simulate(dataclasses.replace(sc, n_modes=None))
    assert np.max(np.abs(r.point("bay1_mid"))) < 0.01 * np.max(np.abs(ref.point("bay1_mid")))
    (w,) = [w for w in _warnings(r) if "moves the deck vertically" in w]
    assert f"mode 1 ({model.modes.frequencies_hz[0]:.3g} Hz, deck share {share[0]:.3f})" in w
    assert f"the first deck mode is mode {first_deck + 1}" in w
    assert not [w for w in _warnings(ref) if "moves the deck vertically" in w]  # the full model keeps every mode


@pytest.mark.parametrize("dt", [0.05, 0.005])
def test_deck_modes_below_f_en_unresolved_by_the_step_warn(dt: float) -> None:
    """dt = 0.05 s resolves 2 Hz; the viaduct's deck modes up to f_EN = 30 Hz reach 12.3 Hz among those computed:
    the warning counts exactly the deck modes in (2 Hz, 30 Hz]. dt = 5 ms (20 Hz) leaves none."""
    structure = structure_by_name("table_4_2_viaduct_3_bay")
    sc = Scenario(structure, Train.of(COACH, 1), speed=50.0, dt=dt, t_end=0.5,
                  outputs=(OutputPoint("bay1_mid", deck_x=15.0),))
    model = structure_model(structure)
    f = model.modes.frequencies_hz
    share = participation(model.mesh, model.system, model.modes).deck_vertical
    deck = (share >= DECK_MODE_SHARE) & (f <= 30.0)
    late = int(np.count_nonzero(deck & (f > 1 / (STEPS_PER_PERIOD * dt))))
    found = [w for w in _warnings(simulate(sc)) if "computed deck modes up to f_EN" in w]
    if late == 0:
        assert dt == 0.005 and found == []
        return
    (w,) = found
    assert f"but {late} of the {int(np.count_nonzero(deck))} computed deck modes up to f_EN = 30 Hz lie above" in w
