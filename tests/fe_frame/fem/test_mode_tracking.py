"""MAC and the one-to-one assignment that follows modes (fe_frame.fem.mode_tracking)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import StructureModel, structure_by_name
from fe_frame.fem.mode_tracking import follow, mac


def test_mac_is_one_for_a_shape_and_zero_for_m_orthogonal_shapes_whatever_their_scale():
    model = StructureModel.build(structure_by_name("table_4_2_viaduct_1_bay"), None, n_modes=6)
    phi, M = model.modes.shapes, model.system.M
    m = mac(phi, -3.0 * phi, M)  # sign and scale do not matter
    assert np.allclose(m, np.eye(phi.shape[1]), atol=1e-10)
    assert mac(phi[:, :2], phi[:, :2])[0, 0] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="mode shapes must be"):
        mac(phi, phi[:-1])


def test_follow_undoes_a_permutation_and_refuses_too_few_modes():
    rng = np.random.default_rng(3)
    a = np.linalg.qr(rng.standard_normal((40, 6)))[0]
    perm = np.array([2, 0, 1, 5, 3, 4])
    b = a[:, perm] + 1e-3 * rng.standard_normal((40, 6))  # the same modes, reordered and slightly changed
    assert list(follow(a, b)) == list(np.argsort(perm))
    with pytest.raises(ValueError, match="cannot follow 6 modes into 5"):
        follow(a, b[:, :5])


def test_two_modes_that_cross_as_a_crack_deepens_are_followed(tmp_path):
    # A 3-span frame with a crack at midspan of the middle span (member 3): its deck mode falls from
    # 8.36 Hz (a/h = 0.6) below the 7.56 Hz sway-dominated mode (a/h = 0.75), so by frequency order
    # "mode 1" changes from one to the other; by shape it does not.
    from fe_frame import Crack, PlaneFrame, Section

    deck = Section(E=3.0e10, A=7.0, I=3.5, mass_per_length=1.8e4, b=4.0, h=1.75)
    pier = Section(E=3.0e10, A=6.0, I=4.5, mass_per_length=1.5e4, b=3.0, h=2.0)
    base = PlaneFrame(bay_lengths=(25.0, 25.0, 25.0), storey_heights=(10.0,), beam_section=deck,
                      column_section=pier, element_size=2.5)
    models = [StructureModel.build(replace(base, cracks=(Crack(3, 12.5, a),)), None, n_modes=6) for a in (0.6, 0.75)]
    f0, f1 = (m.modes.frequencies_hz for m in models)
    step = follow(models[0].modes.shapes, models[1].modes.shapes, models[1].system.M)
    assert list(step[:2]) == [1, 0]  # the first two have swapped places
    assert f1[step[1]] < f0[1] and f1[step[0]] == pytest.approx(f0[0], rel=1e-3)  # the cracked span's mode falls
