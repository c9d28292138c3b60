"""What the automatic mode selection returns: the frequency band it kept (`Band`), the estimated
error of each quantity (`ErrorEstimate`, made by `fe_frame.reduction.truncation`) and the chosen
reduced structure with its rule and estimates (`ModeSelection`); the rule itself is
`fe_frame.reduction.mode_selection`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.reduction.component_modes import ComponentModes
from fe_frame.run_metadata import ModeSelectionInfo
from fe_frame.scenario import STEPS_PER_PERIOD

#: The ways `fe_frame.reduction.mode_selection.select` can reduce a structure ("modal": normal modes,
#: the scenario file's "modes").
Method = Literal["modal", "static-correction", "craig-bampton", "cms"]


@dataclass(frozen=True)
class ErrorEstimate:
    """The estimated truncation error of one quantity's peaks.

    Attributes
    ----------
    quantity : str
        One of `QUANTITIES`.
    error : float
        The bound: the largest value of the response the basis misses, over the output points (wheels,
        car bodies) and the passage, which bounds the change of every peak [m, m/s², N].
    peak : float
        The quantity's largest peak over the output points in the decoupled passage [same unit];
        NaN when the passage has no such quantity.
    likely : float
        The change of the peaks themselves in the decoupled passage (largest over the points) [same
        unit]: the likely error, at most ``error``.
    """

    quantity: str
    error: float
    peak: float
    likely: float = float("nan")

    @property
    def relative(self) -> float:
        """``error`` / ``peak`` [-]: what the rule holds to its tolerance; NaN when the quantity does not exist."""
        return float(self.error / self.peak) if np.isfinite(self.peak) and self.peak > 0 else float("nan")

    @property
    def likely_relative(self) -> float:
        """``likely`` / ``peak`` [-]."""
        return float(self.likely / self.peak) if np.isfinite(self.peak) and self.peak > 0 else float("nan")


def worst_relative(estimates: dict[str, ErrorEstimate]) -> float:
    """The largest finite relative estimate [-] (0 when none is finite)."""
    vals = [e.relative for e in estimates.values() if np.isfinite(e.relative)]
    return max(vals) if vals else 0.0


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
        The worst of ``estimates`` [-]; where no per-quantity estimate was made, max(static residual,
        filter leakage) (`fe_frame.reduction.mode_selection` module notes).
    method : {"modal", "static-correction", "craig-bampton", "cms"}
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
    estimates : dict of str -> ErrorEstimate
        The estimated error of each quantity (`fe_frame.reduction.truncation`); empty if not estimated.
    tolerance : float
        The target of every estimate [-].
    component_modes : ComponentModes or None
        The substructures of a "cms" selection (the Exudyn back end builds one body per substructure).
    wanted_frequency_hz : float or None
        What the rule wanted to resolve before the time step capped it [Hz] (None: not capped).
    alternatives : dict of str -> float
        Methods the rule tried and set aside, with their worst estimated error [-].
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
    estimates: dict[str, ErrorEstimate] = field(default_factory=dict)
    tolerance: float = 0.005
    component_modes: ComponentModes | None = None
    wanted_frequency_hz: float | None = None
    alternatives: dict[str, float] = field(default_factory=dict)

    @property
    def max_frequency_hz(self) -> float:
        """Highest frequency of the reduced model [Hz] (its static shapes included)."""
        return float(self.reduced_model.omega.max() / (2 * np.pi))

    @property
    def step_frequency_hz(self) -> float:
        """Highest frequency the time step must resolve [Hz] (`ReducedModel.step_frequency_hz`)."""
        return self.reduced_model.step_frequency_hz

    @property
    def max_time_step(self) -> float:
        """Largest dt the reduced model admits, 1/(10·`step_frequency_hz`) [s]."""
        return 1.0 / (STEPS_PER_PERIOD * self.step_frequency_hz)

    @property
    def within_tolerance(self) -> bool:
        """Every estimate within ``tolerance`` (True when nothing was estimated and the static residual is)."""
        return bool(self.estimated_error <= self.tolerance)

    def relative_estimates(self) -> dict[str, float]:
        """Quantity → estimated error relative to its largest peak [-] (NaN where the passage lacks it)."""
        return {q: e.relative for q, e in self.estimates.items()}

    def info(self) -> ModeSelectionInfo:
        """What a run's metadata keeps of the choice: the rule, its estimates, the time step it needs."""
        return ModeSelectionInfo(
            self.rule, float(self.estimated_error), bool(self.limited_by_time_step), method=self.method,
            estimates=self.relative_estimates(), likely={q: e.likely_relative for q, e in self.estimates.items()},
            tolerance=float(self.tolerance), n_coordinates=int(self.n_modes),
            max_frequency_hz=float(self.step_frequency_hz), wanted_frequency_hz=self.wanted_frequency_hz,
            max_time_step_s=float(self.max_time_step), alternatives=dict(self.alternatives))

