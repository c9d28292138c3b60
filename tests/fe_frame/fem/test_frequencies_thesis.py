"""Natural frequencies against the thesis's tables (values copied from the thesis, source named per test).

Tolerances: the thesis prints 4–5 significant digits, so its own ('present') values are
met to 0.05 % (a few units in the last printed digit, with room for its rounding); its
ANSYS BEAM54 values differ from its own code by up to 0.29 % (Table 4.3 1-bay f3), so
0.3 % is the bound any correct Hermite model can meet against them.
"""

from dataclasses import replace

import numpy as np
import pytest

from fe_frame import Crack, PlaneFrame, Section, crack_at_point, mesh_structure, solve_modes, structure_by_name
from fe_frame.fem.assembly import assemble
from fe_frame.fem.structure_library import (
    IMPLIED_B_H,
    VIADUCT_MEMBER_STATED,
    cracked_bay_frame,
    cracked_cantilever,
    viaduct_frame,
)

PRESENT_TOL = 5e-4  # 0.05 %: the thesis's own code, printed to 4-5 digits
ANSYS_TOL = 3e-3  # 0.3 %: BEAM54 vs the thesis's code differs by up to 0.29 %


def freqs(name_or_structure, n: int) -> np.ndarray:
    s = structure_by_name(name_or_structure) if isinstance(name_or_structure, str) else name_or_structure
    return solve_modes(assemble(mesh_structure(s)), n).frequencies_hz


def rel(ours, ref) -> np.ndarray:
    return np.abs(np.asarray(ours)[: len(ref)] / np.asarray(ref) - 1.0)


# Table 2.2: i-bay steel frames, L1 = L2 = 1 m, 2×2 cm, 0.25 m elements (first few modes, ascending).
TABLE_2_2 = {
    1: ([14.9095, 58.8334, 96.0673], [14.909, 58.828, 96.042]),
    2: ([13.8145, 56.9094, 71.6759, 96.7276], [13.814, 56.899, 71.662, 96.703]),
    3: ([13.4512, 56.1213, 64.6308, 79.1602, 97.0375], [13.451, 56.090, 64.587, 79.085, 96.919]),
    4: ([13.2444, 55.7224, 61.1623, 71.7695, 83.0051, 97.2106], [13.244, 55.692, 61.124, 71.712, 82.920, 97.091]),
}


@pytest.mark.parametrize("bays", [1, 2, 3, 4])
def test_table_2_2_bay_frames(bays):
    present, ansys = TABLE_2_2[bays]
    f = freqs(f"table_2_1_frame_{bays}_bay", len(present))
    assert rel(f, present).max() < PRESENT_TOL
    assert rel(f, ansys).max() < ANSYS_TOL


# §2.3.1.1: second natural frequency of the 1-bay frame for top-beam lengths L1 (text below Fig. 2.8).
SECOND_FREQUENCY = {1.0: 58.8334, 1.5: 31.7320, 2.0: 19.1612}


@pytest.mark.parametrize("L1", [1.5, 2.0])
def test_section_2_3_1_1_second_frequency(L1):
    f = freqs(f"table_2_1_frame_1_bay_L1_{L1}", 2)
    assert abs(f[1] / SECOND_FREQUENCY[L1] - 1) < PRESENT_TOL


# Table 2.4: 1-bay i-storey frames of Table 2.3 (30 m members, 5 m elements).
TABLE_2_4 = {
    1: ([1.0762, 4.2178], [1.0760, 4.2100]),
    2: ([0.5020, 1.6503, 3.6168, 4.9873], [0.5020, 1.6493, 3.6102, 4.9784]),
    3: ([0.3176, 1.0518, 1.9017, 3.4572, 4.3706], [0.3176, 1.0515, 1.9004, 3.4510, 4.3626]),
    4: (
        [0.2307, 0.7479, 1.3843, 2.0335, 3.3939, 3.9822, 4.4549],
        [0.2307, 0.74780, 1.3837, 2.0320, 3.3878, 3.9752, 4.4511],
    ),
}


@pytest.mark.parametrize("storeys", [1, 2, 3, 4])
def test_table_2_4_storey_frames(storeys):
    present, ansys = TABLE_2_4[storeys]
    f = freqs(f"table_2_3_storey_frame_{storeys}", len(present))
    assert rel(f, present).max() < PRESENT_TOL
    assert rel(f, ansys).max() < ANSYS_TOL


# Table 4.3: i-bay viaduct frames of Table 4.2.
TABLE_4_3 = {
    1: ([0.4714, 1.8477, 3.0356, 3.2412], [0.47135, 1.8442, 3.0267, 3.2343]),
    2: ([0.4370, 1.7933, 2.2309, 3.0555], [0.4370, 1.7898, 2.2265, 3.0469]),
    3: (
        [0.4256, 1.7709, 2.0219, 2.4501, 3.0644, 3.1410, 3.2408],
        [0.4255, 1.7675, 2.0179, 2.4452, 3.0559, 3.1352, 3.2340],
    ),
}


@pytest.mark.parametrize("bays", [1, 2, 3])
def test_table_4_3_viaduct_frames_with_implied_parameters(bays):
    # Table 4.2 states L = 25 m and no A; the table's numbers are those of 30 m members
    # with A = 8.7 m² (the library's table_4_2_viaduct_* frames).
    present, ansys = TABLE_4_3[bays]
    f = freqs(f"table_4_2_viaduct_{bays}_bay", len(present))
    assert rel(f, present).max() < PRESENT_TOL
    assert rel(f, ansys).max() < ANSYS_TOL


def test_table_4_3_cannot_be_met_with_the_stated_25m_members():
    # With L = 25 m as stated, every frequency is ~44 % high whatever A is: A only stiffens
    # the columns axially, it cannot bring the sway and beam modes down together.
    present = TABLE_4_3[1][0]
    for A in (2.0, 8.7, 30.0):
        frame = viaduct_frame(1, member_length=VIADUCT_MEMBER_STATED)
        sec = replace(frame.beam_section, A=A)
        frame = replace(frame, beam_section=sec, column_section=sec)
        assert rel(freqs(frame, 4), present).min() > 0.3


def test_table_4_3_fixes_the_area():
    # Fitting A alone to all 15 Table 4.3 values gives 8.698 m²: ±10 % in A already costs
    # 0.4 % in some frequency, so A = 8.7 m² is pinned down to about 1 %.
    present = TABLE_4_3[3][0]
    for A, worst in ((8.7, PRESENT_TOL), (7.8, None), (9.6, None)):
        frame = viaduct_frame(3)
        sec = replace(frame.beam_section, A=A)
        err = rel(freqs(replace(frame, beam_section=sec, column_section=sec), 7), present).max()
        if worst is None:
            assert err > 2e-3
        else:
            assert err < worst


# Table 3.4: cracked cantilever (§3.4.1), present and Shifrin & Ruotolo (1999).
TABLE_3_4_PRESENT = [26.1141, 164.0851, 459.6195]
TABLE_3_4_SHIFRIN_RUOTOLO = [26.1231, 164.0921, 459.6028]
SHIFRIN_TOL = 1e-3  # 0.1 %: the thesis itself is 0.034 % from Shifrin & Ruotolo in f1


def test_table_3_4_cracked_cantilever():
    f = freqs("cracked_cantilever", 3)
    assert rel(f, TABLE_3_4_PRESENT).max() < PRESENT_TOL
    assert rel(f, TABLE_3_4_SHIFRIN_RUOTOLO).max() < SHIFRIN_TOL
    # 16 elements reproduce every printed digit (rounded to 4 decimals).
    assert np.allclose(np.round(f, 4), TABLE_3_4_PRESENT, rtol=0, atol=1.5e-4)


def test_table_3_4_implies_plane_strain():
    # The text's "E' = E for plane stress" misses f1; E' = E/(1 - ν²) (plane strain) meets it.
    strain = freqs(cracked_cantilever(), 1)[0]
    stress_beam = cracked_cantilever()
    stress_beam = replace(stress_beam, cracks=(replace(stress_beam.cracks[0], plane="stress"),))
    stress = freqs(stress_beam, 1)[0]
    assert abs(strain - TABLE_3_4_PRESENT[0]) < 1e-4
    assert abs(stress - TABLE_3_4_PRESENT[0]) > 5e-3


# §5.1: cracked 1-, 2-, 3-bay frames, crack a/h = 0.4 at point 11 (first two frequencies, text).
SECTION_5_1 = {1: [0.7909, 2.9726], 2: [0.7329, 2.9319], 3: [0.7137, 2.9164]}


@pytest.mark.parametrize("bays", [1, 2, 3])
def test_section_5_1_cracked_frames(bays):
    f = freqs(f"section_5_1_cracked_frame_{bays}_bay", 2)
    assert rel(f, SECTION_5_1[bays]).max() < PRESENT_TOL


def test_section_5_1_point_11_is_the_top_beam_centre():
    frame = cracked_bay_frame(2)
    mesh = mesh_structure(frame)
    (e,) = mesh.cracks
    assert e == 10 and [c.xi for c in mesh.cracks[e]] == [pytest.approx(0.5)]
    beam = mesh.members[int(mesh.element_member[e])]
    assert beam.kind == "beam" and frame.cracks[0].position == pytest.approx(beam.length / 2)


def test_section_5_1_fixes_the_section_depth():
    # The crack flexibility depends on h (b = 12 I / h³ with I = 2.9 m⁴): h = 2.0 m meets
    # f2, while 5 % either way misses it by ~0.2 %; without the crack f2 is 4.5 % high.
    b0, h0 = IMPLIED_B_H
    assert b0 * h0 == pytest.approx(8.7) and b0 * h0**3 / 12 == pytest.approx(2.9)
    target = SECTION_5_1[1][1]
    intact = freqs("section_5_1_frame_1_bay", 2)[1]
    assert intact / target - 1 > 0.04
    for h, ok in ((2.0, True), (1.9, False), (2.1, False)):
        sec = Section(E=2.87e9, A=8.7, I=2.9, mass_per_length=2303.0, b=12 * 2.9 / h**3, h=h)
        frame = PlaneFrame.regular(
            bays=1, storeys=1, bay_length=35.0, storey_height=35.0, section=sec, element_size=5.0
        )
        frame = replace(frame, cracks=(crack_at_point(frame, 11, 0.4),))
        err = abs(freqs(frame, 2)[1] / target - 1)
        assert (err < PRESENT_TOL) if ok else (err > 1e-3)


def test_crack_position_by_member_matches_point_numbering():
    frame = cracked_bay_frame(1, crack_point=None)
    by_point = replace(frame, cracks=(crack_at_point(frame, 11, 0.4),))
    by_member = replace(frame, cracks=(Crack(1, 17.5, 0.4, "strain"),))
    assert np.allclose(freqs(by_point, 4), freqs(by_member, 4), rtol=1e-13)


def test_builtin_reference_copy_matches_shared_thesis_json(shared_thesis_json):
    from scenarios.thesis.frequency_tables import THESIS_FREQUENCIES_HZ

    assert shared_thesis_json["frequencies_hz"] == THESIS_FREQUENCIES_HZ
