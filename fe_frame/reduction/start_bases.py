"""The start of every reduction rule: the band of normal modes (or fixed-interface modes) and its static residual.

Step 2 of the rule (`fe_frame.reduction.mode_selection`): for the train's static axle loads at
every position along the passage (steps of half a deck element), the deck deflection of the full
model, K⁻¹F, is compared with that of the reduced model (K_r⁻¹ Φᵀ F through Φ); the largest
difference over the deck and over all positions, divided by the largest static deck deflection,
is the *static residual* ε_s (`fe_frame.reduction.static_vectors.StaticLoadCases`). Coordinates are
added until ε_s is below its target:

- "modal": further normal modes in order of their static deck contribution |φ_j(x)|·|φ_jᵀF|/ω_j²
  until ε_s ≤ tol;
- "static-correction": *static residual vectors* — the part of K⁻¹F the band misses, compressed
  by an SVD, M-orthonormalised and diagonalised (Ritz vectors: M = I, K diagonal; the
  mode-acceleration idea inside a Ritz basis) — until ε_s ≤ 0.1·tol. They are static shapes
  that answer the moving loads quasi-statically: the time step need resolve only the band's
  modes (`ReducedModel.dynamic_hz`), not their Ritz frequencies;
- "craig-bampton": instead of the normal modes, the u_y of 3, 5, 9 … evenly spaced deck nodes as
  boundary with the fixed-interface modes of the band, until ε_s ≤ tol (the constraint modes are
  static shapes as well).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from fe_frame.fem.modal import Modes
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel, craig_bampton, deck_boundary_dofs, modal_reduction
from fe_frame.post.filters import filter_gain
from fe_frame.reduction.bands import BAND_FACTOR
from fe_frame.reduction.selection_result import Band, ModeSelection
from fe_frame.reduction.static_vectors import StaticLoadCases, static_correction


def leakage(modes: Modes, kept: np.ndarray, band: Band) -> float:
    """Filter gain at the lowest computed normal mode not among ``kept`` (0-based) [-]."""
    dropped = np.setdiff1d(np.arange(modes.n_modes), kept)
    if dropped.size == 0:
        return 0.0
    return float(filter_gain(modes.frequencies_hz[dropped].min(), band.filter_hz))


def band_modes(modes: Modes, band: Band, f_max: float) -> np.ndarray:
    """0-based indices of the modes of step 1 (up to f_cut), capped at ``f_max`` [Hz]."""
    return np.flatnonzero(modes.frequencies_hz <= min(band.cutoff_hz, f_max))


def _cap_note(band: Band, f_max: float) -> str:
    return f"; capped at {f_max:.4g} Hz by the time step" if f_max < np.inf else ""


def start_modal(
    model: StructureModel, modes: Modes, cases: StaticLoadCases, band: Band, tolerance: float, f_max: float,
) -> ModeSelection:
    keep = band_modes(modes, band, f_max)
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
    leak = leakage(modes, keep, band)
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


def start_static_correction(
    model: StructureModel, modes: Modes, cases: StaticLoadCases, band: Band, tolerance: float, f_max: float,
) -> ModeSelection:
    keep = band_modes(modes, band, f_max)
    base = modal_reduction(model.system, model.deck, modes, keep, model.damping)
    red = base
    n_vec = 0
    # Vectors one at a time: each costs one coordinate, and ε_s falls fast (SVD order).
    while cases.residual(red) > tolerance and n_vec < cases.F.shape[1]:
        n_vec += 1
        trial = static_correction(model, base, cases, n_vec)  # static shapes: not capped by the time step
        if trial.n == red.n:  # no further vector survives (rank or frequency cap)
            break
        red = trial
    red = dataclasses.replace(red, dynamic_hz=float(base.omega.max() / (2 * np.pi)))
    eps = cases.residual(red)
    leak = leakage(modes, keep, band)
    rule = (
        f"static-correction: the {keep.size} modes <= {min(band.cutoff_hz, f_max):.3g} Hz "
        f"(f_cut = {band.cutoff_hz:.3g} Hz) + {red.n - base.n} static residual "
        f"vectors (Ritz frequencies up to {red.omega.max() / (2 * np.pi):.4g} Hz)" + _cap_note(band, f_max)
    )
    return ModeSelection(
        red, red.n, rule, max(eps, leak), "static-correction", keep + 1, red.n - base.n, band, eps, leak,
        f_max < np.inf and (eps > tolerance or band.cutoff_hz > f_max),
    )


def start_craig_bampton(
    model: StructureModel, modes: Modes, cases: StaticLoadCases, band: Band, tolerance: float, f_max: float,
) -> ModeSelection:
    deck = model.deck
    n_nodes = deck.elements.size + 1
    n_pts = min(3, n_nodes)
    f_lim = min(band.cutoff_hz, f_max)
    while True:
        boundary = deck_boundary_dofs(deck, n_pts)
        red, n_fixed = craig_bampton_up_to(model, boundary, f_lim)
        red = dataclasses.replace(red, dynamic_hz=f_lim)  # constraint modes: static shapes above the band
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
