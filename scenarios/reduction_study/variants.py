"""The reduction study's model of a case (resonant speed, time step, the rule's selections) and the
reduced structures it runs against the full-FE reference: first-n, deck-share, cut-off, Craig–Bampton,
static-correction and the selection rule.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from fe_frame.fem.modal import Modes, participation, solve_modes
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel, deck_boundary_dofs, modal_reduction
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.reduction.mode_selection import STEPS_PER_PERIOD, ModeSelection, craig_bampton_up_to, select
from fe_frame.reduction.static_vectors import StaticLoadCases, static_correction
from fe_frame.scenario import Scenario
from fe_frame.vehicles.train import train_matrices
from scenarios.reduction_study.cases import StudyCase, build_damping, build_train, deck_points
from scenarios.reduction_study.cms import cms_variants
from scenarios.reduction_study.result import KAPPA


@dataclass
class PreparedCase:
    """A case made ready: model, scenario (speed and step fixed) and the rule's selections."""

    case: StudyCase
    model: StructureModel
    scenario: Scenario
    static_loads: np.ndarray
    selections: dict[str, ModeSelection]
    modes_all: Modes
    f_top: float


#: Highest frequency the study's time step must resolve, as a multiple of f_EN: the
#: sweeps reach 2.5·f_EN so that the error curves go past the rule's κ·f_EN (`KAPPA`).
SWEEP_SPAN = 2.5

#: The static-correction rule's model may set the reference's step up to this multiple of the band's
#: cut-off: a finer step than its static vectors need (they answer quasi-statically), so that the
#: reference every error is relative to is converged well below the 0.5 % target (on the 2-storey
#: frame under forces, one deck element per step alone left 0.18 % between dt and dt/2), capped because
#: on the 1 m steel frames the vectors reach 3 kHz and the step would be 30 µs.
STATIC_SPAN = 4.0


def prepare(case: StudyCase, *, quick: bool = False) -> PreparedCase:
    """Model, resonant speed, time step and the rule's selections of ``case``.

    The speed is V = f_dom·L_f (k = 1 of V = f·L_f/k), f_dom the mode carrying most of the
    static deck deflection under the train: the loads then repeat at that mode's period. The
    time step is the smaller of one deck element per step and 1/(10·f_top), f_top covering
    the sweeps (2.5·f_EN) and both rules' start models (the static-correction's up to `STATIC_SPAN`
    times the cut-off), so every variant runs at the reference's dt; the rules' selections then grow
    within what that step resolves.
    """
    structure = structure_by_name(case.structure)
    n_free = StructureModel.build(structure, None, n_modes=2).system.dofs.n_free
    damping = build_damping(case.damping, n_free)
    model = StructureModel.build(structure, damping, n_modes=20)
    train = build_train(case)
    points = deck_points(model.deck.length, model.min_deck_element())
    # A first scenario (speed 1 m/s) only to find the band and so the dominant deck mode.
    probe = Scenario(structure, train, speed=1.0, dt=1e-3, damping=damping, outputs=points, name=case.key)
    band = select(model, probe, max_frequency_hz=np.inf, estimate=False).band
    speed = band.dominant_hz * case.resonance_length
    # Free vibration: a few periods of the dominant mode (peaks of a resonant passage come
    # while the train is on the deck or just after), at most 0.5 s.
    free = min(0.3, 3.0 / band.dominant_hz) if quick else min(0.5, 5.0 / band.dominant_hz)
    sc = replace(probe, speed=speed, dt=model.min_deck_element() / speed, free_vibration=free)
    sel = {m: select(model, sc, method=m, max_frequency_hz=np.inf, estimate=False)
           for m in ("modal", "static-correction")}
    band = sel["modal"].band
    f_top = max(SWEEP_SPAN * band.filter_hz, sel["modal"].step_frequency_hz,
                min(sel["static-correction"].max_frequency_hz, STATIC_SPAN * band.cutoff_hz))
    dt = min(model.min_deck_element() / speed, 1.0 / (STEPS_PER_PERIOD * f_top))
    sc = replace(sc, dt=dt)
    sel = {m: select(model, sc, method=m, on_time_step_limit="cap") for m in ("modal", "static-correction")}
    modes_all = solve_modes(model.system, _n_massive(model))
    return PreparedCase(case, model, sc, train_matrices(train).static_loads, sel, modes_all, f_top)


def _n_massive(model: StructureModel) -> int:
    row_mass = np.asarray(abs(model.system.M).sum(axis=1)).ravel()
    return int(np.count_nonzero(row_mass))


# --- variants ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Variant:
    """A reduced structure to run: family ("first-n", …), label and the model itself."""

    family: str
    label: str
    reduced: ReducedModel


def _first_n_grid(n_max: int, storeys: int, quick: bool) -> list[int]:
    base = [1, 2, 3, 6, 10, 16, 24, 32, 48, 64, 96]
    if quick:
        base = [1, 2, 3, 6, 12, 24, 48]
    grid = sorted({n for n in base + [storeys, storeys + 1] if n <= n_max} | {n_max})
    return grid


def variants(p: PreparedCase, *, quick: bool = False) -> list[Variant]:
    """Every reduced structure the study runs for case ``p`` (all within the case's time step)."""
    m = p.model
    modes = p.modes_all
    f = modes.frequencies_hz
    f_dt = 1.0 / (STEPS_PER_PERIOD * p.scenario.dt)
    usable = int(np.count_nonzero(f <= f_dt))
    band = p.selections["modal"].band
    f_en = band.filter_hz
    out: list[Variant] = []

    def modal(idx: np.ndarray) -> ReducedModel:
        return modal_reduction(m.system, m.deck, modes, np.asarray(idx, dtype=int), m.damping)

    for n in _first_n_grid(usable, p.case.storeys, quick):
        out.append(Variant("first-n", f"first {n}", modal(np.arange(n))))
    part = participation(m.mesh, m.system, modes)
    for share in (0.1,):
        idx = np.flatnonzero((part.deck_vertical >= share) & (f <= f_dt))
        if idx.size:
            out.append(Variant("deck-share", f"deck share >= {share}", modal(idx)))
    for label, lim in (("f <= f_EN", f_en), (f"f <= {KAPPA:.4g} f_EN", KAPPA * f_en)):
        idx = np.flatnonzero(f <= min(lim, f_dt))
        out.append(Variant("cut-off", label, modal(idx)))
    out.append(Variant("cut-off", f"first N+1 = {p.case.storeys + 1}", modal(np.arange(p.case.storeys + 1))))
    n_deck_nodes = m.deck.elements.size + 1
    for n_b in ((3,) if quick else (3, n_deck_nodes)):
        boundary = deck_boundary_dofs(m.deck, min(n_b, n_deck_nodes))
        red, _ = craig_bampton_up_to(m, boundary, f_en)
        if red.omega.max() / (2 * np.pi) <= f_dt:
            out.append(Variant("craig-bampton", f"CB {boundary.size} deck nodes + fixed ≤ f_EN", red))
    cases = StaticLoadCases(m, p.scenario)
    band_en = np.flatnonzero(f <= min(f_en, f_dt))
    first = np.arange(p.case.storeys + 1)
    static_variants = [("f <= f_EN", band_en, 10)] if quick else [
        ("f <= f_EN", band_en, 10), (f"first N+1 = {p.case.storeys + 1}", first, 10)]
    for label, idx, k in static_variants:
        red = static_correction(m, modal(idx), cases, k, max_frequency_hz=f_dt)
        out.append(Variant("static-correction", f"{label} + {red.n - idx.size} static", red))
    cms, _ = cms_variants(m, band, f_dt)  # component-mode synthesis beside the global modes
    out += [Variant(*v) for v in cms]
    for method, s in p.selections.items():
        out.append(Variant("rule", f"select({method})", s.reduced_model))
    return out




