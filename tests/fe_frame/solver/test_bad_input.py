"""Bad input is refused with a message naming the offending field and its value."""

from __future__ import annotations

import re

import pytest

from fe_frame import (
    BogieCoach,
    Crack,
    MovingForce,
    OutputPoint,
    PlaneFrame,
    Scenario,
    SimplySupportedBeam,
    SprungMass,
    StructureModel,
    Train,
    TwoAxleCar,
    run_reference,
)
from fe_frame.fem.structure_library import NEVES_SECTION, small_frame

BEAM = SimplySupportedBeam(25.0, NEVES_SECTION, 1.0)
FORCE = Train.of(MovingForce(60822.0), 1)


def _coach(**kw: float) -> BogieCoach:
    p = dict(mv=4.175e4, Jv=2.08e6, mb=3.04e3, Jb=3.93e3, mw=1.78e3, kp=1.18e6, cp=3.92e4, ks=5.3e5, cs=9.02e4,
             d1=8.75, d2=8.75, Lb=1.25, Ld=3.0)
    p.update(kw)
    return BogieCoach(**p)


@pytest.mark.parametrize("speed", [0.0, -27.8, float("nan")])
def test_speed_must_be_positive(speed: float) -> None:
    with pytest.raises(ValueError, match=rf"Scenario\.speed must (lie in \(0, 200\]|be a finite number) \[m/s\], "
                                         rf"got {speed!r}"):
        Scenario(BEAM, FORCE, speed, 1e-3)


def test_time_step_crossing_more_than_an_element_is_refused() -> None:
    # V·dt = 30 m/s · 0.05 s = 1.5 m > the 1 m deck elements: the axle would skip elements.
    sc = Scenario(BEAM, FORCE, 30.0, 0.05, name="too-coarse")
    with pytest.raises(ValueError, match=r"'too-coarse': dt = 0\.05 s .* V = 30(\.0)? m/s .*one deck element \(1 m\)"):
        run_reference(sc)


def test_time_step_too_coarse_for_max_frequency_is_refused() -> None:
    with pytest.raises(ValueError, match=r"dt = 0\.002 s is too large for Scenario\.max_frequency_hz = 100 Hz"):
        Scenario(BEAM, FORCE, 30.0, 2e-3, max_frequency_hz=100.0)


def test_time_step_too_coarse_for_the_highest_mode_kept_is_refused() -> None:
    model = StructureModel.build(BEAM)
    reduced = model.reduced(10)
    f_top = reduced.omega.max() / (2 * 3.141592653589793)
    with pytest.raises(ValueError, match=rf"dt = 0\.01 s is too large for the highest mode kept = {f_top:.4g} Hz"):
        run_reference(Scenario(BEAM, FORCE, 30.0, 0.01), model=model, reduced=reduced)


def test_coach_wheelset_beyond_the_body_is_refused() -> None:
    with pytest.raises(ValueError, match=r"BogieCoach\.Lb = 3\.5 m exceeds Ld = 3(\.0)? m"):
        _coach(Lb=3.5)


def test_coach_with_overlapping_bogies_is_refused() -> None:
    msg = r"BogieCoach\.Lb = 2\.5 m must be less than d1 = 2(\.0)? m .*bogies would overlap"
    with pytest.raises(ValueError, match=msg):
        _coach(Lb=2.5, d1=2.0)


def test_overlapping_cars_in_a_train_are_refused() -> None:
    car = TwoAxleCar(mv=48e3, Jv=25e5, mw=5000.0, k=1500e3, c=85e3, d1=9.0, d2=9.0, Ld=3.5)  # 25 m long
    msg = r"Train\.offsets\[1\] = 20(\.0)? m makes vehicle 2 overlap vehicle 1 by 5(\.0)? m"
    with pytest.raises(ValueError, match=msg):
        Train((car, car), (0.0, 20.0))


def test_output_beyond_the_deck_is_refused() -> None:
    msg = r"OutputPoint 'far' has deck_x = 30(\.0)? m, beyond the deck \(0 to 25(\.0)? m\)"
    with pytest.raises(ValueError, match=msg):
        Scenario(BEAM, FORCE, 30.0, 1e-3, outputs=(OutputPoint("far", deck_x=30.0),))
    # The point alone cannot know the deck; located on a mesh it is refused by name as well.
    model = StructureModel.build(BEAM)
    with pytest.raises(ValueError, match=r"OutputPoint 'far': deck_x = 30(\.0)? m lies beyond the deck"):
        model.output_matrix((OutputPoint("far", deck_x=30.0),))


def test_output_at_negative_deck_x_is_refused() -> None:
    with pytest.raises(ValueError, match=r"OutputPoint 'before': deck_x must be a finite number >= 0 m, got -1(\.0)?"):
        OutputPoint("before", deck_x=-1.0)


def test_output_point_number_too_large_is_refused() -> None:
    frame = small_frame(1)  # 4 + 4 + 4 elements of 0.25 m: points 1..12
    sc = Scenario(frame, Train.of(MovingForce(50.0), 1), 10.0, 1e-4, outputs=(OutputPoint("p99", point=99),))
    with pytest.raises(ValueError, match=r"OutputPoint 'p99': point = 99 does not exist; the structure has 12 "):
        run_reference(sc)


def test_output_member_out_of_range_is_refused() -> None:
    sc = Scenario(BEAM, FORCE, 30.0, 1e-3, outputs=(OutputPoint("m3", member=3, xi=0.5),))
    with pytest.raises(ValueError, match=r"OutputPoint 'm3': member = 3 does not exist; the structure has 1 members"):
        run_reference(sc)
    with pytest.raises(ValueError, match=r"OutputPoint 'm0': xi must lie in \[0, 1\] along the member, got 1\.5"):
        OutputPoint("m0", member=0, xi=1.5)


def test_crack_deeper_than_the_fits_allow_is_refused() -> None:
    with pytest.raises(ValueError, match=r"Crack\.depth_ratio must lie in \[0(\.0)?, 0\.8\], got 1\.2"):
        Crack(member=0, position=1.0, depth_ratio=1.2)


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: SimplySupportedBeam(-25.0, NEVES_SECTION, 1.0), "SimplySupportedBeam.length"),
        (lambda: SimplySupportedBeam(25.0, NEVES_SECTION, -1.0), "SimplySupportedBeam.element_size"),
        (lambda: PlaneFrame((1.0, -2.0), (1.0,), NEVES_SECTION, NEVES_SECTION, 0.25), "PlaneFrame.bay_lengths[1]"),
        (lambda: SprungMass(5750.0, 1595e3, length=-3.0), "SprungMass.length"),
    ],
)
def test_negative_length_is_refused(build, field: str) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match=re.escape(field) + r" must (be a finite number > 0|lie in \(0, 1000\] \[m\]), "
                                                            r"got -\d"):
        build()


def test_negative_force_spacing_is_refused() -> None:
    # a spacing of 0 is allowed (coincident forces), a negative one is not
    with pytest.raises(ValueError, match=r"MovingForce\.length must lie in \[0, 1000\] \[m\], got -2\.0"):
        MovingForce(50.0, length=-2.0)


def test_a_train_of_point_vehicles_needs_their_spacing() -> None:
    from fe_frame.vehicles.train import Train

    with pytest.raises(ValueError, match=r"MovingForce\.length \(the spacing to the next vehicle \[m\]\) is not given"):
        Train.of(MovingForce(50.0), 3)
    with pytest.raises(ValueError, match=r"SprungMass\.length"):
        Train.of(SprungMass(5750.0, 1595e3), 2)
    assert Train.of(MovingForce(50.0), 1).length == 0.0  # a lone force needs none
