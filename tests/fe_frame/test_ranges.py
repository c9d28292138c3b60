"""One set of range checks (`fe_frame.ranges`) applied by the Python constructors; the README states the same table.

Every case here was accepted before the constructors applied the table: a string kept as a
Young's modulus, a boolean taken for 1 kg or 1 m, a 1e30 N axle, a damping ratio of 0.8, a
Hertz constant of 1e-3, a 4 km radius of gyration, NaN as an entry point.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace

import pytest
from conftest import REPO

from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.ranges import RANGES
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import PlaneFrame, SimplySupportedBeam
from fe_frame.structure.section import Section
from fe_frame.track.contact import Hertz, LinearPenalty, hertz_coefficient
from fe_frame.track.contact_law import contact_law
from fe_frame.track.irregularity import Sinusoid
from fe_frame.vehicles.models import BogieCoach, MovingForce, SprungMass, TwoAxleCar
from fe_frame.vehicles.train import Train

SECTION = dict(E=3.0e10, A=7.0, I=3.5, mass_per_length=1.8e4)
CAR = dict(mv=1.0e4, Jv=1.0e5, mw=500.0, k=1.0e6, c=1.0e4, d1=4.0, d2=4.0, Ld=1.0)
BEAM = structure_by_name("lou_beam")
FORCE = Train.of(MovingForce(1.0e5), 1)


@pytest.mark.parametrize(("build", "message"), [
    (lambda: Section(**{**SECTION, "E": "2e11"}), "Section.E must be a number [Pa], got '2e11' (str)"),
    (lambda: Section(**{**SECTION, "A": True}), "Section.A must be a number [m²], got true (a boolean)"),
    (lambda: Section(**{**SECTION, "I": math.nan}), "Section.I must be a finite number [m⁴], got nan"),
    (lambda: Section(**{**SECTION, "A": 5e3}), "Section.A must lie in [1e-06, 1000] [m²], got 5000.0"),
    (lambda: Section(**{**SECTION, "I": 1e6}), "Section.I must lie in [1e-14, 100000] [m⁴], got 1000000.0"),
    (lambda: Section(**{**SECTION, "b": "4"}), "Section.b must be a number, got '4' (str)"),
])
def test_a_section_refuses_strings_booleans_nan_and_absurd_a_and_i(build, message: str) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match=re.escape(message)):
        build()


def test_a_member_shorter_than_its_radius_of_gyration_is_refused() -> None:
    """I = 1e4 m⁴ on A = 0.05 m² (I typed for 1e-4): r = √(I/A) = 447 m on a 25 m span."""
    absurd = Section(E=2.1e11, A=0.05, I=1.0e4, mass_per_length=400.0)
    with pytest.raises(ValueError, match=r"SimplySupportedBeam.length: .*radius of gyration .* = 447.2 m exceeds "
                                         r"the member's length 25 m"):
        SimplySupportedBeam(25.0, absurd, 1.0)
    with pytest.raises(ValueError, match=r"PlaneFrame.storey_heights\[0\]: .*exceeds the member's length 10 m"):
        PlaneFrame((25.0,), (10.0,), Section(**SECTION), absurd, 1.0)
    # The thesis's stockiest member (the 1-storey viaduct's pier: L/r ≈ 11) is a beam.
    structure_by_name("table_4_2_viaduct_1_bay")


@pytest.mark.parametrize(("build", "field", "shown"), [
    (lambda: SprungMass(Mv=True, kv=1.6e6), "SprungMass.Mv", "true (a boolean)"),
    (lambda: SprungMass(Mv="2000", kv=1.6e6), "SprungMass.Mv", "'2000' (str)"),
    (lambda: SprungMass(Mv=1e12, kv=1.6e6), "SprungMass.Mv", "1000000000000.0"),
    (lambda: TwoAxleCar(**{**CAR, "d1": True}), "TwoAxleCar.d1", "true (a boolean)"),
    (lambda: TwoAxleCar(**{**CAR, "Ld": [1.0]}), "TwoAxleCar.Ld", "[1.0] (list)"),
    (lambda: MovingForce(1e30), "MovingForce.load", "1e+30"),
    (lambda: MovingForce("170e3"), "MovingForce.load", "'170e3' (str)"),
    (lambda: BogieCoach(mv=4e4, Jv=2e6, mb=3e3, Jb=4e3, mw=1.8e3, kp=1.2e6, cp=4e4, ks=5e5, cs=9e4, d1=8.75,
                        d2=8.75, Lb=1.25, Ld=math.inf), "BogieCoach.Ld", "inf"),
])
def test_every_vehicle_field_is_range_checked(build, field: str, shown: str) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match=re.escape(field) + r" must .*got " + re.escape(shown)):
        build()


@pytest.mark.parametrize(("build", "message"), [
    (lambda: Scenario(BEAM, FORCE, speed=True, dt=1e-3), "Scenario.speed must be a number [m/s], got true"),
    (lambda: Scenario(BEAM, FORCE, speed=1e9, dt=1e-3), "Scenario.speed must lie in (0, 200] [m/s], got 1000000000.0"),
    (lambda: Scenario(BEAM, FORCE, speed=30.0, dt=1e-3, n_modes=0), "Scenario.n_modes must be an integer >= 1, got 0"),
    (lambda: replace(Scenario(BEAM, FORCE, speed=30.0, dt=1e-3), entry=math.nan),
     "Scenario.entry must be a finite number [m], got nan"),
    (lambda: Scenario(BEAM, FORCE, speed=30.0, dt=1e-3, damping="rayleigh"),
     "Scenario.damping must be Rayleigh, Modal or None, got 'rayleigh'"),
    (lambda: Scenario(BEAM, FORCE, speed=30.0, dt=1e-3, outputs=("mid",)),
     "Scenario.outputs must be OutputPoint objects, got ('mid',)"),
    (lambda: Rayleigh(0.8), "Rayleigh.zeta must lie in [0, 0.5] [-], got 0.8"),
    (lambda: Modal(-0.1, 5), "Modal.zeta must lie in [0, 0.5] [-], got -0.1"),
    (lambda: Sinusoid(True, 5.0), "Sinusoid.amplitude must be a number [m], got true"),
    (lambda: Sinusoid(1e-3, 5.0, math.nan), "Sinusoid.phase must be a finite number [rad], got nan"),
])
def test_scenario_damping_and_irregularity_refuse_what_the_files_refuse(build, message: str) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match=re.escape(message)):
        build()


@pytest.mark.parametrize(("build", "message"), [
    (lambda: Hertz(1e-3), "contact.coefficient must lie in [1e+06, 1e+14] [N/m^1.5], got 0.001"),
    (lambda: LinearPenalty(1e-3), "contact.stiffness must lie in [10000, 1e+13] [N/m], got 0.001"),
    (lambda: Hertz(1e11, damping=1e3), "contact.damping must lie in [0, 10] [s/m], got 1000.0"),
    (lambda: contact_law(["hertz"]), "contact.model must be one of 'constraint', 'linear', 'hertz', got ['hertz']"),
    (lambda: hertz_coefficient(wheel_radius=1e-9, rail_profile_radius=1e9, young_modulus=2.1e11, poisson_ratio=0.3),
     "contact.wheel_radius must lie in [0.001, 1000] [m], got 1e-09"),
])
def test_contact_laws_have_ranges(build, message: str) -> None:  # noqa: ANN001
    """Before: C_H = 1e-3 ran to a car-body displacement of 6070 m; ["hertz"] gave "unhashable type";
    extreme radii "f(a) and f(b) must have different signs"."""
    with pytest.raises(ValueError, match=re.escape(message)):
        build()


@pytest.mark.parametrize(("rw", "rr"), [(1e-3, 1e3), (1e3, 1e-3), (1e-3, 1e-3), (1e3, 1e3)])
def test_hertz_geometry_at_the_corners_of_the_radius_range_solves(rw: float, rr: float) -> None:
    """Curvature ratios up to 1e6 (the range's corners) bracket the eccentricity root: no solver error."""
    c = hertz_coefficient(wheel_radius=rw, rail_profile_radius=rr, young_modulus=2.1e11, poisson_ratio=0.3)
    assert math.isfinite(c) and c > 0


def _readme_ranges() -> dict[str, tuple[str, str]]:
    """The README's range table: first column (the quantity as the README names it) -> accepted interval text."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    table = text[text.index("| quantity | accepted |"):]
    rows = {}
    for line in table.splitlines()[2:]:
        line = line.strip()
        if not line.startswith("|"):
            break
        name, accepted = (c.strip() for c in line.strip("|").split("|"))
        rows[name] = accepted
    return rows


#: README row -> the `RANGES` quantities it states, in its order ("a / b" rows state two).
README_ROWS = {
    "speed": ("speed",), "vehicle masses `Mv, mv, mb, mw`": ("mass",), "inertias `Jv, Jb`": ("inertia",),
    "moving-force loads": ("load",), "springs `kv, k, kp, ks` / dampers `cv, c, cp, cs`": ("stiffness", "damper"),
    "vehicle lengths `length, Lb, Ld, d1, d2`": ("vehicle_length",), "damping ratio ζ": ("zeta",),
    "irregularity amplitude / wavelength": ("amplitude", "wavelength"), "Young's modulus E": ("E",),
    "mass per length m / density ρ": ("mass_per_length", "rho"), "section area A / second moment I": (
        "area", "second_moment"),
    "Hertz constant `coefficient` / penalty `stiffness`": ("contact_coefficient", "contact_stiffness"),
    "contact radii `wheel_radius, rail_profile_radius`": ("contact_radius",),
    "Hunt–Crossley `damping` / `rail_transition`": ("hunt_crossley", "rail_transition"),
    "train `acceleration` / braking adhesion `mu`": ("acceleration", "friction"),
}


def _numbers(text: str) -> list[float]:
    """The ends of the intervals ``[a, b]`` / ``(a, b]`` of a README cell: 10⁶, 1.2·10¹², 0.5, 1000."""
    sup = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
    out = []
    for interval in re.findall(r"[\[(]([^\])]+)\]", text):
        for end in interval.split(","):
            end = end.replace("−", "-")  # the README's minus sign
            m = re.fullmatch(r"\s*(?:(?:(\d+(?:\.\d+)?)·)?10([⁰¹²³⁴⁵⁶⁷⁸⁹⁻]+)|(-?\d+(?:\.\d+)?))\s*", end)
            assert m, (text, end)
            if m.group(3):
                out.append(float(m.group(3)))
            else:
                out.append(float(m.group(1) or 1.0) * 10.0 ** int(m.group(2).translate(sup)))
    return out


def test_the_readme_states_the_range_table_of_the_code() -> None:
    rows = _readme_ranges()
    assert set(rows) == set(README_ROWS), sorted(rows)
    stated = {q for qs in README_ROWS.values() for q in qs}
    assert stated == set(RANGES), set(RANGES) ^ stated
    for row, quantities in README_ROWS.items():
        expected = [v for q in quantities for v in RANGES[q][:2]]
        assert _numbers(rows[row]) == pytest.approx(expected, rel=1e-12), (row, rows[row])
