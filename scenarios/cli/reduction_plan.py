"""The reduced structure of a run, chosen and said before the run: what it keeps, the step it needs, its estimates.

`reduction_plan` builds the reduction a reduced back end would choose for the scenario
(`fe_frame.reduction.choose.reduce_structure`: the scenario's ``[reduction]`` or the automatic
rule), so that ``vsi run`` and ``vsi compare`` print it before the run (a step too coarse for an
explicit choice is refused there, naming the step and the alternative) and hand it to the back
end, which then runs exactly that structure. A scenario that fixes ``[run] n_modes`` keeps
that many normal modes as given.
"""

from __future__ import annotations

from typing import Any

from fe_frame.fem.model import StructureModel
from fe_frame.reduction.choose import reduce_structure
from fe_frame.scenario import Scenario
from scenarios.cli.notes import reduction_note

#: Back ends whose reduced structure is planned here (the modal fast path chooses its normal modes itself).
PLANNED = ("exudyn",)


def reduction_plan(scenario: Scenario, backend: str, model: StructureModel, *,
                   in_compare: bool = False) -> tuple[dict[str, Any], str | None]:
    """The back-end options that run the planned structure, and the sentence to print (None: nothing planned;
    ``in_compare``: said inside ``vsi compare``, which is then not suggested).

    Raises
    ------
    ValueError
        A reduction the scenario's step cannot run (naming the step it needs and the alternative).
    """
    if backend not in PLANNED or (scenario.reduction is None and scenario.n_modes is not None):
        return {}, None
    sel = reduce_structure(model, scenario)
    return {"selection": sel}, reduction_note(sel.info(), scenario.dt, backend=backend, before=True,
                                              in_compare=in_compare)
