"""Compare two output folders of a study or sweep (before / after a change): the largest relative change per column.

Every CSV of the folders (``sweep.csv``, ``speeds.csv``, ``mean_dmf.csv``, ``cases/index.csv``, per sweep),
every ``sweep.nc`` and every ``result.json`` are matched by their path below the folder; per file and numeric
column (JSON: per key path) the largest |a − b| / max(|a|, |b|, tiny) is printed, text columns must be equal.
Timing columns (``wall_time_s``) and JSON keys naming a time are skipped.

    python benchmarks/compare_study_outputs.py BEFORE_DIR AFTER_DIR [--all]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

SKIP = ("wall_time_s", "wall_s", "time_s", "elapsed")


def _num(x: str) -> float | None:
    try:
        return float(x)
    except ValueError:
        return None


def _rel(a: float, b: float) -> float:
    if math.isnan(a) and math.isnan(b):
        return 0.0
    if math.isnan(a) or math.isnan(b):
        return math.inf
    if a == b:
        return 0.0
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def compare_csv(a: Path, b: Path) -> dict[str, float | str]:
    ra, rb = (list(csv.reader(p.open(encoding="utf-8"))) for p in (a, b))
    if ra[0] != rb[0]:
        return {"<header>": f"{ra[0]} != {rb[0]}"}
    if len(ra) != len(rb):
        return {"<rows>": f"{len(ra)} != {len(rb)}"}
    out: dict[str, float | str] = {}
    for j, name in enumerate(ra[0]):
        if any(s in name for s in SKIP):
            continue
        worst: float | str = 0.0
        for x, y in zip(ra[1:], rb[1:]):
            u, v = x[j], y[j]
            fu, fv = _num(u), _num(v)
            if fu is None or fv is None:
                if u != v:
                    worst = f"text differs: {u!r} != {v!r}"
                    break
            else:
                worst = max(worst, _rel(fu, fv)) if isinstance(worst, float) else worst
        out[name] = worst
    return out


def _flatten(x: object, key: str = "") -> dict[str, object]:
    if isinstance(x, dict):
        return {k2: v2 for k, v in x.items() for k2, v2 in _flatten(v, f"{key}.{k}" if key else str(k)).items()}
    if isinstance(x, list):
        return {k2: v2 for i, v in enumerate(x) for k2, v2 in _flatten(v, f"{key}[{i}]").items()}
    return {key: x}


def compare_json(a: Path, b: Path) -> dict[str, float | str]:
    fa, fb = (_flatten(json.loads(p.read_text())) for p in (a, b))
    out: dict[str, float | str] = {}
    for k in sorted(set(fa) | set(fb)):
        if any(s in k for s in SKIP):
            continue
        u, v = fa.get(k, "<absent>"), fb.get(k, "<absent>")
        if isinstance(u, str) and isinstance(v, str) and k.endswith(("path", "out", "folder")):
            u, v = Path(u).name, Path(v).name  # the folders differ, the file names must not
        if isinstance(u, (int, float)) and isinstance(v, (int, float)) and not isinstance(u, bool):
            out[k] = _rel(float(u), float(v))
        elif u != v:
            out[k] = f"{u!r} != {v!r}"
        else:
            out[k] = 0.0
    return out


def compare_netcdf(a: Path, b: Path) -> dict[str, float | str]:
    import numpy as np
    import xarray as xr

    out: dict[str, float | str] = {}
    with xr.open_dataset(a, engine="scipy") as da, xr.open_dataset(b, engine="scipy") as db:
        if list(da.variables) != list(db.variables):
            return {"<variables>": f"{list(da.variables)} != {list(db.variables)}"}
        for k in da.variables:
            if any(s in str(k) for s in SKIP):
                continue
            x, y = da[k].values, db[k].values
            if da[k].attrs != db[k].attrs or x.shape != y.shape or x.dtype != y.dtype:
                out[str(k)] = f"attrs, shape or dtype differ ({x.dtype}{x.shape} vs {y.dtype}{y.shape})"
            elif x.dtype.kind == "f":
                both = np.isnan(x) & np.isnan(y)
                if np.any(np.isnan(x) != np.isnan(y)):
                    out[str(k)] = "NaN where the other has a number"
                else:
                    d = np.abs(x - y)[~both] / np.maximum(np.maximum(np.abs(x), np.abs(y))[~both], 1e-300)
                    out[str(k)] = float(d.max(initial=0.0))
            else:
                out[str(k)] = 0.0 if np.array_equal(x, y) else "values differ"
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--all", action="store_true", help="print every column, not only those that changed")
    args = parser.parse_args()
    files = sorted(p.relative_to(args.before) for p in args.before.rglob("*") if p.suffix in (".csv", ".json", ".nc")
                   and p.name != "manifest.json")
    overall = 0.0
    for rel in files:
        other = args.after / rel
        if not other.exists():
            print(f"{rel}: missing in {args.after}")
            continue
        compare = {".csv": compare_csv, ".json": compare_json, ".nc": compare_netcdf}[rel.suffix]
        diff = compare(args.before / rel, other)
        changed = {k: v for k, v in diff.items() if args.all or v != 0.0}
        for k, v in changed.items():
            print(f"{rel}: {k}: {v if isinstance(v, str) else f'{v:.3g}'}")
        overall = max([overall] + [v for v in diff.values() if isinstance(v, float)])
        if any(isinstance(v, str) for v in diff.values()):
            overall = math.inf
    print(f"{len(files)} files compared; largest relative change {overall:.3g}")


if __name__ == "__main__":
    main()
