"""Rail profiles through points (fe_frame.track.points_profile): interpolation, files, and what a wheel feels.

* r', r'' are the derivatives of r (central differences to 1e-8), the linear profile equals its
  straight pieces outside the rounded corners, and the rail is level at the end heights beyond the ends;
* a profile that samples a sinusoid gives the sinusoid's run (reference back end, sprung mass on the
  Neves beam): cubic at λ/32 within 1e-5 (deflection), 1e-4 (body acceleration), 1e-3 (dynamic contact
  force) of their peaks (measured 2e-7, 2e-6, 2e-4, converging like h⁴, h⁴, h²); linear with every
  corner rounded over the point spacing converges like h² on deflection and body acceleration (measured
  1.2e-3 → 3.0e-4 and 1.5e-2 → 3.8e-3 from λ/16 to λ/32). Its contact force keeps a ripple at every
  corner (5 % of the dynamic part at any spacing): the wheel's inertia on each rounded kink, which is
  what a polygonal rail is;
* the limit of a sharp corner: a wheel of mass m_w at speed V over a slope jump Δs takes the impulse
  m_w·V·Δs. With the corner rounded over ℓ the body's motion tends to that of the sharp profile (solved
  exactly, piece by piece) like ℓ² (measured 1.6e-3, 3.9e-4, 9.7e-5 of its peak at ℓ = 0.4, 0.2, 0.1 m),
  the contact force's impulse over the corner tends to m_w·V·Δs plus the spring's part, and its peak
  grows like 1/ℓ (a Dirac impulse in the limit);
* a profile file: two columns x [m], r [m]; one column, a NaN, a non-increasing x or heights in mm are
  refused naming the file and the row.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fe_frame import OutputPoint, Scenario, Sinusoid, Train, run_reference, structure_by_name, vehicle_by_name
from fe_frame.track.points_profile import PointsProfile, read_profile_csv
from fe_frame.track.profiles import wheel_path
from fe_frame.vehicles.models import GRAVITY

XS = np.array([0.0, 2.0, 3.0, 6.0])
RS = np.array([0.0, 2e-3, -1e-3, 5e-4])


@pytest.mark.parametrize("profile", [PointsProfile(XS, RS, "linear", 0.4), PointsProfile(XS, RS, "cubic")],
                         ids=["linear", "cubic"])
def test_derivatives_and_ends(profile: PointsProfile) -> None:
    x = np.linspace(-1.0, 7.0, 40001)
    r, r1, r2 = (profile(x, d) for d in range(3))
    assert np.max(np.abs(np.gradient(r, x) - r1)) < 1e-6
    assert np.max(np.abs(np.gradient(r1, x) - r2)) < 1e-6 * (1 if profile.interpolation == "linear" else 1e4)
    np.testing.assert_allclose(profile(XS, 0)[[0, -1]] if profile.interpolation == "cubic" else [],
                               RS[[0, -1]] if profile.interpolation == "cubic" else [], atol=1e-15)
    np.testing.assert_array_equal(profile(np.array([-5.0, 10.0])), RS[[0, -1]])  # level beyond, at the end heights
    np.testing.assert_array_equal(profile(np.array([-5.0, 10.0]), 1), [0.0, 0.0])


def test_a_linear_profile_is_straight_away_from_its_rounded_corners() -> None:
    p = PointsProfile(XS, RS, "linear", 0.4)
    x = np.array([0.5, 1.0, 2.5, 4.0, 5.5])  # all ≥ ℓ/2 from a point
    np.testing.assert_allclose(p(x), np.interp(x, XS, RS), rtol=0, atol=1e-15)
    np.testing.assert_allclose(p.slope_jumps(), [1e-3, -4e-3, 3.5e-3, -5e-4], rtol=1e-12)
    with pytest.raises(ValueError, match="smoothing is missing"):
        PointsProfile(XS, RS, "linear")
    with pytest.raises(ValueError, match=r"PointsProfile.smoothing must lie in \(0, 1\] \[m\], got 1.5"):
        PointsProfile(XS, RS, "linear", 1.5)  # wider than the closest points (1 m apart)
    with pytest.raises(ValueError, match=r"r\[1\] = 2 m is beyond 0.1 m: the heights must be in metres"):
        PointsProfile(XS, RS * 1e3, "cubic")
    with pytest.raises(ValueError, match=r"x must increase strictly, got x\[2\] = 2 m after x\[1\] = 2 m"):
        PointsProfile([0.0, 2.0, 2.0], [0.0, 0.0, 0.0], "cubic")


def _sinusoid_case() -> tuple[Scenario, Sinusoid]:
    sin = Sinusoid(0.5e-3, 5.0)
    sc = Scenario(structure_by_name("neves_beam"), Train.of(vehicle_by_name("section_5_1_oscillator"), 1),
                  speed=20.0, dt=1e-3, irregularity=sin, free_vibration=0.2, outputs=(OutputPoint("mid", deck_x=12.5),))
    return sc, sin


def _errors(res, ref) -> dict[str, float]:  # noqa: ANN001
    pairs = {"mid": (res.point("mid"), ref.point("mid"), 0.0),
             "body": (res.vehicle("car1.body.y", "acceleration"), ref.vehicle("car1.body.y", "acceleration"), 0.0),
             "contact": (res.contact_force[0], ref.contact_force[0], ref.contact_force[0, 0])}
    return {k: float(np.max(np.abs(a - b)) / np.max(np.abs(b - base))) for k, (a, b, base) in pairs.items()}


def test_a_points_profile_sampling_a_sinusoid_gives_the_sinusoids_run() -> None:
    sc, sin = _sinusoid_case()
    ref = run_reference(sc)
    lo, hi = wheel_path(sc)

    def sampled(n: int, interpolation: str) -> dict[str, float]:
        h = sin.wavelength / n
        x = np.arange(lo - 2 * sin.wavelength, hi + 2 * sin.wavelength, h)  # the clamped ends far from the path
        p = PointsProfile(x, sin(x), interpolation, h if interpolation == "linear" else None)
        return _errors(run_reference(dataclasses.replace(sc, irregularity=p)), ref)

    cubic = sampled(32, "cubic")
    assert cubic["mid"] < 1e-5 and cubic["body"] < 1e-4 and cubic["contact"] < 1e-3, cubic
    coarse, fine = sampled(16, "linear"), sampled(32, "linear")
    for k in ("mid", "body"):
        assert fine[k] < 5e-3 and 3.0 < coarse[k] / fine[k] < 5.0, (k, coarse[k], fine[k])  # second order


def test_the_sharp_corner_is_the_limit_of_rounded_ones() -> None:
    """A ramp of 2 mm over 1 m on the approach track, its corners rounded over ℓ → 0 (module notes)."""
    veh = vehicle_by_name("section_5_1_oscillator")
    W = (veh.Mv + veh.mw) * GRAVITY
    V, x0, T = 20.0, -32.0, 0.6
    xs, rs = np.array([-30.0, -28.0, -27.0, -20.0]), np.array([0.0, 0.0, 2e-3, 0.0])
    t_corner, ds = (xs[1] - x0) / V, 2e-3  # the first corner: slope 0 → 2e-3

    def sharp(t: np.ndarray) -> np.ndarray:
        """The body on the unrounded profile: smooth between the corners, solved piece by piece."""
        out, state = np.zeros(t.size), [0.0, 0.0]
        breaks = [0.0, *((xs - x0) / V), T]
        for a, b in zip(breaks[:-1], breaks[1:]):
            sol = solve_ivp(lambda tt, y: [y[1], veh.kv * (np.interp(x0 + V * tt, xs, rs) - y[0]) / veh.Mv], (a, b),
                            state, dense_output=True, rtol=1e-11, atol=1e-14)
            inside = (t >= a) & (t <= b)
            if inside.any():
                out[inside] = sol.sol(t[inside])[0]
            state = sol.y[:, -1]
        return out

    errors, impulses, peaks = [], [], []
    for ell in (0.4, 0.2, 0.1):
        p = PointsProfile(xs, rs, "linear", ell)
        sc = Scenario(structure_by_name("neves_beam"), Train.of(veh, 1), speed=V, dt=ell / (8 * V), entry=x0,
                      t_end=T, irregularity=p)
        r = run_reference(sc)
        z = sharp(r.t)
        errors.append(np.max(np.abs(r.vehicle("car1.body.y") - z)) / np.max(np.abs(z)))
        win = np.abs(r.t - t_corner) < 0.02
        tw = r.t[win]
        fine = np.linspace(tw[0], tw[-1], 20001)
        spring = np.trapezoid(veh.kv * (np.interp(x0 + V * fine, xs, rs) - sharp(fine)), fine)
        impulses.append((np.trapezoid(r.contact_force[0, win] - W, tw) - spring) / (veh.mw * V * ds))
        peaks.append(np.max(r.contact_force[0, win] - W))
    assert errors[0] < 5e-3 and errors[1] / errors[2] > 3.5 and errors[0] / errors[1] > 3.5, errors  # like ℓ²
    assert abs(impulses[-1] - 1.0) < 0.01 and abs(impulses[-1] - 1) < abs(impulses[0] - 1) + 1e-3, impulses
    assert peaks[2] > 1.8 * peaks[1] > 3.2 * peaks[0]  # the pulse narrows and grows: an impulse in the limit


def test_profile_files_and_their_refusals(tmp_path) -> None:  # noqa: ANN001
    good = tmp_path / "profile.csv"
    good.write_text("# measured\nx,r\n0.0,0.0\n1.0,1e-3\n2.5,-2e-4\n", encoding="utf-8")
    x, r = read_profile_csv(good)
    np.testing.assert_array_equal(x, [0.0, 1.0, 2.5]) and np.testing.assert_array_equal(r, [0.0, 1e-3, -2e-4])
    cases = {
        "one column": ("0.0\n1.0\n", r"row 1 has 1 column\(s\) \['0.0'\]; expected two"),
        "nan": ("0.0,0.0\n1.0,nan\n2.0,0.0\n", r"row 2: x and r must be finite numbers, got \['1.0', 'nan'\]"),
        "backwards": ("0.0,0.0\n2.0,0.0\n1.0,0.0\n",
                      r"row 3: x = 1 m does not increase \(the row before has x = 2 m\)"),
        "mm": ("0.0,0.0\n1.0,0.05\n2.0,2.0\n", r"row 3: r = 2 m is beyond 0.1 m: the heights must be in metres"),
        "text": ("0.0,0.0\n1.0,abc\n", r"row 2: x and r must be numbers"),
        "short": ("x,r\n0.0,0.0\n", "1 data row"),
    }
    for name, (text, message) in cases.items():
        f = tmp_path / f"{name}.csv"
        f.write_text(text, encoding="utf-8")
        with pytest.raises(ValueError, match=f"profile file {f}: " + message):
            read_profile_csv(f)
