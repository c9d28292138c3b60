"""What a run reports about itself: `RunMetadata`, the typed metadata every back end fills.

Every back end returns a `fe_frame.results.Result` whose ``metadata`` is a `RunMetadata`: the
fields every back end fills (the back end and its structure model, the integrator, dt, speed,
DOF counts, steps, wall time, the contact law), how a reduced back end chose its modes
(`ModeSelectionInfo`), the plausibility of the finished run (`Plausibility`,
`fe_frame.post.plausibility.assess`), and the back end's own counters in ``extras``: a frozen
dataclass of that back end implementing `BackendExtras` (`fe_frame.solver.reference.ReferenceExtras`,
`fe_frame.solver.moving_load_run.ModalExtras`, `exudyn_models.run_info.ExudynExtras`).

`RunMetadata.to_dict` is the ``metadata`` table of ``summary.json``: one flat table, the back
end's own keys beside the common ones; `RunMetadata.from_dict` reads it back.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

#: What summary.json and the console say to read.
READ_FILTERED = ("read the filtered deck accelerations: EN 1990 A2.4.4.2.1 limits (3.5 m/s² ballasted, 5 m/s² "
                 "direct fastening) apply to the deck acceleration up to f_EN; the raw peak includes modes above "
                 "it (for the full FE model, undamped high modes at the step's Nyquist rate)")


@dataclass(frozen=True)
class Plausibility:
    """What `fe_frame.post.plausibility.assess` found about a finished run.

    Attributes
    ----------
    cutoff_hz : float or None
        f_EN [Hz]; None when fewer than three deck modes were computed.
    filtered_peaks : dict of str -> float
        Max |acceleration| of each output point low-passed at f_EN [m/s²] ("<point>.acceleration").
    warnings : list of str
        One sentence per implausible result or unresolved input.
    fatal : list of str
        Results no linear model can mean (deflection beyond the span itself): the run fails, so a
        finished run's metadata never holds any (they are not written to summary.json).
    notes : list of str
        What is worth knowing but not wrong (a filtered peak above the raw one, and why).
    """

    cutoff_hz: float | None
    filtered_peaks: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    fatal: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {"acceleration_cutoff_hz": self.cutoff_hz, "acceleration_filtered_peaks": self.filtered_peaks,
                "read": READ_FILTERED, "warnings": self.warnings, "notes": self.notes}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Plausibility:
        return cls(d["acceleration_cutoff_hz"], dict(d["acceleration_filtered_peaks"]), list(d["warnings"]),
                   notes=list(d.get("notes", [])))


@dataclass(frozen=True)
class ModeSelectionInfo:
    """How a reduced back end chose its structure (`fe_frame.reduction.selection_result.ModeSelection.info`).

    Attributes
    ----------
    rule : str
        The rule in words (e.g. "scenario.n_modes = 5", or the automatic rule with its f_cut).
    estimated_error : float or None
        The largest estimated error of the passage's peaks [-] (the worst of ``estimates``, or of
        the static residual where no per-quantity estimate was made); None when not estimated.
    limited_by_time_step : bool or None
        True when dt capped the modes below what the rule wanted; None when the modes were given.
    method : str or None
        The reduction method ("modal", "static-correction", "craig-bampton", "cms").
    estimates : dict of str -> float
        Per quantity (`fe_frame.reduction.truncation.QUANTITIES`), the estimated error (its bound)
        relative to that quantity's largest peak over the output points [-]; NaN where the passage
        has no such quantity.
    likely : dict of str -> float
        Per quantity, the likely error (the peak change in the decoupled passage), relative [-].
    tolerance : float or None
        The target of every estimate [-].
    n_coordinates : int or None
        Reduced coordinates kept.
    max_frequency_hz : float or None
        Highest frequency the time step must resolve in the kept structure [Hz].
    wanted_frequency_hz : float or None
        Highest frequency the rule wanted before the time step capped it [Hz] (None: not capped).
    max_time_step_s : float or None
        Largest dt the kept structure admits, 1/(10 · ``max_frequency_hz``) [s].
    alternatives : dict of str -> float
        Other methods the rule tried and set aside, with their worst estimated error [-].
    """

    rule: str
    estimated_error: float | None = None
    limited_by_time_step: bool | None = None
    method: str | None = None
    estimates: dict[str, float] = field(default_factory=dict)
    likely: dict[str, float] = field(default_factory=dict)
    tolerance: float | None = None
    n_coordinates: int | None = None
    max_frequency_hz: float | None = None
    wanted_frequency_hz: float | None = None
    max_time_step_s: float | None = None
    alternatives: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        # summary.json has no NaN: a quantity the passage lacks is written null and read back as NaN.
        for name in ("estimates", "likely"):
            object.__setattr__(self, name, {q: float("nan") if v is None else float(v)
                                            for q, v in dict(getattr(self, name)).items()})

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"mode_selection_rule": self.rule}
        for key, attr in _MODE_KEYS.items():
            value = getattr(self, attr)
            if attr in ("estimates", "likely"):
                if value:
                    out[key] = {q: None if math.isnan(v) else v for q, v in value.items()}
            elif attr == "alternatives":
                if value:
                    out[key] = dict(value)
            elif attr != "rule" and value is not None:
                out[key] = value
        return out


@runtime_checkable
class BackendExtras(Protocol):
    """A back end's own entries of the metadata: a frozen dataclass with these two methods."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready entries for summary.json (keys distinct from `RunMetadata`'s own)."""
        ...

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> BackendExtras:
        """The extras from the entries `to_dict` wrote."""
        ...


@dataclass(frozen=True)
class UntypedExtras:
    """The extras of a summary read without naming its back end's type: the entries as written."""

    values: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return dict(self.values)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> UntypedExtras:
        return cls(dict(values))


#: summary.json keys of the fields every back end fills (`RunMetadata`), in the order written.
_HEAD = ("backend", "integrator", "scenario", "dt_s", "speed_m_s", "n_structure_dofs", "n_vehicle_dofs",
         "n_wheels", "n_steps")
_TAIL = ("contact_model", "wall_time_s")
_MODE_KEYS = {"mode_selection_rule": "rule", "mode_selection_estimated_error": "estimated_error",
              "mode_selection_limited_by_time_step": "limited_by_time_step", "mode_selection_method": "method",
              "mode_selection_estimates": "estimates", "mode_selection_likely_errors": "likely",
              "mode_selection_tolerance": "tolerance",
              "mode_selection_n_coordinates": "n_coordinates", "mode_selection_max_frequency_hz": "max_frequency_hz",
              "mode_selection_wanted_frequency_hz": "wanted_frequency_hz",
              "mode_selection_max_time_step_s": "max_time_step_s", "mode_selection_alternatives": "alternatives"}


@dataclass(frozen=True)
class RunMetadata:
    """The metadata of one run (module docstring).

    Attributes
    ----------
    backend : str
        The back end and its structure model, e.g. "reference", "reference-reduced-modal-5",
        "exudyn-modal-20", "modal-5".
    scenario : str
        The scenario's name.
    integrator : str
        "newmark" or "wilson" (reference), "generalized-alpha" (Exudyn), "modal-recursion" (modal).
    dt_s : float
        Time step [s].
    speed_m_s : float
        Train speed [m/s].
    n_structure_dofs, n_vehicle_dofs, n_wheels : int
        Structure coordinates integrated (free FE DOFs, or reduced coordinates), free vehicle
        DOFs, wheels and axles.
    n_steps : int
        Time steps run.
    wall_time_s : float
        Wall-clock time of the run [s].
    contact_model : str
        The wheel–rail contact law's name (`fe_frame.track.contact_law.CONTACT_LAWS`).
    mode_selection : ModeSelectionInfo or None
        How the modes were chosen (reduced back ends that chose them).
    plausibility : Plausibility or None
        The finished run's check (`fe_frame.backend.finish`); None before it.
    extras : BackendExtras or None
        The back end's own entries.
    """

    backend: str
    scenario: str
    integrator: str
    dt_s: float
    speed_m_s: float
    n_structure_dofs: int
    n_vehicle_dofs: int
    n_wheels: int
    n_steps: int
    wall_time_s: float
    contact_model: str
    mode_selection: ModeSelectionInfo | None = None
    plausibility: Plausibility | None = None
    extras: BackendExtras | None = None

    def with_plausibility(self, plausibility: Plausibility) -> RunMetadata:
        """A copy carrying ``plausibility``."""
        return dataclasses.replace(self, plausibility=plausibility)

    def to_dict(self) -> dict[str, Any]:
        """The summary.json ``metadata`` table (module docstring)."""
        out: dict[str, Any] = {k: getattr(self, k) for k in _HEAD}
        extra = {} if self.extras is None else self.extras.to_dict()
        clash = sorted(set(extra) & (set(_HEAD) | set(_TAIL) | set(_MODE_KEYS) | {"plausibility"}))
        if clash:
            raise ValueError(f"{type(self.extras).__name__} repeats the metadata key {clash[0]!r}")
        out.update(extra)
        out.update({k: getattr(self, k) for k in _TAIL})
        if self.mode_selection is not None:
            out.update(self.mode_selection.to_dict())
        if self.plausibility is not None:
            out["plausibility"] = self.plausibility.to_dict()
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], extras: type[BackendExtras] | None = None) -> RunMetadata:
        """Read `to_dict`'s table back; the back end's own keys go to ``extras`` (`UntypedExtras` if None)."""
        missing = [k for k in _HEAD + _TAIL if k not in d]
        if missing:
            raise ValueError(f"metadata has no {missing[0]!r} (keys: {', '.join(d)})")
        mode = {attr: d[k] for k, attr in _MODE_KEYS.items() if k in d}
        rest = {k: v for k, v in d.items() if k not in _HEAD + _TAIL and k not in _MODE_KEYS and k != "plausibility"}
        return cls(**{k: d[k] for k in _HEAD + _TAIL},
                   mode_selection=ModeSelectionInfo(**mode) if mode else None,
                   plausibility=Plausibility.from_dict(d["plausibility"]) if "plausibility" in d else None,
                   extras=(extras or UntypedExtras).from_dict(rest) if rest or extras is not None else None)
