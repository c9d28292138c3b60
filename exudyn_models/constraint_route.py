"""How the wheel–rail constraint rows reach Exudyn: the "scaling" or the "user-function" route, and the "auto" choice.

The routes themselves are `exudyn_models.contact.ConstraintContact`'s (its module notes).
"""

from __future__ import annotations

from typing import Literal

from exudyn_models.modal_body import StructureBodies

#: "auto" picks "scaling" for one body while n_c·r² (wheels × coordinates²) stays below this,
#: else "user-function". Exudyn's reaction forces of ``scalingMarker0`` cost O(n_c·r²), the user
#: functions a few Python calls per Newton iteration. Measured (µs per step, scaling / user
#: function): 4 wheels, r = 5: 11.2 / 23.0; 20 wheels, r = 5: 55.5 / 66.5; 4 wheels, r = 25:
#: 36.5 / 49.0; 20 wheels, r = 25: 130 / 109; 20 wheels, r = 40: 186 / 118.
SCALING_MAX_WORK = 6000


ConstraintMode = Literal["auto", "scaling", "user-function"]
CONSTRAINT_MODES: tuple[str, ...] = ("auto", "scaling", "user-function")


def resolve_constraint(structure: StructureBodies, constraint: ConstraintMode, n_c: int) -> str:
    """The constraint route for ``structure``: "scaling" or "user-function" ("auto" picks by size).

    Several bodies: "scaling" is one connector per (wheel, body), "user-function" one
    connector for all wheels on a carrier of all structure coordinates. "auto" takes the
    user function there: Exudyn's fixed cost per connector (≈0.7 µs per step each, active or
    not) made n_c × n_bodies connectors the slower choice (measured in benchmarks/bench_exudyn_speed.py).
    """
    if constraint not in CONSTRAINT_MODES:
        raise ValueError(f"constraint must be one of {CONSTRAINT_MODES}, got {constraint!r}")
    if constraint != "auto":
        return constraint
    if structure.n_bodies > 1:
        return "user-function"
    return "scaling" if n_c * structure.n**2 <= SCALING_MAX_WORK else "user-function"
