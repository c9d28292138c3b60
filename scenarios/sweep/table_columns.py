"""The columns of a sweep table, filled one case record at a time in any order, read in grid order.

`scenarios.sweep.table.collect` fills them from the store (`scenarios.sweep.store.scan`); the engine
fills them as it stores each batch (`scenarios.sweep.engine.run_sweep`), so that the table of a sweep
that has just run is written without reading its batch files back. Either way the columns are those
of the records as stored (`scenarios.sweep.record_checks.jsonable`): a column appears where a case in
grid order first has it, is text if that first value is text (``""`` where missing) and float64
otherwise (NaN where missing); ``error`` comes last.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from scenarios.files.sweep_file import SweepFile
from scenarios.sweep.record_checks import jsonable
from scenarios.sweep.store import OK, Stored, load_arrays_of

#: A cell no record of its case has filled (a value of None fills it: it reads as NaN or "").
_ABSENT = object()


class TableColumns:
    """The table of ``sweep`` built from case records (module notes).

    `add` takes a record (`scenarios.sweep.case`: case_id, status, error, wall_time_s, row) and its
    spectrum; a second record of a case replaces the first, as the newest stored record does.
    """

    def __init__(self, sweep: SweepFile) -> None:
        n = sweep.n_cases
        self.n = n
        self.bins = sweep.options.spectrum_bins
        self.index: dict[str, int] = {}
        lead: dict[str, np.ndarray] = {"case_id": np.full(n, "", dtype=object),
                                       "status": np.full(n, "missing", dtype=object)}
        for a in sweep.axes:
            # Every case has its axis values, so integer axes stay integers (no NaN needed).
            if any(isinstance(v, str) for v in a.values):
                lead[a.name] = np.full(n, "", dtype=object)
            elif all(isinstance(v, int) for v in a.values):
                lead[a.name] = np.zeros(n, dtype=np.int64)
            else:
                lead[a.name] = np.full(n, np.nan)
        for i, case in enumerate(sweep.cases()):
            lead["case_id"][i] = case.case_id
            self.index[case.case_id] = i
            for k, v in case.params.items():
                lead[k][i] = v
        self.lead = lead
        self.raw: dict[str, np.ndarray] = {}  # column -> (n,) object: each case's value as stored, or _ABSENT
        self.keys: list[tuple[str, ...] | None] = [None] * n  # each case's row keys in their order
        self._last: tuple[str, ...] = ()
        self.spectra: np.ndarray | None = None

    def __contains__(self, case_id: str) -> bool:
        i = self.index.get(case_id)
        return i is not None and self.keys[i] is not None

    def add(self, record: dict[str, Any], spectrum: np.ndarray | None = None) -> None:
        """Fill the row of ``record``'s case (a case not in the sweep is passed over)."""
        i = self.index.get(record["case_id"])
        if i is None:
            return
        if self.keys[i] is not None:  # a newer record of the case: nothing of the older one stays
            for k in self.keys[i]:
                self.raw[k][i] = _ABSENT
            if self.spectra is not None:
                self.spectra[i] = np.nan
        self.lead["status"][i] = record["status"]
        row = jsonable(dict(record.get("row") or {}))
        row["wall_time_s"] = jsonable(record.get("wall_time_s", math.nan))
        if record.get("error"):
            row["error"] = record["error"]
        for k, v in row.items():
            col = self.raw.get(k)
            if col is None:
                col = self.raw[k] = np.full(self.n, _ABSENT, dtype=object)
            col[i] = v
        keys = tuple(row)
        self.keys[i] = self._last = self._last if keys == self._last else keys  # one tuple for cases alike
        if spectrum is not None and self.bins:
            if self.spectra is None:
                self.spectra = np.full((self.n, self.bins), np.nan)
            self.spectra[i] = spectrum

    def add_stored(self, stored: Mapping[str, Stored]) -> None:
        """`add` the stored cases (`scenarios.sweep.store.scan`) that have no record here yet, with their spectra."""
        rest = [e for cid, e in stored.items() if cid in self.index and cid not in self]
        kept = load_arrays_of(e for e in rest if e.status == OK) if self.bins else {}
        for e in rest:
            self.add(e.record, kept.get(e.record["case_id"], {}).get("spectrum"))

    def columns(self) -> tuple[dict[str, np.ndarray], np.ndarray | None]:
        """(columns, spectra) as `scenarios.sweep.table.collect` returns them."""
        order: dict[str, None] = {}
        last = None
        for keys in self.keys:
            if keys is None or keys == last:  # most cases have the keys of the one before
                continue
            last = keys
            for k in keys:
                order.setdefault(k, None)
        cols = dict(self.lead)
        for k in order:
            raw = self.raw[k]
            first = next(v for v, keys in zip(raw, self.keys) if keys is not None and v is not _ABSENT)
            if isinstance(first, str):
                cols[k] = np.array(["" if v is None or v is _ABSENT else str(v) for v in raw.tolist()], dtype=object)
            else:
                cols[k] = np.array([math.nan if v is None or v is _ABSENT else float(v) for v in raw.tolist()],
                                   dtype=float)
        if "error" in cols:  # error last, for a readable CSV
            cols["error"] = cols.pop("error")
        return cols, self.spectra
