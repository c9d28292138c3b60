"""The reduced frame as one Exudyn body: `NodeGenericODE2` + `ObjectGenericODE2`.

The body carries the reduced M, K, D of a `fe_frame.reduction.reduced_model.ReducedModel` on its r
coordinates q (u ≈ Φ q): diagonal for mass-normalised normal modes, full for
Craig–Bampton; modal or Rayleigh damping comes in through ``ReducedModel.D``. Its
``forceVector`` holds the deck loads Φᵀ Nᵀ P of the static wheel loads and moving forces
and is rewritten each step by the contact's PreStep function.

Two Exudyn 1.13 costs shape this module (measured here): an `ObjectGenericODE2` without
a ``jacobianUserFunction`` gets its Jacobian by numerical differentiation, 2r evaluations
of M, K, D products per Newton Jacobian — O(r³) once D is full (Rayleigh or modal damping
projected on the modes is diagonal only up to round-off, ≈1e-13 off the diagonal);
≈2.9 ms per step at r = 50. A user function returning the (zero) Jacobian of the user
force makes Exudyn add K and D directly. And dense numpy matrices are slower than sparse
triplets throughout, so the matrices go to Exudyn as triplets even when full.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import scipy.sparse as sp

from fe_frame.reduction.reduced_model import ReducedModel


@dataclass(frozen=True)
class ModalBody:
    """Item numbers of the modal body in its Exudyn system.

    Attributes
    ----------
    node : int
        The `NodeGenericODE2` holding q (r coordinates).
    object : int
        The `ObjectGenericODE2` with M, K, D and the force vector Φᵀ f [N].
    marker : int
        A `MarkerNodeCoordinates` on all of q, for the wheel–rail constraint.
    n : int
        r, the number of reduced coordinates.
    """

    node: int
    object: int
    marker: int
    n: int


def matrix_container(A: np.ndarray) -> exu.MatrixContainer:
    """``A`` (n, n) as an Exudyn sparse-triplet matrix, exact zeros dropped."""
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrix(sp.csr_matrix(np.asarray(A, dtype=float)), useDenseMatrix=False)
    return mc


#: Damping entries below this fraction of √(|D_ii|·|D_jj|) are projection round-off.
ROUNDOFF = 1e-9


def _drop_roundoff(D: np.ndarray) -> np.ndarray:
    """``D`` without round-off entries, so that a diagonal-in-exact-arithmetic D stays sparse.

    Rayleigh or modal damping projected on mass-normalised modes is diagonal up to ≈1e-13
    relative round-off; kept, those entries make the Newton matrix's modal block full and
    every sparse factorisation dense. Entries below `ROUNDOFF`·√(|D_ii|·|D_jj|) go; a
    genuinely full D (Craig–Bampton, or damping coupling the modes) keeps its entries.
    """
    D = np.asarray(D, dtype=float)
    d = np.sqrt(np.abs(np.diag(D)))
    keep = np.abs(D) > ROUNDOFF * np.outer(d, d)
    np.fill_diagonal(keep, True)
    return np.where(keep, D, 0.0)


def zero_jacobian(n: int):  # noqa: ANN201
    """An `ObjectGenericODE2` ``jacobianUserFunction`` for an object without user forces.

    It returns the zero n × n Jacobian of the (absent) user force, so Exudyn adds the
    object's own K and D analytically instead of differentiating numerically.
    """
    zero = matrix_container(np.zeros((n, n)))

    def jacobian(mbs, t, item, q, q_t, factor_ode2, factor_ode2_t):  # noqa: ANN001, ANN202
        return zero

    return jacobian


def add_modal_body(mbs: exu.MainSystem, reduced: ReducedModel) -> ModalBody:
    """Add ``reduced`` to ``mbs`` as a generic second-order body, at rest and undeformed.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    reduced : ReducedModel
        Its M, K, D (r, r) become the body's mass, stiffness and damping matrices.

    Returns
    -------
    ModalBody
    """
    r = reduced.n
    zeros = [0.0] * r
    node = mbs.AddNode(
        eii.NodeGenericODE2(
            referenceCoordinates=zeros, initialCoordinates=zeros, initialCoordinates_t=zeros,
            numberOfODE2Coordinates=r, name="frame.q",
        )
    )
    D = _drop_roundoff(reduced.D)
    obj = mbs.AddObject(
        eii.ObjectGenericODE2(
            nodeNumbers=[node], massMatrix=matrix_container(reduced.M), stiffnessMatrix=matrix_container(reduced.K),
            dampingMatrix=matrix_container(D), forceVector=np.zeros(r), jacobianUserFunction=zero_jacobian(r),
            name="frame",
        )
    )
    marker = mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=node))
    return ModalBody(node=int(node), object=int(obj), marker=int(marker), n=r)
