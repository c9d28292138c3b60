"""The exceptions every back end raises: a run that failed, and a scenario a back end does not model.

They live here, apart from any back end, so that a caller (the ``vsi`` command line, the sweep
engine, a study) catches one class whichever back end ran, and so that importing them loads
nothing else.
"""

from __future__ import annotations


class SimulationError(RuntimeError):
    """A run that failed (diverged, non-finite, a solver error, a result no linear model can mean).

    The message names the scenario and, where known, the time or step.
    """


class UnsupportedScenarioError(ValueError):
    """A back end asked to run a scenario it does not model (a train with mass on the moving-force
    path, a free-wheel contact law on the reference, a contact law without an Exudyn component).

    A `ValueError`: like any other bad input it is reported with the reason and which back end
    can run the scenario instead.
    """
