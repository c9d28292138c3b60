"""vsi modes: natural frequencies, participation and mode-shape plots of one structure.

The structure is a TOML description (see scenarios/files/structure_file.py and the README), the
``[structure]`` table of a scenario or sweep file, or a thesis structure by --name (list them with
--list). Without either, the 3-bay viaduct frame of Table 4.3 is analysed. Prints per mode the
frequency, the shares of the kinetic energy in deck-vertical, horizontal and vertical motion, and
the dominant kind (its rule printed under the table: `fe_frame.fem.modal.KIND_RULE`); draws the
mode shapes (PNG) and, with --json, writes the same as JSON. The structure's cracks are echoed
(member, position, a/h, and the element and thesis point they fall in); --numbering draws the
member indices and point numbers that cracks and outputs refer to.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from fe_frame.fem.mesh import mesh_structure
from fe_frame.fem.structure_library import DEFAULT_NAME, NAMES, describe, structure_by_name
from fe_frame.io_safety import write_text
from scenarios.cli.output import claim, out_arg
from scenarios.files.structure_file import StructureDescription, structure_from_mapping
from scenarios.files.values import parse_toml, read_text
from scenarios.modal_analysis import analyse
from scenarios.plotting.mode_shapes import plot_modes

HELP = "natural frequencies, participation and mode plots of a structure"

DEFAULT_N_MODES = 8
DEFAULT_OUT = "out/modes"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi modes``."""
    which = parser.add_mutually_exclusive_group()
    which.add_argument("structure", nargs="?", metavar="STRUCTURE.toml",
                       help="structure description file, or a scenario or sweep file (its [structure])")
    which.add_argument("--name", help=f"a thesis structure by name (default {DEFAULT_NAME})")
    which.add_argument("--list", action="store_true", help="list the thesis structures and exit")
    parser.add_argument("--n-modes", type=int, default=DEFAULT_N_MODES, metavar="N",
                        help=f"number of modes (default {DEFAULT_N_MODES})")
    parser.add_argument("--json", metavar="PATH", help="write frequencies and participation as JSON")
    parser.add_argument("--out", metavar="DIR", default=None,
                        help=f"folder for the mode-shape PNG (default {DEFAULT_OUT})")
    parser.add_argument("--no-plots", action="store_true", help="do not draw the mode shapes")
    parser.add_argument("--numbering", action="store_true",
                        help="also draw the member indices and thesis point numbers (DIR/<name>_numbering.png)")
    parser.add_argument("--mass", choices=("consistent", "lumped"), default="consistent",
                        help="element mass matrix (default consistent, as the thesis)")
    parser.add_argument("--method", choices=("auto", "dense", "sparse"), default="auto",
                        help="eigensolver (default auto: dense below 1500 free DOFs)")


def _resolve(args: argparse.Namespace) -> StructureDescription:
    if args.structure:
        return structure_of_file(args.structure)
    name = args.name or DEFAULT_NAME
    return StructureDescription(name, structure_by_name(name))


def structure_of_file(path: str) -> StructureDescription:
    """The structure of a structure file, or of a scenario or sweep file (its ``[structure]`` table)."""
    p = Path(path)
    data = parse_toml(read_text(p), str(p))
    if isinstance(data.get("structure"), Mapping):  # a scenario (or sweep) file: its structure
        return structure_from_mapping(data["structure"], source=f"{p} [structure]", label=p.stem)
    return structure_from_mapping(data, source=str(p), label=p.stem)


def crack_records(structure, mesh) -> list[dict]:  # noqa: ANN001
    """The structure's cracks as written (member, position, a/h, plane), with their element and thesis point."""
    out = []
    for c in getattr(structure, "cracks", ()):
        m = mesh.members[c.member]
        length = float(np.hypot(m.end[0] - m.start[0], m.end[1] - m.start[1]))
        n = len(m.elements)
        element = int(m.elements[min(int(c.position / (length / n)), n - 1)])
        out.append({"member": c.member, "position_m": c.position, "depth_ratio": c.depth_ratio, "plane": c.plane,
                    "element": element, "point": element + 1})
    return out


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi modes``; returns the exit code."""
    if args.list:
        width = max(len(n) for n in NAMES)
        for n in NAMES:
            print(f"{n:<{width}}  {describe(n)}")
        return 0
    if args.n_modes < 1:
        raise ValueError(f"--n-modes must be an integer >= 1, got {args.n_modes}")
    json_path = None if args.json is None else out_arg(args.json, "out/modes.json", option="--json")
    desc = _resolve(args)
    mesh = mesh_structure(desc.structure)
    n_free = mesh.n_dofs - mesh.fixed_dofs.size
    if args.n_modes > n_free:
        raise ValueError(f"--n-modes = {args.n_modes} exceeds the {n_free} free DOFs of {desc.label}")
    out = Path()
    pngs = ([] if args.no_plots else [f"{desc.label}_modes.png"]) + ([f"{desc.label}_numbering.png"]
                                                                     if args.numbering else [])
    if pngs:  # before the analysis: a PNG vsi did not write is refused at once
        out = claim(out_arg(args.out, DEFAULT_OUT), pngs)
    study = analyse(desc.structure, args.n_modes, label=desc.label, mass=args.mass, method=args.method)
    about = describe(desc.label) if desc.label in NAMES else f"from {args.structure}"
    print(f"{desc.label}: {about}")
    print(f"{mesh.n_elements} elements, {study.system.dofs.n_free} free DOFs, {args.mass} mass")
    cracks = crack_records(desc.structure, mesh)
    for c in cracks:
        print(f"crack: member {c['member']} at {c['position_m']:g} m from its start, a/h = {c['depth_ratio']:g} "
              f"(plane {c['plane']}): element {c['element']}, thesis point {c['point']}")
    if not cracks:
        print("no cracks")
    print()
    print(study.table())
    record = study.record()
    record["cracks"] = cracks
    if not args.no_plots:
        png = plot_modes(study.mesh, study.system, study.modes, out / f"{desc.label}_modes.png",
                         title=f"{desc.label}: {about}", participation=study.participation)
        record["plot"] = str(png)
        print(f"\nmode shapes: {png}")
    if args.numbering:
        from scenarios.plotting.numbering import plot_numbering

        png = plot_numbering(mesh, out / f"{desc.label}_numbering.png",
                             title=f"{desc.label}: member indices and thesis point numbers")
        record["numbering_plot"] = str(png)
        print(f"numbering: {png}")
    if json_path is not None:
        path = write_text(json_path, json.dumps(record, indent=2) + "\n")
        print(f"json: {path}")
    return 0
