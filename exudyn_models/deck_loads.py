"""Moving forces on the deck: axle loads without a body, and horizontal (braking, traction) forces,
as generalised forces on the structure.

A moving force P at x(t) on the deck loads the reduced structure with −P·G(x)ᵀ (G the
deck rows, downward P): the moving axle loads of `fe_frame.vehicles.wheel_kinematics`
(`step_loads`) on the rows of each body. A horizontal force F_x at x loads it with F_x·H(x)ᵀ,
H the deck's horizontal rows (axial, and the slope for a force at rail level), the forces being
the scenario's prescribed history (`fe_frame.vehicles.longitudinal`), or the wheels' longitudinal forces a
train's own dynamics gives (`exudyn_models.train_longitudinal`, from the state the PreStep sees). The
prescribed loads of every step are computed in blocks before the solver reaches them and copied into the
bodies' ``forceVector`` in the PreStep;
a body is written only while a force is on it or has just left it. Static wheel loads of vehicles
with bodies are not here: their wheel coordinates carry them to the deck through the contact
(`exudyn_models.train_body`).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import exudyn as exu
import numpy as np
import scipy.sparse as sp

from exudyn_models.deck_rows import DeckRows
from exudyn_models.modal_body import StructureBodies
from exudyn_models.train_body import TrainBody
from exudyn_models.train_longitudinal import TrainLongitudinal
from fe_frame.vehicles.longitudinal import LongitudinalLoads
from fe_frame.vehicles.motion import TrainMotion
from fe_frame.vehicles.wheel_kinematics import WheelKinematics, block_length, step_loads


class MovingLoads:
    """The moving-force axles of a train on a reduced structure.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    structure : StructureBodies
    rows : DeckRows
        Rows on each deck element's body coordinates, in the body's coordinate order.
    element_body : ndarray of int, shape (n_deck_elements,)
    train : TrainBody
    horizontal : bool
        Whether runs carry horizontal deck forces: prescribed ones (`configure` gets them), or with ``dynamics``
        the train's own.
    dynamics : TrainLongitudinal, optional
        The train's longitudinal dynamics, whose wheel forces load the deck (and whose bodies' loads are set)
        each step.
    """

    def __init__(self, mbs: exu.MainSystem, structure: StructureBodies, rows: DeckRows, element_body: np.ndarray,
                 train: TrainBody, horizontal: bool = False, dynamics: TrainLongitudinal | None = None) -> None:
        self.mbs, self.structure, self.rows = mbs, structure, rows
        self.element_body = np.asarray(element_body, dtype=int)
        self.axles = np.flatnonzero(~train.contact)
        self.loads = train.static_loads[self.axles]
        self.s = train.wheel_s[self.axles]
        self.horizontal = bool(horizontal) and dynamics is None  # prescribed horizontal forces
        self.dynamics = dynamics
        self.longitudinal: LongitudinalLoads | None = None
        self.kinematics: WheelKinematics | None = None
        self.dt, self.n_steps = 1.0, 0

    @property
    def active(self) -> bool:
        """Whether there is work per step: moving-force axles or horizontal forces."""
        return bool(self.axles.size) or self.horizontal or self.dynamics is not None

    def configure(self, motion: TrainMotion, dt: float, n_steps: int,
                  longitudinal: LongitudinalLoads | None = None) -> None:
        """Set a run's motion, its horizontal forces and time grid and write the t = 0 loads (before `Assemble`
        or a re-run)."""
        self.kinematics = WheelKinematics(self.rows.deck, motion, self.s)
        self.dt, self.n_steps = float(dt), int(n_steps)
        if (longitudinal is not None) != self.horizontal:
            raise ValueError("MovingLoads: a run's horizontal forces must match the system built for them")
        self.longitudinal = longitudinal
        if self.dynamics is not None:
            self.dynamics.configure(motion, dt, n_steps)
        if not self.active:
            return
        self._block_size = block_length(self.n_steps + 1, self.structure.n_bodies * self.rows.n_loc)
        self._block = -1
        self._loaded = np.ones(self.structure.n_bodies, dtype=bool)  # write every body at t = 0
        self.apply(self.mbs, 0)

    @contextmanager
    def vertical_only(self) -> Iterator[None]:
        """Inside the ``with`` block, the t = 0 loads without the horizontal forces: the static start is the
        equilibrium under the weights, as the reference's (a braking or traction force is applied from t = 0
        on, like a step); the full t = 0 loads are written back on leaving."""
        saved = self.longitudinal
        if saved is None or not self.active:
            yield
            return
        try:
            self.longitudinal = None
            self._rewrite_start()
            yield
        finally:
            self.longitudinal = saved
            self._rewrite_start()

    def _rewrite_start(self) -> None:
        self._block = -1
        self._loaded[:] = True
        self.apply(self.mbs, 0)

    def _fill(self, block: int) -> None:
        b = self._block_size
        k = np.arange(block * b, min((block + 1) * b, self.n_steps + 1))
        wheels = self.kinematics.block(k * self.dt, derivatives=0)
        # Per body, on its own coordinates: a shared interface coordinate is loaded once,
        # by the body whose element carries the force.
        n_loc, n_bodies = self.rows.n_loc, self.structure.n_bodies
        body = self.element_body[wheels.points.element]
        columns = body[:, None] * n_loc + np.arange(n_loc)
        f = sp.csr_matrix((k.size, n_bodies * n_loc))
        if self.axles.size:
            f = step_loads(wheels.step, -self.loads[wheels.wheel], columns, self.rows.values(wheels.points), k.size,
                           n_bodies * n_loc)
        if self.longitudinal is not None:
            step, points, fx = self.longitudinal.forces(k * self.dt)
            columns = self.element_body[points.element][:, None] * n_loc + np.arange(n_loc)
            f = f + step_loads(step, fx, columns, self.rows.horizontal_values(points, self.longitudinal.height),
                               k.size, n_bodies * n_loc)
        self._block, self._f = block, f.toarray().reshape(k.size, n_bodies, n_loc)

    def apply(self, mbs: exu.MainSystem, k: int) -> None:
        """Write step k's loads into the bodies' force vectors (PreStep of step k)."""
        if not self.active:
            return
        block, j = divmod(k, self._block_size)
        if block != self._block:
            self._fill(block)
        f = self._f[j]
        if self.dynamics is not None:
            f = f + self.dynamics.step(mbs, k)
        for b, (obj, coords) in enumerate(zip(self.structure.objects, self.structure.body_coords)):
            fb = f[b, : coords.size]
            loaded = bool(np.any(fb))
            if loaded or self._loaded[b]:
                self.mbs.SetObjectParameter(obj, "forceVector", fb)
            self._loaded[b] = loaded
