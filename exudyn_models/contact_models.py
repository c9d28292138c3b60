"""Wheel–rail contact in the Exudyn back end: the component protocol and the registry law → component.

A scenario's contact law (`fe_frame.track.contact_law.ContactLaw`, by its ``model`` name) is
carried out in Exudyn by a *contact component*: a class implementing `ContactComponent`,
registered in `CONTACT_COMPONENTS` under the law's name. The back end
(`exudyn_models.backend.ExudynSystem`) knows only this protocol: it asks the component class
whether the train needs one node per wheel (`ContactComponent.separate_wheels`), builds it on the
structure bodies, the deck rows and the train body (`ContactComponent.build`, from a `ContactSetup`),
calls `configure` before each run, `after_assemble` once, `apply` in every PreStep, and reads
`contact_force`, `wheel_x` and `info` afterwards. A new model registers its law in
`fe_frame.track.contact_law.CONTACT_LAWS` and its component in `CONTACT_COMPONENTS`, and edits
nothing else.

The built-in components: ``"constraint"`` → `exudyn_models.contact.ConstraintContact` (every
wheel held on the rail by a constraint, re-seated where the rail jumps); ``"linear"`` and
``"hertz"`` → `exudyn_models.penalty_contact.PenaltyContact` (free wheels on a contact spring,
for any `fe_frame.track.contact_law.FreeWheelLaw`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

import exudyn as exu
import numpy as np

from exudyn_models.deck_rows import DeckRows
from exudyn_models.modal_body import StructureBodies
from exudyn_models.train_body import TrainBody
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.registry import Registry
from fe_frame.scenario import Scenario
from fe_frame.track.contact_law import ContactLaw
from fe_frame.vehicles.motion import TrainMotion


@dataclass(frozen=True)
class ContactInfo:
    """What a contact component did in the last run (`exudyn_models.run_info.ExudynExtras.contact`).

    Attributes
    ----------
    contact : str
        The component's name, e.g. "constraint", "penalty-hertz".
    constraint : str
        How constraint rows reach Exudyn ("scaling", "user-function"; "none" without a constraint).
    n_reseats : int
        Wheel re-seats (state corrections where the rail jumps; 0 for free wheels).
    python_s : dict of str -> float
        Seconds spent in the component's own Python work, by part.
    """

    contact: str
    constraint: str
    n_reseats: int = 0
    python_s: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"contact": self.contact, "constraint": self.constraint, "n_reseats": self.n_reseats,
                "python_s": dict(self.python_s)}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> ContactInfo:
        return cls(str(values["contact"]), str(values["constraint"]), int(values["n_reseats"]),
                   {k: float(v) for k, v in values["python_s"].items()})


@dataclass(frozen=True)
class ContactSetup:
    """Everything a contact component may be built from (the back end fills it; a component takes what it needs).

    Attributes
    ----------
    mbs : exudyn.MainSystem
        The system, before `Assemble`.
    structure : StructureBodies
        The reduced structure's bodies.
    rows : DeckRows
        Deck interpolation rows on each deck element's body coordinates.
    element_body : ndarray of int, shape (n_deck_elements,)
        The body of each deck element.
    scenario : Scenario
        The run's template: its ``contact`` law, ``irregularity`` and ``train``.
    model : StructureModel
        The full structure (mesh, deck).
    reduced : ReducedModel
        The reduced structure the bodies carry.
    constraint : str
        How constraint rows reach Exudyn: "auto", "scaling" or "user-function" (`exudyn_models.contact`).
    reseat_every_node : bool
        Re-seat held wheels at every deck node, not only where the rail jumps (for checks; a changing speed
        always re-seats at every node, `ConstraintContact.build`).
    contact_bodies : tuple of int, optional
        The structure bodies whose deck the wheels reach in the run, if known (default: any).
    """

    mbs: exu.MainSystem
    structure: StructureBodies
    rows: DeckRows
    element_body: np.ndarray
    scenario: Scenario
    model: StructureModel
    reduced: ReducedModel
    constraint: str = "auto"
    reseat_every_node: bool = False
    contact_bodies: tuple[int, ...] | None = None

    @property
    def law(self) -> ContactLaw:
        return self.scenario.contact


class ContactComponent(Protocol):
    """The Exudyn side of a contact model, as `exudyn_models.backend.ExudynSystem` uses it.

    Attributes
    ----------
    n_c : int
        Contact wheels it handles (0: a train of moving forces only; then `apply` is never called).
    starts_static : bool
        True if the run starts from the static equilibrium of structure and train
        (`exudyn_models.static_start`, for wheels held on the rail); False if `configure` sets
        the wheels' own initial states (free wheels on a contact spring).
    """

    n_c: int
    starts_static: ClassVar[bool]

    @classmethod
    def separate_wheels(cls, setup: ContactSetup) -> bool:
        """Whether the train body needs one node per contact wheel (asked before the train is built)."""
        ...

    @classmethod
    def build(cls, setup: ContactSetup, train: TrainBody) -> ContactComponent:
        """Add the component's Exudyn items for ``train`` (its contact wheels ``train.contact``)."""
        ...

    def configure(self, motion: TrainMotion, dt: float, n_steps: int) -> None:
        """Set a run's kinematics (the train's motion, dt [s], steps) and its initial states; called
        before `Assemble` (first run) or `AssembleInitializeSystemCoordinates`."""
        ...

    def after_assemble(self) -> None:
        """Look up what `Assemble` numbered (global coordinate indices)."""
        ...

    def apply(self, mbs: exu.MainSystem, k: int) -> None:
        """PreStep work of step k (ending at t = k·dt)."""
        ...

    def contact_force(self, keep: np.ndarray) -> np.ndarray:
        """Upward rail force on every wheel and axle [N], shape (n_w, keep.size), at the kept step numbers."""
        ...

    def wheel_x(self, t: np.ndarray | float) -> np.ndarray:
        """Positions of all wheels along the deck [m], shape (n_t, n_w), at times t [s]."""
        ...

    def info(self) -> ContactInfo:
        """What it did in the last run, for the run's metadata."""
        ...


#: Contact law name (`fe_frame.track.contact_law.CONTACT_LAWS`) → its Exudyn component class; a new
#: one: ``CONTACT_COMPONENTS.register("law name", "package.module:Class")`` (or the class itself).
CONTACT_COMPONENTS: Registry[type[ContactComponent]] = Registry(
    "contact component", protocol="exudyn_models.contact_models.ContactComponent",
    members=("separate_wheels", "build", "configure", "after_assemble", "apply", "contact_force", "wheel_x", "info",
             "starts_static"))
CONTACT_COMPONENTS.register("constraint", "exudyn_models.contact:ConstraintContact")
CONTACT_COMPONENTS.register("linear", "exudyn_models.penalty_contact:PenaltyContact")
CONTACT_COMPONENTS.register("hertz", "exudyn_models.penalty_contact:PenaltyContact")


def component_for(law: ContactLaw) -> type[ContactComponent]:
    """The component class of ``law`` (by its ``model`` name).

    Raises
    ------
    UnsupportedScenarioError
        If no component is registered for the law.
    """
    if law.model not in CONTACT_COMPONENTS:
        raise UnsupportedScenarioError(
            f"contact model {law.model!r} has no Exudyn component (components: "
            f"{', '.join(map(repr, CONTACT_COMPONENTS))}); register one with "
            "exudyn_models.contact_models.CONTACT_COMPONENTS")
    return CONTACT_COMPONENTS[law.model]
