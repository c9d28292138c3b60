"""EN 1990 Annex A2 rules: the deck's acceleration band f_EN and the comfort levels of Table A2.9."""

import numpy as np
import pytest

from fe_frame import StructureModel, acceleration_cutoff_hz, comfort_level, participation, structure_by_name
from fe_frame.codes.en1990 import NOT_ACCEPTABLE, deck_cutoff_hz, deck_f1_f3, worst_comfort


def test_acceleration_band_takes_the_largest_of_its_three_terms():
    assert acceleration_cutoff_hz(4.0, 36.0) == 36.0  # f3 governs
    assert acceleration_cutoff_hz(25.0, 28.0) == 37.5  # 1.5 f1 governs
    assert acceleration_cutoff_hz(2.0, 9.0) == 30.0  # the 30 Hz floor


def test_deck_band_of_a_simple_beam_is_its_third_mode():
    # Simply supported 25 m beam (Table 3.1): f_k = k² f_1, f_1 = 4.78 Hz, so
    # max(30, 1.5 f_1, f_3) = f_3 = 9 f_1 = 43 Hz (10 Hermite elements: f_3 within 0.01 %).
    beam = structure_by_name("neves_beam")
    model = StructureModel.build(beam, None, n_modes=12)
    sec = beam.section
    f1 = np.pi / (2 * beam.length**2) * np.sqrt(sec.E * sec.I / sec.mass_per_length)
    share = participation(model.mesh, model.system, model.modes).deck_vertical
    assert deck_cutoff_hz(model.modes.frequencies_hz, share) == pytest.approx(9 * f1, rel=1e-3)


def test_deck_modes_skip_the_sway_modes_and_too_few_are_refused():
    f = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    share = np.array([0.01, 0.5, 0.05, 0.6, 0.7])  # mode 1 and 3: sway
    assert deck_f1_f3(f, share) == (2.0, 5.0)
    with pytest.raises(ValueError, match="2 of the 5 computed modes"):
        deck_f1_f3(f, np.array([0.01, 0.5, 0.05, 0.6, 0.0]))


@pytest.mark.parametrize(("a", "level"), [
    (0.0, "very good"), (1.0, "very good"), (1.0001, "good"), (1.3, "good"),
    (1.31, "acceptable"), (2.0, "acceptable"), (2.01, NOT_ACCEPTABLE), (-1.2, "good"),
])
def test_comfort_levels_of_table_a2_9(a: float, level: str) -> None:
    assert comfort_level(a) == level


def test_worst_comfort_and_bad_levels():
    assert worst_comfort(["very good", "acceptable", "good"]) == "acceptable"
    with pytest.raises(ValueError, match="meh"):
        worst_comfort(["good", "meh"])
    with pytest.raises(ValueError, match="acceleration"):
        comfort_level(float("nan"))
