"""One passage on a named back end: the entry point the CLI, the sweep engine and the studies share.

Back ends (`BACKENDS`, the registry of name → back-end class, `fe_frame.backend.Backend`):

* ``"reference"``: direct Newmark / Wilson-θ integration of the full coupled FE system
  (`fe_frame.solver.reference.run_reference`);
* ``"exudyn"``: the Exudyn modal co-simulation (`exudyn_models.backend.run_exudyn`), on the
  reduced structure of the automatic mode selection unless the scenario fixes the modes;
* ``"modal"``: the moving-load fast path (`fe_frame.solver.moving_load_run.run_moving_load`):
  the exact modal recursion with the static correction of the truncated modes, for trains of
  moving forces only (a train with mass is refused with the reason); same mode choice.

A back end's classes are imported when it first runs (Exudyn only for ``"exudyn"``). A new one
registers itself with one call, ``BACKENDS.register("name", "package.module:Class")`` (or the
class itself); the command line, the sweep files and the studies then accept it by name.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

from fe_frame.backend import Backend, check_options, check_run_arguments
from fe_frame.fem.model import StructureModel
from fe_frame.fem.model_cache import structure_model
from fe_frame.registry import Registry
from fe_frame.results import Result
from fe_frame.scenario import Scenario

#: Back-end name → back-end class, the default first (iterating gives the names; looking one up
#: imports its module). A new back end: ``BACKENDS.register("name", "package.module:Class")``.
BACKENDS: Registry[type[Backend]] = Registry("backend", protocol="fe_frame.backend.Backend", members=("name", "run"),
                                             name_attribute="name")
BACKENDS.register("reference", "fe_frame.solver.reference:ReferenceBackend")
BACKENDS.register("exudyn", "exudyn_models.many_runs:ExudynBackend")
BACKENDS.register("modal", "fe_frame.solver.moving_load_run:ModalBackend")


def check_backend(backend: str, *, field: str = "backend") -> str:
    """Return ``backend`` if it names a back end, else raise ValueError naming ``field`` and the value."""
    return BACKENDS.check(backend, field=field)


def simulate(scenario: Scenario, backend: str = "reference", *, model: StructureModel | None = None,
             **options: Any) -> Result:  # noqa: ANN401 (each back end types its own options)
    """Run ``scenario`` on ``backend``.

    Parameters
    ----------
    scenario : Scenario
    backend : str
        A name of `BACKENDS`.
    model : StructureModel, optional
        The scenario's structure already built (a sweep worker's cache); built here if omitted.
    **options
        The back end's own options (the keyword-only parameters of its run function, e.g. the
        reference's ``keep_coordinates``, Exudyn's ``spectral_radius``, ``constraint``,
        ``n_modes`` or ``substructures``); an option the back end does not take is a ValueError
        naming both.

    The result carries the plausibility check (``metadata.plausibility``, `fe_frame.backend.finish`):
    warnings and the deck accelerations filtered at f_EN; a result no linear model can mean raises
    `fe_frame.errors.SimulationError`.
    """
    check_run_arguments(scenario, model)
    cls = BACKENDS.resolve(backend, field="backend")
    check_options(cls, options)
    if model is None:
        model = structure_model(scenario.structure, scenario.damping)
    return cls.run(scenario, model=model, **options)


def simulate_many(scenarios: Sequence[Scenario], backend: str = "reference", *, model: StructureModel | None = None,
                  ) -> Iterator[tuple[int, Result | Exception]]:
    """Run ``scenarios`` (one structure and damping: ``model``, built from the first if omitted) on ``backend``.

    A back end with a ``run_many(scenarios, *, model)`` (`fe_frame.backend.Backend`) runs them
    as one batch: the modal fast path integrates passages of one set of modes together, the
    Exudyn back end re-runs one assembled system at every speed. Any other runs them one by one.

    Yields
    ------
    (i, result) : int, Result or Exception
        Index into ``scenarios`` and its result, or the exception it raised (one failing
        scenario does not stop the others), in the order the back end finishes them.
    """
    scenarios = tuple(scenarios)
    cls = BACKENDS.resolve(backend, field="backend")
    if model is None and scenarios:
        model = structure_model(scenarios[0].structure, scenarios[0].damping)
    run_many = getattr(cls, "run_many", None)
    if run_many is not None:
        yield from run_many(scenarios, model=model)
        return
    for i, scenario in enumerate(scenarios):
        try:
            result: Result | Exception = cls.run(scenario, model=model)
        except Exception as exc:  # noqa: BLE001 - handed to the caller with its scenario
            result = exc
        yield i, result
