"""A contact model from outside the package: its law and its Exudyn component registered here, run end to end.

The toy law is a bilateral spring given by its compliance c [m/N], F = δ/c: the linear penalty of
`fe_frame.track.contact.LinearPenalty` written differently. Its component is a class of this test
(a `PenaltyContact` that reports its own name). Read from a scenario file by its name and run
through `scenarios.backends.simulate`, it must reproduce the built-in linear penalty with k = 1/c
to round-off (the same equations, reached through the registries only), and stay within the
penalty's O(1/k) distance of the constraint.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pytest

from exudyn_models.contact_models import CONTACT_COMPONENTS, ContactInfo
from exudyn_models.penalty_contact import PenaltyContact
from fe_frame.errors import UnsupportedScenarioError
from fe_frame.fem.model import StructureModel
from fe_frame.track.contact import LinearPenalty
from fe_frame.track.contact_law import CONTACT_LAWS, check_fields
from scenarios.backends import simulate
from scenarios.files.scenario_file import parse_scenario


@dataclass(frozen=True)
class Compliance:
    """Bilateral spring of compliance c [m/N]: F = δ/c (a `FreeWheelLaw`)."""

    compliance: float
    model = "toy-compliance"
    damping = 0.0
    rail_transition = 0.0

    def __post_init__(self) -> None:
        if not self.compliance > 0:
            raise ValueError(f"contact.compliance must be > 0 m/N, got {self.compliance!r}")

    @property
    def exponent(self) -> float:
        return 1.0

    @classmethod
    def from_fields(cls, **fields: float) -> Compliance:
        check_fields(cls.model, fields, ("compliance",))
        return cls(float(fields["compliance"]))

    def static_compression(self, load):  # noqa: ANN001, ANN201
        return np.asarray(load, dtype=float) * self.compliance

    def compression(self, force):  # noqa: ANN001, ANN201
        return np.asarray(force, dtype=float) * self.compliance

    def force(self, delta, delta_rate=0.0):  # noqa: ANN001, ANN201
        return np.asarray(delta) / self.compliance

    def tangent(self, delta, delta_rate=0.0):  # noqa: ANN001, ANN201
        d = np.asarray(delta, dtype=float)
        return np.full_like(d, 1.0 / self.compliance), np.zeros_like(d)


class ToySprings(PenaltyContact):
    """The component of the toy law: free wheels on its spring, under its own name."""

    def info(self) -> ContactInfo:
        return ContactInfo("toy-springs", self.constraint)


@pytest.fixture()
def toy() -> Iterator[None]:
    CONTACT_LAWS.register(Compliance.model, Compliance)
    CONTACT_COMPONENTS.register(Compliance.model, ToySprings)
    yield
    CONTACT_LAWS.unregister(Compliance.model)
    CONTACT_COMPONENTS.unregister(Compliance.model)


FILE = """
name = "toy"
[structure]
name = "neves_beam"
[train]
vehicle = "section_5_1_oscillator"
[run]
speed = 27.78
dt = 2e-4
[[outputs]]
name = "mid"
deck_x = 12.5
"""


def test_a_registered_contact_model_runs_end_to_end(toy: None) -> None:
    """The §5.1 oscillator (450 kg wheel) over the 25 m Neves beam on 3 modes, k = 1e10 N/m.

    Toy against the linear penalty: measured 5e-15 of the peak deflection and 4e-12 of the contact
    force (the same equations, δ/c against k·δ rounding differently), bound 1e-9. Against the
    constraint: the 1/k error of the penalty, measured 1.4e-5 of the peak deflection up to the
    wheel's exit, bound 1e-4.
    """
    sc = parse_scenario(FILE + '[contact]\nmodel = "toy-compliance"\ncompliance = 1e-10\n')
    assert sc.contact == Compliance(1e-10)
    model = StructureModel.build(sc.structure)
    toy_run = simulate(sc, "exudyn", model=model, n_modes=3)
    assert toy_run.metadata.contact_model == "toy-compliance"
    assert toy_run.metadata.extras.contact.contact == "toy-springs"  # the registered component ran
    linear = simulate(dataclasses.replace(sc, contact=LinearPenalty(1e10)), "exudyn", model=model, n_modes=3)
    held = simulate(dataclasses.replace(sc, contact=CONTACT_LAWS["constraint"]()), "exudyn", model=model,
                    n_modes=3)
    peak = np.max(np.abs(held.point("mid")))
    np.testing.assert_allclose(toy_run.displacement, linear.displacement, rtol=0, atol=1e-9 * peak)
    np.testing.assert_allclose(toy_run.contact_force, linear.contact_force, rtol=1e-9)
    on = held.t < held.t_leave
    assert np.max(np.abs(toy_run.point("mid")[on] - held.point("mid")[on])) < 1e-4 * peak


def test_the_reference_refuses_it_and_an_unregistered_law_is_no_scenario(toy: None) -> None:
    sc = parse_scenario(FILE + '[contact]\nmodel = "toy-compliance"\ncompliance = 1e-10\n')
    with pytest.raises(UnsupportedScenarioError, match="contact model 'toy-compliance' is not run by the reference"):
        simulate(sc, "reference")
    with pytest.raises(ValueError, match="contact.stiffness is not a field of contact model 'toy-compliance'"):
        parse_scenario(FILE + '[contact]\nmodel = "toy-compliance"\nstiffness = 1e10\n')
    CONTACT_LAWS.unregister(Compliance.model)
    try:
        with pytest.raises(ValueError, match="Scenario.contact must be a registered contact law"):
            dataclasses.replace(sc, contact=Compliance(1e-10))
        with pytest.raises(ValueError, match="contact.model must be one of 'constraint', 'linear', 'hertz', "
                                             "got 'toy-compliance'"):
            parse_scenario(FILE + '[contact]\nmodel = "toy-compliance"\ncompliance = 1e-10\n')
    finally:
        CONTACT_LAWS.register(Compliance.model, Compliance)
