"""Post-processing helpers against closed forms and the thesis's own numbers (thesis.json)."""

from __future__ import annotations

import numpy as np
import pytest

from fe_frame import (
    BogieCoach,
    MovingForce,
    OutputPoint,
    Result,
    SimplySupportedBeam,
    StructureModel,
    Train,
    cancellation_speeds,
    critical_speeds,
    dynamic_magnification_factor,
    free_vibration_spectrum,
    impact_factor,
    max_static_response,
)
from fe_frame.fem.structure_library import NEVES_SECTION, small_frame
from fe_frame.post.passage_measures import (
    amplitude_spectrum,
    bogie_coach_axle_loads,
    influence_line,
    mean_dmf,
    result_dmf,
    speed_from_parameter,
    speed_parameter,
    static_response,
    suppression_spacings,
    train_axle_loads,
)
from fe_frame.vehicles.models import GRAVITY
from scenarios.data import thesis_numbers

THESIS = thesis_numbers()

LOU = dict(mv=4.175e4, Jv=2.08e6, mb=3.04e3, Jb=3.93e3, mw=1.78e3, kp=1.18e6, cp=3.92e4, ks=5.3e5, cs=9.02e4,
           d1=8.75, d2=8.75, Lb=1.25, Ld=3.0)


def test_magnification_and_impact_factor() -> None:
    assert dynamic_magnification_factor(-3.0e-3, -2.0e-3) == pytest.approx(1.5)
    assert impact_factor(3.0e-3, -2.0e-3) == pytest.approx(0.5)
    np.testing.assert_allclose(impact_factor(np.array([2.0, 4.0]), 2.0), [0.0, 1.0])
    with pytest.raises(ValueError, match="static_max must be non-zero"):
        impact_factor(1.0, 0.0)


def test_mean_dmf_is_the_mean_over_speeds() -> None:
    # Eq. 2.19 on a (spacing, speed) grid: rows are spacings, columns V = 1..N.
    grid = np.array([[1.0, 2.0, 3.0], [2.0, 2.0, 5.0]])
    np.testing.assert_allclose(mean_dmf(grid), [2.0, 3.0])
    np.testing.assert_allclose(mean_dmf(grid.T, axis=0), [2.0, 3.0])


def test_speed_parameter_reproduces_the_thesis_speeds() -> None:
    # §2.3.1.1: Sv = 0.58 (point 1) and 0.73 (points j >= 2) with ω2 of Table 2.2 give the
    # speeds the thesis prints (68, 55.2, 44.5 m/s; 66, 65, 83.1, 81.94 m/s), to its rounding.
    f2 = THESIS["frequencies_hz"]["section_2_3_1_1_second_frequency_1_bay"]
    peaks = THESIS["responses"]["section_2_3_impact_factor_peaks"]
    for L1, key in ((1.0, "L1_1.0"), (1.5, "L1_1.5"), (2.0, "L1_2.0")):
        V = speed_from_parameter(0.58, 2 * np.pi * f2[key], L1)
        assert V == pytest.approx(peaks["speeds_at_max_1_bay_m_s"][key], abs=0.3)
        assert speed_parameter(V, 2 * np.pi * f2[key], L1) == pytest.approx(0.58)
    tab = THESIS["frequencies_hz"]["table_2_2_bay_frames_L1_1m"]
    at = peaks["speeds_at_max_L1_1m_m_s"]
    for bays in (2, 3):
        w2 = 2 * np.pi * tab[f"{bays}_bay"]["present"][1]
        assert speed_from_parameter(0.58, w2, 1.0) == pytest.approx(at[f"{bays}_bay_point_1"], abs=0.2)
        assert speed_from_parameter(0.73, w2, 1.0) == pytest.approx(at[f"{bays}_bay_point_2"], abs=0.05)


def test_critical_speeds_reproduce_section_5_1() -> None:
    # Vcr = f_n Lf / k with Lf = 26 m and the cracked frames' f1, f2 (eq. 5.1, k = 1).
    f = THESIS["frequencies_hz"]["section_5_1_cracked_frames_crack_at_point_11"]
    v = THESIS["responses"]["section_5_1_critical_speeds"]
    for bays in ("1_bay", "2_bay", "3_bay"):
        got = [critical_speeds(fn, 26.0, 1)[0] for fn in f[bays]]
        np.testing.assert_allclose(got, v[bays]["formula_m_s"], atol=0.006)
    np.testing.assert_allclose(critical_speeds(2.0, 24.0, 3), [48.0, 24.0, 16.0])


def test_cancellation_speed_of_the_one_bay_frame() -> None:
    # §2.3.1.3: cancellation read at Sv = 0.3314 (V = 39 m/s); the simple-beam formula of
    # Yang et al. (1997) gives Sv = 1/3 for i = 2 and V = 2 f2 L1 / 3 = 39.2 m/s. The frame is
    # not a simple beam, so agreement to the figure's reading (1 m/s) is what is expected.
    r = THESIS["responses"]["section_2_3_1_3_successive_forces"]
    f2 = THESIS["frequencies_hz"]["table_2_2_bay_frames_L1_1m"]["1_bay"]["present"][1]
    V = cancellation_speeds(f2, 1.0, 3)
    assert V[1] == pytest.approx(r["1_bay_cancellation_V"], abs=1.0)
    assert speed_parameter(V[1], 2 * np.pi * f2, 1.0) == pytest.approx(1 / 3)
    assert speed_parameter(V[1], 2 * np.pi * f2, 1.0) == pytest.approx(r["1_bay_cancellation_Sv"], abs=0.005)
    # Eq. 2.18: L/Lf = i − 0.5 -> Lf/L = 0.67 for i = 2, the thesis's minimum of the mean DMF.
    assert 1.0 / suppression_spacings(1.0, 2)[1] == pytest.approx(1.5)
    assert suppression_spacings(1.0, 2)[1] == pytest.approx(r["Lf_over_L1_min_mean_dmf"], abs=0.005)


def test_cancellation_kills_the_free_vibration_of_a_single_load() -> None:
    # Mode 1 of a SS beam after one load of speed V has crossed: amplitude ∝ |cos(π f L/V)|,
    # zero at V_i. Check with the closed-form modal response at the leaving time.
    f, L = 4.0, 25.0
    w = 2 * np.pi * f
    for V in cancellation_speeds(f, L, 3):
        Om, T = np.pi * V / L, L / V
        q = np.sin(Om * T) - Om / w * np.sin(w * T)
        qd = Om * np.cos(Om * T) - Om * np.cos(w * T)
        assert np.hypot(q, qd / w) < 1e-12


def test_spectrum_finds_a_sine_frequency_and_amplitude() -> None:
    t = np.arange(0.0, 4.0, 1e-3)
    y = 2e-3 * np.sin(2 * np.pi * 3.37 * t) + 5e-4 * np.sin(2 * np.pi * 11.0 * t) + 1e-3
    s = amplitude_spectrum(t, y)
    # Hann window, 4 s record: frequency to a fraction of the 0.25 Hz bin (parabolic refinement),
    # amplitude within the window's scalloping loss (≤ 15 %, less after 4× padding).
    assert s.dominant_frequency == pytest.approx(3.37, abs=0.02)
    assert s.dominant_amplitude == pytest.approx(2e-3, rel=0.05)
    # free_vibration_spectrum keeps only t >= t_leave: a forced part before it is ignored.
    y2 = np.where(t < 1.0, 1e-2 * np.sin(2 * np.pi * 0.8 * t), y)
    assert free_vibration_spectrum(t, y2, 1.0).dominant_frequency == pytest.approx(3.37, abs=0.03)
    with pytest.raises(ValueError, match="fewer than 4 samples"):
        free_vibration_spectrum(t, y, 10.0)


def test_bogie_coach_axle_loads_eq_5_2_5_3() -> None:
    c = BogieCoach(**{**LOU, "d1": 8.0, "d2": 9.5})
    p1, p2 = bogie_coach_axle_loads(c)
    assert p1 == pytest.approx((c.mw + 0.5 * c.mb + 0.5 * c.mv * 8.0 / 17.5) * GRAVITY)
    assert p2 == pytest.approx((c.mw + 0.5 * c.mb + 0.5 * c.mv * 9.5 / 17.5) * GRAVITY)
    # Four axles carry the whole coach.
    assert 2 * (p1 + p2) == pytest.approx((c.mv + 2 * c.mb + 4 * c.mw) * GRAVITY)
    # And they are the static wheel loads the solver puts on the deck (front bogie first).
    s, W = train_axle_loads(Train.of(c, 1))
    np.testing.assert_allclose(W, [p1, p1, p2, p2], rtol=1e-12)
    np.testing.assert_allclose(s, [1.75, 4.25, 19.25, 21.75])


@pytest.fixture(scope="module")
def ss_beam() -> StructureModel:
    return StructureModel.build(SimplySupportedBeam(20.0, NEVES_SECTION, 0.5))


def test_influence_line_is_the_static_solution(ss_beam: StructureModel) -> None:
    # Maxwell–Betti: the influence line from one solve equals a static solve per load position,
    # and both equal the Euler–Bernoulli closed form at nodes (Hermite elements are exact there).
    L, EI = 20.0, NEVES_SECTION.E * NEVES_SECTION.I
    mid = OutputPoint("mid", deck_x=10.0)
    x = np.array([2.0, 5.5, 10.0, 17.0])
    eta = influence_line(ss_beam, mid, x)
    direct = [static_response(ss_beam, mid, [(xi, 1.0)]) for xi in x]
    np.testing.assert_allclose(eta, direct, rtol=1e-10)
    a = np.minimum(x, L - x)  # w(L/2) for a unit load at a: −a(3L² − 4a²)/(48EI)
    np.testing.assert_allclose(eta, -a * (3 * L**2 - 4 * a**2) / (48 * EI), rtol=1e-9)


def test_max_static_response_of_two_axles(ss_beam: StructureModel) -> None:
    # Two equal loads P at spacing d on a SS beam: the midspan deflection is largest with the
    # pair symmetric about midspan (each at a = L/2 − d/2), for d small enough.
    L, EI, P, d = 20.0, NEVES_SECTION.E * NEVES_SECTION.I, 1e5, 3.0
    train = Train.moving_forces([P, P], spacing=d)
    smax = max_static_response(ss_beam, train, OutputPoint("mid", deck_x=10.0), resolution=0.01)
    a = L / 2 - d / 2
    assert smax.value == pytest.approx(-2 * P * a * (3 * L**2 - 4 * a**2) / (48 * EI), rel=1e-7)
    assert smax.lead_x == pytest.approx(L / 2 + d / 2, abs=0.01)
    assert len(smax.loads) == 2


def test_static_reference_of_the_successive_forces_study() -> None:
    # §2.3.1.3: the DMF's static reference is 10×F at the centre of the top beam; a single
    # force F crossing reaches 1/10 of it there at most (linearity, and the centre is the
    # worst position for a portal frame's beam centre too).
    model = StructureModel.build(small_frame(1, element_size=0.125))
    p1 = OutputPoint("p1", deck_x=0.5)
    ten = static_response(model, p1, [(0.5, 500.0)])
    one = max_static_response(model, Train.of(MovingForce(50.0), 1), p1)
    assert ten < 0
    assert one.value == pytest.approx(ten / 10, rel=1e-9)
    assert one.lead_x == pytest.approx(0.5)


def test_result_dmf_reads_the_named_point() -> None:
    t = np.linspace(0.0, 1.0, 11)
    d = np.vstack([-2e-3 * np.sin(np.pi * t), 5e-4 * np.sin(np.pi * t)])
    z = np.zeros((0, t.size))
    res = Result(t=t, point_names=("mid", "quarter"), displacement=d, velocity=d * 0, acceleration=d * 0,
                 vehicle_dof_names=(), vehicle_displacement=z, vehicle_velocity=z, vehicle_acceleration=z,
                 wheel_names=(), wheel_x=z, contact_force=z, t_leave=1.0)
    assert result_dmf(res, "mid", -1.6e-3) == pytest.approx(1.25)
    assert result_dmf(res, "quarter", 4e-4) == pytest.approx(1.25)
    with pytest.raises(KeyError, match="no output point 'tip'"):
        result_dmf(res, "tip", 1e-3)
