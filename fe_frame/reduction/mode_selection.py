"""Automatic choice of a reduced structure for a passage, with an error estimate.

``select(model, scenario)`` returns a `ModeSelection`: the `ReducedModel` to integrate
(by the reference solver or by Exudyn), how many coordinates it has, the rule that
picked them, and an estimate of the error it makes. Both back ends take the model as is.

The rule
--------
1. **Band.** Keep every normal mode up to

       f_cut = max(κ·f_EN, 1.5·f_dom, 1.5·V/a_min, 1.5·V/l_e)

   - f_EN = max(30 Hz, 1.5·f₁, f₃) of the deck (EN 1990 A2.4.4.2.1(4)P), the band in which
     deck accelerations count, and κ = `BAND_FACTOR` = 1.94. The EN filter
     (`fe_frame.post.filters.lowpass`: gain 1 up to f_EN, zero above 1.1·f_EN) would let a
     band up to 1.0955·f_EN suffice for the free vibration of the modes left out, but not in
     a coupled run: the moving wheels modulate modes above the filter band into it. Measured
     on the 20 cases of ``tests/fe_frame/reduction`` with κ = 1.0955: filtered contact force
     off by 5.3 % (2-bay viaduct, coaches) and 23 % (3-bay viaduct, cars), filtered deck
     acceleration by 0.6–1.2 % (storey frames, 3-bay viaduct with oscillators); with κ = 1.94
     every case is within 0.5 %. (1.94 was first derived as where an order-4 Butterworth
     passes 0.5 %; it stays as the measured band margin.) The quasi-static response of the
     modes left out is step 2's business;
   - f_dom, the mode carrying most of the static deck deflection under the train (the
     resonating deck mode of thesis §2.4/§4: mode 2 of the 1-storey frame, N + 1 of the
     N-storey frame);
   - V/a_min, the passing frequency of the two closest axles (a bogie), and V/l_e, the
     frequency at which a wheel crosses deck elements: the consistent load vector of a
     moving point load has kinks at every node, so the full FE model is forced at
     k·V/l_e. Above 1.5 times an excitation frequency a mode answers quasi-statically,
     which step 2 accounts for.
   All modes of the band are kept, deck modes or not: a sway mode is cheap and carries the
   horizontal response of the columns.
2. **Static residual.** For the train's static axle loads at every position along the
   passage (steps of half a deck element), the deck deflection of the full model, K⁻¹F,
   is compared with that of the reduced model (K_r⁻¹ Φᵀ F through Φ); the largest
   difference over the deck and over all positions, divided by the largest static deck
   deflection, is the *static residual* ε_s. Coordinates are added until ε_s is below
   its target:
   - method "static-correction" (the default): *static residual vectors* — the part of
     K⁻¹F the band misses, compressed by an SVD, M-orthonormalised and diagonalised
     (Ritz vectors: M = I, K diagonal; the mode-acceleration idea inside a Ritz basis) —
     until ε_s ≤ 0.1·tol;
   - method "modal": further normal modes in order of their static deck contribution
     |φ_j(x)|·|φ_jᵀF|/ω_j² until ε_s ≤ tol;
   - method "craig-bampton": instead of the normal modes, the u_y of 3, 5, 9 … evenly
     spaced deck nodes as boundary with the fixed-interface modes of the band, until
     ε_s ≤ tol.
   Why static vectors and a tenfold tighter target: a moving axle load leaves a
   short-wave quasi-static residual under the wheel; the dropped modes carry it at the
   passing frequencies k·V/l_e and k·V/a, inside the EN band, where the filter cannot
   remove it, and its second time derivative V²·∂²/∂x² is large. Normal modes converge on
   it slowly (the 3-bay viaduct under coaches at 47.5 m/s still missed 0.67 % of the
   filtered deck acceleration with all 53 modes up to 58 Hz); five static vectors capture
   it (0.08 %).
3. **Time step.** The reduced model holds nothing above 1/(10·dt) (the reference solver's
   rule for resolving a mode). If the rule needs more, ``on_time_step_limit="raise"``
   refuses (naming the dt it needs) and ``"cap"`` keeps what dt allows and says so. Static
   vectors and Craig–Bampton constraint modes are static shapes with high Ritz
   frequencies: they need a smaller dt than the band does.

The estimate
------------
``estimated_error = max(ε_s, leakage)``, with leakage the filter gain at the lowest
normal mode left out. ε_s bounds the quasi-static part of the peak-deflection error; the
dynamic peak is larger than the static one, so the measured relative errors are smaller
(``scenarios/reduction_study/study.py`` reports both). It says nothing about unfiltered deck
accelerations and contact forces, which the full model itself does not converge in dt
(`fe_frame.reduction.error`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from fe_frame.codes.en1990 import deck_cutoff_hz
from fe_frame.fem.modal import Modes, participation
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel, craig_bampton, deck_boundary_dofs, modal_reduction
from fe_frame.post.filters import filter_gain
from fe_frame.reduction.selection_result import Band, Method, ModeSelection
from fe_frame.reduction.static_vectors import StaticLoadCases, static_correction
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario
from fe_frame.vehicles.train import train_matrices

METHODS: tuple[str, ...] = ("modal", "static-correction", "craig-bampton")

#: The method `select` uses unless told otherwise (see the module notes for why).
DEFAULT_METHOD: Method = "static-correction"

#: Default tolerance on every metric: 0.5 % of the full-FE reference.
DEFAULT_TOLERANCE = 0.005

#: κ: every mode up to κ·f_EN is kept (module notes: the measured margin for coupled runs).
BAND_FACTOR = 1.94

#: Modes answering above this multiple of an excitation frequency are quasi-static
#: (dynamic amplification 1/(1 − (f_exc/f)²) ≤ 1.8 there; its excess is in ε_s's margin).
EXCITATION_MARGIN = 1.5

#: Modes are first computed up to twice this [Hz] to find the deck modes that fix f_EN
#: (EN's floor is 30 Hz); `modes_up_to` extends them as the band requires.
EN_BAND_GUESS_HZ = 30.0


def modes_up_to(model: StructureModel, f_hz: float) -> Modes:
    """The model's modes, extended (if needed) until one lies above ``f_hz`` or all are computed."""
    modes = model.modes
    row_mass = np.asarray(abs(model.system.M).sum(axis=1)).ravel()
    n_dyn = int(np.count_nonzero(row_mass))
    n = modes.n_modes
    while modes.frequencies_hz[-1] <= f_hz and n < n_dyn:
        n = min(2 * n, n_dyn)
        modes = model.lowest_modes(n)  # solved once per count for every model of this eigen-solution
    return modes


def _band(model: StructureModel, scenario: Scenario, modes: Modes, cases: StaticLoadCases, tolerance: float) -> Band:
    part = participation(model.mesh, model.system, modes)
    f_en = deck_cutoff_hz(modes.frequencies_hz, part.deck_vertical)
    shapes, amps = cases.modal_contributions(modes)
    contrib = np.max(np.abs(shapes), axis=0) * np.max(np.abs(amps), axis=1)
    k_dom = int(np.argmax(contrib))
    f = modes.frequencies_hz
    s = np.unique(np.round(train_matrices(scenario.train).wheel_s, 9))
    gaps = np.diff(s)
    gaps = gaps[gaps > 1e-9]
    speed = scenario.max_speed  # the largest speed on the deck: a changing speed excites up to it
    f_axle = float(speed / gaps.min()) if gaps.size else 0.0
    f_elem = float(speed / model.min_deck_element())
    cut = max(
        BAND_FACTOR * f_en,
        EXCITATION_MARGIN * float(f[k_dom]),
        EXCITATION_MARGIN * f_axle,
        EXCITATION_MARGIN * f_elem,
    )
    return Band(f_en, float(f[k_dom]), k_dom + 1, f_axle, f_elem, cut, 1.0 / (STEPS_PER_PERIOD * scenario.dt))


def select(
    model: StructureModel,
    scenario: Scenario,
    *,
    method: Method = DEFAULT_METHOD,
    tolerance: float = DEFAULT_TOLERANCE,
    static_tolerance: float | None = None,
    max_frequency_hz: float | None = None,
    on_time_step_limit: Literal["raise", "cap"] = "raise",
) -> ModeSelection:
    """Choose a reduced structure for ``scenario`` (rule and estimate: module notes).

    Parameters
    ----------
    model : StructureModel
        The structure and damping of the scenario (built once, re-used).
    scenario : Scenario
        Train, speed and time step (dt caps the kept frequencies at 1/(10·dt)).
    method : {"modal", "static-correction", "craig-bampton"}
    tolerance : float
        Target relative error of every filtered peak metric [-], in (0, 1).
    static_tolerance : float, optional
        Target of the static residual ε_s [-]; default `STATIC_TOLERANCE_SHARE` × tolerance.
    max_frequency_hz : float, optional
        Highest frequency the reduced model may hold [Hz]; default 1/(10·dt), what the
        scenario's step resolves. ``numpy.inf`` asks what the rule wants (then choose dt
        from `ModeSelection.max_time_step`).
    on_time_step_limit : {"raise", "cap"}
        What to do when dt is too coarse for the rule: refuse, or keep what dt allows
        (``limited_by_time_step`` is then True and the estimate grows accordingly).

    Returns
    -------
    ModeSelection

    Raises
    ------
    ValueError
        Unknown method or option, tolerance outside (0, 1), or (with "raise") a time step too
        coarse for the modes the rule needs; the message names the dt required.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if on_time_step_limit not in ("raise", "cap"):
        raise ValueError(f"on_time_step_limit must be 'raise' or 'cap', got {on_time_step_limit!r}")
    if not 0.0 < tolerance < 1.0:
        raise ValueError(f"tolerance must lie in (0, 1), got {tolerance!r}")
    static_tol = STATIC_TOLERANCE_SHARE[method] * tolerance if static_tolerance is None else static_tolerance
    if not 0.0 < static_tol < 1.0:
        raise ValueError(f"static_tolerance must lie in (0, 1), got {static_tolerance!r}")
    if max_frequency_hz is not None and not max_frequency_hz > 0:
        raise ValueError(f"max_frequency_hz must be > 0, got {max_frequency_hz!r}")
    cases = StaticLoadCases(model, scenario)
    f_dt = 1.0 / (STEPS_PER_PERIOD * scenario.dt) if max_frequency_hz is None else float(max_frequency_hz)
    # Modes up to a first guess of the band find the deck modes that fix f_EN; then as far
    # as the band and the static-residual candidates (up to CANDIDATE_SPAN·f_cut) reach.
    modes = modes_up_to(model, 2 * EN_BAND_GUESS_HZ)
    band = _band(model, scenario, modes, cases, tolerance)
    modes = modes_up_to(model, CANDIDATE_SPAN * band.cutoff_hz)
    band = _band(model, scenario, modes, cases, tolerance)
    f = modes.frequencies_hz
    if f[0] > f_dt:
        raise ValueError(
            f"scenario {scenario.name!r}: the frequency limit {f_dt:.4g} Hz (Scenario.dt = {scenario.dt} s) "
            "admits no mode at all "
            f"(the first is {f[0]:.4g} Hz; dt must be <= {1.0 / (STEPS_PER_PERIOD * f[0]):.3g} s)"
        )
    build = {"modal": _select_modal, "static-correction": _select_static_correction,
             "craig-bampton": _select_craig_bampton}[method]
    chosen = build(model, modes, cases, band, static_tol, np.inf)
    if chosen.max_frequency_hz <= f_dt * (1 + 1e-9):
        return chosen
    if on_time_step_limit == "raise":
        raise ValueError(
            f"scenario {scenario.name!r}: Scenario.dt = {scenario.dt} s resolves modes up to {f_dt:.4g} Hz, "
            f"but the {method} rule needs {chosen.n_modes} coordinates up to {chosen.max_frequency_hz:.4g} Hz; "
            f"use dt <= {1.0 / (STEPS_PER_PERIOD * chosen.max_frequency_hz):.3g} s or on_time_step_limit='cap'"
        )
    return build(model, modes, cases, band, static_tol, f_dt)


#: ε_s target as a share of the tolerance, per method. Deck accelerations amplify the
#: quasi-static residual of a moving load (its second time derivative, V²·∂²/∂x², is
#: large for the short-wave residual under a wheel): on the 3-bay viaduct with coaches at
#: 58 m/s, ε_s = 0.07 % still left 0.9 % on the filtered deck acceleration with modes.
STATIC_TOLERANCE_SHARE = {"modal": 1.0, "static-correction": 0.1, "craig-bampton": 1.0}

#: Static-residual candidates are the computed modes up to this multiple of f_cut.
CANDIDATE_SPAN = 10.0


def _leakage(modes: Modes, kept: np.ndarray, band: Band) -> float:
    """Filter gain at the lowest computed normal mode not among ``kept`` (0-based) [-]."""
    dropped = np.setdiff1d(np.arange(modes.n_modes), kept)
    if dropped.size == 0:
        return 0.0
    return float(filter_gain(modes.frequencies_hz[dropped].min(), band.filter_hz))


def _band_modes(modes: Modes, band: Band, f_max: float) -> np.ndarray:
    """0-based indices of the modes of step 1 (up to f_cut), capped at ``f_max`` [Hz]."""
    return np.flatnonzero(modes.frequencies_hz <= min(band.cutoff_hz, f_max))


def _cap_note(band: Band, f_max: float) -> str:
    return f"; capped at {f_max:.4g} Hz by the time step" if f_max < np.inf else ""


def _select_modal(
    model: StructureModel, modes: Modes, cases: StaticLoadCases, band: Band, tolerance: float, f_max: float,
) -> ModeSelection:
    keep = _band_modes(modes, band, f_max)
    n_band = keep.size
    shapes, amps = cases.modal_contributions(modes)
    resid = cases.w - shapes[:, keep] @ amps[keep]
    eps = float(np.max(np.abs(resid)) / cases.scale)
    f = modes.frequencies_hz
    candidates = np.setdiff1d(np.flatnonzero(f <= f_max), keep)
    contrib = np.max(np.abs(shapes[:, candidates]), axis=0) * np.max(np.abs(amps[candidates]), axis=1)
    added = []
    for j in candidates[np.argsort(-contrib, kind="stable")]:
        if eps <= tolerance:
            break
        resid = resid - np.outer(shapes[:, j], amps[j])
        eps = float(np.max(np.abs(resid)) / cases.scale)
        added.append(int(j))
    keep = np.sort(np.concatenate([keep, np.array(added, dtype=int)]))
    red = modal_reduction(model.system, model.deck, modes, keep, model.damping)
    eps = cases.residual(red)
    leak = _leakage(modes, keep, band)
    rule = (
        f"modal: the {n_band} modes <= {min(band.cutoff_hz, f_max):.3g} Hz; f_cut = {band.cutoff_hz:.3g} Hz = "
        f"max({BAND_FACTOR:g}*f_EN, 1.5*f_dom, 1.5*V/a, "
        f"1.5*V/l_e) with f_EN = {band.filter_hz:.3g}, f_dom = {band.dominant_hz:.3g} (mode {band.dominant_mode}), "
        f"V/a = {band.axle_hz:.3g}, V/l_e = {band.element_hz:.3g} Hz; + {len(added)} modes by static deck "
        f"contribution" + (f" ({', '.join(str(j + 1) for j in sorted(added))})" if added else "")
        + _cap_note(band, f_max)
    )
    return ModeSelection(
        red, red.n, rule, max(eps, leak), "modal", keep + 1, 0, band, eps, leak,
        f_max < np.inf and (eps > tolerance or band.cutoff_hz > f_max),
    )


def _select_static_correction(
    model: StructureModel, modes: Modes, cases: StaticLoadCases, band: Band, tolerance: float, f_max: float,
) -> ModeSelection:
    keep = _band_modes(modes, band, f_max)
    base = modal_reduction(model.system, model.deck, modes, keep, model.damping)
    red = base
    n_vec = 0
    # Vectors one at a time: each costs one coordinate, and ε_s falls fast (SVD order).
    while cases.residual(red) > tolerance and n_vec < cases.F.shape[1]:
        n_vec += 1
        trial = static_correction(model, base, cases, n_vec, max_frequency_hz=f_max)
        if trial.n == red.n:  # no further vector survives (rank or frequency cap)
            break
        red = trial
    eps = cases.residual(red)
    leak = _leakage(modes, keep, band)
    rule = (
        f"static-correction: the {keep.size} modes <= {min(band.cutoff_hz, f_max):.3g} Hz "
        f"(f_cut = {band.cutoff_hz:.3g} Hz) + {red.n - base.n} static residual "
        f"vectors (Ritz frequencies up to {red.omega.max() / (2 * np.pi):.4g} Hz)" + _cap_note(band, f_max)
    )
    return ModeSelection(
        red, red.n, rule, max(eps, leak), "static-correction", keep + 1, red.n - base.n, band, eps, leak,
        f_max < np.inf and (eps > tolerance or band.cutoff_hz > f_max),
    )


def _select_craig_bampton(
    model: StructureModel, modes: Modes, cases: StaticLoadCases, band: Band, tolerance: float, f_max: float,
) -> ModeSelection:
    deck = model.deck
    n_nodes = deck.elements.size + 1
    n_pts = min(3, n_nodes)
    f_lim = min(band.cutoff_hz, f_max)
    while True:
        boundary = deck_boundary_dofs(deck, n_pts)
        red, n_fixed = craig_bampton_up_to(model, boundary, f_lim)
        eps = cases.residual(red)
        if eps <= tolerance or n_pts >= n_nodes:
            break
        n_pts = min(2 * n_pts - 1, n_nodes)
    rule = (
        f"craig-bampton: u_y of {boundary.size} deck nodes as boundary + {n_fixed} fixed-interface modes "
        f"<= {f_lim:.3g} Hz (highest frequency {red.omega.max() / (2 * np.pi):.4g} Hz)" + _cap_note(band, f_max)
    )
    return ModeSelection(
        red, red.n, rule, eps, "craig-bampton", np.arange(1, n_fixed + 1), int(boundary.size), band, eps, 0.0,
        f_max < np.inf and (eps > tolerance or band.cutoff_hz > f_max),
    )


def craig_bampton_up_to(model: StructureModel, boundary: np.ndarray, f_lim: float) -> tuple[ReducedModel, int]:
    """Craig–Bampton on ``boundary`` (free-DOF indices) with every fixed-interface mode up to ``f_lim`` [Hz].

    Returns the reduced model and the number of fixed-interface modes in it.
    """
    n_int = model.system.dofs.n_free - boundary.size
    n_fixed = min(8, n_int)
    while True:
        red = craig_bampton(model.system, model.deck, boundary, n_fixed, model.damping)
        # The leading block holds the fixed-interface modes, K- and M-diagonal there.
        om_fixed = np.sqrt(np.maximum(np.diag(red.K)[:n_fixed] / np.diag(red.M)[:n_fixed], 0.0))
        if om_fixed[-1] / (2 * np.pi) > f_lim or n_fixed >= n_int:
            n_keep = int(np.count_nonzero(om_fixed / (2 * np.pi) <= f_lim))
            if n_keep != n_fixed:
                red = craig_bampton(model.system, model.deck, boundary, n_keep, model.damping)
            return red, n_keep
        n_fixed = min(2 * n_fixed, n_int)
