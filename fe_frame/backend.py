"""The back-end contract: what a back end provides, its options, and the step that finishes every result.

A back end (`Backend`) is a class with a ``name`` and a ``run(scenario, *, model=None, **options)``
returning a `fe_frame.results.Result` whose metadata is a `fe_frame.run_metadata.RunMetadata`;
usually ``run`` is the back end's own function as a static method
(`fe_frame.solver.reference.run_reference`, `fe_frame.solver.moving_load_run.run_moving_load`,
`exudyn_models.backend.run_exudyn`). Its options are the keyword-only parameters of ``run``
besides ``model`` (`backend_options`); an unknown one is refused by `check_options`, naming the
back end and the option. The back ends are registered by name in `scenarios.backends`.

A back end may also provide ``run_many(scenarios, *, model)``: the scenarios of one structure
and damping as one batch, yielding ``(index, Result or the exception it raised)`` as each
finishes (`fe_frame.solver.moving_load_run.moving_load_results`,
`exudyn_models.many_runs.run_exudyn_many`); `scenarios.backends.simulate_many` uses it.

Every back end ends its run with `finish`: the plausibility check of
`fe_frame.post.plausibility.assess` goes into the result's metadata, and a result no linear model
can mean raises `fe_frame.errors.SimulationError`, however the back end was called.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable, Mapping
from typing import Any, ClassVar, Protocol

from fe_frame.errors import SimulationError
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.post.plausibility import assess
from fe_frame.results import Result
from fe_frame.scenario import Scenario


class Backend(Protocol):
    """A back end as the registry holds it.

    Attributes
    ----------
    name : str
        Its registry name (what ``vsi run --backend`` and a sweep's ``backend`` say).
    run : callable (scenario, *, model=None, **options) -> Result
        Runs ``scenario`` on ``model`` (the scenario's `StructureModel`, built if None) and
        returns the finished result (`finish`); raises `fe_frame.errors.SimulationError` if the
        run fails and `fe_frame.errors.UnsupportedScenarioError` for a scenario it does not model.
    """

    name: ClassVar[str]
    run: ClassVar[Callable[..., Result]]


def backend_options(backend: type[Backend]) -> tuple[str, ...]:
    """The options of ``backend``: the keyword-only parameters of its ``run`` besides ``model``."""
    params = inspect.signature(backend.run).parameters.values()
    return tuple(p.name for p in params if p.kind is inspect.Parameter.KEYWORD_ONLY and p.name != "model")


def check_run_arguments(scenario: object, model: object) -> None:
    """Refuse a ``scenario`` that is not a `Scenario` or a ``model`` that is neither None nor a `StructureModel`,
    naming the argument and the value (before a back end reads them)."""
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a fe_frame.Scenario (scenarios.load_scenario reads a file), "
                         f"got {scenario!r}")
    if model is not None and not isinstance(model, StructureModel):
        raise ValueError(f"model must be a fe_frame.fem.model.StructureModel of the scenario's structure or None, "
                         f"got {model!r}")


def refuse_window(scenario: Scenario, backend: str) -> None:
    """Refuse a scenario whose ``[reduction]`` asks for a window of bays on a back end that runs every bay."""
    window = None if scenario.reduction is None else scenario.reduction.window
    if window is not None:
        raise ValueError(f"scenario {scenario.name!r}: reduction.window = {window!r} runs on the exudyn back end "
                         f"only, not on {backend!r}")


def check_options(backend: type[Backend], options: Mapping[str, Any]) -> None:
    """Refuse an option ``backend`` does not take, naming the back end, the option and the ones it takes."""
    allowed = backend_options(backend)
    unknown = [k for k in options if k not in allowed]
    if unknown:
        raise ValueError(f"back end {backend.name!r} has no option {unknown[0]!r}; its options: "
                         f"{', '.join(allowed) or 'none'}")


def finish(result: Result, scenario: Scenario, model: StructureModel, reduced: ReducedModel | None = None) -> Result:
    """``result`` with the plausibility check of `fe_frame.post.plausibility.assess` in its metadata
    (``reduced``: the reduced basis a reduced back end ran on, whose modes the check looks at).

    Raises
    ------
    SimulationError
        If the result is beyond anything a linear model can mean (a deflection beyond the span).
    """
    p = assess(result, scenario, model, reduced)
    if p.fatal:
        raise SimulationError(f"scenario {scenario.name!r}: implausible result: {'; '.join(p.fatal)}")
    return dataclasses.replace(result, metadata=result.metadata.with_plausibility(p))
