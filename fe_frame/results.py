"""The result type both back ends return, and its files (histories as CSV, NetCDF or Parquet + summary.json)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fe_frame.io_safety import check_target, make_folder, write_text
from fe_frame.run_metadata import RunMetadata
from fe_frame.track.contact_law import is_unilateral

#: The quantities of a point or vehicle-DOF history.
QUANTITIES = ("displacement", "velocity", "acceleration")


def _check_quantity(quantity: object) -> None:
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {', '.join(map(repr, QUANTITIES))}, got {quantity!r}")


@dataclass(frozen=True)
class Result:
    """Time histories of one run.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Times [s], t = 0 when the first axle is at the scenario's entry.
    point_names : tuple of str
    displacement, velocity, acceleration : ndarray, shape (n_points, n_t)
        Structure point responses [m, m/s, m/s²], in each point's direction.
    vehicle_dof_names : tuple of str
        Free vehicle DOFs, e.g. "car3.body.y" [m] or "car3.body.theta" [rad], from static equilibrium.
    vehicle_displacement, vehicle_velocity, vehicle_acceleration : ndarray, shape (n_z, n_t)
    wheel_names : tuple of str
    wheel_x : ndarray, shape (n_w, n_t)
        Wheel positions along the deck [m].
    contact_force : ndarray, shape (n_w, n_t)
        Upward rail force on each wheel, static load included [N]; < 0 would mean the wheel
        pulls on the rail (loss of contact under the always-in-contact assumption).
    t_leave : float
        When the last axle leaves the deck [s].
    metadata : RunMetadata or None
        What the back end reports about the run (`fe_frame.run_metadata`); None for a result
        not made by a back end.
    force_names : tuple of str
        Member end forces recorded (`fe_frame.fem.member_forces.MemberForce`).
    member_force : ndarray, shape (n_forces, n_t)
        Their histories [N], channel ``<name>.force``.
    """

    t: np.ndarray
    point_names: tuple[str, ...]
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    vehicle_dof_names: tuple[str, ...]
    vehicle_displacement: np.ndarray
    vehicle_velocity: np.ndarray
    vehicle_acceleration: np.ndarray
    wheel_names: tuple[str, ...]
    wheel_x: np.ndarray
    contact_force: np.ndarray
    t_leave: float
    metadata: RunMetadata | None = None
    force_names: tuple[str, ...] = ()
    member_force: np.ndarray | None = None

    def force(self, name: str) -> np.ndarray:
        """History of member end force ``name`` [N]."""
        if name not in self.force_names:
            raise KeyError(f"no member force {name!r}; have {list(self.force_names)}")
        return self.member_force[self.force_names.index(name)]

    def point(self, name: str, quantity: str = "displacement") -> np.ndarray:
        """History of structure point ``name``; ``quantity`` displacement, velocity or acceleration."""
        _check_quantity(quantity)
        if name not in self.point_names:
            raise KeyError(f"no output point {name!r}; have {list(self.point_names)}")
        return getattr(self, quantity)[self.point_names.index(name)]

    def vehicle(self, name: str, quantity: str = "displacement") -> np.ndarray:
        """History of vehicle DOF ``name`` (e.g. "car1.body.y"); ``quantity`` as for `point`."""
        _check_quantity(quantity)
        if name not in self.vehicle_dof_names:
            raise KeyError(f"no vehicle DOF {name!r}; have {list(self.vehicle_dof_names)[:8]}...")
        return getattr(self, f"vehicle_{quantity}")[self.vehicle_dof_names.index(name)]

    def loss_of_contact(self) -> list[tuple[str, float]]:
        """(wheel, first time) for every wheel that loses contact with the rail.

        Under a law that holds the wheel on the rail (the constraint, a bilateral penalty) contact
        is lost where the force turns negative (the rail would have to pull the wheel down); under a
        unilateral law (Hertz: `fe_frame.track.contact_law.is_unilateral` of the metadata's
        ``contact_model``) the force never turns negative, and contact is lost where it reaches
        zero: the wheel flies.
        """
        free = self.metadata is not None and is_unilateral(self.metadata.contact_model)
        out = []
        for i, name in enumerate(self.wheel_names):
            neg = np.flatnonzero(self.contact_force[i] <= 0.0 if free else self.contact_force[i] < 0.0)
            if neg.size:
                out.append((name, float(self.t[neg[0]])))
        return out

    def peaks(self) -> dict[str, float]:
        """Max |value| of every recorded channel, keyed "<name>.<quantity>"."""
        out: dict[str, float] = {}
        for q in ("displacement", "velocity", "acceleration"):
            out.update(zip((f"{name}.{q}" for name in self.point_names), abs_peaks(getattr(self, q))))
            out.update(zip((f"{name}.{q}" for name in self.vehicle_dof_names),
                           abs_peaks(getattr(self, f"vehicle_{q}"))))
        cf = self.contact_force
        if len(self.wheel_names):
            # One reduction per quantity over all wheels (a train of tens of wheels: tens of calls saved).
            for name, hi, lo in zip(self.wheel_names, cf.max(axis=1).tolist(), cf.min(axis=1).tolist()):
                out[f"{name}.contact_force.max"] = float(hi)
                out[f"{name}.contact_force.min"] = float(lo)
        out.update(zip((f"{name}.force" for name in self.force_names), abs_peaks(self._forces())))
        return out

    def _forces(self) -> np.ndarray:
        return np.zeros((0, self.t.size)) if self.member_force is None else self.member_force

    def columns(self) -> dict[str, np.ndarray]:
        """Every history as a named column (the CSV layout)."""
        cols = {"t": self.t}
        for q in ("displacement", "velocity", "acceleration"):
            for name, h in zip(self.point_names, getattr(self, q)):
                cols[f"{name}.{q}"] = h
            for name, h in zip(self.vehicle_dof_names, getattr(self, f"vehicle_{q}")):
                cols[f"{name}.{q}"] = h
        for name, x, f in zip(self.wheel_names, self.wheel_x, self.contact_force):
            cols[f"{name}.x"] = x
            cols[f"{name}.contact_force"] = f
        for name, h in zip(self.force_names, self._forces()):
            cols[f"{name}.force"] = h
        return cols

    def to_dataframe(self):  # noqa: ANN201 (pandas is imported lazily)
        """Every history as a ``pandas.DataFrame`` column over time ``t`` [s]; units in ``df.attrs["units"]``."""
        from fe_frame.result_tables import to_dataframe

        return to_dataframe(self)

    def to_xarray(self):  # noqa: ANN201 (xarray is imported lazily)
        """The histories as an ``xarray.Dataset`` over t and point / vehicle DOF / wheel, units on every variable."""
        from fe_frame.result_tables import to_xarray

        return to_xarray(self)

    def write(self, directory: str | Path, extra: dict | None = None, *, record_every: int = 1,
              format: str = "csv") -> Path:
        """Write the histories (``histories.csv``, ``.nc`` or ``.parquet``) and ``summary.json``.

        ``record_every``: every that many-th time step is written to the histories file (its first
        row is t = 0); the peaks of the summary are taken from every step. ``format``: "csv" (a
        header ``name [unit]`` per column), "netcdf" (`to_xarray`) or "parquet" (the CSV's columns;
        needs pyarrow), `fe_frame.result_tables.write_histories`. ``extra``: further JSON-ready entries
        of the summary (e.g. the wheel-unloading summary). Each file is written to a temporary file
        and renamed into place (`fe_frame.io_safety`): a symbolic link in ``directory`` (or
        ``directory`` itself a link) is refused, not followed.

        Raises
        ------
        ValueError
            If ``directory`` is a file (naming it), a link, or holds a link where a file goes; for an
            unknown format or a ``record_every`` that is not an integer >= 1.
        """
        if not isinstance(directory, str | os.PathLike) or isinstance(os.fspath(directory), bytes):
            raise ValueError(f"Result.write: directory must be a folder path (str or pathlib.Path), got {directory!r}")
        from fe_frame.result_tables import FORMATS, check_format, check_record_every, write_histories

        check_format(format)
        check_record_every(record_every)
        d = Path(directory)
        if os.path.lexists(d) and not d.is_symlink() and not d.is_dir():
            raise ValueError(f"Result.write: directory = {str(d)!r} is a file, not a folder")
        make_folder(d)
        name = f"histories{FORMATS[format]}"
        summary = {
            "metadata": {} if self.metadata is None else self.metadata.to_dict(),
            "t_leave_s": self.t_leave if np.isfinite(self.t_leave) else None,  # None: the train stops on the deck
            "n_steps": int(self.t.size - 1),
            "histories": {"file": name, "format": format, "record_every": record_every},
            "peaks": self.peaks(),
            "loss_of_contact": [{"wheel": w_, "t_s": t_} for w_, t_ in self.loss_of_contact()],
            **(extra or {}),
        }
        check_target(d / "summary.json")  # refuse a link before the long histories are written
        write_histories(self, d / name, fmt=format, record_every=record_every)
        write_text(d / "summary.json", json.dumps(summary, indent=2))
        return d


def abs_peaks(histories: np.ndarray) -> list[float]:
    """max |h| of each row of ``histories`` (n, n_t); 0 for rows without samples."""
    h = np.asarray(histories)
    if h.shape[0] == 0:
        return []
    if h.ndim < 2 or h.shape[-1] == 0:
        return [0.0] * h.shape[0]
    return np.max(np.abs(h), axis=1).tolist()
