"""vsi plot: draw the maps of a finished (or partly finished) sweep from its table.

Reads DIR/sweep.nc and writes PNGs into DIR/plots/: for every DMF point the DMF over
speed (critical speeds f·Lf/k and cancellation speeds marked), a contour map and a 3-D
surface over speed × each other axis (speed × Lf/L₁, speed × crack location, ...), the
mean DMF over speeds against Lf/L₁ (eq. 2.19), the free-vibration spectrum over speed
(speed × frequency × amplitude, map and surface), car-body comfort over speed, and the
kept histories of the extreme case. With --case (an id, or "peak" for the case of the
largest DMF) that case is run again to draw its full histories, its spectrum and, with
--animate, a GIF of the train crossing the deformed frame. --quantity maps any other
column of the table (e.g. p4.displacement, car5.body.y.displacement).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import re
from pathlib import Path

import numpy as np

from scenarios.cli.output import claim, out_arg

#: A case id: the hexadecimal digest `scenarios.files.sweep_file.case_id` names each case by.
_CASE_ID = re.compile(r"[0-9a-f]{1,64}")
#: What `vsi plot` writes into its folder: a folder without the marker holding such a file is not the tool's.
_PLOT_FILES = ("*.png", "*.gif")

HELP = "draw the maps of a sweep (contours, surfaces, spectra, comfort; one case's animation)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi plot``."""
    parser.add_argument("dir", metavar="DIR", help="sweep folder written by `vsi sweep`")
    parser.add_argument("--out", metavar="DIR", default=None, help="where the PNGs go (default DIR/plots)")
    parser.add_argument("--case", metavar="ID", default=None,
                        help='re-run one case ("peak": the largest DMF) for its histories and spectrum')
    parser.add_argument("--animate", action="store_true", help="with --case: also write crossing.gif")
    parser.add_argument("--frames", type=int, default=80, help="frames of the animation (default 80)")
    parser.add_argument("--quantity", action="append", default=None, metavar="COLUMN",
                        help="map this table column instead of the DMFs (repeatable), e.g. p4.displacement "
                             "or car5.body.y.displacement")


def _first_dmf(ds) -> str | None:  # noqa: ANN001
    names = [v for v in ds.data_vars if str(v).endswith(".dmf")]
    return str(names[0]) if names else None


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi plot``; returns the exit code."""
    from scenarios.files.sweep_params import SPEED_AXES, speed_axis
    from scenarios.plotting import sweep_maps as sm
    from scenarios.sweep.table import read_table

    d = Path(args.dir)
    ds = read_table(d)
    case_id = _case_arg(ds, args.case) if args.case else None  # refused before anything is drawn
    out = claim(out_arg(args.out, d / "plots"), _PLOT_FILES)
    axes = sm.axes_of(ds)
    wrote: list[Path] = []
    if args.quantity:
        missing = [q for q in args.quantity if q not in ds.data_vars]
        if missing:
            raise ValueError(f"--quantity {missing[0]!r} is not a column of {d}/sweep.nc; columns: "
                             f"{', '.join(sorted(str(v) for v in ds.data_vars))}")
        quantities = list(args.quantity)
    else:
        quantities = [str(v) for v in ds.data_vars if str(v).endswith(".dmf")]
    if not quantities:  # no DMF points: the peak displacements
        quantities = [str(v) for v in ds.data_vars if str(v).endswith(".displacement")][:4]
    speeds = _read_rows(d / "speeds.csv")
    varying = [a for a in axes if ds.sizes[a] > 1]
    v = speed_axis(varying)  # "speed" [m/s] or "speed_kmh" [km/h]; speeds.csv is in m/s
    for z in quantities:
        tag = z.replace(".", "_")
        if v is not None:
            marks = {k: [s / SPEED_AXES[v] for s in xs] for k, xs in _marks(speeds, z).items()}
            wrote.append(sm.plot_curves(ds, z, out / f"{tag}_over_{v}.png", x=v, marks=marks))
            others = [a for a in varying if a != v]
            for y in others:
                wrote.append(sm.plot_map(ds, z, out / f"{tag}_map_{v}_{y}.png", x=v, y=y))
                wrote.append(sm.plot_surface(ds, z, out / f"{tag}_surface_{v}_{y}.png", x=v, y=y))
        elif len(varying) >= 2:
            wrote.append(sm.plot_map(ds, z, out / f"{tag}_map.png", x=varying[0], y=varying[1]))
            wrote.append(sm.plot_surface(ds, z, out / f"{tag}_surface.png", x=varying[0], y=varying[1]))
        elif varying:
            wrote.append(sm.plot_curves(ds, z, out / f"{tag}_over_{varying[0]}.png", x=varying[0]))
    mean_rows = _read_rows(d / "mean_dmf.csv")
    if mean_rows and "spacing" in varying:
        wrote.append(sm.plot_mean_dmf(mean_rows, out / "mean_dmf.png"))
    x = v if v is not None else (varying[0] if varying else None)
    if "spectrum" in ds and x is not None and np.any(np.isfinite(ds["spectrum"].values)):
        fm = _mode_frequencies(ds)
        wrote.append(sm.plot_spectrum_map(ds, out / f"spectrum_map_{x}.png", x=x, mode_frequencies=fm))
        wrote.append(sm.plot_spectrum_map(ds, out / f"spectrum_surface_{x}.png", x=x, surface=True))
    if "comfort.a_max_m_s2" in ds and x is not None:
        wrote.append(sm.plot_comfort(ds, out / f"comfort_{x}.png", x=x))
    hist = _stored_histories(d, ds, quantities[0] if quantities else None)
    if hist:
        wrote.append(sm.plot_stored_histories(hist, out / "kept_histories.png"))
    if case_id is not None:
        wrote += _replot_case(d, ds, case_id, args, out)
    for p in wrote:
        print(f"  wrote {p}")
    if not wrote:
        print(f"  nothing to draw: {d} has no varying axis with finished cases")
    return 0


def _read_rows(path: Path) -> list[dict[str, str]]:
    from fe_frame.io_safety import read_regular

    try:
        text = read_regular(path).decode("utf-8")
    except FileNotFoundError:
        return []
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path} is not UTF-8 text ({exc}); rerun `vsi sweep` to write it again") from None
    return list(csv.DictReader(io.StringIO(text)))


def _marks(rows: list[dict[str, str]], z: str) -> dict[str, list[float]]:
    """Critical and cancellation speeds of ``z``'s point, from the speed-summary row of its largest DMF."""
    point = z[: -len(".dmf")] if z.endswith(".dmf") else None
    mine = [r for r in rows if r.get("point") == point and r.get("max_dmf")]
    if not mine:
        return {}
    row = max(mine, key=lambda r: float(r["max_dmf"]))
    crit = [float(row[k]) for k in row if k.startswith("critical_k") and row[k]]
    canc = [float(row[k]) for k in row if k.startswith("cancellation_i") and row[k]]
    mode, lf = row.get("mode", "?"), float(row.get("Lf_m") or "nan")
    return {f"critical f·Lf/k (mode {mode}, Lf = {lf:.3g} m)": crit,
            f"cancellation 2fL/(2i−1) (mode {mode})": canc}


def _mode_frequencies(ds) -> np.ndarray:  # noqa: ANN001
    out = []
    for i in range(1, 50):
        k = f"f{i}_hz"
        if k not in ds:
            break
        v = np.asarray(ds[k].values, dtype=float)
        out.append(float(np.nanmedian(v)) if np.any(np.isfinite(v)) else np.nan)
    return np.asarray(out)


def _stored_histories(d: Path, ds, z: str | None):  # noqa: ANN001, ANN202
    """Kept histories of the cases with the largest and smallest ``z`` (if histories were kept)."""
    from scenarios.sweep.store import read_case

    if z is None or "case_id" not in ds:
        return []
    vals = np.asarray(ds[z].values, dtype=float).ravel()
    ids = np.asarray(ds["case_id"].values).ravel()
    if not np.any(np.isfinite(vals)):
        return []
    series = []
    for label, k in (("largest", int(np.nanargmax(vals))), ("smallest", int(np.nanargmin(vals)))):
        rec = read_case(d, str(ids[k]), arrays=True)
        if not rec or rec.get("status") != "ok" or "t" not in rec.get("arrays", {}):
            return []  # not stored, failed or damaged: nothing to draw
        arrays = dict(rec["arrays"])
        t = arrays.pop("t")
        arrays.pop("spectrum", None)
        params = ", ".join(f"{p}={v}" for p, v in rec["params"].items())
        series.append((f"{label} {z}: {params}", t, arrays, float(rec["row"].get("t_leave_s", 0.0))))
    return series


def _case_arg(ds, value: str) -> str:  # noqa: ANN001
    """The case id ``--case`` names: "peak" (the case of the largest DMF) or one of the table's case ids."""
    ids = [str(i) for i in np.asarray(ds["case_id"].values).ravel()] if "case_id" in ds else []
    if value == "peak":
        z = _first_dmf(ds)
        if z is None:
            raise ValueError("--case peak needs DMF points in the table; give a case id instead")
        vals = np.asarray(ds[z].values, dtype=float).ravel()
        if not np.any(np.isfinite(vals)):
            raise ValueError(f"--case peak: no case of the table has a finite {z}")
        return ids[int(np.nanargmax(vals))]
    if not _CASE_ID.fullmatch(value):
        raise ValueError(f"--case {value!r} is not a case id (hexadecimal digits, as in cases/index.csv) nor "
                         "\"peak\"")
    if value not in ids:
        raise ValueError(f"--case {value!r} is not a case of this sweep; cases/index.csv lists them")
    return value


def _replot_case(d: Path, ds, case_id: str, args: argparse.Namespace, out: Path) -> list[Path]:  # noqa: ANN001
    from scenarios.files.sweep_file import load_sweep
    from scenarios.plotting.histories import plot_histories
    from scenarios.plotting.spectra import plot_spectrum
    from scenarios.sweep.case import simulate_case, structure_model
    from scenarios.sweep.store import read_case

    sweep = load_sweep(d / "sweep.toml")
    constants = json.loads(ds.attrs.get("constants", "{}"))
    for k, v in constants.items():
        if k not in sweep.constants:
            sweep = sweep.with_constant(k, v)  # e.g. the --backend the sweep was run with
    case = next((c for c in sweep.cases() if c.case_id == case_id), None)
    if case is None:
        raise ValueError(f"--case {case_id!r} is not a case of {d / 'sweep.toml'}; the table and the sweep file "
                         "disagree: rerun `vsi sweep`")
    rec = read_case(d, case_id, params=case.params)
    if rec is None:
        raise ValueError(f"--case {case_id!r} is not stored in {d / 'cases'}")
    if rec["status"] == "damaged":
        raise ValueError(f"--case {case_id!r}: {rec['error']}; rerun `vsi sweep` to recompute it")
    scenario = sweep.case_scenario(case.params)
    backend = sweep.case_backend(scenario, case.params)  # the sweep's own choice (moving forces: the fast path)
    label = ", ".join(f"{k} = {v}" for k, v in case.params.items())
    stored = rec.get("row", {}).get("backend_run")
    print(f"  case {case_id} ({label}): running it again on {backend}, the back end the sweep ran it on"
          + (f" ({stored})" if stored else "") + " ...", flush=True)
    result = simulate_case(scenario, backend)
    if stored and result.metadata.backend != stored:
        print(f"  note: the sweep stored this case from {stored}, the run again is {result.metadata.backend}: "
              "its numbers may differ from the table's", flush=True)
    model = structure_model(scenario.structure, scenario.damping)
    # File names keep the hash (unique, as in cases/); titles and cases/index.csv give the axis values.
    paths = [plot_histories(result, out / f"case_{case_id}_histories.png",
                            title=f"{scenario.name} ({backend}): {label}", outputs=scenario.outputs)]
    vertical = [p.name for p in scenario.outputs if p.direction == "vertical"] or list(result.point_names[:1])
    if np.count_nonzero(result.t >= result.t_leave) >= 16 and vertical:
        paths.append(plot_spectrum(result, vertical, out / f"case_{case_id}_spectrum.png",
                                   mode_frequencies=model.modes.frequencies_hz, title=f"free vibration: {label}"))
    if args.animate:
        from scenarios.plotting.animation import animate_crossing

        paths.append(animate_crossing(scenario, out / f"case_{case_id}_crossing.gif", backend=backend,
                                      frames=args.frames, model=model, progress=True))
    return paths
