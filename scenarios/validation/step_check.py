"""Time-step convergence check: rerun at dt/2 and compare the peak values.

One implementation for the validation scripts (each study's peaks, `DEFAULT_TOLERANCE`) and for
``vsi run --verify-step`` (a passage's peaks, `passage_peaks`, `RUN_TOLERANCE`).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fe_frame.post.wheel_unloading import contact_summary
from fe_frame.results import Result

#: A study's peaks are taken as converged when halving dt changes none by more than this.
DEFAULT_TOLERANCE = 1e-3
#: ``vsi run --verify-step`` warns about every peak that halving dt changes by more than this [-]
#: (2 %: an engineering tolerance on a peak; the validation studies ask for 0.1 %).
RUN_TOLERANCE = 0.02


@dataclass(frozen=True)
class StepCheck:
    """Peaks at dt and at dt/2 and their relative changes.

    Attributes
    ----------
    dt : float
        The study's step [s].
    changes : dict[str, float]
        |p(dt/2) − p(dt)| / |p(dt/2)| for every peak [-].
    tolerance : float
        Bound for "converged" [-].
    """

    dt: float
    changes: dict[str, float]
    tolerance: float = DEFAULT_TOLERANCE
    #: The peaks at dt and at dt/2 (kept by `check_step`; empty for a check built from the changes alone).
    coarse: dict[str, float] = field(default_factory=dict)
    fine: dict[str, float] = field(default_factory=dict)

    @property
    def worst(self) -> tuple[str, float]:
        """The peak that changed most and its relative change."""
        name = max(self.changes, key=self.changes.get)
        return name, self.changes[name]

    @property
    def converged(self) -> bool:
        return all(v < self.tolerance for v in self.changes.values())

    def beyond(self) -> list[tuple[str, float]]:
        """The peaks that changed by the tolerance or more, largest change first."""
        return sorted(((k, v) for k, v in self.changes.items() if not v < self.tolerance), key=lambda kv: -kv[1])

    def record(self) -> dict:
        """JSON-ready: dt, changes, worst, converged."""
        name, value = self.worst
        finite = {k: (v if math.isfinite(v) else None) for k, v in self.changes.items()}  # JSON has no infinity
        out = {"dt_s": self.dt, "dt_half_s": self.dt / 2, "relative_changes": finite,
               "worst": {"peak": name, "relative_change": finite[name]}, "tolerance": self.tolerance,
               "converged": self.converged}
        if self.coarse:
            out.update({"peaks_dt": self.coarse, "peaks_dt_half": self.fine})
        return out

    def summary(self) -> str:
        name, value = self.worst
        verdict = "converged" if self.converged else "NOT converged"
        change = (f"by at most {100 * value:.3f} % ({name})" if math.isfinite(value) else
                  f"most in {name}, which is zero at dt/2 only")
        return f"dt check: halving dt = {self.dt:.4g} s changes the peaks {change}; {verdict} " \
               f"(tolerance {100 * self.tolerance:.2f} %)"


def relative_changes(coarse: Mapping[str, float], fine: Mapping[str, float]) -> dict[str, float]:
    """|fine − coarse| / |fine| for the keys of ``coarse`` (both hold the same peaks); a peak zero at dt/2
    changed by 0 if it is zero at dt too, else by infinity (it appears at dt only)."""
    missing = set(coarse) - set(fine)
    if missing:
        raise KeyError(f"peaks missing from the dt/2 run: {sorted(missing)}")
    return {k: abs(fine[k] - coarse[k]) / abs(fine[k]) if fine[k] != 0 else (math.inf if coarse[k] else 0.0)
            for k in coarse}


def check_step(peaks_at: Callable[[float], Mapping[str, float]], dt: float, coarse: Mapping[str, float] | None = None,
               *, tolerance: float = DEFAULT_TOLERANCE) -> StepCheck:
    """Run ``peaks_at(dt / 2)`` and compare with ``coarse`` (= ``peaks_at(dt)``, computed if None)."""
    if coarse is None:
        coarse = peaks_at(dt)
    fine = peaks_at(dt / 2)
    return StepCheck(dt, relative_changes(coarse, fine), tolerance, dict(coarse), dict(fine))


#: The name of the largest landing force among `passage_peaks` (0 N without a flight).
LANDING = "wheels.max_landing_force"


def passage_peaks(result: Result, static_loads: np.ndarray, exponent: float = 1.0) -> dict[str, float]:
    """The peaks of one passage that ``vsi run --verify-step`` compares.

    Every channel's (`fe_frame.results.Result.peaks`: max |value|, contact-force max and min), the
    deck accelerations filtered at f_EN ("<point>.acceleration ≤ f_EN"), the largest wheel
    unloading ΔQ/Q₀ and the largest landing force (`LANDING`, 0 N without a flight) of the wheels
    with ``static_loads`` (n_w,) [N] (`fe_frame.post.wheel_unloading.contact_summary`, ``exponent``
    of the contact law).
    """
    peaks = dict(result.peaks())
    plaus = result.metadata.plausibility if result.metadata is not None else None
    if plaus is not None:
        peaks.update({f"{k} ≤ f_EN": v for k, v in plaus.filtered_peaks.items()})
    if len(result.wheel_names):
        s = contact_summary(result, static_loads, exponent)
        peaks["wheels.max_unloading"] = float(s["max_unloading"])
        peaks[LANDING] = float(s["max_landing_force_N"] or 0.0)
    return peaks


def print_step_check_and_plots(out: Mapping[str, Any]) -> None:
    """Print a validation run's dt-halving check (if it ran) and the plots it wrote."""
    if "dt_check" in out:
        d = out["dt_check"]
        print(f"  dt check: halving dt = {d['dt_s']:.4g} s changes the peaks by at most "
              f"{100 * d['worst']['relative_change']:.4f} % ({d['worst']['peak']}); converged: {d['converged']}")
    for path in out["plots"]:
        print(f"  wrote {path}")


def validation_parser(description: str, default_out: str) -> argparse.ArgumentParser:
    """The options every validation script shares: --out, --element-size, --dt, --no-dt-check."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--out", default=default_out, help="directory for the PNGs")
    ap.add_argument("--element-size", type=float, default=0.5, help="beam element length [m]")
    ap.add_argument("--dt", type=float, default=1e-3, help="time step [s]")
    ap.add_argument("--no-dt-check", action="store_true", help="skip the rerun at dt/2")
    return ap
