"""The thesis's vehicles by name (parameters of Tables 3.1–3.3, 4.2 and §5.1)."""

from __future__ import annotations

from collections.abc import Sequence

from fe_frame.vehicles.models import BogieCoach, MovingForce, SprungMass, TwoAxleCar, Vehicle
from fe_frame.vehicles.train import Train, check_wheel_count, wheel_count

#: Table 3.1's moving force [N]; its sprung mass is Mv = 5750 kg on kv = 1595 kN/m (ω_v = 16.66 rad/s).
NEVES_FORCE = 60822.0


def _registry() -> dict[str, tuple[Vehicle, str]]:
    return {
        "neves_sprung_mass": (
            SprungMass(Mv=5750.0, kv=1595e3, mw=0.0, length=3.0),
            "Table 3.1 (Neves et al. 2012): Mv = 5750 kg on kv = 1595 kN/m, massless wheel; 3 m spacing (§3.1.1.1)",
        ),
        "neves_force": (
            MovingForce(NEVES_FORCE, length=3.0),
            "Table 3.1: the moving force F = 60822 N",
        ),
        "section_5_1_oscillator": (
            SprungMass(Mv=5750.0, kv=1595e3, mw=450.0, length=26.0),
            "§5.1: Table 3.1's sprung mass over a 450 kg wheel, Lf = 26 m",
        ),
        "yang1999_car": (
            TwoAxleCar(mv=48e3, Jv=25e5, mw=5000.0, k=1500e3, c=85e3, d1=9.0, d2=9.0, Ld=3.5),
            "Table 3.2 (Yang et al. 1999): 2-axle 4-DOF car, 18 m axle distance, 25 m long",
        ),
        "lou2005_coach": (
            BogieCoach(mv=4.175e4, Jv=2.08e6, mb=3.04e3, Jb=3.93e3, mw=1.78e3, kp=1.18e6, cp=3.92e4,
                       ks=5.3e5, cs=9.02e4, d1=8.75, d2=8.75, Lb=1.25, Ld=3.0),
            "Table 3.3/4.2 (Lou et al. 2005): 4-axle 2-bogie 10-DOF coach, 23.5 m long",
        ),
    }


_VEHICLES = _registry()

#: Every name `vehicle_by_name` accepts.
VEHICLE_NAMES: tuple[str, ...] = tuple(_VEHICLES)


def vehicle_by_name(name: str) -> Vehicle:
    """The thesis vehicle called ``name`` (one of `VEHICLE_NAMES`)."""
    try:
        return _VEHICLES[name][0]
    except (KeyError, TypeError):
        raise ValueError(f"vehicle name {name!r} is unknown; known: {', '.join(VEHICLE_NAMES)}") from None


def describe_vehicle(name: str) -> str:
    """One line on where the vehicle ``name`` comes from."""
    vehicle_by_name(name)
    return _VEHICLES[name][1]


def train_by_names(names: Sequence[str], *, count: int = 1) -> Train:
    """A train of the named thesis vehicles coupled end to end, in order.

    Parameters
    ----------
    names : sequence of str
        Vehicle names (`VEHICLE_NAMES`), front to rear, e.g. ``["lou2005_coach", "yang1999_car"]``.
    count : int
        The sequence is repeated ``count`` times (``count`` = 5 with one name: 5 identical cars).

    Returns
    -------
    Train
        Each car's front end where the previous car ends (`Train.coupled`).
    """
    if isinstance(names, str) or not isinstance(names, Sequence) or len(names) == 0:
        raise ValueError(f"train vehicles must be a non-empty list of vehicle names, got {names!r}")
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"train count must be an integer >= 1, got {count!r}")
    vehicles = [vehicle_by_name(n) for n in names]
    check_wheel_count(count * sum(wheel_count(v) for v in vehicles), f"count = {count} × {len(vehicles)} vehicles")
    return Train.coupled(vehicles * count)
