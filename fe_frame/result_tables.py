"""A `Result` as a pandas DataFrame or an xarray Dataset, and its histories as a file, with units on every column.

Kept apart from `fe_frame.results` so the result type stays numpy-only; pandas and xarray
(a dependency, pandas comes with it) are imported when a conversion is asked for. The
functions take a `fe_frame.results.Result` but do not import it: `Result` imports them.

One table of units serves every writer: `column_unit` gives the unit of a history channel
(``histories.csv``, ``df.attrs["units"]``, the variables of `to_xarray`, the peaks of a sweep
table), `header` writes a CSV column as ``name [unit]`` and `split_header` reads it back.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

#: Unit of each structure / vehicle quantity (vehicle rotations "theta" are in rad, rad/s, rad/s²).
UNITS = {"displacement": "m", "velocity": "m/s", "acceleration": "m/s^2"}
ROTATION_UNITS = {"displacement": "rad", "velocity": "rad/s", "acceleration": "rad/s^2"}
#: Names of the xarray variables of vehicle rotations (translations keep the structure's names).
ROTATION_NAMES = {"displacement": "rotation", "velocity": "angular_velocity", "acceleration": "angular_acceleration"}
#: History file formats `write_histories` writes, by name -> file suffix.
FORMATS = {"csv": ".csv", "netcdf": ".nc", "parquet": ".parquet"}

_HEADER = re.compile(r"(.*\S) \[([^\[\]]*)\]")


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


def header(name: str, unit: str | None) -> str:
    """A CSV column header: ``"name [unit]"`` (``"p1.dmf [1]"``), or the bare name of a text column (no unit)."""
    return name if not unit else f"{name} [{unit}]"


def split_header(text: str) -> tuple[str, str | None]:
    """The name and unit of a CSV header written by `header`: ``"t [s]"`` -> ``("t", "s")``, ``"status"`` ->
    ``("status", None)``."""
    m = _HEADER.fullmatch(text)
    return (m.group(1), m.group(2)) if m else (text, None)


def to_dataframe(result: Any) -> Any:
    """Every history as one column of a ``pandas.DataFrame`` indexed by time ``t`` [s].

    Columns are named as in ``histories.csv`` without the units; ``df.attrs["units"]`` maps each
    to its unit and ``df.attrs["metadata"]`` holds the run's metadata (`RunMetadata.to_dict`, as in
    summary.json).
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

    Variables ``displacement``, ``velocity``, ``acceleration`` (point, t) [m, m/s, m/s^2];
    ``vehicle_displacement``, ``vehicle_velocity``, ``vehicle_acceleration`` (vehicle_dof, t) of the
    translational vehicle DOFs (``car1.body.y``) [m, m/s, m/s^2]; ``vehicle_rotation``,
    ``vehicle_angular_velocity``, ``vehicle_angular_acceleration`` (vehicle_rotation_dof, t) of the
    rotations (``car1.body.theta``) [rad, rad/s, rad/s^2]; ``wheel_x`` [m] and ``contact_force`` [N]
    (wheel, t). Every variable has one CF ``units`` (valid for each of its channels) and a ``long_name``.
    """
    import xarray as xr

    def var(dim: str, data: Any, units: str, long_name: str) -> Any:
        return xr.Variable((dim, "t"), data, attrs={"units": units, "long_name": long_name})

    names = list(result.vehicle_dof_names)
    rot = np.array([n.endswith(".theta") for n in names], dtype=bool)
    data = {}
    for q, unit in UNITS.items():
        data[q] = var("point", getattr(result, q), unit, f"structure {q} in the point's direction")
        values = np.asarray(getattr(result, f"vehicle_{q}")).reshape(len(names), np.size(result.t))
        data[f"vehicle_{q}"] = var("vehicle_dof", values[~rot], unit, f"vehicle {q} from static equilibrium")
        data[f"vehicle_{ROTATION_NAMES[q]}"] = var("vehicle_rotation_dof", values[rot], ROTATION_UNITS[q],
                                                   f"vehicle {ROTATION_NAMES[q].replace('_', ' ')} from static "
                                                   "equilibrium")
    data["wheel_x"] = var("wheel", result.wheel_x, "m", "wheel position along the deck")
    data["contact_force"] = var("wheel", result.contact_force, "N", "upward rail force on the wheel")
    ds = xr.Dataset(data, coords={
        "t": ("t", result.t, {"units": "s", "long_name": "time since the first axle is at the entry"}),
        "point": ("point", list(result.point_names), {"long_name": "output point"}),
        "vehicle_dof": ("vehicle_dof", [n for n, r in zip(names, rot) if not r],
                        {"long_name": "translational vehicle degree of freedom"}),
        "vehicle_rotation_dof": ("vehicle_rotation_dof", [n for n, r in zip(names, rot) if r],
                                 {"long_name": "rotational vehicle degree of freedom"}),
        "wheel": ("wheel", list(result.wheel_names), {"long_name": "wheel"}),
    })
    meta = result.metadata
    ds.attrs.update({"t_leave_s": result.t_leave, "backend": "" if meta is None else meta.backend,
                     "scenario": "" if meta is None else meta.scenario})
    return ds


def check_format(fmt: str) -> str:
    """``fmt`` if `write_histories` can write it here; ValueError naming it (and what Parquet needs) otherwise."""
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if fmt == "parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise ValueError("format 'parquet' needs pyarrow: pip install 'frame-vsi[parquet]' (csv and netcdf "
                             "need nothing more)") from None
    return fmt


def check_record_every(record_every: Any, field: str = "record_every") -> int:
    """``record_every`` as an int if it is an integer >= 1; ValueError naming ``field`` and the value otherwise."""
    from fe_frame.ranges import integer

    return integer(field, record_every)


def write_histories(result: Any, path: Any, *, fmt: str = "csv", record_every: int = 1) -> Any:
    """Write every ``record_every``-th sample of ``result``'s histories to ``path`` in format ``fmt``.

    ``csv`` and ``parquet``: one column per channel headed ``name [unit]`` (`header`), ``t [s]`` first;
    ``netcdf``: `to_xarray` (NetCDF-3 by scipy, units and long names as attributes, empty
    dimensions left out). Written through `fe_frame.io_safety` (atomically, never through a link).
    """
    import io

    from fe_frame.io_safety import write_bytes, write_file

    check_format(fmt)
    keep = slice(None, None, check_record_every(record_every))
    if fmt == "netcdf":
        ds = to_xarray(result).isel(t=keep)
        ds = ds.drop_vars([v for v in ds.variables if 0 in ds[v].shape])  # NetCDF-3 has one unlimited dimension
        return write_bytes(path, bytes(ds.to_netcdf(engine="scipy")))
    cols = {header(k, column_unit(k)): v[keep] for k, v in result.columns().items()}
    if fmt == "parquet":
        import pandas as pd

        buf = io.BytesIO()
        pd.DataFrame(cols).to_parquet(buf, index=False)
        return write_bytes(path, buf.getvalue())

    def write_csv(fh: Any) -> None:
        import csv

        w = csv.writer(fh)
        w.writerow(list(cols))
        w.writerows(np.column_stack(list(cols.values())).tolist())

    return write_file(path, write_csv, text=True)
