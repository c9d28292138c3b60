"""Columns of A0⁻¹ at the deck DOFs, solved in batches along the deck and kept in a fixed pool.

The coupled system's Woodbury step (`fe_frame.solver.coupled`) needs (A0⁻¹)[f, f] at the DOFs f
under the wheels on the deck. Each column is solved once per run: the train meets the deck DOFs
in order, so a missing column is solved together with the next `COLUMN_BATCH` ones along the deck
(a multi-right-hand-side SuperLU solve costs ~4× less per column than single solves, measured on
3000 DOFs), and only the deck rows of each column are kept. The pool holds the columns between
the first and the last wheel plus some batches; the least recently used are overwritten.
"""

from __future__ import annotations

import numpy as np

from fe_frame.fem.deck import DeckPath

#: Columns solved together along the deck.
COLUMN_BATCH = 32


class DeckColumns:
    """(A0⁻¹)[dofs, dofs] for deck DOFs from cached columns of a factorisation.

    Parameters
    ----------
    factor : object with ``solve(B)``
        The factorisation of A0 (n × n), solving a block of right-hand sides.
    deck : DeckPath
    n : int
        Size of A0.
    train_span : float
        First to last wheel [m] (how many columns must be held at once).
    n_wheels : int
    """

    def __init__(self, factor, deck: DeckPath, n: int, train_span: float, n_wheels: int) -> None:  # noqa: ANN001
        self.factor, self.n = factor, int(n)
        self.n_column_solves = 0
        # Deck DOFs in the order the train meets them, for look-ahead batches of columns.
        order = deck.dofs.ravel()
        order = order[order >= 0]
        _, first = np.unique(order, return_index=True)
        self._deck_order = order[np.sort(first)]
        self._order_pos = np.full(self.n, -1, dtype=int)
        self._order_pos[self._deck_order] = np.arange(self._deck_order.size)
        # Memory n_deck × (train span / element), so each column is solved once per run.
        per_m = self._deck_order.size / max(deck.length, 1e-12)
        size = min(int(per_m * train_span) + 4 * COLUMN_BATCH + 8 * max(n_wheels, 1), self._deck_order.size)
        self._pool = np.zeros((size, self._deck_order.size))
        self._slot = np.full(self.n, -1, dtype=int)
        self._slot_dof = np.full(size, -1, dtype=int)
        self._last_used = np.zeros(size, dtype=np.int64)
        self._clock = 0

    def block(self, dofs: np.ndarray) -> np.ndarray:
        """(A0⁻¹)[dofs, dofs] for deck DOFs ``dofs``, shape (n, n)."""
        self._clock += 1
        slots = self._slot[dofs]
        missing = dofs[slots < 0]
        if missing.size:
            start = int(self._order_pos[missing].min())
            ahead = self._deck_order[start : start + COLUMN_BATCH]
            batch = np.unique(np.concatenate([missing, ahead[self._slot[ahead] < 0]]))
            E = np.zeros((self.n, batch.size), order="F")
            E[batch, np.arange(batch.size)] = 1.0
            X = self.factor.solve(E)[self._deck_order]  # rows in deck order
            self.n_column_solves += int(batch.size)
            # Overwrite the least recently used slots (never those in use this step).
            self._last_used[self._slot[dofs[slots >= 0]]] = self._clock
            free = np.argsort(self._last_used, kind="stable")[: batch.size]
            if np.any(self._last_used[free] == self._clock):
                raise RuntimeError("column cache too small for the wheels on the deck")
            old = self._slot_dof[free]
            self._slot[old[old >= 0]] = -1
            self._pool[free] = X.T
            self._slot[batch] = free
            self._slot_dof[free] = batch
            slots = self._slot[dofs]
        self._last_used[slots] = self._clock
        return self._pool[np.ix_(slots, self._order_pos[dofs])].T
