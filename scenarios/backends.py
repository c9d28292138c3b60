"""One passage on a named back end: the entry point the CLI, the sweep engine and the studies share.

Back ends (`BACKENDS`):

* ``"reference"``: direct Newmark / Wilson-θ integration of the full coupled FE system
  (`fe_frame.solver.reference.run_reference`);
* ``"exudyn"``: the Exudyn modal co-simulation (`exudyn_models.backend.run_exudyn`), on the
  reduced structure of the automatic mode selection unless the scenario fixes the modes;
* ``"modal"``: the moving-load fast path (`fe_frame.solver.moving_load_run.run_moving_load`):
  the exact modal recursion with the static correction of the truncated modes, for trains of
  moving forces only (a train with mass is refused with the reason); same mode choice.
"""

from __future__ import annotations

from fe_frame.fem.model import StructureModel
from fe_frame.results import Result
from fe_frame.scenario import Scenario

#: Back-end names, the default first.
BACKENDS: tuple[str, ...] = ("reference", "exudyn", "modal")


def check_backend(backend: str, *, field: str = "backend") -> str:
    """Return ``backend`` if it names a back end, else raise ValueError naming ``field`` and the value."""
    if backend not in BACKENDS:
        raise ValueError(f"{field} must be one of {', '.join(map(repr, BACKENDS))}, got {backend!r}")
    return backend


def simulate(scenario: Scenario, backend: str = "reference", *, model: StructureModel | None = None) -> Result:
    """Run ``scenario`` on ``backend``.

    Parameters
    ----------
    scenario : Scenario
    backend : str
        One of `BACKENDS`.
    model : StructureModel, optional
        The scenario's structure already built (a sweep worker's cache); built here if omitted.

    The result carries ``metadata["plausibility"]`` (`checked`): warnings and the deck
    accelerations filtered at f_EN; a result no linear model can mean raises SimulationError.
    """
    check_backend(backend)
    if model is None:
        model = StructureModel.build(scenario.structure, scenario.damping)
    if backend == "reference":
        from fe_frame.solver.reference import run_reference

        result = run_reference(scenario, model=model)
    elif backend == "modal":
        from fe_frame.solver.moving_load_run import run_moving_load

        result = run_moving_load(scenario, model=model)
    else:
        from exudyn_models.backend import run_exudyn  # Exudyn is imported only when it runs

        result = run_exudyn(scenario, model=model)
    return checked(result, scenario, model)


def checked(result: Result, scenario: Scenario, model: StructureModel) -> Result:
    """``result`` with the plausibility check of `fe_frame.post.plausibility` in ``metadata["plausibility"]``.

    Raises
    ------
    SimulationError
        If the result is beyond anything a linear model can mean (a deflection beyond the span).
    """
    from fe_frame.post.plausibility import assess
    from fe_frame.solver.reference import SimulationError

    p = assess(result, scenario, model)
    if p.fatal:
        raise SimulationError(f"scenario {scenario.name!r}: implausible result: {'; '.join(p.fatal)}")
    result.metadata["plausibility"] = p.to_dict()
    return result
