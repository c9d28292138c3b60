"""Trains: vehicles coupled front to back, and their stacked matrices."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg as sla

from fe_frame._checks import non_negative, positive_int
from fe_frame.vehicles.models import GRAVITY, MovingForce, Vehicle, VehicleMatrices, vehicle_matrices
from fe_frame.vehicles.plugin import PluginVehicle

#: Refuse trains with more wheels than this: beyond it a run is almost surely a typo
#: (e.g. 10 000 cars) and would exhaust memory in the contact-force histories.
MAX_WHEELS = 2000


@dataclass(frozen=True)
class Train:
    """Vehicles and the position s [m] of each one's front end behind the train's front.

    ``offsets[0]`` is 0; by default each car starts where the previous one ends. A vehicle is one
    of `fe_frame.vehicles.models` or a plug-in's (`fe_frame.vehicles.plugin.PluginVehicle`, run by
    the Exudyn back end only).
    """

    vehicles: tuple[Vehicle | PluginVehicle, ...]
    offsets: tuple[float, ...]

    def __post_init__(self) -> None:
        if isinstance(self.vehicles, str) or not isinstance(self.vehicles, Sequence):
            raise ValueError(f"Train.vehicles must be a sequence of vehicles, got {self.vehicles!r}")
        for i, v in enumerate(self.vehicles):
            check_vehicle(v, f"Train.vehicles[{i}]")
        object.__setattr__(self, "vehicles", tuple(self.vehicles))
        object.__setattr__(self, "offsets", tuple(float(o) for o in self.offsets))
        if len(self.vehicles) == 0:
            raise ValueError("Train.vehicles must hold at least one vehicle, got 0")
        if len(self.offsets) != len(self.vehicles):
            raise ValueError(f"Train.offsets has {len(self.offsets)} entries for {len(self.vehicles)} vehicles")
        for i in range(1, len(self.vehicles)):
            gap = self.offsets[i] - self.offsets[i - 1] - vehicle_length(self.vehicles[i - 1])
            if gap < -1e-9:
                raise ValueError(
                    f"Train.offsets[{i}] = {self.offsets[i]} m makes vehicle {i + 1} overlap vehicle {i} by {-gap} m"
                )
        check_wheel_count(sum(wheel_count(v) for v in self.vehicles))

    @classmethod
    def of(cls, vehicle: Vehicle, count: int) -> Train:
        """``count`` identical vehicles coupled end to end."""
        check_vehicle(vehicle, "Train.of: vehicle")
        positive_int("count", count)
        # Refuse before building the tuple: a count of 10⁶ took 89 s to reach the check in __post_init__.
        check_wheel_count(count * wheel_count(vehicle), f"count = {count} × {wheel_count(vehicle)} per vehicle")
        if count > 1:
            _require_length(vehicle, "Train.of")
        L = vehicle_length(vehicle)
        return cls((vehicle,) * count, tuple(i * L for i in range(count)))

    @classmethod
    def coupled(cls, vehicles: Sequence[Vehicle]) -> Train:
        """Mixed vehicles coupled end to end, in order."""
        if isinstance(vehicles, str) or not isinstance(vehicles, Sequence):
            raise ValueError(f"Train.coupled: vehicles must be a sequence of vehicles, got {vehicles!r}")
        for i, v in enumerate(vehicles):
            check_vehicle(v, f"Train.coupled: vehicles[{i}]")
        for v in list(vehicles)[:-1]:
            _require_length(v, "Train.coupled")
        offs = np.concatenate([[0.0], np.cumsum([vehicle_length(v) for v in vehicles])[:-1]])
        return cls(tuple(vehicles), tuple(offs))

    @classmethod
    def moving_forces(cls, loads: Sequence[float], positions: Sequence[float] | None = None,
                      spacing: float | None = None) -> Train:
        """Moving forces P_i [N] at ``positions`` s_i [m] behind the first, or at a constant ``spacing``.

        A single force needs neither; coincident positions (spacing 0) are allowed.
        """
        loads = list(loads)
        if not loads:
            raise ValueError("loads must hold at least one moving force, got []")
        if positions is None:
            if spacing is None and len(loads) > 1:
                raise ValueError("give positions or spacing for a series of moving forces")
            spacing = 0.0 if spacing is None else non_negative("spacing", spacing)
            positions = [i * spacing for i in range(len(loads))]
        positions = [float(p) for p in positions]
        if len(positions) != len(loads):
            raise ValueError(f"{len(loads)} loads but {len(positions)} positions")
        if any(b < a for a, b in zip(positions[:-1], positions[1:])):
            raise ValueError(f"moving-force positions must be non-decreasing, got {positions}")
        gaps = np.diff(positions + [positions[-1] + 1.0])
        vehicles = tuple(MovingForce(P, length=float(g)) for P, g in zip(loads, gaps))
        return cls(vehicles, tuple(positions))

    @property
    def length(self) -> float:
        """From the front end of the first vehicle to the rear end of the last [m]."""
        return self.offsets[-1] + vehicle_length(self.vehicles[-1])


def vehicle_length(vehicle: Vehicle | PluginVehicle) -> float:
    """Length of a vehicle [m]: where the next car of a train starts behind its front end."""
    if isinstance(vehicle, PluginVehicle):
        return vehicle.length
    return vehicle.layout().length


def check_vehicle(vehicle: object, field: str) -> None:
    """Refuse anything but a vehicle (an object with a ``layout()``, `fe_frame.vehicles.models`, or a plug-in's
    `PluginVehicle`), naming ``field``."""
    if not isinstance(vehicle, PluginVehicle) and not callable(getattr(vehicle, "layout", None)):
        hint = " (a vehicle's name: fe_frame.vehicle_by_name)" if isinstance(vehicle, str) else ""
        raise ValueError(f"{field} must be a vehicle (e.g. fe_frame.vehicles.models.SprungMass), got {vehicle!r}"
                         f"{hint}")


def wheel_count(vehicle: Vehicle | PluginVehicle) -> int:
    """Wheels (or moving-force axles) of one vehicle."""
    if isinstance(vehicle, PluginVehicle):
        return len(vehicle.wheel_s)
    layout = vehicle.layout()
    return len(layout.axle_loads) or sum(b.is_wheel for b in layout.bodies)


def check_wheel_count(n_w: int, how: str = "") -> None:
    if n_w > MAX_WHEELS:
        detail = f" ({how})" if how else ""
        raise ValueError(f"the train has {n_w} wheels/axles{detail}, more than the {MAX_WHEELS} accepted")


def _require_length(vehicle: Vehicle, where: str) -> None:
    """Refuse a point vehicle (moving force, sprung mass) whose spacing to the next was never given."""
    if getattr(vehicle, "length", 0.0) is None:
        raise ValueError(
            f"{where}: {type(vehicle).__name__}.length (the spacing to the next vehicle [m]) is not given; "
            "set it, e.g. MovingForce(P, length=Lf)"
        )


@dataclass(frozen=True)
class TrainMatrices:
    """A train's DOFs: free body DOFs z (all cars), then wheels; block-diagonal by car.

    Attributes
    ----------
    Mzz, Czz, Kzz : ndarray, shape (n_z, n_z)
    Cwz, Kwz : ndarray, shape (n_w, n_z)
        Coupling of wheel and body DOFs.
    m_w, c_w, k_w : ndarray, shape (n_w,)
        Wheel masses and the diagonal wheel–wheel damping and stiffness.
    wheel_s : ndarray, shape (n_w,)
        Wheel positions behind the train's front [m].
    static_loads : ndarray, shape (n_w,)
        Static downward wheel loads W [N].
    z_names, wheel_names : tuple of str
        e.g. "car2.body.y", "car2.wheel3".
    z_car : ndarray of int, shape (n_z,); wheel_car : ndarray of int, shape (n_w,)
        0-based car of each DOF / wheel.
    z_is_translation : ndarray of bool, shape (n_z,)
    plugins : tuple of str
        The labels of the train's plug-in vehicles (`fe_frame.vehicles.plugin`): their wheels are here
        (positions, static loads) but not their bodies, so no solver of these matrices may run the train.
    """

    Mzz: np.ndarray
    Czz: np.ndarray
    Kzz: np.ndarray
    Cwz: np.ndarray
    Kwz: np.ndarray
    m_w: np.ndarray
    c_w: np.ndarray
    k_w: np.ndarray
    wheel_s: np.ndarray
    static_loads: np.ndarray
    z_names: tuple[str, ...]
    wheel_names: tuple[str, ...]
    z_car: np.ndarray
    wheel_car: np.ndarray
    z_is_translation: np.ndarray
    plugins: tuple[str, ...] = ()

    @property
    def n_z(self) -> int:
        return int(self.Mzz.shape[0])

    @property
    def n_w(self) -> int:
        return int(self.m_w.size)


def train_matrices(train: Train, g: float = GRAVITY) -> TrainMatrices:
    """Stack the vehicles' matrices; raise if a wheel is coupled directly to another wheel.

    Built once per (train, g) and shared (`TRAIN_CACHE_SIZE` trains are kept): the arrays are
    read-only. A train of HSLM forces has dozens of vehicles, and its matrices cost more than
    the modal recursion of its passage.
    """
    try:
        return _stacked_matrices(train, float(g))
    except TypeError:  # a vehicle with an unhashable field: built every time
        return _stacked_matrices.__wrapped__(train, float(g))


#: Trains whose stacked matrices `train_matrices` keeps.
TRAIN_CACHE_SIZE = 128


@lru_cache(maxsize=TRAIN_CACHE_SIZE)
def _stacked_matrices(train: Train, g: float) -> TrainMatrices:
    per: list[VehicleMatrices] = [v.matrices() if isinstance(v, PluginVehicle) else vehicle_matrices(v.layout(), g)
                                  for v in train.vehicles]
    zM, zC, zK, wz_C, wz_K = [], [], [], [], []
    m_w, c_w, k_w, s_w, W = [], [], [], [], []
    z_names, w_names, z_car, w_car, z_tr = [], [], [], [], []
    for i, (vm, off) in enumerate(zip(per, train.offsets)):
        nb = vm.n_body
        Cww, Kww = vm.C[nb:, nb:], vm.K[nb:, nb:]
        if np.any(np.abs(Cww - np.diag(np.diag(Cww))) > 0) or np.any(np.abs(Kww - np.diag(np.diag(Kww))) > 0):
            raise ValueError(f"vehicle {i + 1}: wheels coupled to each other directly are not supported")
        zM.append(vm.M[:nb, :nb])
        zC.append(vm.C[:nb, :nb])
        zK.append(vm.K[:nb, :nb])
        wz_C.append(vm.C[nb:, :nb])
        wz_K.append(vm.K[nb:, :nb])
        m_w.append(np.diag(vm.M)[nb:] if vm.M.size else np.zeros(vm.wheel_s.size))
        c_w.append(np.diag(Cww))
        k_w.append(np.diag(Kww))
        s_w.append(off + vm.wheel_s)
        W.append(vm.static_wheel_loads)
        names = vm.dof_names
        z_names += [f"car{i + 1}.{n}" for n in names[:nb]]
        w_names += [f"car{i + 1}.{n[:-2]}" for n in names[nb:]]
        z_car += [i] * nb
        w_car += [i] * vm.wheel_s.size
        z_tr += [not n.endswith(".theta") for n in names[:nb]]
    tm = TrainMatrices(
        Mzz=sla.block_diag(*zM) if zM else np.zeros((0, 0)),
        Czz=sla.block_diag(*zC), Kzz=sla.block_diag(*zK),
        Cwz=sla.block_diag(*wz_C), Kwz=sla.block_diag(*wz_K),
        m_w=np.concatenate(m_w), c_w=np.concatenate(c_w), k_w=np.concatenate(k_w),
        wheel_s=np.concatenate(s_w), static_loads=np.concatenate(W),
        z_names=tuple(z_names), wheel_names=tuple(w_names),
        z_car=np.asarray(z_car, dtype=int), wheel_car=np.asarray(w_car, dtype=int),
        z_is_translation=np.asarray(z_tr, dtype=bool),
        plugins=tuple(v.label for v in train.vehicles if isinstance(v, PluginVehicle)),
    )
    for value in vars(tm).values():
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return tm


def static_axle_loads(train: Train | TrainMatrices, g: float = GRAVITY) -> tuple[np.ndarray, np.ndarray]:
    """Static axle loads of a train on a level rigid track, sorted by position (stable).

    ``g`` [m/s²] applies to a `Train` (a `TrainMatrices` carries its own loads).

    Returns
    -------
    s : ndarray, shape (n_w,)
        Wheel (or moving-force axle) positions behind the train's front end [m].
    W : ndarray, shape (n_w,)
        Downward static loads [N] (for coaches they equal thesis eq. 5.2–5.3).
    """
    tm = train if isinstance(train, TrainMatrices) else train_matrices(train, g)
    order = np.argsort(tm.wheel_s, kind="stable")
    return tm.wheel_s[order].copy(), tm.static_loads[order].copy()
