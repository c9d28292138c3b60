"""The reduced structure a scenario asks for (``[reduction]``, `fe_frame.reduction_choice.Reduction`), built.

`reduce_structure(model, scenario)` is what the reduced back ends call:

* a size given (``n_modes`` or ``cutoff_hz``): that basis, its errors estimated
  (`fe_frame.reduction.truncation`) and reported, nothing grown; a time step too coarse for it is
  refused naming the step it needs;
* a size left to the rule: `fe_frame.reduction.mode_selection.select` for "modes",
  "static-correction" and "craig-bampton" (a step too coarse for what the tolerance needs is
  refused, naming the step and the alternative), and for "cms" the substructures' cut-off raised
  until every estimate holds (`cms_selection`);
* no ``[reduction]`` at all (nor ``[run] n_modes``): normal modes by the automatic rule, kept
  within what the step resolves; when they cannot reach the tolerance there, the rule switches
  to "static-correction" (its static vectors need no smaller step) if that meets it, and
  otherwise keeps the better of the two and says what it costs.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel, craig_bampton, deck_boundary_dofs, modal_reduction
from fe_frame.reduction.bands import modes_up_to, passage_band
from fe_frame.reduction.component_modes import component_modes
from fe_frame.reduction.refinement import GROWTH, MAX_STEPS
from fe_frame.reduction.selection_result import Band, ModeSelection, worst_relative
from fe_frame.reduction.start_bases import craig_bampton_up_to
from fe_frame.reduction.static_vectors import StaticLoadCases, static_correction
from fe_frame.reduction.truncation import TruncationEstimator
from fe_frame.reduction_choice import Reduction
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario

#: `Reduction.method` → the method name of `fe_frame.reduction.mode_selection.select` and `ModeSelection.method`.
SELECT_METHOD = {"modes": "modal", "static-correction": "static-correction", "craig-bampton": "craig-bampton",
                 "cms": "cms"}


def scenario_reduction(scenario: Scenario) -> Reduction | None:
    """What ``scenario`` asks for: its ``reduction``, ``n_modes`` normal modes, or None (the back end's rule)."""
    if scenario.reduction is not None:
        return scenario.reduction
    if scenario.n_modes is not None:
        return Reduction("modes", n_modes=scenario.n_modes)
    return None


def reduce_structure(model: StructureModel, scenario: Scenario, reduction: Reduction | None = None) -> ModeSelection:
    """The reduced structure for ``scenario`` (``reduction``: default `scenario_reduction`; module notes).

    Raises
    ------
    ValueError
        A time step too coarse for the basis asked for (naming the step it needs and the
        alternative), a method the structure cannot take (CMS with modal damping), a size beyond
        the structure's modes.
    """
    from fe_frame.reduction.mode_selection import select

    spec = scenario_reduction(scenario) if reduction is None else reduction
    if spec is None:
        return _default(model, scenario, select)
    if spec.method == "cms":
        return cms_selection(model, scenario, spec)
    if spec.automatic and spec.n_static is None and spec.boundary_nodes is None:
        return select(model, scenario, method=SELECT_METHOD[spec.method], tolerance=spec.tolerance)
    return _given(model, scenario, spec)


def _default(model: StructureModel, scenario: Scenario, select) -> ModeSelection:  # noqa: ANN001
    modal = select(model, scenario, method="modal", on_time_step_limit="cap")
    if modal.within_tolerance or not modal.limited_by_time_step:
        return modal
    static = select(model, scenario, method="static-correction", on_time_step_limit="cap")
    if not (static.within_tolerance or static.estimated_error < modal.estimated_error):
        return dataclasses.replace(modal, alternatives={"static-correction": float(static.estimated_error)})
    why = (f"normal modes estimated at {100 * modal.estimated_error:.2g} % within what dt = {scenario.dt:g} s "
           "resolves, so switched to ")
    return dataclasses.replace(static, rule=why + static.rule, wanted_frequency_hz=modal.wanted_frequency_hz,
                               alternatives={"modal": float(modal.estimated_error)})


def _context(model: StructureModel, scenario: Scenario) -> tuple[StaticLoadCases, Band, TruncationEstimator]:
    cases = StaticLoadCases(model, scenario)
    _, band = passage_band(model, scenario, cases)
    return cases, band, TruncationEstimator(model, scenario, filter_hz=band.filter_hz, cutoff_hz=band.cutoff_hz)


def _modes_kept(model: StructureModel, spec: Reduction) -> tuple[np.ndarray, object]:
    """0-based normal modes of ``spec``'s size, and the modes they index."""
    if spec.n_modes is not None:
        modes = model.modes if spec.n_modes <= model.modes.n_modes else model.lowest_modes(int(spec.n_modes))
        if modes.n_modes < spec.n_modes:
            raise ValueError(f"reduction.n_modes = {spec.n_modes} exceeds the structure's {modes.n_modes} modes")
        return np.arange(int(spec.n_modes)), modes
    modes = modes_up_to(model, float(spec.cutoff_hz))
    keep = np.flatnonzero(modes.frequencies_hz <= spec.cutoff_hz)
    if keep.size == 0:
        raise ValueError(f"reduction.cutoff_hz = {spec.cutoff_hz:g} Hz lies below the first mode "
                         f"({modes.frequencies_hz[0]:.4g} Hz)")
    return keep, modes


def _given(model: StructureModel, scenario: Scenario, spec: Reduction) -> ModeSelection:
    """The basis of an explicit size, estimated (nothing grown)."""
    cases, band, estimator = _context(model, scenario)
    method = SELECT_METHOD[spec.method]
    if spec.method == "craig-bampton":
        n_pts = min(int(spec.boundary_nodes or 3), model.deck.elements.size + 1)
        boundary = deck_boundary_dofs(model.deck, n_pts)
        f_lim = band.cutoff_hz if spec.cutoff_hz is None and spec.n_modes is None else spec.cutoff_hz
        if spec.n_modes is not None:
            red = craig_bampton(model.system, model.deck, boundary, int(spec.n_modes), model.damping)
            n_fixed = int(spec.n_modes)
            om = np.sqrt(np.maximum(np.diag(red.K)[:n_fixed] / np.diag(red.M)[:n_fixed], 0.0))
            f_lim = float(om.max() / (2 * np.pi)) if n_fixed else 0.0
        else:
            red, n_fixed = craig_bampton_up_to(model, boundary, float(f_lim))
        red = dataclasses.replace(red, dynamic_hz=float(f_lim))
        numbers, extra = np.arange(1, n_fixed + 1), int(boundary.size)
        rule = f"craig-bampton: u_y of {boundary.size} deck nodes + {n_fixed} fixed-interface modes <= {f_lim:.4g} Hz"
    else:
        if spec.automatic:  # static-correction with n_static given: the band's modes
            modes = modes_up_to(model, band.cutoff_hz)
            keep = np.flatnonzero(modes.frequencies_hz <= band.cutoff_hz)
        else:
            keep, modes = _modes_kept(model, spec)
        red = modal_reduction(model.system, model.deck, modes, keep, model.damping)
        numbers, extra = keep + 1, 0
        rule = f"modes: the {keep.size} modes up to {modes.frequencies_hz[keep].max():.4g} Hz (as asked)"
        if spec.method == "static-correction":
            n_vec = int(spec.n_static) if spec.n_static is not None else _vectors_for(model, red, cases, spec)
            base = red
            red = dataclasses.replace(static_correction(model, base, cases, n_vec),
                                      dynamic_hz=float(base.omega.max() / (2 * np.pi)))
            extra = red.n - base.n
            rule = (f"static-correction: the {keep.size} modes up to {modes.frequencies_hz[keep].max():.4g} Hz "
                    f"+ {extra} static residual vectors (as asked)")
    return _finish(scenario, spec, method, red, rule, numbers, extra, band, cases, estimator)


def _vectors_for(model: StructureModel, base: ReducedModel, cases: StaticLoadCases, spec: Reduction) -> int:
    """Static vectors until the static residual is a tenth of the tolerance (the rule's step 2)."""
    n_vec = 0
    red = base
    while cases.residual(red) > 0.1 * spec.tolerance and n_vec < cases.F.shape[1]:
        n_vec += 1
        trial = static_correction(model, base, cases, n_vec)
        if trial.n == red.n:
            break
        red = trial
    return n_vec


def _finish(scenario: Scenario, spec: Reduction, method: str, red: ReducedModel, rule: str, numbers: np.ndarray,
            extra: int, band: Band, cases: StaticLoadCases, estimator: TruncationEstimator, *,
            components=None) -> ModeSelection:  # noqa: ANN001
    f_dt = 1.0 / (STEPS_PER_PERIOD * scenario.dt)
    if red.step_frequency_hz > f_dt * (1 + 1e-9):
        alt = ("; or method 'static-correction', whose static vectors answer quasi-statically"
               if method == "modal" else "")
        raise ValueError(
            f"scenario {scenario.name!r}: [reduction] {spec.describe()} keeps modes up to "
            f"{red.step_frequency_hz:.4g} Hz, which dt = {scenario.dt:g} s does not resolve (it resolves "
            f"{f_dt:.4g} Hz): use dt <= {1.0 / (STEPS_PER_PERIOD * red.step_frequency_hz):.3g} s, or fewer modes{alt}")
    est = estimator.estimate(red)
    worst = worst_relative(est)
    words = ", ".join(f"{q.replace('_', ' ')} {100 * e.relative:.2g} %" for q, e in est.items()
                      if np.isfinite(e.relative))
    eps = cases.residual(red)
    rule = f"{rule}; estimated errors: {words} (tolerance {100 * spec.tolerance:.2g} %)"
    return ModeSelection(red, red.n, rule, worst, method, np.asarray(numbers, dtype=int), int(extra), band, eps, 0.0,
                         False, est, spec.tolerance, components)


def cms_selection(model: StructureModel, scenario: Scenario, spec: Reduction) -> ModeSelection:
    """Component-mode synthesis for ``scenario`` (`fe_frame.reduction.component_modes`), sized by ``spec``.

    Substructures: one per bay, or cut at ``spec.interfaces``. Each keeps its fixed-interface modes up to
    ``spec.cutoff_hz``, or its first ``spec.n_modes``; left to the rule, up to the band's cut-off f_cut
    (within what the step resolves), then with static residual vectors of the loads on its deck
    (`CMS_VECTORS`, interior static shapes that answer quasi-statically), then with the cut-off raised by
    `fe_frame.reduction.refinement.GROWTH`, until every estimate is within the tolerance.
    """
    cases, band, estimator = _context(model, scenario)
    f_dt = 1.0 / (STEPS_PER_PERIOD * scenario.dt)
    if not spec.automatic:
        cms = _cms(model, spec, spec.cutoff_hz if spec.cutoff_hz is not None else None, 0)
        return _finish(scenario, spec, "cms", cms.reduced, _cms_rule(cms, 0, "as asked"), np.zeros(0, dtype=int),
                       int(cms.interface_nodes.size), band, cases, estimator, components=cms)
    f_lim, k = min(band.cutoff_hz, f_dt), 0
    steps = [(f_lim, n) for n in (0, *CMS_VECTORS)]
    top = f_lim
    while len(steps) < MAX_STEPS and top < f_dt * (1 - 1e-9):
        top = min(GROWTH * top, f_dt)
        steps.append((top, CMS_VECTORS[-1]))
    best = None
    for f_lim, k in steps:
        cms = _cms(model, spec, f_lim, k)
        est = estimator.estimate(cms.reduced)
        if best is None or worst_relative(est) < worst_relative(best[1]):
            best = (cms, est, f_lim, k)
        if worst_relative(est) <= spec.tolerance:
            break
    cms, est, f_lim, k = best
    limited = worst_relative(est) > spec.tolerance and f_lim >= f_dt * (1 - 1e-9)
    how = f"from the rule's cut-off f_cut = {band.cutoff_hz:.4g} Hz grown until the estimates hold"
    sel = _finish(scenario, spec, "cms", cms.reduced, _cms_rule(cms, k, how), np.zeros(0, dtype=int),
                  int(cms.interface_nodes.size), band, cases, estimator, components=cms)
    return dataclasses.replace(sel, limited_by_time_step=bool(limited),
                               wanted_frequency_hz=GROWTH * f_dt if limited else None)


#: Static residual vectors per substructure the CMS rule tries, in turn.
CMS_VECTORS = (3, 6, 10, 15)


def _cms(model: StructureModel, spec: Reduction, f_lim: float | None, vectors: int):  # noqa: ANN202
    """Component modes of ``spec``: up to ``f_lim`` [Hz] (or the first ``spec.n_modes`` per substructure),
    with ``vectors`` static residual vectors per substructure."""
    if f_lim is None:  # the first n_modes per substructure: the highest of them fixes the dynamic band
        cms = component_modes(model, max_frequency_hz=1e9, interfaces=spec.interfaces, max_modes=int(spec.n_modes))
        f_lim = max(float(c.fixed_interface_hz.max()) for c in cms.components if c.n_modes)
    else:
        cms = component_modes(model, max_frequency_hz=float(f_lim), interfaces=spec.interfaces,
                              static_vectors=vectors)
    return dataclasses.replace(cms, reduced=dataclasses.replace(cms.reduced, dynamic_hz=float(f_lim)))


def _cms_rule(cms, vectors: int, how: str) -> str:  # noqa: ANN001
    f_dyn = float(cms.reduced.dynamic_hz)
    modes = "+".join(str(int(np.count_nonzero(c.fixed_interface_hz <= f_dyn * (1 + 1e-9)))) for c in cms.components)
    extra = f" + up to {vectors} static residual vectors each" if vectors else ""
    return (f"cms: {len(cms.components)} substructures ({cms.interface_nodes.size} interface nodes), fixed-interface "
            f"modes {modes} up to {f_dyn:.4g} Hz{extra}, {how}")
