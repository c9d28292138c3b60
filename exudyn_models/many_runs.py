"""Many Exudyn runs of one structure: one assembled system re-run across speeds, and the registry entry.

`run_exudyn_many` is what a sweep's batch of Exudyn cases calls (`scenarios.backends.simulate_many`);
`ExudynBackend` is the Exudyn back end as the registry (`scenarios.backends`) names it.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from exudyn_models.backend import ExudynSystem, run_exudyn
from exudyn_models.moving_window import run_moving_window, wants_moving_window
from fe_frame.fem.model import StructureModel
from fe_frame.results import Result
from fe_frame.scenario import Scenario


def run_exudyn_many(scenarios: Sequence[Scenario], *, model: StructureModel | None = None,
                    ) -> Iterator[tuple[int, Result | Exception]]:
    """`run_exudyn` of every scenario of ``scenarios`` (one structure and damping: ``model``), one system reused.

    Consecutive scenarios that differ only in speed (and name) and keep the same modes re-run one assembled
    `ExudynSystem` (the same numbers as a fresh one, to the last bit). The reduction (the scenario's, or
    the automatic rule, which depends on the speed) is chosen per scenario; another basis gets another system.
    Yields ``(i, Result)``, or ``(i, the exception scenario i raised)``.
    """
    system: ExudynSystem | None = None
    built_for: tuple | None = None
    for i, sc in enumerate(scenarios):
        try:
            model = StructureModel.build(sc.structure, sc.damping) if model is None else model
            if wants_moving_window(sc):  # its own systems, one per segment
                yield i, run_moving_window(sc, model=model)
                continue
            selection = None
            if sc.n_modes is None:  # the scenario's [reduction], else the automatic rule, as `ExudynSystem` does
                from fe_frame.reduction.choose import reduce_structure

                selection = reduce_structure(model, sc)
            basis = None if selection is None else selection.reduced_model.basis
            key = (dataclasses.replace(sc, speed=1.0, name="any"),
                   None if basis is None else (basis.shape, hashlib.sha1(np.ascontiguousarray(basis)).hexdigest()))
            try:  # a rail profile held as arrays has no truth value of ==: another system
                same = system is not None and bool(key == built_for)
            except (ValueError, TypeError):
                same = False
            if not same:
                system = ExudynSystem(sc, model=model, selection=selection)
                built_for = key
            system.template, system.selection = sc, selection  # this case's name, rule and estimate in its result
            yield i, system.run(sc.speed)
        except Exception as exc:  # noqa: BLE001 - handed to the caller with its scenario
            yield i, exc


@functools.wraps(run_exudyn)
def run_exudyn_scenario(scenario: Scenario, **options: Any) -> Result:  # noqa: ANN401
    """`run_exudyn`, or `exudyn_models.moving_window.run_moving_window` when the scenario's ``[reduction]`` asks
    for a moving window and no reduced structure is given."""
    if wants_moving_window(scenario) and not {"reduced", "n_modes", "substructures"} & set(options):
        taken = {k: v for k, v in options.items() if k in ("model", "selection", "spectral_radius", "train_model",
                                                              "jacobian_per_step")}
        if set(options) - set(taken) - {"record_every"} or options.get("record_every", 1) != 1:
            other = sorted(set(options) - set(taken))[0]
            raise ValueError(f"scenario {scenario.name!r}: a moving window (reduction.window = 'moving') takes no "
                             f"option {other!r} = {options[other]!r}")
        return run_moving_window(scenario, **taken)
    return run_exudyn(scenario, **options)


class ExudynBackend:
    """The Exudyn back end in the registry (`scenarios.backends`): `run_exudyn` (or the moving window a scenario
    asks for), and `run_exudyn_many` for a batch."""

    name = "exudyn"
    run = staticmethod(run_exudyn_scenario)
    run_many = staticmethod(run_exudyn_many)
