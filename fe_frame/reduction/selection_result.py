"""What the automatic mode selection returns: the frequency band it kept (`Band`) and the
chosen reduced structure with its rule and error estimate (`ModeSelection`); the rule itself
is `fe_frame.reduction.mode_selection`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.run_metadata import ModeSelectionInfo
from fe_frame.scenario import STEPS_PER_PERIOD

#: The ways `fe_frame.reduction.mode_selection.select` can close the static residual.
Method = Literal["modal", "static-correction", "craig-bampton"]


@dataclass(frozen=True)
class Band:
    """The frequencies the rule looked at [Hz].

    Attributes
    ----------
    filter_hz : float
        f_EN = max(30, 1.5·f₁, f₃) of the deck.
    dominant_hz : float
        The mode with the largest static deck contribution under the train.
    dominant_mode : int
        Its 1-based number.
    axle_hz : float
        V / shortest axle spacing (0 for a single axle).
    element_hz : float
        V / shortest deck element.
    cutoff_hz : float
        f_cut of step 1.
    time_step_hz : float
        1/(10·dt): the highest frequency the scenario's step resolves.
    """

    filter_hz: float
    dominant_hz: float
    dominant_mode: int
    axle_hz: float
    element_hz: float
    cutoff_hz: float
    time_step_hz: float


@dataclass(frozen=True)
class ModeSelection:
    """A reduced structure chosen for a scenario.

    Attributes
    ----------
    reduced_model : ReducedModel
    n_modes : int
        Number of reduced coordinates r (normal modes, plus static vectors or boundary DOFs).
    rule : str
        What was kept and why, in one line.
    estimated_error : float
        max(static residual, filter leakage) [-]; see the module notes.
    method : {"modal", "static-correction", "craig-bampton"}
    mode_numbers : ndarray of int
        1-based numbers of the normal modes in the basis (fixed-interface modes for CB).
    n_extra : int
        Static residual vectors ("static-correction") or boundary DOFs ("craig-bampton"); 0 for "modal".
    band : Band
    static_residual : float
        ε_s [-].
    filter_leakage : float
        Filter gain at the lowest normal mode left out [-] (0 if none is left out).
    limited_by_time_step : bool
        True if the scenario's dt kept the rule from reaching its band or tolerance.
    """

    reduced_model: ReducedModel
    n_modes: int
    rule: str
    estimated_error: float
    method: str
    mode_numbers: np.ndarray
    n_extra: int
    band: Band
    static_residual: float
    filter_leakage: float
    limited_by_time_step: bool

    @property
    def max_frequency_hz(self) -> float:
        """Highest frequency of the reduced model [Hz]."""
        return float(self.reduced_model.omega.max() / (2 * np.pi))

    @property
    def max_time_step(self) -> float:
        """Largest dt the reduced model admits, 1/(10·`max_frequency_hz`) [s]."""
        return 1.0 / (STEPS_PER_PERIOD * self.max_frequency_hz)

    def info(self) -> ModeSelectionInfo:
        """What a run's metadata keeps of the choice: the rule, its error estimate, the time-step cap."""
        return ModeSelectionInfo(self.rule, float(self.estimated_error), bool(self.limited_by_time_step))
