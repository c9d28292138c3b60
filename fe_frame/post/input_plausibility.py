"""What a run's inputs leave unresolved or out of proportion, in sentences with the numbers.

Part of the plausibility check of every run (`fe_frame.post.plausibility.assess`): each function
returns the warnings it finds (an empty list when there is nothing to say).

* `unresolved_deck_modes`: deck modes below f_EN that the step resolves with fewer than
  `fe_frame.scenario.STEPS_PER_PERIOD` steps per period (the reduced back ends refuse such a mode
  among the modes they keep; the full FE model of the reference integrates it without a word);
* `unresolved_vehicle_modes`: vehicle modes on a rigid track (the bodies on their suspensions, the
  wheels held) above what the step resolves (a pitch inertia of 1e-6 kg·m² puts a bogie's pitch
  at 10⁵ Hz, and its accelerations at 10⁷ rad/s² are then the integrator's, not the vehicle's);
* `kept_deck_modes`: a reduced basis of normal modes none of which moves the deck vertically (one
  sway mode kept: the deck deflection is zero);
* `vehicles_heavier_than_deck`: vehicles weighing more per metre than `MASS_RATIO` times the deck
  (a deck of 1e-3 kg/m: its modes are those of a massless beam, its response the wheels' masses on
  its stiffness).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from fe_frame.codes.en1990 import DECK_MODE_SHARE
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario
from fe_frame.vehicles.train import TrainMatrices

#: Vehicles heavier per metre than this multiple of the deck are not a train on a bridge [-]
#: (passenger trains weigh 0.1–0.3 × the deck per metre, heavy freight on a light steel deck ≈ 1.6).
MASS_RATIO = 3.0


def resolved_hz(dt: float) -> float:
    """The highest frequency [Hz] a step dt [s] resolves: 1/(`STEPS_PER_PERIOD`·dt)."""
    return 1.0 / (STEPS_PER_PERIOD * dt)


def unresolved_deck_modes(frequencies_hz: np.ndarray, deck_share: np.ndarray, f_en: float | None,
                          dt: float) -> list[str]:
    """A warning if deck modes (share ≥ `DECK_MODE_SHARE`) at or below ``f_en`` [Hz] lie above `resolved_hz`."""
    if f_en is None:
        return []
    f = np.asarray(frequencies_hz, dtype=float)
    deck = np.flatnonzero((np.asarray(deck_share) >= DECK_MODE_SHARE) & (f <= f_en))
    late = deck[f[deck] > resolved_hz(dt)]
    if not late.size:
        return []
    listed = ", ".join(f"mode {k + 1} ({f[k]:.4g} Hz)" for k in late[:4]) + (" ..." if late.size > 4 else "")
    return [f"dt = {dt:g} s resolves modes up to 1/({STEPS_PER_PERIOD}·dt) = {resolved_hz(dt):.3g} Hz, but "
            f"{late.size} of the {deck.size} computed deck modes up to f_EN = {f_en:.3g} Hz lie above: {listed}; "
            f"deflections and deck accelerations miss them: use dt <= {1.0 / (STEPS_PER_PERIOD * f[late[-1]]):.2g} s"]


def vehicle_modes(train: TrainMatrices) -> tuple[np.ndarray, list[str]]:
    """Natural frequencies [Hz] of the vehicle bodies on a rigid track (wheels held), and each mode's
    largest DOF name; empty when the train has no bodies or a massless one."""
    if train.n_z == 0:
        return np.zeros(0), []
    M, K = np.asarray(train.Mzz), np.asarray(train.Kzz)
    if np.any(np.diag(M) <= 0.0):
        return np.zeros(0), []
    w2, shapes = sla.eigh(K, M)
    f = np.sqrt(np.maximum(w2, 0.0)) / (2.0 * np.pi)
    return f, [train.z_names[int(np.argmax(np.abs(v)))] for v in shapes.T]


def unresolved_vehicle_modes(train: TrainMatrices, dt: float) -> list[str]:
    """A warning naming the highest vehicle mode, and the DOF it moves, when it lies above `resolved_hz`."""
    f, dofs = vehicle_modes(train)
    late = np.flatnonzero(f > resolved_hz(dt))
    if not late.size:
        return []
    k = int(late[-1])
    i = train.z_names.index(dofs[k])
    what = (f"mass {train.Mzz[i, i]:.3g} kg" if train.z_is_translation[i] else f"inertia {train.Mzz[i, i]:.3g} kg·m²")
    return [f"{late.size} vehicle mode(s) on a rigid track lie above the {resolved_hz(dt):.3g} Hz that dt = {dt:g} s "
            f"resolves, the highest at {f[k]:.3g} Hz moving {dofs[k]} ({what}): the accelerations of that body are "
            f"the integrator's; check the vehicle's masses and inertias, or use dt <= "
            f"{1.0 / (STEPS_PER_PERIOD * f[k]):.2g} s"]


def kept_deck_modes(reduced: ReducedModel | None, frequencies_hz: np.ndarray, deck_share: np.ndarray) -> list[str]:
    """A warning when a reduced basis of normal modes holds no deck mode (share ≥ `DECK_MODE_SHARE`)."""
    if reduced is None or reduced.kind != "modal" or not reduced.mode_numbers.size:
        return []
    kept = np.asarray(reduced.mode_numbers, dtype=int) - 1
    share = np.asarray(deck_share, dtype=float)
    if np.any(kept >= share.size) or np.any(share[kept] >= DECK_MODE_SHARE):
        return []
    deck = np.flatnonzero(share >= DECK_MODE_SHARE)
    f = np.asarray(frequencies_hz, dtype=float)
    listed = ", ".join(f"mode {k + 1} ({f[k]:.3g} Hz, deck share {share[k]:.3f})" for k in kept[:4])
    first = (f"; the first deck mode is mode {deck[0] + 1} ({f[deck[0]]:.3g} Hz): keep at least {deck[0] + 1} modes"
             if deck.size else "")
    return [f"none of the {kept.size} mode(s) kept moves the deck vertically ({listed}; a deck mode has a vertical "
            f"deck share >= {DECK_MODE_SHARE}): the deck's vertical response is missing{first}"]


def _deck_mass_per_length(model: StructureModel) -> float:
    mesh = model.mesh
    deck = np.asarray(mesh.deck_elements, dtype=int)
    mass = sum(mesh.element_section(int(e)).mass_per_length * mesh.element_length(int(e)) for e in deck)
    return float(mass / model.deck.length)


def vehicles_heavier_than_deck(scenario: Scenario, train: TrainMatrices, model: StructureModel) -> list[str]:
    """A warning when the vehicles weigh more per metre of train than `MASS_RATIO` × the deck per metre.

    The vehicles' mass is that of their bodies' translations and their wheels; per metre of the
    train's length, or of the deck when the train is shorter than it (one vehicle on a long deck).
    """
    mass = float(np.sum(np.diag(train.Mzz)[np.asarray(train.z_is_translation, dtype=bool)]) + np.sum(train.m_w))
    if mass <= 0.0:
        return []
    length = max(float(scenario.train.length), model.deck.length)
    per_m, deck = mass / length, _deck_mass_per_length(model)
    if per_m <= MASS_RATIO * deck:
        return []
    return [f"the vehicles weigh {per_m:.3g} kg per metre ({mass:.4g} kg over {length:.4g} m) against "
            f"{deck:.3g} kg/m of deck: {per_m / deck:.3g} × the deck, beyond {MASS_RATIO:g} ×; the structure's modes "
            "are not a bridge's and its response is the wheels' masses on its stiffness: check the deck's mass "
            "per length"]

