"""Real trains with published parameters: strings of 10-DOF coaches and their axle loads.

Only trains whose planar (2-D) parameters are published are given; every number below
carries its source. They were read from D. Cantero's TTB-2D (Train–Track–Bridge
interaction tool, SoftwareX 20 (2022) 101253, github.com/DanielCanteroNTNU/TTB-2D,
files ``TrainProp_*.m``), which reduces each source's 3-D vehicle to the plane by
doubling the per-side suspension values, exactly the per-wheelset / per-bogie values
that `BogieCoach` takes.

* **ICE 3 / AVE S-103 (Siemens Velaro E)**, 8 cars: J. M. Goicolea (2014), *Simplified
  mechanical description of AVE S-103 – ICE3 Velaro E high speed train*, UPM,
  oa.upm.es/43946 (via TTB-2D ``TrainProp_AVE_S103_ICE3_Velaro_E_C*.m``).
* **Manchester benchmark coach**: S. Iwnicki (1998), Manchester benchmarks for rail
  vehicle simulation, *Vehicle System Dynamics* 30(3–4), 295–313 (via TTB-2D
  ``TrainProp_Manchester_BenchMark.m``).

Left out for want of a planar source that this model can represent: Eurostar (its
trailers are articulated on shared Jacobs bogies, which `BogieCoach` strings cannot
express; TTB-2D's Doménech (2014) data model them as separate cars) and TGV (no
parameters found).

Axle-load lists are the static wheel loads of the same coach models on a level rigid
track (`fe_frame.vehicles.models.vehicle_matrices`), so both representations of a train carry
identical loads at identical positions.
"""

from __future__ import annotations

from fe_frame.vehicles.models import BogieCoach
from fe_frame.vehicles.train import Train, static_axle_loads

# --- ICE 3 / AVE S-103 (Goicolea 2014, via TTB-2D) -----------------------------------------
# Bogie centres 17.375 m apart (Body.L), bogie axle base 2.5 m (Bogie.L), 7.4/2 = 3.7 m from
# a bogie centre to the coupling of an intermediate car (Body.Le); the end cars' nose adds
# 4.76 m instead of 3.7 m, which changes no axle position (only the overhang ahead of the
# first axle and behind the last), so the end cars use Ld = 3.7 m too.
_ICE3_GEOMETRY = dict(d1=17.375 / 2, d2=17.375 / 2, Lb=2.5 / 2, Ld=7.4 / 2)
# Suspension per wheelset / per bogie in the plane: 2 × (1200 kN/m, 10 kN·s/m) primary and
# 2 × (350 kN/m, 20 kN·s/m) secondary; wheelset 1800 kg; bogie 3500 kg.
_ICE3_SUSPENSION = dict(mw=1800.0, kp=2 * 1200e3, cp=2 * 10e3, ks=2 * 350e3, cs=2 * 20e3, mb=3500.0)

#: Cars 1, 2, 3, 6, 7, 8: body 47 800 kg, pitch inertia 1 957 888 kg·m²; bogie pitch 1715 kg·m².
ICE3_CAR = BogieCoach(mv=47800.0, Jv=1957888.0, Jb=1715.0, **_ICE3_SUSPENSION, **_ICE3_GEOMETRY)
#: Cars 4 and 5: body 41 200 kg, pitch inertia 1 687 552 kg·m²; bogie pitch 1372 kg·m².
ICE3_CENTRE_CAR = BogieCoach(mv=41200.0, Jv=1687552.0, Jb=1372.0, **_ICE3_SUSPENSION, **_ICE3_GEOMETRY)

# --- Manchester benchmark coach (Iwnicki 1998, via TTB-2D) ---------------------------------
#: Body 32 000 kg, 1.97e6 kg·m²; bogie 2615 kg, 1476 kg·m²; wheelset 1813 kg; bogie centres
#: 2 × 9.5 m apart, axle base 2 × 1.28 m, 1.5 + 3/2 = 3 m bogie centre to body end;
#: primary 2 × (1200 kN/m, 4 kN·s/m) per wheelset, secondary 2 × (430 kN/m, 20 kN·s/m) per bogie.
MANCHESTER_COACH = BogieCoach(
    mv=32000.0, Jv=1.97e6, mb=2615.0, Jb=1476.0, mw=1813.0,
    kp=2 * 1200e3, cp=2 * 4e3, ks=2 * 430e3, cs=2 * 20e3,
    d1=9.5, d2=9.5, Lb=1.28, Ld=3.0,
)


def ice3_train(units: int = 1) -> Train:
    """``units`` ICE 3 / AVE S-103 sets of 8 cars (1, 2, 3, 4, 5, 6, 7, 8) coupled in multiple."""
    if isinstance(units, bool) or int(units) != units or not 1 <= units <= 2:
        raise ValueError(f"ICE 3 units must be 1 or 2 (single or double traction), got {units!r}")
    one = [ICE3_CAR] * 3 + [ICE3_CENTRE_CAR] * 2 + [ICE3_CAR] * 3
    return Train.coupled(one * int(units))


def manchester_train(count: int) -> Train:
    """``count`` Manchester benchmark coaches coupled end to end."""
    return Train.of(MANCHESTER_COACH, count)


def axle_load_train(train: Train) -> Train:
    """The same train as moving forces: each wheelset's static load at its position."""
    s, P = static_axle_loads(train)
    return Train.moving_forces(P, positions=s - s.min())


def real_trains() -> dict[str, Train]:
    """The real trains by name: 10-DOF coach strings and their axle-load (moving force) versions."""
    ice = ice3_train(1)
    man = manchester_train(8)
    return {
        "ICE3-coaches": ice,
        "ICE3-axle-loads": axle_load_train(ice),
        "Manchester-8-coaches": man,
        "Manchester-8-axle-loads": axle_load_train(man),
    }
