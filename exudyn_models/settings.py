"""Exudyn solver settings of a passage: generalised-α, fixed step, linear solver by size; and of a static solve.

Generalised-α with ρ∞ = 0.9 (DESIGN: 1.0 and plain Newmark diverged once an axle left the
deck), fixed step (no adaptive step: a failed Newton step must fail, not shrink the step
off the time grid), ``endTime = n·dt`` exactly, Newton tolerances at Exudyn's defaults
(DESIGN: loosened ones gave 250 % errors), the Jacobian renewed every step.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii

#: Generalised-α spectral radius at infinite frequency (DESIGN: 1.0 diverged).
SPECTRAL_RADIUS = 0.9

#: Systems with fewer unknowns (ODE2 + constraint equations) than this use Exudyn's dense LU,
#: larger ones the sparse LU (DESIGN: EXUdense beat EigenSparse below ~50 unknowns, the
#: reverse above ~100: the Newton matrix is a diagonal modal block bordered by the
#: constraint rows, which a sparse factorisation handles in O(r·n_c²)).
DENSE_SOLVER_LIMIT = 50


def linear_solver(n_unknowns: int) -> exu.LinearSolverType:
    """Exudyn's linear solver for a Newton system of ``n_unknowns`` unknowns."""
    return exu.LinearSolverType.EXUdense if n_unknowns < DENSE_SOLVER_LIMIT else exu.LinearSolverType.EigenSparse


def simulation_settings(n: int, dt: float, record_every: int, *, spectral_radius: float, jacobian_per_step: bool,
                        n_unknowns: int, timers: bool = False) -> exu.SimulationSettings:
    """Settings of a run of ``n`` steps of ``dt`` [s], sensors every ``record_every``-th step.

    ``n_unknowns`` picks the linear solver (`linear_solver`); ``timers`` switches Exudyn's
    CPU timers on (filled silently with verboseMode 0).
    """
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.startTime = 0.0
    ti.endTime = n * dt
    ti.numberOfSteps = n
    ti.adaptiveStep = False
    ti.automaticStepSize = False
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.newton.modifiedNewtonJacUpdatePerStep = jacobian_per_step
    # The connectors' Jacobian without the derivative of their direction terms: the suspensions act along
    # fixed axes of bodies that pitch by milliradians, so the term is second order. Measured (3-bay viaduct,
    # 25 modes, 5 coaches, multibody train): one Newton iteration per step either way, histories equal to
    # 1.5e-12 of the peak, the run 320 → 270 µs per step (CPU, load 3.9).
    ti.newton.numericalDifferentiation.jacobianConnectorDerivative = False
    s.linearSolver.solverType = linear_solver(n_unknowns)
    # The Newton matrix keeps its sparsity pattern from step to step (connector rows keep their
    # zeros as entries): the sparse LU's ordering is computed once. Measured: bit-identical
    # results, factorisation 96 → 58 µs per step (3-bay viaduct, 25 modes, 5 coaches), 435 → 192
    # µs (10-bay CMS model as one body).
    s.linearSolver.reuseAnalyzedPattern = True
    s.solution.file.write = False  # DESIGN: 3.5× faster
    s.solution.file.writeInitialValues = True  # also gates the t = 0 sensor sample
    # Exudyn stores a sample when t ≥ t_last − 1e-10 and then advances t_last to
    # max(t_last + period, t). Half a step makes every step a sample whatever the round-off
    # in t; for every k-th step the period must be k·dt exactly (t_last accumulates it, and
    # k·dt − dt/2 would drift by half a step per sample); the back end checks the times.
    s.solution.sensors.writePeriod = 0.5 * dt if record_every == 1 else record_every * dt
    s.show.statistics = False
    s.show.computationTime = bool(timers)
    return s


def static_settings(n_unknowns: int = 0) -> exu.SimulationSettings:
    """Settings of a static solve (`MainSystem.SolveStatic`): one load step, loads at full size, Newton at
    Exudyn's default tolerances, sensors not sampled, the linear solver by size (`linear_solver`)."""
    s = exu.SimulationSettings()
    s.staticSolver.numberOfLoadSteps = 1
    s.staticSolver.useLoadFactor = False
    s.staticSolver.verboseMode = 0
    s.solution.file.write = False
    s.solution.sensors.writePeriod = 1e30  # the static solve is not a sample of the run
    s.linearSolver.solverType = linear_solver(n_unknowns)
    s.show.statistics = False
    return s


def internal_sensor(mbs: exu.MainSystem, item: eii.SensorNode | eii.SensorObject) -> int:
    """Add ``item`` as a sensor that keeps its samples in memory (no file: the solution files are off too)."""
    item.storeInternal = True
    item.writeToFile = False
    return mbs.AddSensor(item)
