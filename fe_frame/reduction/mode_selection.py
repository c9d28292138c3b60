"""Automatic choice of a reduced structure for a passage, with an error estimate per quantity.

``select(model, scenario)`` returns a `ModeSelection`: the `ReducedModel` to integrate
(by the reference solver or by Exudyn), how many coordinates it has, the rule that
picked them, and the estimated error of each quantity of the passage. Both back ends take
the model as is; `fe_frame.reduction.choose` builds what a scenario's ``[reduction]`` asks for.

The rule
--------
1. **Band** (`fe_frame.reduction.bands`): every normal mode up to
   f_cut = max(κ·f_EN, 1.5·f_dom, 1.5·V/a_min, 1.5·V/l_e), κ = `BAND_FACTOR` = 1.94.
2. **Static residual** (`fe_frame.reduction.start_bases`): coordinates are added until the static
   deck deflection of the train's axle loads at every position is reproduced to ε_s: normal modes
   by their static deck contribution ("modal"), static residual vectors ("static-correction"),
   or, instead of normal modes, deck nodes as a Craig–Bampton boundary ("craig-bampton").
3. **Estimated errors** (`fe_frame.reduction.truncation`, `fe_frame.reduction.refinement`): the
   passage is run decoupled on the full model and on the basis, and the difference gives the
   error of each quantity's peaks — deck deflection, deck acceleration filtered at f_EN, contact
   force filtered at f_EN, car-body acceleration — relative to that quantity's largest peak over
   the output points. The basis grows until every estimate is within ``tolerance`` (default 0.5 %).
4. **Time step**: normal and fixed-interface modes need 10 steps per period; static vectors and
   constraint modes are static shapes above the band that answer quasi-statically (both
   integrators are unconditionally stable, and their answer to a load that changes slowly
   against their period is the static one), so they do not count (`ReducedModel.dynamic_hz`).
   When the step is too coarse for what the rule needs, ``on_time_step_limit="raise"`` refuses,
   naming the dt required, and ``"cap"`` keeps what dt allows (``limited_by_time_step``).

Why a per-quantity estimate: the static residual bounds the quasi-static part of the deflection
only. Deck accelerations also carry the modes above the band that the wheels modulate into it
(the reason κ had to be 1.94) and the dynamic contact forces of the rail irregularity; on a 3-span
frame viaduct with one crack and five coaches at 250 km/h over a 1 mm sinusoid, the 16 modes
of steps 1–2 (ε_s = 0.48 %) left 1.8 % on the filtered deck acceleration (2.2 % with a 2 m
wavelength: 5.4 %). The estimate of step 3 said 4.1 % (6.6 %) and grew the basis until it held.
"""

from __future__ import annotations

import dataclasses
from typing import Literal

import numpy as np

from fe_frame.fem.model import StructureModel
from fe_frame.reduction.bands import (  # noqa: F401  (the rule's constants, read here by its users)
    BAND_FACTOR,
    CANDIDATE_SPAN,
    EN_BAND_GUESS_HZ,
    EXCITATION_MARGIN,
    modes_up_to,
    passage_band,
)
from fe_frame.reduction.refinement import grow_craig_bampton, grow_modal, grow_static_correction, refine
from fe_frame.reduction.selection_result import Band, Method, ModeSelection  # noqa: F401
from fe_frame.reduction.start_bases import (  # noqa: F401
    craig_bampton_up_to,
    start_craig_bampton,
    start_modal,
    start_static_correction,
)
from fe_frame.reduction.static_vectors import StaticLoadCases
from fe_frame.reduction.truncation import TruncationEstimator
from fe_frame.reduction_choice import DEFAULT_TOLERANCE
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario

METHODS: tuple[str, ...] = ("modal", "static-correction", "craig-bampton")

#: The method `select` uses unless told otherwise.
DEFAULT_METHOD: Method = "static-correction"

#: ε_s target as a share of the tolerance, per method. Deck accelerations amplify the
#: quasi-static residual of a moving load (its second time derivative, V²·∂²/∂x², is
#: large for the short-wave residual under a wheel): on the 3-bay viaduct with coaches at
#: 58 m/s, ε_s = 0.07 % still left 0.9 % on the filtered deck acceleration with modes.
STATIC_TOLERANCE_SHARE = {"modal": 1.0, "static-correction": 0.1, "craig-bampton": 1.0}

_START = {"modal": start_modal, "static-correction": start_static_correction, "craig-bampton": start_craig_bampton}


def select(
    model: StructureModel,
    scenario: Scenario,
    *,
    method: Method = DEFAULT_METHOD,
    tolerance: float = DEFAULT_TOLERANCE,
    static_tolerance: float | None = None,
    max_frequency_hz: float | None = None,
    on_time_step_limit: Literal["raise", "cap"] = "raise",
    estimate: bool = True,
) -> ModeSelection:
    """Choose a reduced structure for ``scenario`` (rule and estimates: module notes).

    Parameters
    ----------
    model : StructureModel
        The structure and damping of the scenario (built once, re-used).
    scenario : Scenario
        Train, speed and time step (dt caps the kept frequencies at 1/(10·dt)); its output points
        are where the estimates are judged (the deck's midspans and quarter points if it has none).
    method : {"modal", "static-correction", "craig-bampton"}
    tolerance : float
        Target of every estimated error, relative to its quantity's largest peak [-], in (0, 1).
    static_tolerance : float, optional
        Target of the static residual ε_s [-]; default `STATIC_TOLERANCE_SHARE` × tolerance.
    max_frequency_hz : float, optional
        Highest frequency the reduced model may hold dynamically [Hz]; default 1/(10·dt), what the
        scenario's step resolves. ``numpy.inf`` asks what the rule wants (then choose dt
        from `ModeSelection.max_time_step`).
    on_time_step_limit : {"raise", "cap"}
        What to do when dt is too coarse for the rule: refuse, or keep what dt allows
        (``limited_by_time_step`` is then True and the estimates say what it costs).
    estimate : bool
        Estimate the errors and grow the basis until they are within ``tolerance`` (step 3); False
        stops after step 2 (``estimated_error`` is then max(ε_s, filter leakage)).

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
    modes, band = passage_band(model, scenario, cases)
    f = modes.frequencies_hz
    if f[0] > f_dt:
        raise ValueError(
            f"scenario {scenario.name!r}: the frequency limit {f_dt:.4g} Hz (Scenario.dt = {scenario.dt} s) "
            "admits no mode at all "
            f"(the first is {f[0]:.4g} Hz; dt must be <= {1.0 / (STEPS_PER_PERIOD * f[0]):.3g} s)"
        )
    build = _START[method]
    chosen = build(model, modes, cases, band, static_tol, np.inf)
    if chosen.step_frequency_hz > f_dt * (1 + 1e-9):
        if on_time_step_limit == "raise":
            raise ValueError(time_step_message(scenario, f_dt, method, chosen))
        chosen = build(model, modes, cases, band, static_tol, f_dt)
        chosen = _wanting(chosen, band.cutoff_hz)
    if not estimate:
        return _with_tolerance(chosen, tolerance)
    estimator = TruncationEstimator(model, scenario, filter_hz=band.filter_hz, cutoff_hz=band.cutoff_hz)
    f_grow = f_dt if chosen.limited_by_time_step or on_time_step_limit == "cap" else np.inf
    refined, met = refine(chosen, _growth(method, model, modes, cases, chosen, f_grow), estimator.estimate,
                          tolerance, cases)
    if not met and refined.step_frequency_hz <= f_dt * (1 + 1e-9) and f_grow < np.inf:
        # The step limited the growth: say what it costs, and what a free growth would need.
        wanted = max(refined.wanted_frequency_hz or 0.0, _next_frequency(modes.frequencies_hz, f_dt))
        refined = _wanting(refined, wanted)
    elif refined.step_frequency_hz > f_dt * (1 + 1e-9):
        if on_time_step_limit == "raise":
            raise ValueError(time_step_message(scenario, f_dt, method, refined))
    return refined


def _growth(method: str, model: StructureModel, modes, cases: StaticLoadCases,  # noqa: ANN001
            start: ModeSelection, f_max: float):  # noqa: ANN202
    """The growth steps of ``method`` from ``start`` (`fe_frame.reduction.refinement`)."""
    red = start.reduced_model
    if method == "modal":
        return grow_modal(model, modes, red.mode_numbers - 1, f_max)
    if method == "static-correction":
        return grow_static_correction(model, modes, cases, red.mode_numbers - 1, start.n_extra, f_max)
    return grow_craig_bampton(model, max(start.n_extra, 2), red.step_frequency_hz, f_max)


def _next_frequency(f: np.ndarray, f_limit: float) -> float:
    above = f[f > f_limit * (1 + 1e-9)]
    return float(above[0]) if above.size else float(f_limit)


def _wanting(sel: ModeSelection, wanted_hz: float) -> ModeSelection:
    return dataclasses.replace(sel, limited_by_time_step=True, wanted_frequency_hz=float(wanted_hz))


def _with_tolerance(sel: ModeSelection, tolerance: float) -> ModeSelection:
    return dataclasses.replace(sel, tolerance=float(tolerance))


def time_step_message(scenario: Scenario, f_dt: float, method: str, sel: ModeSelection) -> str:
    """Why dt is too coarse for ``sel``, the step it needs, and the alternatives."""
    alt = ("; or method 'static-correction', whose static vectors answer quasi-statically and need no smaller step"
           if method == "modal" else "")
    return (f"scenario {scenario.name!r}: Scenario.dt = {scenario.dt} s resolves modes up to {f_dt:.4g} Hz, "
            f"but the {method} rule needs {sel.n_modes} coordinates resolving {sel.step_frequency_hz:.4g} Hz; "
            f"use dt <= {1.0 / (STEPS_PER_PERIOD * sel.step_frequency_hz):.3g} s, or keep what dt resolves "
            f"(on_time_step_limit='cap'; in a scenario file: no [reduction] table){alt}")
