"""EN 1991-2 dynamic check: the structure's modes up to f_EN, the static reference, and the speed sweep.

Rules (every number carries its clause):

* speeds from a start to the maximum design speed 1.2 × maximum line speed in fixed
  steps (EN 1991-2 §6.4.6.2(1));
* structural damping: the lower limits ζ of EN 1991-2 Table 6.6 by bridge type and span
  L, plus the additional damping Δζ of eq. (6.13) (§6.4.6.3.1(3), Figure 6.15) that
  accounts for vehicle–bridge mass interaction on spans below 30 m;
* peak deck acceleration against γ_bt = 3.5 m/s² (ballasted track) and γ_df = 5 m/s²
  (direct fastening), considering modes up to max(30 Hz, 1.5·f₁, f₃) (EN 1990
  A2.4.4.2.1(4)P): the structure is reduced to its modes up to that cut-off and the
  accelerations are low-pass filtered at it;
* the dynamic factor y_dyn/y_stat and the dynamic enhancement φ'_dyn = y_dyn/y_stat − 1
  (EN 1991-2 §6.4.6.5), y_stat the largest static response to the same train;
* car-body vertical acceleration against the comfort levels of EN 1990 Table A2.9
  (1.0 / 1.3 / 2.0 m/s² for very good / good / acceptable).

The sweep (`run_check`) runs on the normal-mode model of the structure up to the cut-off and
records the deck at seven points per span, keeping peaks only. Moving-force trains (HSLM,
axle lists) take the moving-load fast path (`fe_frame.solver.moving_load`): the exact modal
recursion, all trains at all speeds in arrays, displacements with the static correction of
the truncated modes. Trains of vehicle models (mass, springs) run one passage per speed on
the reference back end (`fe_frame.solver.reference.run_reference`), in parallel processes.
It knows nothing of HSLM: give it any trains (``fe_frame.codes.hslm.hslm_trains()`` for the
ten Universal Trains).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace

import numpy as np

from fe_frame._checks import positive, positive_int
from fe_frame.codes.en1990 import DECK_MODE_SHARE, acceleration_cutoff_hz, deck_mode_indices
from fe_frame.codes.en1991 import design_damping_ratio, spans
from fe_frame.codes.en1991_settings import CheckResult, CheckSettings, ModalBasis, TrainCurve
from fe_frame.dynamic_check.speed_refinement import refine
from fe_frame.fem.damping import Modal
from fe_frame.fem.modal import participation
from fe_frame.fem.model import StructureModel
from fe_frame.fem.model_cache import solved_model
from fe_frame.fem.points import OutputPoint
from fe_frame.parallel import process_pool
from fe_frame.post.filters import lowpass
from fe_frame.post.passage_measures import max_static_response
from fe_frame.scenario import max_step_for_elements
from fe_frame.solver.moving_load import MovingLoadModel
from fe_frame.solver.moving_load_peaks import hold_in_worker, sweep_peaks
from fe_frame.solver.moving_load_run import axle_set, is_moving_force_train
from fe_frame.structure.frames import Structure
from fe_frame.vehicles.train import Train, train_matrices

# --- modal basis up to the cut-off --------------------------------------------------------

#: Modes solved first when searching the EN band (doubled until the band is reached).
FIRST_MODES = 40


def modal_basis(structure: Structure) -> ModalBasis:
    """Compute enough modes of ``structure`` to reach the EN cut-off and decide which to keep."""
    return solved_basis(structure)[0]


def solved_basis(structure: Structure) -> tuple[ModalBasis, StructureModel]:
    """`modal_basis`, and the undamped model holding the modes it solved (at least those it keeps)."""
    model = solved_model(structure, FIRST_MODES)
    system = model.system
    n_max = int(system.dofs.n_free - np.count_nonzero(np.asarray(abs(system.M).sum(axis=1)).ravel() == 0))
    n = min(FIRST_MODES, n_max)
    while True:
        modes = model.lowest_modes(n)
        share = participation(model.mesh, system, modes).deck_vertical
        deck = deck_mode_indices(share)
        f = modes.frequencies_hz
        if deck.size >= 3:
            f_cut = acceleration_cutoff_hz(f[deck[0]], f[deck[2]])
            if f[-1] > f_cut or n == n_max:
                break
        elif n == n_max:
            raise ValueError(f"the structure has {deck.size} deck modes (vertical deck share >= {DECK_MODE_SHARE}); "
                             "an EN 1991-2 check needs at least 3 (refine the mesh)")
        n = min(2 * n, n_max)
    keep = int(np.count_nonzero(f <= f_cut))
    solved = model if modes is model.modes else replace(model, modes=modes)
    return ModalBasis(f, share, float(f[deck[0]]), float(f[deck[2]]), float(f_cut), keep), solved


# --- static reference ---------------------------------------------------------------------


def static_maximum(model: StructureModel, train: Train, point: OutputPoint, *, step: float = 0.05) -> float:
    """Largest |static response| [m] at ``point`` as ``train``'s static axle loads cross the deck
    (`fe_frame.post.passage_measures.max_static_response` with the front end placed every ``step`` [m])."""
    return abs(max_static_response(model, train, point, resolution=positive("step", step)).value)


def deck_points(structure: Structure, per_span: int) -> tuple[np.ndarray, np.ndarray]:
    """(x of the recording points, x of the midspans) along the deck [m]."""
    edges = np.concatenate([[0.0], np.cumsum(spans(structure))])
    frac = np.arange(1, per_span + 1) / (per_span + 1)
    pts = np.concatenate([a + frac * (b - a) for a, b in zip(edges[:-1], edges[1:])])
    mids = 0.5 * (edges[:-1] + edges[1:])
    return np.unique(np.concatenate([pts, mids])), mids


def _body_points(train: Train) -> list[tuple[str, str | None, float]]:
    """(y DOF, θ DOF or None, lever s_c − s [m]) for each car body's centre and secondary-spring points."""
    out = []
    for i, v in enumerate(train.vehicles):
        lay = v.layout()
        for b in lay.bodies:
            if b.is_wheel or b.name != "body":
                continue
            y = f"car{i + 1}.body.y"
            th = f"car{i + 1}.body.theta" if b.inertia is not None else None
            out.append((y, th, 0.0))
            if th is not None:
                out += [(y, th, b.s - sd.s) for sd in lay.springs if sd.upper == "body"]
    return out


# One model per worker process: built once by the pool initializer, used by every run.
_WORKER: dict = {}


def _init_worker(
    model: StructureModel, n_keep: int, zetas: tuple[float, ...], points: tuple[OutputPoint, ...]
) -> None:
    """Hold ``model`` (solved, undamped) with each damping ratio of ``zetas`` on its ``n_keep`` modes."""
    _WORKER.clear()
    for zeta in sorted(set(zetas)):
        damped = model.with_damping(Modal(zeta, n_keep))
        _WORKER[zeta] = (damped, damped.reduced(n_keep))
    _WORKER["points"] = points


def _peaks(acc: np.ndarray, disp: np.ndarray, dt: float, f_cut: float) -> tuple[float, float, int, np.ndarray]:
    """(filtered peak |a|, raw peak |a|, index of the point of the filtered peak, peak |u| per midspan)."""
    filt = np.abs(lowpass(acc, dt, f_cut))
    k = int(np.unravel_index(np.argmax(filt), filt.shape)[0])
    return float(filt.max()), float(np.abs(acc).max()), k, np.max(np.abs(disp), axis=1)


def _scenario(train: Train, speed: float, dt: float, zeta: float, free_vib: float, irregularity, name: str):  # noqa: ANN001, ANN202
    from fe_frame.scenario import Scenario

    model, reduced = _WORKER[zeta]
    return Scenario(structure=model.structure, train=train, speed=speed, dt=dt, damping=Modal(zeta, reduced.n),
                    free_vibration=free_vib, outputs=_WORKER["points"], irregularity=irregularity,
                    name=f"{name} at {speed * 3.6:.1f} km/h")


def _run_vehicles(args: tuple) -> list[tuple]:
    """One passage of a vehicle-model train: [(i_train, i_speed, peaks..., body peak)]."""
    from fe_frame.solver.reference import run_reference

    i, j, name, train, speed, dt, zeta, free_vib, f_cut, n_acc, irregularity = args
    model, reduced = _WORKER[zeta]
    res = run_reference(_scenario(train, speed, dt, zeta, free_vib, irregularity, name), model=model, reduced=reduced)
    vals = []
    for y, th, lever in _body_points(train):
        a = res.vehicle(y, "acceleration")
        if th is not None and lever != 0.0:
            a = a + lever * res.vehicle(th, "acceleration")
        vals.append(np.max(np.abs(a)))
    body = float(max(vals)) if vals else np.nan
    return [(i, j, *_peaks(res.acceleration[:n_acc], res.displacement[n_acc:], dt, f_cut), body)]


def _init_check_worker(model: StructureModel, n_keep: int, zetas: tuple[float, ...], points: tuple[OutputPoint, ...],
                       modal: MovingLoadModel | None) -> None:
    """A worker of `run_check`'s one pool: the vehicle-model passages' models, the static maxima's (``model``)
    and the fast path's `modal`."""
    _init_worker(model, n_keep, zetas, points)
    _WORKER["static"] = model  # the static maxima (`_static_row`): its stiffness
    _WORKER["modal"] = modal  # the refinement's moving-force runs (`_refine_peaks`)
    if modal is not None:
        hold_in_worker(modal)


def _static_row(train: Train, mid_x: tuple[float, ...]) -> list[float]:
    """`static_maximum` of ``train`` at each midspan x [m], in a process set up by `_init_check_worker`."""
    return [static_maximum(_WORKER["static"], train, OutputPoint("m", deck_x=x)) for x in mid_x]


def _moving_force_peaks(modal: MovingLoadModel, trains: list[Train], speeds_kmh: np.ndarray, dt: float,
                        n_acc: int, settings: CheckSettings, f_cut: float, pool: ProcessPoolExecutor | None,
                        progress: Callable[[int], None]) -> tuple[np.ndarray, ...]:
    """(filtered peak |a|, raw peak |a|, index of the filtered peak's point, peak |u| per midspan) of
    every moving-force train at every speed on ``modal``, shapes (n_tr, n_v) and (n_tr, n_v, n_s): the
    fast path (on ``pool``'s workers, which hold ``modal``, or in this process)."""
    n_p = len(modal.outputs)
    pk = sweep_peaks(modal, [axle_set(t) for t in trains], speeds_kmh / 3.6, dt,
                     free_vibration=settings.free_vibration, f_cut=f_cut, filtered_points=np.arange(n_acc),
                     displacement_points=np.arange(n_acc, n_p), velocity_points=np.arange(0),
                     acceleration_points=np.arange(n_acc), peak_interpolation=True, pool=pool, progress=progress)
    filt = pk.acceleration_filtered[:, :, :n_acc]
    return (filt.max(axis=2), pk.acceleration[:, :, :n_acc].max(axis=2), filt.argmax(axis=2),
            pk.displacement[:, :, n_acc:])


def required_profile_range(
    structure: Structure, trains: Mapping[str, Train], settings: CheckSettings
) -> tuple[float, float]:
    """[x_min, x_max] [m] that every wheel of every run of `run_check` crosses (entry at x = 0)."""
    deck = float(sum(spans(structure)))
    reach = max(float(np.ptp(train_matrices(t).wheel_s)) for t in trains.values())
    v_max = float(settings.speeds_kmh.max()) / 3.6
    return -reach - 1.0, deck + reach + v_max * settings.free_vibration + 1.0


def run_check(
    structure: Structure,
    trains: Mapping[str, Train],
    settings: CheckSettings,
    *,
    workers: int = 1,
    progress: Callable[[int, int], None] | None = None,
    irregularity: Callable | None = None,
) -> CheckResult:
    """Run every train at every speed of ``settings`` over ``structure`` and collect the EN 1991-2 peaks.

    Parameters
    ----------
    structure : PlaneFrame, SimplySupportedBeam or Cantilever
    trains : mapping of name -> Train
        Moving-force trains get ζ + Δζ, trains of vehicle models ζ (Table 6.6 only).
    settings : CheckSettings
    workers : int
        Processes running passages in parallel (1: in this process), moving-force runs
        (shared among them by `sweep_peaks`) and vehicle-model passages alike: one pool for the
        check, its workers started once.
    progress : callable(done, total), optional
        Called with the runs finished (0 at the start) and the runs in all (trains × speeds), as they finish.
    irregularity : callable r(x, derivative), optional
        Rail profile for every run (it must cover every wheel's path: `required_profile_range`);
        it moves the vehicles of vehicle-model trains and leaves moving forces unchanged.

    Returns
    -------
    CheckResult
    """
    positive_int("workers", workers)
    if not trains:
        raise ValueError("run_check needs at least one train, got none")
    total = len(trains) * settings.speeds_kmh.size  # runs: every train at every speed
    done = [0]

    def advance(n: int) -> None:
        done[0] += n
        if progress is not None:
            progress(done[0], total)

    advance(0)  # the bar counts the runs from the start, before the modes are solved
    basis, undamped = solved_basis(structure)  # the structure's one eigen-solve
    span = settings.span if settings.span is not None else max(spans(structure))
    if settings.damping_ratio is not None:
        z_mf = z_veh = float(settings.damping_ratio)
    else:
        z_mf = design_damping_ratio(span, settings.bridge_type)
        z_veh = design_damping_ratio(span, settings.bridge_type, vehicle_interaction=False)
    x_acc, mids = deck_points(structure, settings.points_per_span)
    points = tuple(OutputPoint(f"a{k}", deck_x=float(x)) for k, x in enumerate(x_acc))
    points += tuple(OutputPoint(f"mid{k}", deck_x=float(x)) for k, x in enumerate(mids))
    speeds = settings.speeds_kmh
    f_top = float(basis.frequencies_hz[basis.n_keep - 1])
    names = tuple(trains)
    is_mf = np.array([is_moving_force_train(trains[n]) for n in names])

    model = undamped.with_damping(Modal(z_mf, basis.n_keep))

    def time_step(steps_per_period: int) -> float:
        # Steps per period of the highest mode kept, and an axle crossing at most one deck element per
        # step (the deck interpolation of both routes).
        return min(1.0 / (steps_per_period * f_top), max_step_for_elements(speeds.max() / 3.6,
                                                                           model.min_deck_element()))

    # Each route its own step, from its own error (CheckSettings): Newmark's period error for vehicle
    # models, the load held linear between samples for the fast path's exact recursion.
    dt, dt_mf = time_step(settings.steps_per_period), time_step(settings.moving_force_steps_per_period)
    shape = (len(names), speeds.size)
    a_f, a_raw, a_x, body = np.zeros(shape), np.zeros(shape), np.zeros(shape), np.full(shape, np.nan)
    disp = np.zeros(shape + (mids.size,))
    mf = np.flatnonzero(is_mf)
    tasks = [(i, j, n, trains[n], float(v) / 3.6, dt, z_veh, settings.free_vibration, basis.cutoff_hz, x_acc.size,
              irregularity) for i, n in enumerate(names) if not is_mf[i] for j, v in enumerate(speeds)]
    modal = (MovingLoadModel(model, model.reduced(basis.n_keep), points, static_correction=settings.static_correction,
                             match_end_impulses=True) if mf.size else None)
    n_w = min(workers, os.cpu_count() or 1, total)
    # One pool for the whole check: its workers start once, holding the fast path's model and the passages';
    # without one this process holds them, once for the grid and the refinement.
    held = (undamped, basis.n_keep, (z_veh,), points, modal)
    pool = process_pool(n_w, initializer=_init_check_worker, initargs=held) if n_w > 1 else None
    if pool is None:
        _init_check_worker(*held)
    mid_x = tuple(float(x) for x in mids)
    try:
        # The static maxima on the workers first (queued ahead of the passages), else here.
        rows = ([pool.submit(_static_row, trains[n], mid_x) for n in names] if pool is not None else
                [_static_row(trains[n], mid_x) for n in names])
        if mf.size:
            af, ar, k, d = _moving_force_peaks(modal, [trains[names[i]] for i in mf], speeds, dt_mf, x_acc.size,
                                               settings, basis.cutoff_hz, pool, advance)
            a_f[mf], a_raw[mf], a_x[mf], disp[mf] = af, ar, x_acc[k], d

        def collect(outs: list[tuple]) -> None:
            for i, j, af_, ar_, k_, d_, b_ in outs:
                a_f[i, j], a_raw[i, j], a_x[i, j], disp[i, j], body[i, j] = af_, ar_, x_acc[k_], d_, b_
            advance(len(outs))

        if tasks and pool is None:
            for a in tasks:
                collect(_run_vehicles(a))
        elif tasks:
            for fut in as_completed([pool.submit(_run_vehicles, a) for a in tasks]):
                collect(fut.result())
        static = np.array([r.result() if pool is not None else r for r in rows])
        curves: tuple[TrainCurve, ...] = ()
        if settings.refine_tolerance is not None:
            jobs = [(i, bool(is_mf[i]), names[i], trains[names[i]], dt_mf if is_mf[i] else dt, z_veh, settings,
                     basis.cutoff_hz, x_acc.size, irregularity) for i in range(len(names))]
            grids = [(speeds, a_f[i], a_raw[i], a_x[i], disp[i], body[i]) for i in range(len(names))]
            curves = _refined_curves(jobs, grids, settings, x_acc, pool)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    routes = []
    if mf.size:
        routes.append(f"moving forces: modal fast path (exact recursion, {basis.n_keep} normal modes, "
                      f"dt = {dt_mf * 1e3:.3f} ms" + (", static correction)" if settings.static_correction else ")"))
    if tasks:
        routes.append(f"vehicle models: reference back end (Newmark, {basis.n_keep} normal modes, "
                      f"dt = {dt * 1e3:.3f} ms)")
    return CheckResult(
        settings=settings, basis=basis, span=float(span), damping_moving_forces=float(z_mf),
        damping_vehicles=float(z_veh), dt=float(dt), dt_moving_forces=float(dt_mf), speeds_kmh=speeds,
        train_names=names, moving_forces=is_mf,
        deck_x=x_acc, midspans=mids, peak_acceleration=a_f, peak_acceleration_unfiltered=a_raw,
        peak_acceleration_x=a_x, peak_displacement=disp, static_displacement=static, car_body_acceleration=body,
        metadata={"backend": "; ".join(routes), "workers": int(workers),
                  "n_runs": len(tasks) + int(mf.size) * speeds.size, "n_time_stepped_runs": len(tasks),
                  "n_refined_runs": sum(int(c.refined.sum()) for c in curves)},
        curves=curves,
    )


def _refine_peaks(job: tuple, v_kmh: np.ndarray) -> tuple[np.ndarray, ...]:
    """(filtered peak |a|, raw peak |a|, index of its point, peak |u| per midspan, car-body peak) of one
    train at speeds ``v_kmh`` [km/h], in a process set up by `_init_check_worker`."""
    i, moving_forces, name, train, dt, z_veh, settings, f_cut, n_acc, irregularity = job
    if moving_forces:
        af, ar, k, d = _moving_force_peaks(_WORKER["modal"], [train], v_kmh, dt, n_acc, settings, f_cut, None,
                                           lambda n: None)
        return af[0], ar[0], k[0], d[0], np.full(v_kmh.size, np.nan)
    outs = [_run_vehicles((i, j, name, train, float(v) / 3.6, dt, z_veh, settings.free_vibration, f_cut, n_acc,
                           irregularity))[0][2:] for j, v in enumerate(v_kmh)]
    return tuple(np.array(c) for c in zip(*outs))


def _refined_curves(jobs: list[tuple], grids: list[tuple], settings: CheckSettings, x_acc: np.ndarray,
                    pool: ProcessPoolExecutor | None) -> tuple[TrainCurve, ...]:
    """Every train's `TrainCurve`: its grid values (``grids``) and the speeds `refine` adds around its peaks.

    The trains are refined side by side (a thread each), their runs shared among the check's ``pool``
    (None: in this process, which `_init_check_worker` has set up).
    """
    from concurrent.futures import ThreadPoolExecutor

    def curve(job: tuple, grid: tuple, run: Callable) -> TrainCurve:
        def peaks_at(v: np.ndarray) -> tuple[np.ndarray, ...]:
            af, ar, k, d, b = run(job, v)
            return af, ar, x_acc[np.asarray(k, dtype=int)], d, b

        return _train_curve(*grid, settings, peaks_at)

    if pool is None:
        return tuple(curve(j, g, _refine_peaks) for j, g in zip(jobs, grids))
    with ThreadPoolExecutor(len(jobs)) as threads:
        def run(job: tuple, v: np.ndarray) -> tuple[np.ndarray, ...]:
            return pool.submit(_refine_peaks, job, v).result()

        return tuple(f.result() for f in [threads.submit(curve, j, g, run) for j, g in zip(jobs, grids)])


def _train_curve(speeds: np.ndarray, a_f: np.ndarray, a_raw: np.ndarray, a_x: np.ndarray, disp: np.ndarray,
                 body: np.ndarray, settings: CheckSettings, peaks_at: Callable) -> TrainCurve:
    """One train's grid values and those `refine` adds around its peaks, sorted by speed."""
    ref = refine(speeds, a_f, peaks_at, step_kmh=settings.step_kmh, rel_tol=float(settings.refine_tolerance))
    cols = [np.concatenate([grid, added]) for grid, added in
            zip((speeds, a_f, a_raw, a_x, disp, body), (ref.speeds_kmh, *ref.rows) if ref.rows else
                (np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros((0, disp.shape[1])), np.zeros(0)))]
    order = np.argsort(cols[0], kind="stable")
    refined = np.concatenate([np.zeros(speeds.size, dtype=bool), np.ones(ref.speeds_kmh.size, dtype=bool)])
    return TrainCurve(*(c[order] for c in cols), refined=refined[order], peak_changes=ref.peak_changes,
                      remaining=ref.remaining)
