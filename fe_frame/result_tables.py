"""A `Result` as a pandas DataFrame or an xarray Dataset, with units on every column.

Kept apart from `fe_frame.results` so the result type stays numpy-only; pandas and xarray
(a dependency, pandas comes with it) are imported when a conversion is asked for. The
functions take a `fe_frame.results.Result` but do not import it: `Result` imports them.
"""

from __future__ import annotations

from typing import Any

#: Unit of each structure / vehicle quantity (vehicle rotations "theta" are in rad, rad/s, rad/s²).
UNITS = {"displacement": "m", "velocity": "m/s", "acceleration": "m/s^2"}
ROTATION_UNITS = {"displacement": "rad", "velocity": "rad/s", "acceleration": "rad/s^2"}


def column_unit(column: str) -> str:
    """Unit of a `Result.columns` name, e.g. "p1.acceleration" -> "m/s^2", "car1.w1.contact_force" -> "N"."""
    if column == "t":
        return "s"
    head, _, quantity = column.rpartition(".")
    if quantity == "contact_force":
        return "N"
    if quantity == "force":
        return "N"  # a member end force
    if quantity == "x":
        return "m"
    if quantity in UNITS:
        return (ROTATION_UNITS if head.endswith(".theta") else UNITS)[quantity]
    raise ValueError(f"column {column!r} has no known quantity (displacement, velocity, acceleration, x, "
                     "contact_force, force)")


def to_dataframe(result: Any) -> Any:
    """Every history as one column of a ``pandas.DataFrame`` indexed by time ``t`` [s].

    Columns are named as in ``histories.csv``; ``df.attrs["units"]`` maps each to its unit
    and ``df.attrs["metadata"]`` holds the run's metadata (`RunMetadata.to_dict`, as in summary.json).
    """
    import pandas as pd

    cols = result.columns()
    t = cols.pop("t")
    df = pd.DataFrame(cols, index=pd.Index(t, name="t"))
    df.attrs["units"] = {"t": "s", **{c: column_unit(c) for c in cols}}
    df.attrs["metadata"] = {} if result.metadata is None else result.metadata.to_dict()
    df.attrs["t_leave_s"] = result.t_leave
    return df


def to_xarray(result: Any) -> Any:
    """The histories as an ``xarray.Dataset`` over ``t`` and the ``point`` / ``vehicle_dof`` / ``wheel`` names.

    Variables ``displacement``, ``velocity``, ``acceleration`` (point, t), ``vehicle_displacement``,
    ``vehicle_velocity``, ``vehicle_acceleration`` (vehicle_dof, t) [m or rad, per second, per second²],
    ``wheel_x`` [m] and ``contact_force`` [N] (wheel, t); each carries CF ``units`` and ``long_name``.
    """
    import xarray as xr

    def var(dim: str, data: Any, units: str, long_name: str) -> Any:
        return xr.Variable((dim, "t"), data, attrs={"units": units, "long_name": long_name})

    data = {}
    for q, unit in UNITS.items():
        data[q] = var("point", getattr(result, q), unit, f"structure {q} in the point's direction")
        data[f"vehicle_{q}"] = var("vehicle_dof", getattr(result, f"vehicle_{q}"), f"{unit} (rad for theta)",
                                   f"vehicle {q} from static equilibrium")
    data["wheel_x"] = var("wheel", result.wheel_x, "m", "wheel position along the deck")
    data["contact_force"] = var("wheel", result.contact_force, "N", "upward rail force on the wheel")
    ds = xr.Dataset(data, coords={
        "t": ("t", result.t, {"units": "s", "long_name": "time since the first axle is at the entry"}),
        "point": ("point", list(result.point_names), {"long_name": "output point"}),
        "vehicle_dof": ("vehicle_dof", list(result.vehicle_dof_names), {"long_name": "vehicle degree of freedom"}),
        "wheel": ("wheel", list(result.wheel_names), {"long_name": "wheel"}),
    })
    meta = result.metadata
    ds.attrs.update({"t_leave_s": result.t_leave, "backend": "" if meta is None else meta.backend,
                     "scenario": "" if meta is None else meta.scenario})
    return ds
