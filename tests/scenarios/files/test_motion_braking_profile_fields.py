"""The scenario file's changing speed ([run]), braking ([braking]), member forces ([[outputs]] force) and rail
profiles ([irregularity]): what each builds, and each mistake refused naming the field and the value."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fe_frame.fem.member_forces import MemberForce
from fe_frame.track.joints import RailStep
from fe_frame.track.points_profile import PointsProfile
from fe_frame.track.profiles import DippedJoint, ProfileSum, Ramp, RandomProfile, Step
from fe_frame.vehicles.longitudinal import AxleBraking, EN1991Longitudinal, TrainInertia
from fe_frame.vehicles.motion import ConstantAcceleration, ConstantSpeed, SpeedProfile
from scenarios.files.scenario_file import load_scenario, parse_scenario

HEAD = """name = "t"
[structure]
name = "table_4_2_viaduct_1_bay"
[train]
vehicle = "lou2005_coach"
count = 2
"""
RUN = "[run]\nspeed = 40.0\ndt = 0.005\nfree_vibration = 0.5\n"


def scenario(run: str = RUN, extra: str = "", source: str = "<string>"):  # noqa: ANN201
    return parse_scenario(HEAD + run + extra, source=source)


def test_run_speed_changes() -> None:
    assert isinstance(scenario().motion, ConstantSpeed)
    sc = scenario(RUN + "acceleration = -1.5\n")
    assert isinstance(sc.motion, ConstantAcceleration) and sc.acceleration == -1.5
    sc = scenario("[run]\nspeed_profile = [[0.0, 40.0], [5.0, 30.0]]\ndt = 0.005\n")
    assert isinstance(sc.motion, SpeedProfile) and sc.speed == 40.0 and sc.speed_profile == ((0.0, 40.0), (5.0, 30.0))
    sc = scenario("[run]\nspeed_profile_kmh = [[0.0, 144.0], [5.0, 108.0]]\ndt = 0.005\n")
    assert sc.speed_profile == ((0.0, 40.0), (5.0, 30.0)) and sc.speed == pytest.approx(40.0)
    assert scenario("[run]\nspeed = 0.0\nacceleration = 2.0\ndt = 0.005\n").speed == 0.0  # a start from rest


@pytest.mark.parametrize("run, message", [
    ("speed = 40.0\nspeed_profile = [[0.0, 40.0], [5.0, 30.0]]\n", "give one of speed .* got speed and speed_profile"),
    ("speed_profile = [[0.0, 40.0], [5.0, 30.0]]\nacceleration = 1.0\n", "acceleration or a speed profile, not both"),
    ("speed_profile = [[0.0, 40.0], [5.0, 30.0], [4.0, 20.0]]\n",
     r"run.speed_profile\[2\] = \[4.0, 20.0\]: times must increase strictly, got a time before the one it follows"),
    ("speed_profile = [[0.0, 40.0], [5.0, -3.0]]\n", r"run.speed_profile\[1\] speed must lie in \[0, 200\]"),
    ("speed_profile = [[0.0, 40.0], [5.0, 30.0], [5.0, 35.0]]\n", "a jump of the speed from 30 to 35 m/s at t = 5 s"),
    ("speed_profile = [[0.0, 40.0, 1.0]]\n", r"run.speed_profile\[0\] must be a pair"),
    ("speed_profile_kmh = [[0.0, 144.0], [5.0, true]]\n", r"run.speed_profile_kmh\[1\]\[1\] must be a number"),
    ("speed = 40.0\nacceleration = -20.0\n", r"run.acceleration must lie in \[-10, 10\] \[m/s²\], got -20.0"),
    ("speed = 20.0\nacceleration = -2.0\nentry = -150.0\n",
     r"acceleration = -2 m/s² \(from speed = 20 m/s\) stops the train after 100 m, before its first axle reaches the"
     r" deck 150 m ahead \(entry = -150 m\)"),
    ("speed = 0.0\n", r"run.speed must lie in \(0, 200\]"),
])
def test_bad_speed_changes_are_refused(run: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        scenario("[run]\n" + run + "dt = 0.005\n")


def test_braking_tables() -> None:
    assert scenario(RUN + "acceleration = -1.0\n", '[braking]\ntype = "inertia"\nheight = 1.5\n').longitudinal == \
        TrainInertia(1.5)
    sc = scenario(extra='[braking]\ntype = "adhesion"\nmu = 0.15\naxles = [0, 1]\n')
    assert sc.longitudinal == AxleBraking(0.15, "braking", (0, 1))
    assert scenario(extra='[braking]\ntype = "en1991"\naction = "traction"\n').longitudinal == \
        EN1991Longitudinal("traction")
    for table, message in [('type = "skid"', "braking.type must be one of 'inertia', 'adhesion', 'en1991', 'dynamics', "
                                             "got 'skid'"),
                           ('type = "adhesion"', "braking.mu is missing"),
                           ('type = "adhesion"\nmu = 2.0', r"braking.mu must lie in \(0, 1\] \[-\], got 2.0"),
                           ('type = "en1991"\naction = "coast"', "braking.action must be 'braking' or 'traction'"),
                           ('type = "inertia"\nmu = 0.1', "unknown key 'mu' in \\[braking\\] of type 'inertia'"),
                           ('type = "adhesion"\nmu = 0.1\naxles = [40]', r"axles = \[40\] names axle 40, but the train "
                                                                         r"has 8 axles")]:
        with pytest.raises(ValueError, match=message):
            scenario(extra=f"[braking]\n{table}\n")


def test_member_force_outputs() -> None:
    sc = scenario(extra='[[outputs]]\nname = "V0"\nmember = 0\nforce = "horizontal"\n'
                        '[[outputs]]\nname = "N2"\nmember = 2\nforce = "vertical"\nend = "top"\n'
                        '[[outputs]]\nname = "sway"\nmember = 1\nxi = 0.0\ndirection = "horizontal"\n')
    assert sc.member_forces == (MemberForce("V0", 0), MemberForce("N2", 2, "top", "vertical"))
    assert [p.name for p in sc.outputs] == ["sway"]
    for table, message in [('name = "V"\nmember = 0\nforce = "moment"', "outputs\\[0\\].force must be one of"),
                           ('name = "V"\nmember = 0\nforce = "horizontal"\nend = "middle"',
                            "outputs\\[0\\].end must be"),
                           ('name = "V"\nforce = "horizontal"', r"outputs\[0\].member is missing"),
                           ('name = "V"\nmember = 9\nforce = "horizontal"', "member = 9 does not exist"),
                           ('name = "V"\nmember = 1\nforce = "horizontal"\nend = "bottom"', "member 1 is horizontal")]:
        with pytest.raises(ValueError, match=message):
            sc = scenario(extra=f"[[outputs]]\n{table}\n")
            from fe_frame.fem.model_cache import mesh_of

            sc.member_forces[0].locate(mesh_of(sc.structure))


def test_every_irregularity_type(tmp_path: Path) -> None:
    kinds = {
        'type = "points"\nx = [0.0, 10.0, 10.5, 30.0]\nr = [0.0, 0.0, 2e-3, 0.0]\nsmoothing = 0.2': PointsProfile,
        'type = "points"\nx = [0.0, 10.0, 10.5, 30.0]\nr = [0.0, 0.0, 2e-3, 0.0]\ninterpolation = "cubic"':
            PointsProfile,
        'type = "ramp"\nheight = 2e-3\nposition = 10.0\nlength = 3.0\nrounding = 0.5': Ramp,
        'type = "step"\nheight = -1e-3\nposition = 10.0\nlength = 0.5': Step,
        'type = "dipped_joint"\ndepth = 2e-3\nposition = 15.0\nlength = 1.0': DippedJoint,
        'type = "random"\nspectrum = "german-low"\nseed = 3\nband = [1.0, 40.0]': RandomProfile,
    }
    for table, cls in kinds.items():
        irr = scenario(extra=f"[irregularity]\n{table}\n").irregularity
        assert isinstance(irr, cls), table
    rnd = scenario(extra='[irregularity]\ntype = "random"\nspectrum = "fra5"\nseed = 7\n').irregularity
    again = scenario(extra='[irregularity]\ntype = "random"\nspectrum = "fra5"\nseed = 7\n').irregularity
    np.testing.assert_array_equal(rnd.profile.r, again.profile.r)  # reproducible from its seed
    sc = scenario(extra='[irregularity]\ntype = "random"\nspectrum = "fra5"\nseed = 7\n')
    from fe_frame.track.profiles import wheel_path

    lo, hi = wheel_path(sc)
    assert rnd.profile.x[0] < lo and rnd.profile.x[-1] > hi  # covers every wheel's path
    both = scenario(extra='[[irregularity]]\ntype = "sinusoid"\namplitude = 1e-4\nwavelength = 5.0\n'
                          '[[irregularity]]\ntype = "dipped_joint"\ndepth = 2e-3\nposition = 15.0\nlength = 1.0\n')
    assert isinstance(both.irregularity, ProfileSum) and len(both.irregularity.parts) == 2
    # a profile file, found beside the scenario file
    (tmp_path / "rail.csv").write_text("x,r\n0.0,0.0\n10.0,1e-3\n20.0,0.0\n", encoding="utf-8")
    f = tmp_path / "s.toml"
    f.write_text(HEAD + RUN + '[irregularity]\ntype = "points"\nfile = "rail.csv"\nsmoothing = 0.5\n', encoding="utf-8")
    irr = load_scenario(f).irregularity
    np.testing.assert_array_equal(irr.x, [0.0, 10.0, 20.0]) and irr.smoothing == 0.5


def test_bad_irregularity_tables_are_refused(tmp_path: Path) -> None:
    (tmp_path / "mm.csv").write_text("0.0,0.0\n10.0,1.5\n20.0,0.0\n", encoding="utf-8")
    f = tmp_path / "s.toml"
    f.write_text(HEAD + RUN + '[irregularity]\ntype = "points"\nfile = "mm.csv"\nsmoothing = 0.5\n', encoding="utf-8")
    with pytest.raises(ValueError, match=f"profile file {tmp_path / 'mm.csv'}: row 2: r = 1.5 m is beyond 0.1 m"):
        load_scenario(f)
    cases = [
        ('type = "wave"', "irregularity.type must be one of 'sinusoid', 'points'"),
        ('type = "points"\nx = [0.0, 1.0]\nr = [0.0, 1e-3]', "irregularity.smoothing is missing: a linear profile's"),
        ('type = "points"\nx = [0.0, 1.0]\nr = [0.0, 1e-3]\nsmoothing = 0.1\nfile = "a.csv"', "not both"),
        ('type = "points"\nx = [0.0, 1.0, 0.5]\nr = [0.0, 1e-3, 0.0]\nsmoothing = 0.1',
         r"irregularity: x must increase strictly, got x\[2\] = 0.5 m"),
        ('type = "points"\nx = [0.0, 1.0]\nr = [0.0, 1e-3]\ninterpolation = "cubic"\nsmoothing = 0.1',
         "smoothing is for interpolation"),
        ('type = "ramp"\nheight = 2e-3\nposition = 1.0\nlength = 3.0', r"irregularity.rounding is missing"),
        ('type = "step"\nheight = 0.5\nposition = 1.0\nlength = 0.1', r"irregularity.height \(its size\) must lie in"),
        ('type = "random"\nspectrum = "fra9"', "irregularity.spectrum: .*FRASpectrum.track_class"),
        ('type = "random"\nspectrum = "iso-c"\nband = [10.0, 1.0]', "shortest first"),
        ('type = "sinusoid"\namplitude = 1e-3\nwavelength = 5.0\nheight = 1.0', "unknown key 'height'"),
    ]
    for table, message in cases:
        with pytest.raises(ValueError, match=message):
            scenario(extra=f"[irregularity]\n{table}\n")


def test_sharp_profiles_need_free_wheels() -> None:
    sharp = '[irregularity]\ntype = "step"\nheight = -1e-3\nposition = 10.0\nlength = 0.0\n'
    with pytest.raises(ValueError, match=r"has a jump or a sharp corner at x = \[10.0\] m, an infinite impulse for a "
                                         r"wheel held on the rail"):
        scenario(extra=sharp)
    # free wheels need a step that resolves them on their contact springs (~150 Hz here: dt 1 ms)
    sc = scenario("[run]\nspeed = 30.0\ndt = 0.001\n", extra=sharp + '[contact]\nmodel = "hertz"\ncoefficient = 1e11\n')
    assert isinstance(sc.irregularity, RailStep)
    v = '[irregularity]\ntype = "dipped_joint"\ndepth = 2e-3\nposition = 15.0\nlength = 1.0\nshape = "v"\n'
    with pytest.raises(ValueError, match="sharp corner"):
        scenario(extra=v)
