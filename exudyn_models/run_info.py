"""What an Exudyn run reports besides the common metadata: `ExudynExtras` (`RunMetadata.extras`).

The solver's counters and timers, the contact component's record (`ContactInfo`) and the size
of the system; `fe_frame.run_metadata.RunMetadata.to_dict` writes them beside the common keys
of summary.json.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from exudyn_models.contact_models import ContactInfo

#: Exudyn's CPU timers kept with ``timers=True`` (`exudyn_timers`).
TIMERS = ("total", "factorization", "newtonIncrement", "integrationFormula", "ODE2RHS", "AERHS", "totalJacobian",
          "jacobianODE2", "jacobianAE", "massMatrix", "reactionForces", "python", "writeSolution", "overhead")


def exudyn_timers(timer: Any) -> dict[str, float]:  # noqa: ANN401 (Exudyn's solver timer object)
    """Exudyn's CPU-timer shares [s] of the last solve (empty unless the timers were on)."""
    return {k: float(getattr(timer, k)) for k in TIMERS} if timer.useTimer else {}


@dataclass(frozen=True)
class ExudynExtras:
    """The Exudyn back end's own metadata.

    Attributes
    ----------
    spectral_radius : float
        Generalised-α ρ∞.
    newton_iterations : int
        Newton iterations over the run (one per step when the Jacobian is renewed every step).
    solver_time_s : float
        Exudyn's own timer of the solve [s].
    exudyn_timers_s : dict of str -> float
        Exudyn's CPU-timer shares [s] (`exudyn_timers`; empty unless ``timers=True``).
    contact : ContactInfo
        The contact component's record.
    n_bodies : int
        Structure bodies (1, or one per substructure).
    n_unknowns : int
        Unknowns of the Newton system (ODE2 coordinates plus constraint equations).
    solve_wall_s, solve_cpu_s : float
        Wall-clock and CPU time of ``SolveDynamic`` [s].
    train_model : str
        How the train was built ("multibody" or "one-matrix": `exudyn_models.train_body`).
    """

    spectral_radius: float
    newton_iterations: int
    solver_time_s: float
    contact: ContactInfo
    n_bodies: int
    n_unknowns: int
    solve_wall_s: float
    solve_cpu_s: float
    exudyn_timers_s: dict[str, float] = field(default_factory=dict)
    train_model: str = "multibody"

    def to_dict(self) -> dict[str, Any]:
        return {"spectral_radius": self.spectral_radius, "newton_iterations": self.newton_iterations,
                "solver_time_s": self.solver_time_s, "exudyn_timers_s": dict(self.exudyn_timers_s),
                **self.contact.to_dict(), "n_bodies": self.n_bodies, "n_unknowns": self.n_unknowns,
                "solve_wall_s": self.solve_wall_s, "solve_cpu_s": self.solve_cpu_s, "train_model": self.train_model}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> ExudynExtras:
        return cls(float(values["spectral_radius"]), int(values["newton_iterations"]),
                   float(values["solver_time_s"]), ContactInfo.from_dict(values), int(values["n_bodies"]),
                   int(values["n_unknowns"]), float(values["solve_wall_s"]), float(values["solve_cpu_s"]),
                   {k: float(v) for k, v in values["exudyn_timers_s"].items()}, str(values["train_model"]))
