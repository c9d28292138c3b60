"""The free vibration of the whole structure as a rail that moves under the wheels.

A moving window carries part of the structure's motion; the rest, the free vibration of the whole
component-mode model (`fe_frame.reduction.free_vibration`), is known ahead of each segment. The
train feels it as a rail that moves: under contact wheel i the rail is w_B(x_i(t), t), the free
vibration's deflection there, added to the contact's offsets
(`exudyn_models.contact.ConstraintContact.prescribe_offsets`),
and where a wheel crosses a rail-piece joint (the deck ends, re-seated nodes) its re-seat moves the
wheel by the jumps of w_B's height, slope and curvature as well (`exudyn_models.reseat.Reseater.moving_rail`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from exudyn_models.deck_rows import DeckRows
from exudyn_models.reseat import Reseater
from fe_frame.reduction.component_modes import ComponentModes
from fe_frame.reduction.free_vibration import FreeVibration
from fe_frame.scenario import Scenario
from fe_frame.vehicles.wheel_kinematics import WheelKinematics


class FreeRail:
    """The deck under the wheels moved by ``free``, the free vibration of ``cms`` (module notes).

    Parameters
    ----------
    cms : ComponentModes
        The whole component-mode model; each deck element's rows act on its component's coordinates.
    scenario : Scenario
        Its train's motion and step.
    free : FreeVibration
        Of ``cms.reduced``.
    """

    def __init__(self, cms: ComponentModes, scenario: Scenario, free: FreeVibration) -> None:
        coords = [cms.components[c].coords for c in cms.deck_component]
        element_coords = np.full((len(coords), max(c.size for c in coords)), -1, dtype=int)
        for e, c in enumerate(coords):
            element_coords[e, : c.size] = c
        self.rows = DeckRows(cms.reduced, element_coords)
        self.free, self.dt = free, float(scenario.dt)
        self._reseater = Reseater(self.rows, None, np.zeros(0))  # its deck part: the free vibration's rail
        self._reseater.reset(scenario.motion, scenario.dt)

    def offsets(self, wheels: WheelKinematics, start: int, eta: np.ndarray) -> np.ndarray:
        """w_B [m] under ``wheels`` at steps ``start`` … ``start`` + m − 1 from the free vibration's modal
        displacements ``eta`` (n_modes, m) there; shape (m, n_wheels), zero off the deck."""
        block = wheels.block((start + np.arange(eta.shape[1])) * self.dt, derivatives=0)
        table = np.zeros((eta.shape[1], block.x.shape[1]))
        if block.step.size:
            weights = self.rows.values(block.points)  # (p, n_loc)
            coords = self.rows.element_coords[block.points.element]
            used, pos = np.unique(np.where(coords < 0, 0, coords), return_inverse=True)
            q_b = self.free.modes[used] @ eta  # (n_used, m): only the coordinates under the wheels
            values = q_b[pos.reshape(coords.shape), block.step[:, None]]
            table[block.step, block.wheel] = np.sum(np.where(coords < 0, 0.0, weights * values), axis=1)
        return table

    def deck_part(self, start: int, modal: np.ndarray) -> Callable[[np.ndarray, np.ndarray, float], np.ndarray]:
        """(x, branch, t) -> (4, n): w_B's motion on rail piece ``branch`` at x and time t, as
        `exudyn_models.reseat.Reseater.deck_part`, from the modal histories ``modal`` (3, n_modes, m) of steps
        ``start`` … ``start`` + m − 1."""
        modes, dt = self.free.modes, self.dt

        def part(x: np.ndarray, branch: np.ndarray, t: float) -> np.ndarray:
            q = modes @ modal[:, :, int(round(t / dt)) - start].T  # (r, 3): q, q̇, q̈ of the free vibration
            return self._reseater.deck_part(x, branch, (q[:, 0], q[:, 1], q[:, 2]), t=t)

        return part
