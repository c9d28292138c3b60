"""Structure descriptions in TOML.

A file names a thesis structure of `fe_frame.fem.structure_library` (optionally with another element
size and extra cracks)::

    name = "section_5_1_frame_1_bay"
    element_size = 2.5          # [m], optional
    [[cracks]]                  # optional, added to the structure's own
    point = 11                  # thesis element-centre number (element index + 1)
    depth_ratio = 0.4           # a/h

or describes one explicitly::

    kind = "frame"              # "frame", "simply_supported_beam" or "cantilever"
    bay_lengths = [25.0, 25.0]  # [m], left to right (or: bays = 2, bay_length = 25.0)
    storey_heights = [25.0]     # [m], bottom to top (or: storeys = 1, storey_height = 25.0)
    element_size = 5.0          # target element length [m]
    [section]                   # all members; or [beam_section] and [column_section]
    E = 2.87e9                  # Young's modulus [Pa]
    A = 8.7                     # area [m²]      (A and I default to b·h and b·h³/12)
    I = 2.9                     # inertia [m⁴]
    m = 1.2e4                   # mass per length [kg/m]  (or rho [kg/m³], m = rho·A)
    b = 4.35                    # width [m]  (b, h: needed by cracks)
    h = 2.0                     # depth [m]
    nu = 0.3                    # Poisson's ratio (default 0.3)
    [[cracks]]
    member = 1                  # 0-based member index in thesis order ...
    position = 17.5             # ... and distance from its start node [m]
    depth_ratio = 0.4
    plane = "strain"            # or "stress" (default "strain", what the thesis's numbers imply)

Beams take ``length`` [m] instead of bays and storeys. Every mistake raises ValueError
naming the file, the field and its value; unknown keys are errors.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from fe_frame.fem.model_cache import mesh_of
from fe_frame.fem.structure_library import crack_at_point, structure_by_name
from fe_frame.structure.frames import Cantilever, Crack, PlaneFrame, SimplySupportedBeam, Structure
from fe_frame.structure.section import Section
from scenarios.files.values import in_physical_range, input_path, integer, parse_toml, read_text, real, string

KINDS = ("frame", "simply_supported_beam", "cantilever")
_SECTION_KEYS = {"E", "A", "I", "m", "rho", "b", "h", "nu"}
_CRACK_KEYS = {"member", "position", "point", "depth_ratio", "plane"}
_NAMED_KEYS = {"name", "element_size", "cracks", "description"}
_FRAME_KEYS = {
    "kind", "bay_lengths", "bays", "bay_length", "storey_heights", "storeys", "storey_height",
    "element_size", "section", "beam_section", "column_section", "cracks", "description",
}
_BEAM_KEYS = {"kind", "length", "element_size", "section", "cracks", "description"}


@dataclass(frozen=True)
class StructureDescription:
    """A structure read from a description, with the label it is reported under.

    Attributes
    ----------
    label : str
        The library name, or the file's stem for explicit descriptions.
    structure : PlaneFrame, SimplySupportedBeam or Cantilever
    """

    label: str
    structure: Structure


def load_structure(path: str | Path) -> StructureDescription:
    """Read a structure TOML file (format: module docstring).

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        If it is not valid TOML or describes no valid structure (the message names the field).
    """
    p = input_path(path, "load_structure: path")
    text = read_text(p)
    return parse_structure(text, source=str(p), label=p.stem)


def parse_structure(text: str, *, source: str = "<string>", label: str = "structure") -> StructureDescription:
    """Parse TOML ``text``; ``source`` prefixes error messages, ``label`` names explicit structures."""
    return structure_from_mapping(parse_toml(text, source), source=source, label=label)


def structure_from_mapping(
    data: Mapping[str, Any], *, source: str = "<structure>", label: str = "structure"
) -> StructureDescription:
    """Build a structure from a parsed description (e.g. a ``[structure]`` table of a larger file)."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: a structure description must be a table, got {data!r}")
    try:
        if "name" in data:
            return _named(data)
        return StructureDescription(label, _explicit(data))
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


def _named(data: Mapping[str, Any]) -> StructureDescription:
    _check_keys(data, _NAMED_KEYS, "the top level (a named structure takes only name, element_size, cracks)")
    name = string("name", data["name"])
    structure = structure_by_name(name)
    if "element_size" in data:
        structure = replace(structure, element_size=_number("element_size", data["element_size"]))
    cracks = _cracks(data.get("cracks", []), structure)
    if cracks:
        structure = replace(structure, cracks=structure.cracks + cracks)
    mesh_of(structure)  # places the cracks now, so that their errors surface here (and the run reuses the mesh)
    return StructureDescription(name, structure)


def _explicit(data: Mapping[str, Any]) -> Structure:
    if "kind" not in data:
        raise ValueError(f"kind is missing: give name = \"<thesis structure>\" or kind = one of {', '.join(KINDS)}")
    kind = data["kind"]
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    if "element_size" not in data:
        raise ValueError("element_size is missing (target element length [m])")
    size = _number("element_size", data["element_size"])
    if kind == "frame":
        _check_keys(data, _FRAME_KEYS, "the top level of a frame")
        bays = _lengths(data, "bay_lengths", "bays", "bay_length")
        storeys = _lengths(data, "storey_heights", "storeys", "storey_height")
        beam_sec, column_sec = _frame_sections(data)
        structure: Structure = PlaneFrame(bays, storeys, beam_sec, column_sec, size)
    else:
        _check_keys(data, _BEAM_KEYS, f"the top level of a {kind}")
        if "length" not in data:
            raise ValueError(f"length is missing (span of the {kind} [m])")
        length = _number("length", data["length"])
        if "section" not in data:
            raise ValueError("[section] is missing")
        sec = _section(data["section"], "section")
        cls = SimplySupportedBeam if kind == "simply_supported_beam" else Cantilever
        structure = cls(length, sec, size)
    cracks = _cracks(data.get("cracks", []), structure)
    if cracks:
        structure = replace(structure, cracks=cracks)
    mesh_of(structure)
    return structure


def _check_keys(table: Mapping[str, Any], allowed: set[str], where: str) -> None:
    for key in table:
        if key not in allowed:
            raise ValueError(f"unknown key {key!r} in {where}; allowed: {', '.join(sorted(allowed))}")


def _number(field: str, value: Any) -> float:
    return real(field, value, lo=0.0, lo_open=True)


def _lengths(data: Mapping[str, Any], list_key: str, count_key: str, length_key: str) -> tuple[float, ...]:
    """A list of member lengths, given as ``list_key = [...]`` or ``count_key`` × ``length_key``."""
    if list_key in data:
        if count_key in data or length_key in data:
            raise ValueError(f"give either {list_key} or {count_key} and {length_key}, not both")
        values = data[list_key]
        if not isinstance(values, list):
            raise ValueError(f"{list_key} must be a list of lengths [m], got {values!r}")
        if not values:
            raise ValueError(f"{list_key} must hold at least one length, got [] (zero {count_key})")
        return tuple(_number(f"{list_key}[{i}]", v) for i, v in enumerate(values))
    if count_key in data or length_key in data:
        if count_key not in data or length_key not in data:
            raise ValueError(f"{count_key} and {length_key} go together; give both or {list_key}")
        n = integer(count_key, data[count_key], lo=1)
        return (_number(length_key, data[length_key]),) * n
    raise ValueError(f"{list_key} is missing (or {count_key} and {length_key})")


def _frame_sections(data: Mapping[str, Any]) -> tuple[Section, Section]:
    has_common = "section" in data
    has_split = "beam_section" in data or "column_section" in data
    if has_common and has_split:
        raise ValueError("give either [section] or [beam_section] and [column_section], not both")
    if has_common:
        sec = _section(data["section"], "section")
        return sec, sec
    if "beam_section" in data and "column_section" in data:
        return _section(data["beam_section"], "beam_section"), _section(data["column_section"], "column_section")
    if has_split:
        missing = "column_section" if "beam_section" in data else "beam_section"
        raise ValueError(f"[{missing}] is missing")
    raise ValueError("[section] is missing")


def _section(table: Any, where: str) -> Section:
    if not isinstance(table, Mapping):
        raise ValueError(f"{where} must be a table, got {table!r}")
    _check_keys(table, _SECTION_KEYS, f"[{where}]")
    if "E" not in table:
        raise ValueError(f"{where}.E is missing (Young's modulus [Pa])")
    E = in_physical_range(f"{where}.E", table["E"], "E")
    b = _number(f"{where}.b", table["b"]) if "b" in table else 0.0
    h = _number(f"{where}.h", table["h"]) if "h" in table else 0.0
    if "A" in table:
        A = in_physical_range(f"{where}.A", table["A"], "area")
    elif b and h:
        A = b * h
    else:
        raise ValueError(f"{where}.A is missing (area [m²]; or give b and h)")
    if "I" in table:
        I = in_physical_range(f"{where}.I", table["I"], "second_moment")  # noqa: E741
    elif b and h:
        I = b * h**3 / 12.0  # noqa: E741
    else:
        raise ValueError(f"{where}.I is missing (second moment of area [m⁴]; or give b and h)")
    if ("m" in table) == ("rho" in table):
        given = ", ".join(f"{k} = {table[k]!r}" for k in ("m", "rho") if k in table) or "neither"
        raise ValueError(
            f"{where} needs exactly one of m (mass per length [kg/m]) and rho (density [kg/m³]), got {given}"
        )
    if "m" in table:
        m = in_physical_range(f"{where}.m", table["m"], "mass_per_length")
    else:
        m = in_physical_range(f"{where}.rho", table["rho"], "rho") * A
    nu = real(f"{where}.nu", table.get("nu", 0.3), lo=0.0, hi=0.5, lo_open=True, hi_open=True)
    return Section(E=E, A=A, I=I, mass_per_length=m, b=b, h=h, nu=nu)


def _cracks(items: Any, structure: Structure) -> tuple[Crack, ...]:
    if not isinstance(items, list):
        raise ValueError(f"cracks must be an array of tables ([[cracks]]), got {items!r}")
    out = []
    for i, item in enumerate(items):
        where = f"cracks[{i}]"
        if not isinstance(item, Mapping):
            raise ValueError(f"{where} must be a table, got {item!r}")
        _check_keys(item, _CRACK_KEYS, f"[[cracks]] number {i}")
        if "depth_ratio" not in item:
            raise ValueError(f"{where}.depth_ratio is missing (a/h)")
        ratio = real(f"{where}.depth_ratio", item["depth_ratio"])
        plane = item.get("plane", "strain")
        if plane not in ("strain", "stress"):
            raise ValueError(f"{where}.plane must be 'strain' or 'stress', got {plane!r}")
        try:
            if "point" in item:
                if "member" in item or "position" in item:
                    raise ValueError("give either point or member and position, not both")
                point = integer("point", item["point"], lo=1)
                out.append(crack_at_point(structure, point, ratio, plane, mesh=mesh_of(structure)))
            elif "member" in item and "position" in item:
                member = integer("member", item["member"], lo=0)
                out.append(Crack(member, real("position", item["position"], unit="m"), ratio, plane))
            else:
                raise ValueError("needs point, or member and position")
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    return tuple(out)
