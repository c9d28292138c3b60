"""What a wheel–rail contact law is: the `ContactLaw` protocol, and the registry of laws by name.

A contact law is a frozen dataclass with a class attribute ``model`` (its name in a scenario
file's ``[contact]`` table and the key of `CONTACT_LAWS`), a property ``exponent`` (n of F ∝ δⁿ,
used to locate contact-loss instants, `fe_frame.post.wheel_unloading`) and a class method
``from_fields(**fields)`` that builds it from the table's other entries, refusing unknown or
bad ones (`check_fields`). `Scenario` accepts any registered law (`check_contact_law`); the
scenario file reads any by name (`contact_law`); each back end decides which laws it runs (the
Exudyn back end through `exudyn_models.contact_models.CONTACT_COMPONENTS`). A law whose wheels
are free masses on a contact spring also implements `FreeWheelLaw`, the force law the Exudyn
component for free wheels evaluates. A law whose wheels may leave the rail (zero force in
flight, never a negative one) says so with a class attribute ``unilateral = True``: a contact
force of zero then counts as a loss of contact (`fe_frame.results.Result.loss_of_contact`), and
the time step must resolve the wheel on its spring (`fe_frame.track.contact_step`).

The built-in laws are `fe_frame.track.contact`'s: "constraint", "linear", "hertz". A new law
registers itself with ``CONTACT_LAWS.register(name, cls)``; nothing else needs editing.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from fe_frame.registry import Registry


@runtime_checkable
class ContactLaw(Protocol):
    """A wheel–rail contact law (module docstring)."""

    model: ClassVar[str]

    @property
    def exponent(self) -> float:
        """n of F ∝ δⁿ near contact loss (1 for a constraint force, linear in time there)."""
        ...

    @classmethod
    def from_fields(cls, **fields: float) -> ContactLaw:
        """The law from its scenario-file fields; ValueError naming a missing, unknown or bad field."""
        ...


@runtime_checkable
class FreeWheelLaw(ContactLaw, Protocol):
    """A contact law of free wheels on a contact spring: the force F(δ, δ̇) [N] at compression δ [m].

    δ > 0 is compression (the wheel presses on the rail); δ₀ its value under the static load.
    `exudyn_models.penalty_contact.PenaltyContact` runs any law implementing this.

    Attributes
    ----------
    damping : float
        > 0 when δ̇ enters the force (the component then evaluates δ̇).
    rail_transition : float
        Length [m] over which the rail passes from the rigid track onto the deck at each end
        (`fe_frame.track.contact.rail_transition_weight`); 0: the kinked rail.
    """

    damping: float
    rail_transition: float

    def static_compression(self, load: np.ndarray | float) -> np.ndarray:
        """δ₀ [m] under static wheel loads W [N]."""
        ...

    def compression(self, force: np.ndarray | float) -> np.ndarray:
        """δ [m] at which the spring alone (δ̇ = 0) carries ``force`` [N]."""
        ...

    def force(self, delta: np.ndarray, delta_rate: np.ndarray | float) -> np.ndarray:
        """Upward rail force on the wheel [N] at δ [m] and δ̇ [m/s], shape of δ."""
        ...

    def tangent(self, delta: np.ndarray, delta_rate: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(∂F/∂δ [N/m], ∂F/∂δ̇ [N·s/m]) at δ, δ̇, each shape of δ."""
        ...


#: Contact law name → law class, the default first.
CONTACT_LAWS: Registry[type[ContactLaw]] = Registry("contact.model", protocol="fe_frame.track.contact_law.ContactLaw",
                                                    members=("model", "exponent", "from_fields"),
                                                    name_attribute="model")
CONTACT_LAWS.register("constraint", "fe_frame.track.contact:Constraint")
CONTACT_LAWS.register("linear", "fe_frame.track.contact:LinearPenalty")
CONTACT_LAWS.register("hertz", "fe_frame.track.contact:Hertz")


def is_unilateral(law: object) -> bool:
    """Whether ``law`` (a law, its class, or a registered law's name) lets wheels leave the rail (``unilateral``)."""
    if isinstance(law, str):
        law = CONTACT_LAWS[law] if law in CONTACT_LAWS else None
    return bool(getattr(law, "unilateral", False))


def check_fields(model: str, fields: Mapping[str, Any], allowed: Iterable[str]) -> None:
    """Refuse a field of ``fields`` not in ``allowed``, or one that is not a number (messages name both)."""
    allowed = set(allowed)
    extra = sorted(set(fields) - allowed)
    if extra:
        raise ValueError(f"contact.{extra[0]} is not a field of contact model {model!r}; "
                         f"allowed: {', '.join(sorted(allowed)) or 'none'}")
    for k, v in fields.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"contact.{k} must be a number, got {v!r}")


def contact_law(model: str, **fields: float) -> ContactLaw:
    """A contact law by its scenario-file name and fields (the law's ``from_fields``).

    Raises
    ------
    ValueError
        Naming the field and its value: an unknown model, a missing, unknown or bad field.
    """
    return CONTACT_LAWS.resolve(model).from_fields(**fields)


def check_contact_law(law: object, *, field: str = "Scenario.contact") -> ContactLaw:
    """Return ``law`` if it is an instance of the law class registered under its ``model``, else ValueError."""
    model = getattr(type(law), "model", None)
    if not isinstance(model, str) or model not in CONTACT_LAWS or not isinstance(law, CONTACT_LAWS[model]):
        raise ValueError(f"{field} must be a registered contact law (models "
                         f"{', '.join(map(repr, CONTACT_LAWS))}), got {law!r}")
    return law  # type: ignore[return-value]
