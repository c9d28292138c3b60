"""The thesis's frequency tables, recomputed and compared.

``python -m scenarios.thesis.frequency_tables --json PATH [--out DIR]`` prints our frequencies
beside the thesis's own ('present') and its ANSYS (or literature) values with relative
differences, for every entry of ``frequencies_hz`` in the thesis reference
(shared/reference/thesis.json; an identical copy is `THESIS_FREQUENCIES_HZ`), draws the
mode shapes of every structure, and writes PATH as JSON mirroring ``frequencies_hz``:
same keys, and where the thesis lists values (a list, a dict of sources, or one number)
our first (number listed + 3) frequencies in Hz, ascending.

The structures come from `fe_frame.fem.structure_library` (see its notes for the parameters the
numbers imply where the thesis's tables leave them out or contradict them).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from fe_frame.fem.structure_library import describe, structure_by_name
from fe_frame.io_safety import write_text
from scenarios.data import thesis_numbers
from scenarios.modal_analysis import ModalAnalysis, analyse
from scenarios.plotting.mode_shapes import plot_modes

#: ``frequencies_hz`` of shared/reference/thesis.json [Hz], transcribed from the thesis's
#: Tables 2.2, 2.4, 3.4, 4.3 and §2.3.1.1, §5.1 (tests check it equals the shared file).
THESIS_FREQUENCIES_HZ: dict = thesis_numbers()["frequencies_hz"]

#: Which library structure each entry of ``frequencies_hz`` is about: a name, or sub-key -> name.
STRUCTURES: dict[str, str | dict[str, str]] = {
    "table_2_2_bay_frames_L1_1m": {f"{n}_bay": f"table_2_1_frame_{n}_bay" for n in range(1, 5)},
    "section_2_3_1_1_second_frequency_1_bay": {
        "L1_1.0": "table_2_1_frame_1_bay",
        "L1_1.5": "table_2_1_frame_1_bay_L1_1.5",
        "L1_2.0": "table_2_1_frame_1_bay_L1_2.0",
    },
    "table_2_4_storey_frames": {f"{n}_storey": f"table_2_3_storey_frame_{n}" for n in range(1, 5)},
    "table_4_3_viaduct_bay_frames": {f"{n}_bay": f"table_4_2_viaduct_{n}_bay" for n in range(1, 4)},
    "table_3_4_cracked_cantilever": "cracked_cantilever",
    "section_5_1_cracked_frames_crack_at_point_11": {
        f"{n}_bay": f"section_5_1_cracked_frame_{n}_bay" for n in range(1, 4)
    },
}

#: Mode number (1-based) of a reference given as one number rather than a list.
SCALAR_MODE = {"section_2_3_1_1_second_frequency_1_bay": 2}

#: Extra modes computed beyond those the thesis lists.
EXTRA_MODES = 3


@dataclass(frozen=True)
class Comparison:
    """One listed thesis frequency beside ours.

    ``references`` maps a source ("present", "ansys", "shifrin_ruotolo_1999") to its value [Hz].
    """

    key: str
    case: str | None
    structure: str
    mode: int
    ours_hz: float
    references: dict[str, float]

    def relative(self, source: str) -> float:
        """ours / reference − 1 [-]."""
        return self.ours_hz / self.references[source] - 1.0


@dataclass(frozen=True)
class FrequencyTables:
    """The result of `run`.

    Attributes
    ----------
    ours : dict
        Mirrors ``frequencies_hz``: our first (listed + 3) frequencies [Hz] where it lists values.
    comparisons : list of Comparison
        Every listed thesis value beside ours.
    plots : list of Path
        Mode-shape PNGs written.
    """

    ours: dict
    comparisons: list[Comparison] = field(default_factory=list)
    plots: list[Path] = field(default_factory=list)

    def max_relative(self, source: str = "present") -> float:
        """Largest |ours / ``source`` − 1| over all comparisons that have ``source``."""
        return max(abs(c.relative(source)) for c in self.comparisons if source in c.references)


def _listed(entry: object, key: str) -> dict[str, list[float | None]]:
    """Normalise a reference entry to source -> values by mode position (None: not listed)."""
    if isinstance(entry, bool):
        raise ValueError(f"frequencies_hz.{key} must be numbers, got {entry!r}")
    if isinstance(entry, (int, float)):
        mode = SCALAR_MODE.get(key.split("/")[0], 1)
        return {"present": [None] * (mode - 1) + [float(entry)]}
    if isinstance(entry, Sequence) and not isinstance(entry, str):
        return {"present": [float(v) for v in entry]}
    if isinstance(entry, Mapping):
        return {src: [float(v) for v in vals] for src, vals in entry.items()}
    raise ValueError(f"frequencies_hz.{key} must be a number, a list or a dict of lists, got {entry!r}")


def _n_listed(refs: dict[str, list[float | None]]) -> int:
    return max(sum(v is not None for v in vals) for vals in refs.values())


def run(
    *,
    json_path: str | Path | None = None,
    out_dir: str | Path | None = "out/frequency_tables",
    reference: Mapping | None = None,
    verbose: bool = True,
) -> FrequencyTables:
    """Recompute every thesis frequency table.

    Parameters
    ----------
    json_path : str or Path, optional
        Where to write our frequencies as JSON mirroring ``frequencies_hz``.
    out_dir : str or Path, optional
        Folder for the mode-shape PNGs (None: no plots).
    reference : mapping, optional
        A ``frequencies_hz`` mapping to compare against (default `THESIS_FREQUENCIES_HZ`).
    verbose : bool
        Print the comparison tables to stdout.

    Returns
    -------
    FrequencyTables
    """
    reference = THESIS_FREQUENCIES_HZ if reference is None else reference
    ours: dict = {}
    comparisons: list[Comparison] = []
    plots: list[Path] = []
    studies: dict[str, ModalAnalysis] = {}  # one analysis per structure, shared by the tables that use it
    for key, entry in reference.items():
        if key not in STRUCTURES:
            raise ValueError(f"frequencies_hz has the entry {key!r}, which no structure is known for")
        names = STRUCTURES[key]
        if isinstance(names, str):
            cases: list[tuple[str | None, object, str]] = [(None, entry, names)]
        else:
            cases = []
            for sub, value in entry.items():
                if sub == "note":
                    continue
                if sub not in names:
                    raise ValueError(f"frequencies_hz.{key} has the entry {sub!r}, which no structure is known for")
                cases.append((sub, value, names[sub]))
            ours[key] = {"note": entry["note"]} if "note" in entry else {}
        for sub, value, name in cases:
            where = key if sub is None else f"{key}/{sub}"
            refs = _listed(value, where)
            n = max(_n_listed(refs) + EXTRA_MODES, max(len(v) for v in refs.values()))
            if name not in studies or studies[name].modes.n_modes < n:
                studies[name] = analyse(structure_by_name(name), n, label=name)
            study = studies[name]
            freqs = [float(f) for f in study.modes.frequencies_hz[:n]]
            if sub is None:
                ours[key] = freqs
            else:
                ours[key][sub] = freqs
            rows = []
            for i in range(max(len(v) for v in refs.values())):
                vals = {src: v[i] for src, v in refs.items() if i < len(v) and v[i] is not None}
                if vals:
                    rows.append(Comparison(key, sub, name, i + 1, freqs[i], vals))
            comparisons.extend(rows)
            if verbose:
                print(_format_block(where, name, rows))
            if out_dir is not None and Path(out_dir) / f"{name}.png" not in plots:
                plots.append(
                    plot_modes(
                        study.mesh, study.system, study.modes, Path(out_dir) / f"{name}.png",
                        title=f"{where}: {describe(name)}", participation=study.participation,
                    )
                )
    result = FrequencyTables(ours, comparisons, plots)
    if verbose:
        print(
            f"largest |difference|: {100 * result.max_relative('present'):.4f} % to the thesis's own values"
            + (f", {100 * result.max_relative('ansys'):.4f} % to ANSYS" if _has(comparisons, "ansys") else "")
        )
    if json_path is not None:
        write_text(Path(json_path), json.dumps(ours, indent=2) + "\n")
    return result


def _has(comparisons: list[Comparison], source: str) -> bool:
    return any(source in c.references for c in comparisons)


def _format_block(where: str, name: str, rows: list[Comparison]) -> str:
    sources = list(dict.fromkeys(s for r in rows for s in r.references))
    head = f"{'mode':>4}  {'ours [Hz]':>11}" + "".join(f"  {s:>21} {'diff':>8}" for s in sources)
    lines = [f"\n{where}  ({name}: {describe(name)})", head]
    for r in rows:
        cells = ""
        for s in sources:
            if s in r.references:
                cells += f"  {r.references[s]:>21.5f} {100 * r.relative(s):>+7.4f}%"
            else:
                cells += f"  {'':>21} {'':>8}"
        lines.append(f"{r.mode:>4}  {r.ours_hz:>11.5f}{cells}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``python -m scenarios.thesis.frequency_tables --json PATH [--out DIR] [--reference FILE]``."""
    parser = argparse.ArgumentParser(prog="python -m scenarios.thesis.frequency_tables",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", metavar="PATH", help="write our frequencies as JSON mirroring frequencies_hz")
    parser.add_argument("--out", metavar="DIR", default="out/frequency_tables", help="folder for mode-shape PNGs")
    parser.add_argument("--no-plots", action="store_true", help="do not draw mode shapes")
    parser.add_argument(
        "--reference", metavar="FILE",
        help="a thesis.json whose frequencies_hz to compare with (default: the built-in copy)",
    )
    args = parser.parse_args(argv)
    reference = None
    if args.reference:
        try:
            reference = json.loads(Path(args.reference).read_text(encoding="utf-8"))["frequencies_hz"]
        except (OSError, KeyError, json.JSONDecodeError) as exc:
            print(f"error: --reference {args.reference!r} holds no readable frequencies_hz: {exc}", file=sys.stderr)
            return 2
    run(json_path=args.json, out_dir=None if args.no_plots else args.out, reference=reference)
    return 0


if __name__ == "__main__":
    sys.exit(main())
