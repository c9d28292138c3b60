"""Running the thesis studies' sweeps through the sweep engine.

A study describes each of its sweeps as a mapping with the layout of a sweep file
(`scenarios.files.sweep_file`); `run_study_sweep` writes it out as TOML, parses it back with
`scenarios.files.sweep_file.parse_sweep` (so a study's sweep is exactly a file ``vsi sweep``
could run, and is stored as ``sweep.toml`` beside its results), fixes the back end, runs
it with `scenarios.sweep.engine.run_sweep` and returns the gridded table.

The reduced (modal) path of the Exudyn back end keeps the first ``n_modes`` modes, and its
integrator needs ten steps per period of the highest one (`fe_frame.scenario.check_time_step`).
`modes_for_time_step` picks every mode the step resolves; `static_truncation` says how
much of the static deck deflection those modes carry, the bias the truncation puts on a
DMF whose static reference comes from the full FE model.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np

from fe_frame.fem.model import StructureModel
from fe_frame.fem.model_cache import structure_model
from fe_frame.fem.points import OutputPoint
from fe_frame.post.passage_measures import influence_line
from fe_frame.structure.frames import Structure
from scenarios.backends import check_backend

Backend = Literal["exudyn", "reference"]

#: Modes computed when counting those below a cut-off; frames of the thesis have their
#: 1/(10·dt) cut-off well inside this many.
MAX_MODES_COUNTED = 60


@dataclass(frozen=True)
class StudySettings:
    """How a study runs.

    Attributes
    ----------
    out_dir : Path
        The study's folder; its sweeps go to ``out_dir/sweeps/<name>``, figures to ``out_dir/figures``.
    backend : {"exudyn", "reference"}
        Back end of every case: the Exudyn modal co-simulation or the full-FE reference.
    quick : bool
        Coarse grids (smoke tests): same studies, a few speeds and spacings each.
    workers : int
        Local worker processes of the sweep engine (1: serially in this process).
    progress : bool
        Show the engine's progress bars.
    """

    out_dir: Path
    backend: Backend = "exudyn"
    quick: bool = False
    workers: int = 2
    progress: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "out_dir", Path(self.out_dir))
        check_backend(self.backend)
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise ValueError(f"workers must be an integer >= 1, got {self.workers!r}")

    @property
    def figures(self) -> Path:
        return self.out_dir / "figures"


@dataclass(frozen=True)
class StudySweep:
    """A finished sweep of a study.

    Attributes
    ----------
    name : str
        Sweep name (its folder under ``sweeps/``).
    path : Path
        The sweep folder (cases, sweep.toml, sweep.csv, sweep.nc).
    table : xarray.Dataset
        The gridded table (`scenarios.sweep.table.read_table`).
    n_cases, n_run : int
        Cases in the sweep; cases integrated by this call (the rest were stored already).
    wall_time_s : float
        Wall time of this call [s].
    """

    name: str
    path: Path
    table: Any = field(repr=False)
    n_cases: int
    n_run: int
    wall_time_s: float

    @cached_property
    def stored(self) -> dict[str, Any]:
        """Case id → `scenarios.sweep.store.Stored` of every case in the folder, read and checked once
        (a study reads dozens of cases of one sweep back)."""
        from scenarios.sweep.store import scan

        return scan(self.path)[0]

    def arrays(self, case_id: str) -> dict[str, np.ndarray]:
        """The kept arrays of stored case ``case_id`` (`stored`), its batch archive read whole at the first ask.

        A study reads the cases of a sweep back one by one, mostly batch after batch: opening the
        archive for each case parsed its index of hundreds of members every time. The arrays of the
        last batch read are kept (one batch, not the sweep), read-only.
        """
        from scenarios.sweep.store import DAMAGED, load_arrays_of

        entry = self.stored[case_id]
        held = self._last_batch
        if held.get("batch") != entry.batch or "arrays" not in held:
            group = [e for e in self.stored.values() if e.batch == entry.batch and e.status != DAMAGED]
            kept = load_arrays_of(group)
            for arrays in kept.values():
                for a in arrays.values():
                    a.flags.writeable = False  # shared by every read of the case
            held.update(batch=entry.batch, arrays=kept)
        return dict(held["arrays"].get(case_id, {}))

    @cached_property
    def _last_batch(self) -> dict[str, Any]:
        return {}


def toml_text(data: Mapping[str, Any]) -> str:
    """``data`` as TOML: scalars, lists of scalars, tables and arrays of tables.

    Tables and arrays of tables follow the scalars of their parent, as TOML requires.
    Floats use Python's shortest round-trip form, so values survive the round trip exactly.
    """
    lines: list[str] = []
    _emit(data, (), lines)
    return "\n".join(lines).strip() + "\n"


def _emit(table: Mapping[str, Any], prefix: tuple[str, ...], lines: list[str]) -> None:
    scalars = {k: v for k, v in table.items() if not _is_table(v) and not _is_table_array(v)}
    for k, v in scalars.items():
        lines.append(f"{_key(k)} = {_value(v, '.'.join(prefix + (k,)))}")
    for k, v in table.items():
        if _is_table(v):
            lines.append("")
            lines.append(f"[{'.'.join(_key(p) for p in prefix + (k,))}]")
            _emit(v, prefix + (k,), lines)
        elif _is_table_array(v):
            for item in v:
                lines.append("")
                lines.append(f"[[{'.'.join(_key(p) for p in prefix + (k,))}]]")
                _emit(item, prefix + (k,), lines)


def _is_table(v: Any) -> bool:
    return isinstance(v, Mapping)


def _is_table_array(v: Any) -> bool:
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(i, Mapping) for i in v)


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else f'"{k}"'


def _value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if not math.isfinite(f):
            raise ValueError(f"{where} must be finite to be written as TOML, got {f!r}")
        return repr(f)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(i, where) for i in v) + "]"
    raise ValueError(f"{where}: cannot write {type(v).__name__} {v!r} as TOML")


def run_study_sweep(name: str, data: Mapping[str, Any], settings: StudySettings) -> StudySweep:
    """Run the sweep described by ``data`` (a sweep file as a mapping) on the study's back end.

    Parameters
    ----------
    name : str
        Sweep name: its folder ``settings.out_dir/sweeps/<name>`` and its scenario name.
    data : mapping
        The sweep file's content (``[structure]``, ``[train]``, ``[run]``, ``[[outputs]]``,
        ``[sweep]``, ``[sweep.options]``); ``name`` is set here.
    settings : StudySettings

    Returns
    -------
    StudySweep

    Raises
    ------
    RuntimeError
        If a case failed; the message names up to three of them with their errors.
    """
    from scenarios.files.sweep_file import parse_sweep
    from scenarios.sweep.engine import run_sweep
    from scenarios.sweep.table import collect, read_table

    text = toml_text({"name": name, **{k: v for k, v in data.items() if k != "name"}})
    sweep = parse_sweep(text, source=f"sweep {name}", default_name=name, held={"backend": settings.backend})
    out = settings.out_dir / "sweeps" / name
    t0 = time.perf_counter()
    summary = run_sweep(sweep, out, workers=min(settings.workers, sweep.n_cases), progress=settings.progress)
    wall = time.perf_counter() - t0
    if summary.n_failed:
        cols, _ = collect(sweep, out)
        bad = np.flatnonzero(cols["status"] == "error")[:3]
        what = "; ".join(
            f"{', '.join(f'{a.name}={cols[a.name][i]}' for a in sweep.axes)}: {cols['error'][i]}" for i in bad)
        raise RuntimeError(f"sweep {name}: {summary.n_failed} of {summary.n_cases} cases failed ({what}); "
                           f"their errors are stored in {out}/cases (rerun to retry with --retry-failed)")
    return StudySweep(name, out, read_table(out), summary.n_cases, summary.n_run, wall)


def case_record(sweep: StudySweep, **at: float) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """(row, arrays) of the stored case at the grid coordinates ``at`` (nearest values), e.g. speed=43.0.

    ``row`` holds the case's scalars (`scenarios.sweep.case.case_row`), ``arrays`` its kept
    histories (``t`` and the requested channels) and spectrum.
    """
    from scenarios.sweep.store import DAMAGED

    cid = sweep.table["case_id"].sel(at, method="nearest") if at else sweep.table["case_id"]
    entry = sweep.stored.get(str(np.asarray(cid.values).ravel()[0]))
    if entry is None or entry.status == DAMAGED:
        why = "" if entry is None else f" ({entry.record['error']})"
        raise ValueError(f"sweep {sweep.name}: no stored case at {at}{why}")
    return dict(entry.record["row"]), sweep.arrays(entry.record["case_id"])


def _model(structure: Structure) -> StructureModel:
    # The count is capped at the free DOFs of small meshes.
    return structure_model(structure, None, n_modes=MAX_MODES_COUNTED)


def mode_frequencies_hz(structure: Structure) -> np.ndarray:
    """Natural frequencies [Hz] of ``structure``'s first (up to `MAX_MODES_COUNTED`) modes, ascending."""
    return _model(structure).modes.frequencies_hz.copy()


def modes_for_time_step(structure: Structure, dt: float) -> int:
    """Modes the reduced back end keeps at step ``dt`` [s]: all with f ≤ 1/(10·dt).

    Raises
    ------
    ValueError
        If even the first mode is above the cut-off (``dt`` too coarse for the structure).
    """
    f = mode_frequencies_hz(structure)
    n = int(np.count_nonzero(f <= 1.0 / (10.0 * dt) * (1 - 1e-9)))
    if n < 1:
        raise ValueError(f"dt = {dt} s resolves no mode of the structure (first mode {f[0]:.4g} Hz); "
                         f"use dt <= {1.0 / (10.0 * f[0]):.3g} s")
    return n


def static_truncation(structure: Structure, n_modes: int, deck_x: float) -> float:
    """Share of the static deflection at deck point ``deck_x`` [m], loaded there, that ``n_modes`` modes carry.

    Σ_j φ_j(x)² / ω_j² over the kept modes divided by the full FE flexibility at x: 1 for
    the full model, < 1 for a truncated modal model (its static deflection is that much
    too small, and so is every DMF it gives against the full model's static reference).
    """
    model = _model(structure)
    if n_modes > model.modes.n_modes:
        raise ValueError(f"n_modes = {n_modes} exceeds the {model.modes.n_modes} modes computed")
    point = OutputPoint("x", deck_x=float(deck_x))
    full = float(influence_line(model, point, np.array([float(deck_x)]))[0])
    red = model.reduced(n_modes)
    rows = red.deck_rows(np.array([float(deck_x)]))[0][0]  # w(x) = rows @ q, shape (n_modes,)
    modal = -float(np.sum(rows * rows / np.diag(red.K)))
    return modal / full
