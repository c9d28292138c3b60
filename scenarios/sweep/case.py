"""The worker side of a sweep: run a batch of cases and reduce each to a table row.

A task is a batch of cases run in one worker process (`scenarios.sweep.plan`). Its cases go to
their back end together, grouped by structure and damping (`scenarios.backends.simulate_many`):
moving forces of one set of modes are integrated in one recursion call over all their speeds
and trains, coupled cases that differ only in speed re-run one assembled Exudyn system. A Result
never leaves the worker:
what comes back is, per case, a row of scalars (the peaks and derived figures) and the
few arrays asked for (histories, the free-vibration spectrum), so the main process and
the network carry a few kilobytes per case whatever the length of the run.

Structure models (mesh, matrices, modes) and static references are cached per process
(`fe_frame.fem.model_cache`): a speed sweep builds its frame once per worker, and a sweep over
the damping ratio solves its eigenproblem once.

Cases whose train is made of moving forces run on the moving-load fast path (back end
"modal": the exact modal recursion, `fe_frame.solver.moving_load_run`) unless the sweep's
``superposition`` option is "off"; the table's ``backend_run`` column says which ran.
"""

from __future__ import annotations

import time
import traceback
from functools import lru_cache
from typing import Any

import numpy as np

from fe_frame.codes.en1990 import worst_comfort
from fe_frame.fem.model_cache import structure_model
from fe_frame.fem.points import OutputPoint
from fe_frame.post.passage_measures import (
    dynamic_magnification_factor,
    free_vibration_spectrum,
    max_static_response,
    speed_parameter,
)
from fe_frame.post.plausibility import without_filtered_peaks
from fe_frame.post.wheel_unloading import unloading_ratio
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.solver.moving_load_run import is_moving_force_train
from fe_frame.structure.frames import Structure
from fe_frame.vehicles.train import Train, train_matrices
from scenarios.backends import simulate, simulate_many
from scenarios.files.sweep_file import Case, SweepFile, SweepOptions
from scenarios.sweep.post import car_body_comfort, lumped_static_response, match_mode


@lru_cache(maxsize=256)
def _static_crossing(structure: Structure, train: Train, point: OutputPoint) -> float:
    # The static response depends on the stiffness only: one per structure whatever the damping.
    return max_static_response(structure_model(structure), train, point).value


@lru_cache(maxsize=256)
def _static_lumped(structure: Structure, point: OutputPoint, total: float) -> float:
    # The whole train's load at the point: one static solve per structure, point and load, whatever the case.
    return lumped_static_response(structure_model(structure), point, total)


def simulate_case(scenario: Scenario, backend: str) -> Result:
    """Run one case on ``backend`` (`scenarios.backends.simulate`) with this worker's cached structure model."""
    return simulate(scenario, backend, model=structure_model(scenario.structure, scenario.damping))


def span_of(structure: Structure) -> float:
    """L₁ [m]: the first bay of a frame, the length of a beam."""
    return float(structure.bay_lengths[0]) if hasattr(structure, "bay_lengths") else float(structure.length)


def train_spacing(train: Train) -> float:
    """Lf [m]: distance between the front ends of the first two vehicles (one vehicle: its length)."""
    if len(train.offsets) > 1:
        return float(train.offsets[1] - train.offsets[0])
    return float(train.vehicles[0].layout().length)


def case_row(
    scenario: Scenario, result: Result, options: SweepOptions, *, spectrum_f_max: float | None,
    spacing: float | None = None,
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The table row and kept arrays of one finished case.

    Row keys: every `Result.peaks` channel (max |value|, contact-force max/min but for moving forces,
    whose contact force is their constant load); ``span_m``,
    ``Lf_m``, ``Lf_over_L``, ``Sv`` (eq. 2.17 with ω₂), ``f1_hz``...; per DMF point
    ``<p>.static_m`` (signed Rs), ``<p>.dmf``, ``<p>.impact_factor``; ``fft.frequency_hz``,
    ``fft.amplitude``, ``fft.mode``, ``fft.mode_frequency_hz`` (free vibration of the FFT
    point); ``<car>.body.comfort`` per car body and ``comfort.worst``, ``comfort.a_max_m_s2``;
    ``t_leave_s``, ``n_steps``, ``backend_run``; ``wheel.max_unloading`` (max ΔQ/Q₀ over the wheels).

    Arrays: ``t`` [s] and each requested history channel, shape (n_t,), every ``scenario.record_every``-th
    sample; ``spectrum``,
    shape (spectrum_bins,), the free-vibration amplitude on ``linspace(0, spectrum_f_max, bins)``.

    ``spacing`` [m] is the case's swept Lf, reported instead of the train's own (moving
    forces at Lf = 0 are merged into one force, whose train has no spacing).
    """
    model = structure_model(scenario.structure, scenario.damping)
    peaks = result.peaks()
    row: dict[str, Any] = dict(peaks)
    if is_moving_force_train(scenario.train):  # a moving force's "contact force" is its load: a constant column
        row = {k: v for k, v in row.items() if ".contact_force." not in k}
    span = options.span if options.span is not None else span_of(scenario.structure)
    freqs = model.modes.frequencies_hz
    for i in range(options.n_frequencies):
        row[f"f{i + 1}_hz"] = float(freqs[i]) if i < freqs.size else float("nan")
    lf = train_spacing(scenario.train) if spacing is None else float(spacing)
    row.update({
        "span_m": span, "Lf_m": lf, "Lf_over_L": lf / span,
        "Sv": float(speed_parameter(scenario.speed, 2 * np.pi * float(freqs[1]), span)),
        "t_leave_s": result.t_leave, "n_steps": int(result.t.size - 1),
        "backend_run": result.metadata.backend,
    })
    # Wheel unloading ΔQ/Q₀ = (Q₀ − min Q)/Q₀ over the wheels (> 1: the constraint would pull the wheel down).
    q0 = train_matrices(scenario.train).static_loads
    row["wheel.max_unloading"] = (float(np.max(unloading_ratio(result.contact_force.min(axis=1), q0))) if q0.size
                                  else 0.0)
    points = {p.name: p for p in scenario.outputs}
    dmf_points = options.dmf_points
    if dmf_points is None:
        dmf_points = tuple(p.name for p in scenario.outputs if p.direction == "vertical")
    for name in dmf_points:
        point = points[name]
        if options.static == "lumped":
            total = float(np.sum(train_matrices(scenario.train).static_loads))
            rs = _static_lumped(scenario.structure, point, total)
        else:
            rs = _static_crossing(scenario.structure, scenario.train, point)
        row[f"{name}.static_m"] = rs
        dmf = float(dynamic_magnification_factor(peaks[f"{name}.displacement"], rs)) if rs != 0 else float("nan")
        row[f"{name}.dmf"] = dmf
        row[f"{name}.impact_factor"] = dmf - 1.0
    arrays: dict[str, np.ndarray] = {}
    fft_point = options.fft_point or (dmf_points[0] if dmf_points else (
        scenario.outputs[0].name if scenario.outputs else None))
    if fft_point is not None and np.count_nonzero(result.t >= result.t_leave - 1e-12) >= 16:
        spec = free_vibration_spectrum(result.t, result.point(fft_point), result.t_leave)
        row["fft.frequency_hz"] = spec.dominant_frequency
        row["fft.amplitude"] = spec.dominant_amplitude
        if spec.dominant_frequency > 0:
            m = match_mode(spec.dominant_frequency, freqs)
            row["fft.mode"] = m.mode
            row["fft.mode_frequency_hz"] = m.frequency_hz
        if options.spectrum_bins and spectrum_f_max:
            grid = np.linspace(0.0, spectrum_f_max, options.spectrum_bins)
            arrays["spectrum"] = np.interp(grid, spec.frequency, spec.amplitude, right=np.nan)
    comfort = car_body_comfort(peaks)
    for body, (_, level) in comfort.items():
        row[f"{body}.comfort"] = level
    if comfort:
        row["comfort.worst"] = worst_comfort([lvl for _, lvl in comfort.values()])
        row["comfort.a_max_m_s2"] = max(a for a, _ in comfort.values())
    if options.histories:
        cols = result.columns()
        missing = [h for h in options.histories if h not in cols]
        if missing:
            raise ValueError(f"sweep.options.histories names {missing}, not channels of this case; "
                             f"channels: {list(cols)[:12]}...")
        keep = slice(None, None, scenario.record_every)
        arrays["t"] = result.t[keep]
        for h in options.histories:
            arrays[h] = cols[h][keep]
    return row, arrays


def _record(case: Case, status: str, *, row: dict | None = None, arrays: dict | None = None,
            error: str | None = None, wall: float = 0.0) -> dict[str, Any]:
    return {"case_id": case.case_id, "index": list(case.index), "params": case.params, "status": status,
            "error": error, "wall_time_s": wall, "row": row or {}, "arrays": arrays or {}}


def _error_text(exc: Exception) -> str:
    # The message names the field and value; the last frame says where it was raised.
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" (at {tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno})" if tb else ""
    return f"{type(exc).__name__}: {exc}{where}"


def case_backend(sweep: SweepFile, scenario: Scenario, params: dict[str, Any]) -> str:
    """The back end a case runs on (`scenarios.files.sweep_file.SweepFile.case_backend`)."""
    return sweep.case_backend(scenario, params)


class BatchInterrupted(KeyboardInterrupt):
    """Ctrl-C inside a batch: the records of its cases finished so far travel with it (the engine stores them)."""

    def __init__(self, records: list[dict[str, Any]] | None = None) -> None:
        super().__init__("interrupted")
        self.records = list(records or [])


def simulate_batch(scenarios: list[Scenario], backend: str, model: Any) -> Any:
    """`scenarios.backends.simulate_many` of one batch group (the hook tests replace)."""
    return simulate_many(scenarios, backend, model=model)


def run_task(sweep: SweepFile, cases: tuple[Case, ...], spectrum_f_max: float | None) -> list[dict[str, Any]]:
    """Run the batch ``cases`` and return one record per case, in their order.

    The cases are grouped by back end, structure and damping; each group goes to its back end as
    one batch (`simulate_batch`) on this worker's cached structure model. A case that raises an
    ``Exception`` is recorded with status "error" and its message; the others go on.
    KeyboardInterrupt and SystemExit stop the batch: a `BatchInterrupted` carries the records of
    the cases finished before it.
    """
    records: dict[str, dict[str, Any]] = {}
    groups: dict[tuple, list[tuple[Case, Scenario]]] = {}
    try:
        for case in cases:
            t0 = time.perf_counter()
            try:
                scenario = sweep.case_scenario(case.params)
                key = (case_backend(sweep, scenario, case.params), scenario.structure, scenario.damping)
            except Exception as exc:  # a failing case is recorded, the sweep goes on
                records[case.case_id] = _record(case, "error", error=_error_text(exc), wall=time.perf_counter() - t0)
                continue
            groups.setdefault(key, []).append((case, scenario))
        # A row holds no filtered accelerations (`case_row`): the plausibility check is spared their low-pass.
        with without_filtered_peaks():
            for (backend, structure, damping), members in groups.items():
                model = structure_model(structure, damping)
                for i, result in simulate_batch([sc for _, sc in members], backend, model):
                    case, scenario = members[i]
                    records[case.case_id] = _case_record(sweep, case, scenario, result, spectrum_f_max)
    except (KeyboardInterrupt, SystemExit):
        raise BatchInterrupted([records[c.case_id] for c in cases if c.case_id in records]) from None
    return [records[c.case_id] for c in cases]


def _case_record(sweep: SweepFile, case: Case, scenario: Scenario, result: Result | Exception,
                 spectrum_f_max: float | None) -> dict[str, Any]:
    t0 = time.perf_counter()
    if isinstance(result, Exception):
        return _record(case, "error", error=_error_text(result))
    try:
        row, arrays = case_row(scenario, result, sweep.options, spectrum_f_max=spectrum_f_max,
                               spacing=case.params.get("spacing", sweep.constants.get("spacing")))
    except Exception as exc:  # a failing case is recorded, the sweep goes on
        return _record(case, "error", error=_error_text(exc), wall=result.metadata.wall_time_s)
    return _record(case, "ok", row=row, arrays=arrays, wall=result.metadata.wall_time_s + time.perf_counter() - t0)


def spectrum_f_max(sweep: SweepFile) -> float | None:
    """Upper frequency of the kept spectra [Hz]: the option, else 1.25 × the base structure's 6th mode.

    Capped at the Nyquist frequency of the time step.
    """
    if not sweep.options.spectrum_bins:
        return None
    base = sweep.case_scenario({a.name: a.values[0] for a in sweep.axes})
    f_nyq = 0.5 / base.dt
    if sweep.options.spectrum_f_max is not None:
        return float(min(sweep.options.spectrum_f_max, f_nyq))
    model = structure_model(base.structure, base.damping)
    f = model.modes.frequencies_hz
    return float(min(1.25 * f[min(5, f.size - 1)], f_nyq))
