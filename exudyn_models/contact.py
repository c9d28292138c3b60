"""Wheel–rail contact model "constraint": every wheel held on the rail by a point constraint.

`ConstraintContact` implements the contact-component protocol of the back end
(`exudyn_models.contact_models.ContactComponent`, registered there for the law "constraint"):
built on the structure bodies, the deck rows and the train (`exudyn_models.train_body.TrainBody`) before `Assemble`;
``configure`` (a run's kinematics and initial states), ``after_assemble``, ``apply``
(the PreStep of step k), ``contact_force``, ``wheel_x``, ``info`` and ``n_c``.

Each contact wheel i obeys

    y_i − G(x_i(t))·q − r(x_i(t)) = 0,      x_i(t) = x_lead(t) − s_i,

with x_i(t) from the train's motion (`fe_frame.vehicles.wheel_kinematics`), G the deck
interpolation rows there (`exudyn_models.deck_rows`; zero off the deck: the rigid approach
track) and r the rail irregularity. The rows and offsets of every step
are computed up front, in blocks of steps, before the solver reaches them; the PreStep
(`ConstraintContact.apply`) only copies step k's rows into Exudyn. The static wheel
loads are carried by the wheel coordinates (the vehicles' weight, or a constant load on them:
`exudyn_models.train_body`), so −λ_i is the whole upward rail force on wheel i.

How the rows reach Exudyn:

* one structure body (normal modes, one Craig–Bampton body): one
  `ObjectConnectorCoordinateVector` with a row per wheel between the body's coordinates
  (marker 0) and the wheels' node (marker 1), X1·y − X0·q − v_off = 0 with X1 = I, X0 = G
  written into ``scalingMarker0`` ("scaling") or given by a constraint user function and
  its Jacobian [−G, I] ("user-function"). Exudyn 1.13 multiplies ``scalingMarker0``
  (n_c × r) by its marker's r × r identity Jacobian at every residual, O(n_c·r²), so above
  a size the user function wins ("auto", `SCALING_MAX_WORK`);
* several bodies (component modes): a wheel's row is non-zero only on the substructure
  under it. Either one user-function connector for all wheels on a carrier of all
  structure nodes ("user-function", the "auto" choice), or one connector per (wheel,
  substructure) on that substructure's coordinates only, active while the wheel is on it
  (inactive: λ = 0; "scaling"). The second keeps every connector small, but Exudyn's fixed
  cost per connector, active or not, grows with wheels × bays.

Where a wheel crosses a point where the rail's height, slope or (at cracked elements)
curvature jumps, its state is re-seated (`exudyn_models.reseat`).
"""

from __future__ import annotations

from collections.abc import Callable

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models.constraint_route import ConstraintMode, resolve_constraint
from exudyn_models.contact_models import ContactInfo, ContactSetup
from exudyn_models.deck_rows import DeckRows
from exudyn_models.modal_body import StructureBodies, matrix_container, zero_jacobian
from exudyn_models.reseat import Reseater, pieces, reseat_nodes
from exudyn_models.train_body import TrainBody, set_wheel_states
from fe_frame.track.irregularity import Irregularity
from fe_frame.vehicles.motion import TrainMotion
from fe_frame.vehicles.wheel_kinematics import WheelKinematics, block_length

#: Steps whose rows are computed together at most (fewer beyond `fe_frame.vehicles.wheel_kinematics.BLOCK_FLOATS`).
MAX_BLOCK_STEPS = 512


class ConstraintContact:
    """The "constraint" contact model of one train on one reduced structure.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system, before `Assemble`.
    structure : StructureBodies
    rows : DeckRows
        Rows on each deck element's body coordinates (``rows.element_coords``).
    element_body : ndarray of int, shape (n_deck_elements,)
        The body of each deck element.
    train : TrainBody
    irregularity : Irregularity or None
        Rail profile [m], the same on and off the deck.
    reseat_at : ndarray of int
        Interior deck node positions where wheels are re-seated (`exudyn_models.reseat.reseat_nodes`).
    constraint : {"auto", "scaling", "user-function"}
        How the rows reach a single body's connector (see the module notes).
    carrier_bodies : tuple of int, optional
        Several bodies, one connector: the bodies whose deck the wheels reach in the run (default all); the
        connector's rows span only their coordinates, and a wheel reaching another body fails the run.
    """

    name = "constraint"
    starts_static = True  # the run starts in the static equilibrium of structure and train (exudyn_models.static_start)

    @classmethod
    def separate_wheels(cls, setup: ContactSetup) -> bool:
        """Whether the train needs one node per wheel (one connector per wheel and substructure)."""
        return setup.structure.n_bodies > 1 and setup.constraint == "scaling"

    @classmethod
    def build(cls, setup: ContactSetup, train: TrainBody) -> ConstraintContact:
        """The constraints of ``train``, re-seated where `exudyn_models.reseat.reseat_nodes` says."""
        # A changing speed puts the crossings of nodes off the step grid: a wheel crossing an unselected node
        # between two steps rings at the Nyquist rate (1.4–1.9 % of the dynamic contact force), so every node.
        every_node = setup.reseat_every_node or setup.scenario.varying_speed
        reseat_at = reseat_nodes(setup.model.mesh, setup.rows, setup.reduced.K, every_node=every_node)
        return cls(setup.mbs, setup.structure, setup.rows, setup.element_body, train, setup.scenario.irregularity,
                   reseat_at=reseat_at, constraint=setup.constraint, carrier_bodies=setup.contact_bodies)

    def info(self) -> ContactInfo:
        """What the contact model did in the last run, for the run's metadata."""
        return ContactInfo(self.name, self.constraint, self.reseater.n_reseats, {"reseat": self.reseater.time_s})

    def __init__(self, mbs: exu.MainSystem, structure: StructureBodies, rows: DeckRows, element_body: np.ndarray,
                 train: TrainBody, irregularity: Irregularity | None, *, reseat_at: np.ndarray,
                 constraint: ConstraintMode = "auto", carrier_bodies: tuple[int, ...] | None = None) -> None:
        constraint = resolve_constraint(structure, constraint, int(np.count_nonzero(train.contact)))
        self.constraint = constraint
        #: One connector per (wheel, body), or one for all wheels.
        self.per_body = structure.n_bodies > 1 and constraint == "scaling"
        self.mbs, self.structure, self.rows, self.train = mbs, structure, rows, train
        self.element_body = np.asarray(element_body, dtype=int)
        self.wheels = np.flatnonzero(train.contact)  # indices into the train's wheels
        self.n_c = int(self.wheels.size)
        self.reseat_at = np.asarray(reseat_at, dtype=int)
        self.carrier_bodies = tuple(range(structure.n_bodies)) if carrier_bodies is None else tuple(carrier_bodies)
        self.reseater = Reseater(rows, irregularity, train.wheel_mass)
        self.irregularity = irregularity
        self._prescribed: tuple[int, np.ndarray] | None = None  # `prescribe_offsets`
        self._offsets_vary = irregularity is not None
        self.connectors: np.ndarray = np.zeros((self.n_c, 0), dtype=int)  # (n_c, n_bodies), or (1, 1) for one body
        self.kinematics: WheelKinematics | None = None  # of the contact wheels, set by `configure`
        self._all_wheels: WheelKinematics | None = None
        self.dt, self.n_steps = 1.0, 0
        if self.n_c:
            self._build()

    # -- Exudyn items ---------------------------------------------------------------------
    def _build(self) -> None:
        mbs, n_c, st = self.mbs, self.n_c, self.structure
        if not self.per_body:
            wheels = self.train.wheel_marker
            r = st.n
            marker = st.markers[0]
            self._carrier_order = np.arange(r)
            if st.n_bodies > 1:
                # A carrier with zero matrices bundles the structure nodes of the bodies the wheels reach (all,
                # or ``carrier_bodies``) for one marker; its coordinates are the nodes' in node order.
                coords = np.concatenate([st.body_coords[b] for b in self.carrier_bodies])
                nodes = [i for i, c in enumerate(st.node_coords) if np.isin(c, coords).all()]
                r = int(sum(st.node_coords[i].size for i in nodes))
                carrier = mbs.AddObject(eii.ObjectGenericODE2(
                    nodeNumbers=[st.nodes[i] for i in nodes], massMatrix=matrix_container(np.zeros((r, r))),
                    jacobianUserFunction=zero_jacobian(r), name="structure-carrier"))
                marker = int(mbs.AddMarker(eii.MarkerObjectODE2Coordinates(objectNumber=carrier)))
                self._carrier_order = np.concatenate([st.node_coords[i] for i in nodes])
            self._n_rows = r
            if self.constraint == "scaling":
                item = eii.ObjectConnectorCoordinateVector(
                    markerNumbers=[marker, wheels], scalingMarker0=np.zeros((n_c, r)),
                    scalingMarker1=np.eye(n_c), offset=np.zeros(n_c), name="wheel-rail")
            else:
                # scalingMarker0 only sets the number of equations; the user functions use the
                # rows and offsets the PreStep copies for the step.
                item = eii.ObjectConnectorCoordinateVector(
                    markerNumbers=[marker, wheels], scalingMarker0=np.zeros((n_c, 1)),
                    constraintUserFunction=self._constraint_uf, jacobianUserFunction=self._jacobian_uf,
                    name="wheel-rail")
                self._jac = np.zeros((n_c, r + n_c))
                self._jac[:, r:] = np.eye(n_c)
                self._rows_k, self._offset_k = np.zeros((n_c, r)), np.zeros(n_c)
            self._connector = int(mbs.AddObject(item))
            self.connectors = np.array([[self._connector]], dtype=int)
            self._sensor = int(mbs.AddSensor(eii.SensorObject(objectNumber=int(self.connectors[0, 0]),
                                                              outputVariableType=exu.OutputVariableType.Force,
                                                              storeInternal=True, writeToFile=False)))
            return
        # One connector per (wheel, body), on that body's coordinates and the wheel's own node.
        con = np.empty((n_c, st.n_bodies), dtype=int)
        for i in range(n_c):
            wheel = int(mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=self.train.wheel_nodes[i])))
            for b in range(st.n_bodies):
                con[i, b] = mbs.AddObject(eii.ObjectConnectorCoordinateVector(
                    markerNumbers=[st.markers[b], wheel], scalingMarker0=np.zeros((1, st.body_coords[b].size)),
                    scalingMarker1=np.eye(1), offset=np.zeros(1), activeConnector=False,
                    name=f"wheel{i + 1}-body{b + 1}"))
        self.connectors = con
        self._body_size = np.array([c.size for c in st.body_coords])

    def _constraint_uf(self, mbs, t, item, q, q_t, velocity_level):  # noqa: ANN001, ANN202
        """y − G q − r for the step's rows (Exudyn constraintUserFunction; q = (modal q, wheel y))."""
        if velocity_level:  # the index-3 generalised-α solver asks for the position level only
            raise RuntimeError("the wheel-rail constraint is position-level only")
        q = np.asarray(q)
        n = self._n_rows
        return q[n:] - self._rows_k @ q[:n] - self._offset_k

    def _jacobian_uf(self, mbs, t, item, q, q_t, velocity_level):  # noqa: ANN001, ANN202
        """∂c/∂(q, y) = [−G, I] (Exudyn jacobianUserFunction)."""
        return self._jac

    # -- precomputed rows -----------------------------------------------------------------
    def wheel_x(self, t: np.ndarray | float) -> np.ndarray:
        """Positions [m] of all wheels, shape (n_t, n_w), at times t (n_t,)."""
        return self._all_wheels.positions(t)

    def _fill(self, block: int) -> None:
        """Rows, offsets, bodies and re-seats of the steps of ``block`` (and the step before it)."""
        b = self._block_size
        k = np.arange(max(block * b - 1, 0), min((block + 1) * b, self.n_steps + 1))
        wheels = self.kinematics.block(k * self.dt, derivatives=0)
        x, branch, on = wheels.x, wheels.branch, wheels.on  # (n_k, n_c)
        piece = pieces(branch, self.reseat_at, self.rows.deck.elements.size)
        # Re-seats: where a wheel's rail piece changes, and every wheel in the first step, each from its
        # position one step before; the deck weights of both pieces there are computed here, ahead.
        event = np.zeros_like(branch, dtype=bool)
        event[1:] = (piece[1:] != piece[:-1]) | (k[1:, None] == 1)
        row, wheel = np.nonzero(event)
        x_old, b_old, b_new = x[row - 1, wheel], branch[row - 1, wheel], branch[row, wheel]
        self._reseats = (wheel, x_old, b_old, b_new, self.reseater.weights(x_old, b_new),
                         self.reseater.weights(x_old, b_old))
        rows = np.zeros(x.shape + (self.rows.n_loc,))
        rows[wheels.step, wheels.wheel] = self.rows.values(wheels.points)
        first = 1 if block > 0 else 0  # row 0 is the previous block's last step
        x, branch, on, rows = x[first:], branch[first:], on[first:], rows[first:]
        # Steps j of the block hold re-seats _reseats[...][start[j]:start[j + 1]].
        self._reseat_start = np.searchsorted(row - first, np.arange(x.shape[0] + 1)).tolist()
        self._block = block
        self._x, self._on = x, on
        # Python lists: the per-step tests in `apply` are then list look-ups, not numpy calls.
        self._on_any = np.any(on, axis=1).tolist()
        self._body = self.element_body[np.clip(branch, 0, self.element_body.size - 1)]
        off = np.any(on & ~np.isin(self._body, self.carrier_bodies), axis=1)  # a wheel on a body without rows
        self._lost = off.tolist()
        if self.structure.n_bodies > 1 and not self.per_body:
            # Local rows to the carrier's order (a padding -1, or a coordinate off the carrier, goes to a dropped
            # last column).
            n_rows = self._n_rows
            pos = np.full(self.structure.n + 1, n_rows)
            pos[self._carrier_order] = np.arange(n_rows)
            local = self.rows.element_coords[np.clip(branch, 0, self.element_body.size - 1)]
            cols = pos[local]
            # Steps whose rows leave the carrier, or off its bodies (a list: one look-up per step in `apply`).
            self._lost = (np.any((cols == n_rows) & (local >= 0) & (rows != 0.0), axis=(1, 2)) | off).tolist()
            full = np.zeros(x.shape + (n_rows + 1,))
            np.put_along_axis(full, cols, rows, axis=2)
            rows = full[..., :-1]
        self._rows = rows
        self._offset = self.reseater.rail(x, 0)
        if self._prescribed is not None:
            start, table = self._prescribed
            j = k[first:] - start
            inside = (j >= 0) & (j < table.shape[0])
            self._offset[inside] += table[j[inside]]

    def prescribe_offsets(self, start: int, table: np.ndarray | None, moving_rail: Callable | None = None) -> None:
        """Add ``table[j]`` (shape (n_steps, n_c), [m]) to the contact wheels' rail at step ``start + j`` (zero at
        the other steps), on top of the irregularity: a rail that moves with time, such as the deck's motion carried
        outside the model (`exudyn_models.moving_window`). None removes it. Call after `configure`.

        ``moving_rail`` (x, branch, t) -> (4, n): that motion's deck part on rail piece ``branch`` at x, t, as
        `exudyn_models.reseat.Reseater.deck_part`'s, so that re-seats move the wheels by its jumps too."""
        self.reseater.moving_rail = moving_rail
        if table is not None:
            table = np.asarray(table, dtype=float)
            if table.ndim != 2 or table.shape[1] != self.n_c or not np.all(np.isfinite(table)):
                raise ValueError(f"prescribed rail offsets must be a finite (n_steps, {self.n_c}) table, got shape "
                                 f"{table.shape}")
        self._prescribed = None if table is None else (int(start), table)
        self._offsets_vary = self.irregularity is not None or table is not None
        self._block = -1  # the rows and offsets are filled again

    def _step(self, k: int) -> int:
        block, j = divmod(k, self._block_size)
        if block != self._block:
            self._fill(block)
        return j

    def _write(self, j: int) -> None:
        """Copy the rows and offsets of step j of the current block into Exudyn."""
        mbs, con = self.mbs, self.connectors
        if not self.per_body:
            on = self._on_any[j]
            if self.constraint == "scaling":
                if on or self._any_on:  # rows off the deck stay zero: no write
                    mbs.SetObjectParameter(self._connector, "scalingMarker0", self._rows[j])
                if self._offsets_vary:
                    mbs.SetObjectParameter(self._connector, "offset", self._offset[j])
            else:
                self._rows_k, self._offset_k = self._rows[j], self._offset[j]
                self._jac[:, : self._n_rows] = -self._rows_k
            self._any_on = on
            return
        body = self._body[j]
        for i in np.flatnonzero(body != self._active):
            mbs.SetObjectParameter(int(con[i, self._active[i]]), "activeConnector", False)
            mbs.SetObjectParameter(int(con[i, body[i]]), "activeConnector", True)
        write = self._on[j] | self._was_on
        for i in np.flatnonzero(write):
            c = int(con[i, body[i]])
            mbs.SetObjectParameter(c, "scalingMarker0", self._rows[j, i, None, : self._body_size[body[i]]])
            if self._offsets_vary:
                mbs.SetObjectParameter(c, "offset", self._offset[j, i : i + 1])
        if self._offsets_vary:
            for i in np.flatnonzero(~write):
                mbs.SetObjectParameter(int(con[i, body[i]]), "offset", self._offset[j, i : i + 1])
        self._active, self._was_on = body.copy(), self._on[j].copy()

    # -- run ------------------------------------------------------------------------------
    def configure(self, motion: TrainMotion, dt: float, n_steps: int) -> None:
        """Set a run's motion and time grid, write the t = 0 rows and the wheels' initial states.

        Call before `Assemble` (first run) or before `AssembleInitializeSystemCoordinates`
        (re-used system): Exudyn computes the initial accelerations from the parameters
        and node initial values present when the solver starts.
        """
        self.kinematics = WheelKinematics(self.rows.deck, motion, self.train.wheel_s[self.wheels])
        self._all_wheels = WheelKinematics(self.rows.deck, motion, self.train.wheel_s)
        self.dt, self.n_steps = float(dt), int(n_steps)
        self.reseater.reset(motion, self.dt)
        self._prescribed, self._offsets_vary = None, self.irregularity is not None  # a run starts on the rail alone
        self.reseater.moving_rail = None
        if not self.n_c:
            return
        self._several = self.per_body
        # One connector on a carrier of the structure coordinates holds each step's rows on all of them; at most
        # MAX_BLOCK_STEPS, so that a run continued from a later step (`seek`) fills only what it reaches.
        carrier = self.structure.n_bodies > 1 and not self.per_body
        floats = self.n_c * (self._n_rows + 1 if carrier else self.rows.n_loc)
        self._block_size = min(MAX_BLOCK_STEPS, block_length(self.n_steps + 1, floats))
        self._block = -1
        self._lam: list[np.ndarray] = []
        if self.per_body:
            j = self._step(0)
            self._active = self._body[j].copy()
            for i in range(self.n_c):  # a re-used system: every connector back to its t = 0 state
                for b in range(self.structure.n_bodies):
                    active = bool(b == self._active[i])
                    self.mbs.SetObjectParameter(int(self.connectors[i, b]), "activeConnector", active)
            self._was_on = np.ones(self.n_c, dtype=bool)
        self._any_on = True
        self._write(self._step(0))
        x0 = self._x[0]
        # The structure starts undeformed at rest (q = q̇ = 0): each wheel is at r(x), moving with V·r'(x).
        y0, v0 = self.reseater.rail(x0, 0), float(motion.velocity(0.0)) * self.reseater.rail(x0, 1)
        set_wheel_states(self.mbs, self.train, y0, v0)

    def seek(self, k: int) -> None:
        """Write step k's rows and offsets into Exudyn (after `configure`): a run continued from t_k."""
        if self.n_c:
            self._write(self._step(k))

    def after_assemble(self) -> None:
        """Look up the global ODE2 indices of q and of the wheel coordinates (after `Assemble`)."""
        mbs, st = self.mbs, self.structure
        iq = np.empty(st.n, dtype=int)
        for node, coords in zip(st.nodes, st.node_coords):
            iq[coords] = mbs.GetNodeODE2Index(node) + np.arange(coords.size)
        self.reseater.q_index = iq
        if self.n_c:
            self.reseater.wheel_index = self.train.wheel_indices(mbs.GetNodeODE2Index)
            if self.per_body:
                self._lam_index = np.array([[mbs.systemData.GetObjectLTGAE(int(c))[0] for c in row]
                                            for row in self.connectors], dtype=int)

    def apply(self, mbs: exu.MainSystem, k: int) -> None:
        """PreStep work for step k (ending at t_k): record λ(t_{k−1}), copy rows, re-seat.

        Kept lean: at a few µs per step for a small model, every Python call here shows.
        """
        block, j = divmod(k, self._block_size)
        if block != self._block:
            self._fill(block)
        if self._lost[j]:
            raise RuntimeError(f"at t = {k * self.dt:.6g} s a wheel reaches a structure body outside the contact's "
                               f"bodies {list(self.carrier_bodies)}")
        if self._several:
            self._record_lambda()
        self._write(j)
        a, b = self._reseat_start[j], self._reseat_start[j + 1]
        if b > a:
            wheel, x_old, b_old, b_new, w_new, w_old = self._reseats
            self.reseater.apply(mbs, wheel[a:b], x_old[a:b], b_old[a:b], b_new[a:b], first=k == 1,
                                weights=(w_new[:, a:b], w_old[:, a:b]), t=(k - 1) * self.dt)

    def _record_lambda(self) -> None:
        lam = np.asarray(self.mbs.systemData.GetAECoordinates(configuration=exu.ConfigurationType.Current))
        self._lam.append(lam[self._lam_index[np.arange(self.n_c), self._active]])

    def contact_force(self, keep: np.ndarray) -> np.ndarray:
        """Upward rail force on every wheel [N], shape (n_w, n_keep), at the kept step numbers ``keep``.

        Moving-force axles carry their load; wheels −λ, with the t = 0 correction of the re-seat.
        """
        cf = np.tile(self.train.static_loads[:, None], (1, keep.size))
        if self.n_c:
            if not self.per_body:
                lam = np.asarray(self.mbs.GetSensorStoredData(self._sensor))[:, 1:]
                lam = lam[: keep.size].T.reshape(self.n_c, keep.size)
            else:
                self._record_lambda()  # the last step's
                lam = np.array(self._lam).T[:, keep]
            cf[self.wheels] = -lam
            cf[self.wheels, 0] += self.reseater.initial_force_correction
        return cf
