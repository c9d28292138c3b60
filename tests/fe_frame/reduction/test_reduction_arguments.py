"""The reduction functions refuse bad arguments at the call, naming the argument and the value."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fe_frame import Rayleigh, craig_bampton, mesh_structure, solve_modes, structure_by_name
from fe_frame.fem.assembly import assemble
from fe_frame.fem.damping import damping_model
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import deck_boundary_dofs, select_modes
from fe_frame.reduction.component_modes import component_modes


@pytest.fixture(scope="module")
def frame():  # noqa: ANN201
    mesh = mesh_structure(structure_by_name("table_4_2_viaduct_3_bay"))
    system = assemble(mesh)
    modes = solve_modes(system, 8)
    return system, modes, DeckPath.from_mesh(mesh, system.dofs), damping_model(None, system.M, modes)


@pytest.mark.parametrize("bad", [3.7, "3", True, None])
def test_craig_bampton_refuses_a_boundary_dof_that_is_not_an_integer(frame, bad) -> None:  # noqa: ANN001
    system, _, deck, damping = frame
    with pytest.raises(ValueError, match=rf"boundary must hold integer free-DOF indices, got {bad!r}"):
        craig_bampton(system, deck, [1, bad], 4, damping)  # 3.7 was silently DOF 3


def test_craig_bampton_takes_numpy_integer_indices(frame) -> None:  # noqa: ANN001
    system, _, deck, damping = frame
    red = craig_bampton(system, deck, deck_boundary_dofs(deck, 3), 4, damping)
    assert red.n == 4 + deck_boundary_dofs(deck, 3).size


@pytest.mark.parametrize("bad", [math.nan, math.inf, 2.5, "3", True, 0, 9])
def test_select_modes_refuses_a_count_that_is_not_a_mode_count(frame, bad) -> None:  # noqa: ANN001
    _, modes, _, _ = frame
    with pytest.raises(ValueError, match=r"count must be an integer in \[1, 8\], got"):
        select_modes(modes, count=bad)  # NaN was "cannot convert float NaN to integer"
    np.testing.assert_array_equal(select_modes(modes, count=3.0), [0, 1, 2])


@pytest.fixture(scope="module")
def viaduct() -> StructureModel:
    return StructureModel.build(structure_by_name("table_4_2_viaduct_3_bay"), Rayleigh(0.02), n_modes=8)


def test_component_modes_refuses_a_cut_off_below_every_mode(viaduct: StructureModel) -> None:
    # Was accepted: constraint modes alone, a static condensation presented as a modal model.
    with pytest.raises(ValueError, match=r"max_frequency_hz = 0.01 Hz lies below every fixed-interface mode "
                                         r"\(the lowest is [0-9.]+ Hz\)"):
        component_modes(viaduct, max_frequency_hz=0.01)
    static = component_modes(viaduct, max_frequency_hz=0.0)  # asked for explicitly: no mode, interfaces only
    assert [c.n_modes for c in static.components] == [0, 0, 0] and static.reduced.n == 6
    for bad in (math.nan, -1.0, "30", True):
        with pytest.raises(ValueError, match=r"max_frequency_hz must be a frequency >= 0 \[Hz\], got"):
            component_modes(viaduct, max_frequency_hz=bad)


@pytest.mark.parametrize(("interfaces", "message"), [
    ([30.0, 30.0, 60.0], r"interfaces\[1\] = 30.0 m repeats interfaces\[0\]"),
    (["30", "60"], r"interfaces\[0\] must be a deck x \[m\], got '30' \(str\)"),
    ([30.0, True], r"interfaces\[1\] must be a deck x \[m\], got True"),
    ([], r"interfaces = \[\] names no interface"),
    ("30", r"interfaces must be a sequence of deck x \[m\] \(or None\), got '30'"),
])
def test_component_modes_refuses_a_bad_interface_list(viaduct: StructureModel, interfaces, message: str) -> None:  # noqa: ANN001
    with pytest.raises(ValueError, match=message):
        component_modes(viaduct, max_frequency_hz=30.0, interfaces=interfaces)


def test_component_modes_takes_the_column_joints_given_as_numbers(viaduct: StructureModel) -> None:
    default = component_modes(viaduct, max_frequency_hz=30.0)
    given = component_modes(viaduct, max_frequency_hz=30.0, interfaces=np.array([30.0, 60.0]))
    np.testing.assert_array_equal(given.interface_nodes, default.interface_nodes)
