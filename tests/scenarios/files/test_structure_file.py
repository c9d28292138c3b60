"""Structure TOML descriptions: named and explicit structures, and errors that name field and value."""

import numpy as np
import pytest

from fe_frame import Cantilever, PlaneFrame, SimplySupportedBeam, mesh_structure, solve_modes, structure_by_name
from fe_frame.fem.assembly import assemble
from fe_frame.fem.structure_library import NAMES
from scenarios import load_structure
from scenarios.files.structure_file import parse_structure

FRAME = """
kind = "frame"
bay_lengths = [35.0]
storey_heights = [35.0]
element_size = 5.0
[section]
E = 2.87e9
A = 8.7
I = 2.9
m = 2303.0
b = 4.35
h = 2.0
[[cracks]]
point = 11
depth_ratio = 0.4
"""


def f(structure, n=4):
    return solve_modes(assemble(mesh_structure(structure)), n).frequencies_hz


def test_explicit_frame_equals_the_library_frame():
    desc = parse_structure(FRAME, label="mine")
    assert desc.label == "mine" and isinstance(desc.structure, PlaneFrame)
    assert np.allclose(f(desc.structure), f(structure_by_name("section_5_1_cracked_frame_1_bay")), rtol=1e-12)


def test_named_structure_with_extra_crack_and_element_size(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('name = "section_5_1_frame_1_bay"\n[[cracks]]\npoint = 11\ndepth_ratio = 0.4\n', encoding="utf-8")
    desc = load_structure(path)
    assert desc.label == "section_5_1_frame_1_bay"
    assert np.allclose(f(desc.structure), f(structure_by_name("section_5_1_cracked_frame_1_bay")), rtol=1e-12)
    finer = parse_structure('name = "table_4_2_viaduct_1_bay"\nelement_size = 2.5\n').structure
    assert mesh_structure(finer).n_elements == 36


def test_counts_and_lengths_shorthand_rho_and_split_sections():
    text = """
kind = "frame"
bays = 2
bay_length = 30.0
storeys = 1
storey_height = 30.0
element_size = 5.0
[beam_section]
E = 2.87e9
A = 8.7
I = 2.9
rho = 1379.31
[column_section]
E = 2.87e9
A = 8.7
I = 2.9
m = 1.2e4
"""
    s = parse_structure(text).structure
    assert s.bay_lengths == (30.0, 30.0) and s.storey_heights == (30.0,)
    assert s.beam_section.mass_per_length == pytest.approx(1379.31 * 8.7)
    assert s.column_section.mass_per_length == 1.2e4


def test_beams_and_rectangular_section():
    ss = parse_structure('kind = "simply_supported_beam"\nlength = 25.0\nelement_size = 2.5\n'
                         '[section]\nE = 2.87e9\nA = 8.7\nI = 2.9\nm = 2303.0\n').structure
    assert isinstance(ss, SimplySupportedBeam)
    assert f(ss, 1)[0] * 2 * np.pi == pytest.approx(30.02, abs=0.01)  # ω1 of Table 3.1 (Neves)
    cant = parse_structure('kind = "cantilever"\nlength = 0.8\nelement_size = 0.05\n'
                           '[section]\nE = 210e9\nb = 0.02\nh = 0.02\nrho = 7800.0\n'
                           '[[cracks]]\nmember = 0\nposition = 0.12\ndepth_ratio = 0.1\n').structure
    assert isinstance(cant, Cantilever)
    assert f(cant, 3) == pytest.approx(f(structure_by_name("cracked_cantilever"), 3), rel=1e-12)


def test_every_library_name_loads():
    for name in NAMES:
        assert parse_structure(f'name = "{name}"').label == name


def _replace(text: str, old: str, new: str) -> str:
    assert old in text
    return text.replace(old, new)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        (_replace(FRAME, "bay_lengths = [35.0]", "bay_lengths = [-35.0]"), r"bay_lengths\[0\].*-35\.0"),
        (_replace(FRAME, "bay_lengths = [35.0]", "bay_lengths = []"), r"bay_lengths.*\[\].*zero bays"),
        (_replace(FRAME, "bay_lengths = [35.0]", "bays = 0\nbay_length = 35.0"), r"bays.*>= 1.*got 0"),
        (_replace(FRAME, "depth_ratio = 0.4", "depth_ratio = 1.2"), r"cracks\[0\].*depth_ratio.*1\.2"),
        (_replace(FRAME, "element_size = 5.0", "element_size = 50.0"), r"element_size = 50\.0.*larger"),
        (_replace(FRAME, "element_size = 5.0", "element_size = 0"), r"element_size.*> 0.*got 0"),
        (_replace(FRAME, "E = 2.87e9", "E = -1.0"), r"section\.E.*-1\.0"),
        (_replace(FRAME, "E = 2.87e9", "E = 'stiff'"), r"section\.E.*number.*'stiff'"),
        (_replace(FRAME, "m = 2303.0", "m = 2303.0\nrho = 2500.0"), r"exactly one of m.*rho"),
        (_replace(FRAME, "b = 4.35\n", ""), r"section has no b × h"),
        (_replace(FRAME, "point = 11", "point = 99"), r"cracks\[0\].*point.*99"),
        (_replace(FRAME, "point = 11", "member = 7\nposition = 1.0"), r"cracks\[0\]\.member = 7 does not exist"),
        (_replace(FRAME, "point = 11", "member = 1\nposition = 40.0"), r"position = 40\.0 m lies outside"),
        (_replace(FRAME, "depth_ratio = 0.4", "depth_ratio = 0.4\nplane = 'plain'"), r"plane.*'plain'"),
        (_replace(FRAME, "kind = \"frame\"", "kind = \"arch\""), r"kind.*'arch'"),
        (_replace(FRAME, "kind = \"frame\"", "kind = \"frame\"\ncolour = 'red'"), r"unknown key 'colour'"),
        (_replace(FRAME, "h = 2.0", "h = 2.0\nthickness = 1"), r"unknown key 'thickness' in \[section\]"),
        (_replace(_replace(FRAME, "I = 2.9\n", ""), "b = 4.35\n", ""), r"section\.I is missing"),
        ('name = "table_9_9_bridge"', r"structure name 'table_9_9_bridge' is unknown"),
        ('name = "neves_beam"\nbays = 2', r"unknown key 'bays'"),
        ("kind = frame", r"not valid TOML"),
    ],
)
def test_bad_input_names_field_and_value(text, pattern):
    with pytest.raises(ValueError, match=pattern):
        parse_structure(text, source="bad.toml")


def test_errors_name_the_file():
    with pytest.raises(ValueError, match=r"^bad\.toml: "):
        parse_structure("kind = 'frame'", source="bad.toml")
