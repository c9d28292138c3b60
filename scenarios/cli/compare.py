"""vsi compare: one passage on both back ends, their peaks side by side with the differences.

Runs SCENARIO.toml (or a built-in, as ``vsi run``) on the reference solver (full FE model,
direct integration) and on the Exudyn modal co-simulation, then prints per output point
the peak deflection, the peak acceleration and the peak acceleration low-pass filtered at
f_EN = max(30 Hz, 1.5·f1, f3) (EN 1990 A2.4.4.2.1(4)P; `fe_frame.post.filters.lowpass`), the
largest car-body acceleration, and the extreme wheel contact forces (also filtered at
f_EN), each with exudyn − reference in percent of the reference. Unfiltered deck
accelerations and contact forces depend on the time step and the modes kept (README,
"Reducing the structure"): judge the filtered ones. ``--json PATH`` writes the table.
``--method``, ``--n-modes``, ``--cutoff-hz`` and ``--tolerance`` choose the Exudyn side's reduced
structure as a ``[reduction]`` table would; it is said, with its estimated errors, before the runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import textwrap
from dataclasses import asdict, dataclass

import numpy as np

from fe_frame.codes.en1990 import deck_cutoff_hz
from fe_frame.fem.modal import participation
from fe_frame.fem.model import StructureModel
from fe_frame.io_safety import write_text
from fe_frame.post.filters import lowpass
from fe_frame.reduction.bands import modes_up_to
from fe_frame.reduction_choice import AUTO, METHODS, Reduction
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from scenarios.cli.notes import speed_text
from scenarios.cli.output import out_arg
from scenarios.cli.reduction_plan import reduction_plan
from scenarios.cli.run import DEFAULT_SCENARIO, resolve

HELP = "run one passage on both back ends and print their peaks side by side"


@dataclass(frozen=True)
class Row:
    """One compared quantity: its name, unit and the value of each back end."""

    quantity: str
    unit: str
    reference: float
    exudyn: float

    @property
    def difference(self) -> float:
        """(exudyn − reference) / |reference| [-]; NaN if the reference is 0."""
        return (self.exudyn - self.reference) / abs(self.reference) if self.reference else math.nan


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsi compare``."""
    which = parser.add_mutually_exclusive_group()
    which.add_argument("scenario", nargs="?", metavar="SCENARIO.toml", help="scenario description")
    which.add_argument("--builtin", metavar="NAME", help=f"a built-in scenario (default {DEFAULT_SCENARIO})")
    parser.add_argument("--json", metavar="PATH", help="write the compared peaks as JSON")
    red = parser.add_argument_group("reduction of the exudyn side (the scenario's [reduction] table by default)")
    red.add_argument("--method", choices=METHODS, help="reduction method")
    red.add_argument("--n-modes", metavar="N|auto", help="modes kept (per substructure for cms), or auto")
    red.add_argument("--cutoff-hz", metavar="F|auto", help="modes up to F [Hz] (per substructure for cms), or auto")
    red.add_argument("--tolerance", type=float, metavar="TOL", help="target of every estimated error [-]")


def _size(option: str, value: str | None, kind: type) -> object:
    if value is None or value == AUTO:
        return value
    try:
        return kind(value)
    except ValueError:
        raise ValueError(f"{option} must be a number or 'auto', got {value!r}") from None


def with_reduction_options(scenario: Scenario, args: argparse.Namespace) -> Scenario:
    """``scenario`` with the command line's ``--method``, ``--n-modes``, ``--cutoff-hz``, ``--tolerance`` applied
    to its ``[reduction]`` (or to the default one); unchanged if none is given."""
    given = {k: v for k, v in (("method", args.method), ("n_modes", _size("--n-modes", args.n_modes, int)),
                               ("cutoff_hz", _size("--cutoff-hz", args.cutoff_hz, float)),
                               ("tolerance", args.tolerance)) if v is not None}
    if not given:
        return scenario
    base = scenario.reduction or (Reduction(n_modes=scenario.n_modes) if scenario.n_modes is not None else Reduction())
    kw = {"method": base.method, "n_modes": base.n_modes, "cutoff_hz": base.cutoff_hz, "tolerance": base.tolerance}
    if "n_modes" in given or "cutoff_hz" in given:
        kw.update(n_modes=None, cutoff_hz=None)
    if given.get("method", base.method) == base.method:
        kw.update(n_static=base.n_static, boundary_nodes=base.boundary_nodes, interfaces=base.interfaces,
                  window=base.window, lead_bays=base.lead_bays)
    kw.update(given)
    return dataclasses.replace(scenario, n_modes=None, reduction=Reduction(**kw))


def en_cutoff_hz(model: StructureModel) -> float:
    """f_EN [Hz] of the model's deck, computing modes until its third deck mode is found."""
    f_limit = 60.0
    while True:
        modes = modes_up_to(model, f_limit)
        try:
            return deck_cutoff_hz(modes.frequencies_hz, participation(model.mesh, model.system, modes).deck_vertical)
        except ValueError:
            if modes.n_modes >= model.system.dofs.n_free or f_limit > 1e4:
                raise
            f_limit *= 4.0


def compare_results(reference: Result, exudyn: Result, f_en_hz: float) -> list[Row]:
    """The peaks of two runs of one scenario, raw and low-pass filtered at ``f_en_hz`` [Hz]."""
    rows: list[Row] = []

    def peak(r: Result, h: np.ndarray, filtered: bool) -> float:
        return float(np.max(np.abs(lowpass(h, r.metadata.dt_s, f_en_hz) if filtered else h)))

    for name in reference.point_names:
        rows.append(Row(f"{name} max |deflection|", "mm", 1e3 * peak(reference, reference.point(name), False),
                        1e3 * peak(exudyn, exudyn.point(name), False)))
        for filtered in (False, True):
            label = f"{name} max |acceleration|" + (f" ≤ {f_en_hz:.3g} Hz" if filtered else "")
            rows.append(Row(label, "m/s²", peak(reference, reference.point(name, "acceleration"), filtered),
                            peak(exudyn, exudyn.point(name, "acceleration"), filtered)))
    bodies = [n for n in reference.vehicle_dof_names if n.endswith("body.y")]
    if bodies:
        rows.append(Row("car bodies max |acceleration|", "m/s²",
                        *(max(float(np.max(np.abs(r.vehicle(n, "acceleration")))) for n in bodies)
                          for r in (reference, exudyn))))
    for filtered in (False, True):
        tag = f" ≤ {f_en_hz:.3g} Hz" if filtered else ""
        forces = [lowpass(r.contact_force, r.metadata.dt_s, f_en_hz) if filtered else r.contact_force
                  for r in (reference, exudyn)]
        rows.append(Row(f"contact force min{tag}", "kN", *(float(f.min()) / 1e3 for f in forces)))
        rows.append(Row(f"contact force max{tag}", "kN", *(float(f.max()) / 1e3 for f in forces)))
    return rows


def format_table(rows: list[Row]) -> str:
    """The rows as an aligned text table."""
    width = max(len(r.quantity) + len(r.unit) + 3 for r in rows)
    lines = [f"{'quantity':<{width}} {'reference':>11} {'exudyn':>11} {'difference':>11}"]
    for r in rows:
        d = "-" if math.isnan(r.difference) else f"{100 * r.difference:+.2f} %"
        lines.append(f"{f'{r.quantity} [{r.unit}]':<{width}} {r.reference:11.5g} {r.exudyn:11.5g} {d:>11}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Carry out ``vsi compare``; returns the exit code."""
    from scenarios.backends import simulate
    from scenarios.sweep.case import structure_model

    args.list = False  # `resolve` is shared with `vsi run`, which also has --list
    json_path = None if args.json is None else out_arg(args.json, "out/compare.json", option="--json")
    scenario = with_reduction_options(resolve(args), args)
    model = structure_model(scenario.structure, scenario.damping)
    options, plan = reduction_plan(scenario, "exudyn", model, in_compare=True)  # chosen and said before the runs
    if plan:
        print(textwrap.fill(plan, 100, subsequent_indent="  "))
    runs = {"reference": simulate(scenario, "reference", model=model),
            "exudyn": simulate(scenario, "exudyn", model=model, **options)}
    f_en = en_cutoff_hz(model)
    rows = compare_results(runs["reference"], runs["exudyn"], f_en)
    print(f"{scenario.name}: {speed_text(scenario.speed)}, dt = {scenario.dt:g} s; "
          f"back ends {runs['reference'].metadata.backend} vs {runs['exudyn'].metadata.backend}; "
          f"f_EN = {f_en:.4g} Hz")
    print(format_table(rows))
    if json_path is not None:
        path = json_path
        record = {"scenario": scenario.name, "speed_m_s": scenario.speed, "f_en_hz": f_en,
                  "rows": [asdict(r) | {"difference": r.difference} for r in rows]}
        write_text(path, json.dumps(record, indent=2) + "\n")
        print(f"json: {path}")
    return 0
