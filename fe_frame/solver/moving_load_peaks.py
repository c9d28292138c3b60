"""Peaks of many moving-force trains at many speeds in arrays, no `Result` per run: `sweep_peaks`.

The EN 1991-2 check's route (`fe_frame.dynamic_check.en1991_sweep`): every train at every speed
on one normal-mode model (`fe_frame.solver.moving_load.MovingLoadModel`), only the peaks a caller
reads computed, the runs shared among worker processes (`fe_frame.parallel.process_pool`) and their
progress reported as they finish.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np

from fe_frame.parallel import process_pool
from fe_frame.solver.moving_load import AxleSet, MovingLoadModel
from fe_frame.time_grid import step_count
from fe_frame.vehicles.motion import ConstantSpeed, run_duration


@dataclass(frozen=True)
class SweepPeaks:
    """Peaks of moving-force runs over trains × speeds (`sweep_peaks`).

    Attributes
    ----------
    displacement, velocity, acceleration : ndarray, shape (n_tr, n_v, n_p)
        max |·| over each run at each output point [m, m/s, m/s²].
    acceleration_filtered : ndarray, shape (n_tr, n_v, n_p)
        max |lowpass(a)| (`fe_frame.post.filters.lowpass` at ``f_cut``; = acceleration when None), at the
        samples or between them (`interpolated_peaks`, ``peak_interpolation``).
    n_steps : ndarray of int, shape (n_tr, n_v)
        Steps of each run.
    """

    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    acceleration_filtered: np.ndarray
    n_steps: np.ndarray


def sweep_peaks(
    modal: MovingLoadModel,
    trains: Sequence[AxleSet],
    speeds: np.ndarray,
    dt: float,
    *,
    free_vibration: float = 0.0,
    entry: float = 0.0,
    f_cut: float | None = None,
    filtered_points: np.ndarray | None = None,
    displacement_points: np.ndarray | None = None,
    velocity_points: np.ndarray | None = None,
    acceleration_points: np.ndarray | None = None,
    peak_interpolation: bool = False,
    workers: int = 1,
    pool: ProcessPoolExecutor | None = None,
    progress: Callable[[int], None] | None = None,
) -> SweepPeaks:
    """Peaks at ``modal``'s output points of every train of ``trains`` at every speed of ``speeds`` [m/s].

    Each run is a `Scenario` with this train, speed, ``dt``, ``entry`` and ``free_vibration``
    (t = 0 with the first axle at ``entry``; the run ends ``free_vibration`` s after the
    last axle has left the deck). ``filtered_points`` (indices of output points, default
    all) are the points whose accelerations are low-pass filtered (elsewhere NaN);
    ``displacement_points``, ``velocity_points`` and ``acceleration_points`` (default all)
    those whose peaks of that quantity are computed (elsewhere NaN): only what a caller reads
    is computed. ``peak_interpolation`` takes the filtered peaks between the samples
    (`interpolated_peaks`; the filtered record is band-limited to 1.1 ``f_cut``). ``workers`` > 1
    shares the runs among that many processes (each run's peaks are the same whichever process
    computes them at the same number of BLAS threads: `process_pool` pins its workers to one, as `vsi`
    pins itself); ``pool`` is a `process_pool` of the caller's whose workers hold ``modal``
    already (`hold_in_worker`), used instead of a new one.
    ``progress`` is called with the number of runs finished each time some finish.
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if np.any(speeds <= 0) or not np.all(np.isfinite(speeds)):
        raise ValueError(f"speeds must be finite and > 0 m/s, got {speeds[~(speeds > 0)][:3]}")
    if entry > 0:
        raise ValueError(f"entry must be <= 0 m, got {entry!r}")
    if int(workers) != workers or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    L = modal.deck.length
    n_p = len(modal.outputs)
    pts = tuple(np.arange(n_p) if k is None else np.asarray(k, dtype=int).ravel()
                for k in (filtered_points, displacement_points, velocity_points, acceleration_points))
    runs, where = [], []
    for i, ax in enumerate(trains):
        for j, V in enumerate(speeds):
            motion = ConstantSpeed(entry + float(ax.s.min()), float(V))  # the first axle at ``entry`` at t = 0
            t_end = run_duration(motion, L, entry, ax.length, free_vibration=free_vibration)
            runs.append((ax, motion, step_count(t_end, dt) + 1))
            where.append((i, j))
    n_w = min(int(workers), os.cpu_count() or 1, len(runs))
    if n_w <= 1 and pool is None:
        peaks = _run_peaks(modal, runs, dt, f_cut, pts, peak_interpolation, progress)
    else:
        # Interleaved by length, so every share holds as many long runs as short ones; a few shares per
        # process, so that progress is reported along the way.
        order = np.argsort([run[2] for run in runs], kind="stable")
        n_sh = min(len(runs), SHARES_PER_WORKER * max(n_w, 2))
        shares = [order[w::n_sh] for w in range(n_sh)]
        peaks = np.full((4, len(runs), n_p), np.nan)
        own = pool is None
        executor = process_pool(n_w, initializer=hold_in_worker, initargs=(modal,)) if own else pool
        try:
            futures = {executor.submit(_worker_peaks, [runs[k] for k in share], dt, f_cut, pts, peak_interpolation):
                       share
                       for share in shares}
            for fut in as_completed(futures):
                peaks[:, futures[fut]] = fut.result()
                if progress is not None:
                    progress(len(futures[fut]))
        finally:
            if own:
                executor.shutdown(wait=True, cancel_futures=True)
    shape = (len(trains), speeds.size, n_p)
    ij = tuple(np.array(where, dtype=int).reshape(-1, 2).T)
    u, v, a, a_f = (np.full(shape, np.nan) for _ in range(4))
    for arr, pk in zip((u, v, a, a_f), peaks):
        arr[ij] = pk
    steps = np.zeros(shape[:2], dtype=int)
    steps[ij] = [run[2] - 1 for run in runs]
    return SweepPeaks(u, v, a, a_f, steps)


# One model per worker process of `sweep_peaks`, sent once by the pool initializer.
_WORKER: dict = {}
#: Shares of the runs per worker process of `sweep_peaks`.
SHARES_PER_WORKER = 4


def hold_in_worker(modal: MovingLoadModel) -> None:
    """Keep ``modal`` in this worker process for `sweep_peaks` (a pool initializer, or part of one)."""
    _WORKER["modal"] = modal


def _worker_peaks(runs: list, dt: float, f_cut: float | None, pts: tuple[np.ndarray, ...],
                  interpolate: bool) -> np.ndarray:
    return _run_peaks(_WORKER["modal"], runs, dt, f_cut, pts, interpolate)


def interpolated_peaks(records: np.ndarray) -> np.ndarray:
    """max |x| of each record (n, n_t) taken at the vertex of the parabola through its largest sample and
    the two beside it (at a record's first or last sample: that sample), shape (n,).

    For a band-limited record the sample maximum misses the peak between samples by up to
    1 − cos(πfΔt) of it at frequency f, the vertex by O((fΔt)⁴) (a sinusoid at 20 samples per
    period: 1.2 % and 2.3e-4; `tests/fe_frame/solver/test_interpolated_peaks.py`).
    """
    x = np.asarray(records, dtype=float)
    rows = np.arange(x.shape[0])
    k = np.argmax(np.abs(x), axis=1)
    top = x[rows, k]
    inner = (k > 0) & (k < x.shape[1] - 1)
    kk = np.clip(k, 1, max(x.shape[1] - 2, 1))
    sign = np.where(top < 0, -1.0, 1.0)
    z0, z1, z2 = (sign * x[rows, np.clip(kk + d, 0, x.shape[1] - 1)] for d in (-1, 0, 1))
    curvature = z0 - 2.0 * z1 + z2  # ≤ 0 about the largest |x|
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(curvature < 0, z1 - (z0 - z2) ** 2 / (8.0 * curvature), z1)
    return np.where(inner, vertex, np.abs(top))


def _run_peaks(modal: MovingLoadModel, runs: list, dt: float, f_cut: float | None,
               pts: tuple[np.ndarray, ...], interpolate: bool = False,
               progress: Callable[[int], None] | None = None) -> np.ndarray:
    """Peaks (u, v, a, filtered a) of ``runs``, shape (4, n_runs, n_p), NaN where not asked (`sweep_peaks`)."""
    filt, iu, iv, ia = pts
    out = np.full((4, len(runs), len(modal.outputs)), np.nan)
    # Without a filter the "filtered" accelerations are the raw ones, at the filtered points too.
    ia_all = ia if f_cut is not None else np.union1d(ia, filt)
    at_filt = np.searchsorted(ia_all, filt)
    for k, u, v, a, af in modal.histories(runs, dt, f_cut=f_cut, filtered=filt, displacement=iu, velocity=iv,
                                          acceleration=ia_all):
        for m, idx, h in ((0, iu, u), (1, iv, v), (2, ia_all, a)):
            if idx.size:
                out[m, k, idx] = np.max(np.abs(h), axis=1)
        filtered = a[at_filt] if af is None else af
        out[3, k, filt] = interpolated_peaks(filtered) if interpolate else np.max(np.abs(filtered), axis=1)
        if progress is not None:
            progress(1)
    if f_cut is None:
        out[2][:, np.setdiff1d(ia_all, ia)] = np.nan
    return out
