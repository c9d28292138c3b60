"""Time-step convergence check of a study: rerun at dt/2 and compare the peak values."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

#: A study's peaks are taken as converged when halving dt changes none by more than this.
DEFAULT_TOLERANCE = 1e-3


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

    @property
    def worst(self) -> tuple[str, float]:
        """The peak that changed most and its relative change."""
        name = max(self.changes, key=self.changes.get)
        return name, self.changes[name]

    @property
    def converged(self) -> bool:
        return all(v < self.tolerance for v in self.changes.values())

    def record(self) -> dict:
        """JSON-ready: dt, changes, worst, converged."""
        name, value = self.worst
        return {"dt_s": self.dt, "dt_half_s": self.dt / 2, "relative_changes": self.changes,
                "worst": {"peak": name, "relative_change": value}, "tolerance": self.tolerance,
                "converged": self.converged}

    def summary(self) -> str:
        name, value = self.worst
        verdict = "converged" if self.converged else "NOT converged"
        return (f"dt check: halving dt = {self.dt:.4g} s changes the peaks by at most {100 * value:.3f} % "
                f"({name}); {verdict} (tolerance {100 * self.tolerance:.2f} %)")


def relative_changes(coarse: Mapping[str, float], fine: Mapping[str, float]) -> dict[str, float]:
    """|fine − coarse| / |fine| for the keys of ``coarse`` (both hold the same peaks)."""
    missing = set(coarse) - set(fine)
    if missing:
        raise KeyError(f"peaks missing from the dt/2 run: {sorted(missing)}")
    return {k: abs(fine[k] - coarse[k]) / abs(fine[k]) if fine[k] != 0 else abs(coarse[k]) for k in coarse}


def check_step(peaks_at: Callable[[float], Mapping[str, float]], dt: float, coarse: Mapping[str, float] | None = None,
               *, tolerance: float = DEFAULT_TOLERANCE) -> StepCheck:
    """Run ``peaks_at(dt / 2)`` and compare with ``coarse`` (= ``peaks_at(dt)``, computed if None)."""
    if coarse is None:
        coarse = peaks_at(dt)
    return StepCheck(dt, relative_changes(coarse, peaks_at(dt / 2)), tolerance)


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
