"""The reduced frame as Exudyn bodies: `NodeGenericODE2` + `ObjectGenericODE2`.

One body for a normal-mode (or single Craig–Bampton) model; for a component-mode model
(`fe_frame.reduction.component_modes`) one body per substructure, sharing the nodes of
their interface coordinates.

The body carries the reduced M, K, D of a `fe_frame.fem.reduced_model.ReducedModel` on its r
coordinates q (u ≈ Φ q): diagonal for mass-normalised normal modes, full for
Craig–Bampton; modal or Rayleigh damping comes in through ``ReducedModel.D``. Its
``forceVector`` holds the deck loads Φᵀ Nᵀ P of moving forces (`exudyn_models.deck_loads`);
static wheel loads of vehicles reach the deck through the constraint.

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

from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.reduction.component_modes import ComponentModes


def check_reduced(reduced: ReducedModel, name: str) -> None:
    """Refuse a reduced model Exudyn would integrate into nonsense without failing.

    A mass matrix that is not symmetric positive definite (e.g. a negative entry) lets the
    solve run to the end with displacements of 1e12 m; non-finite entries fail inside Exudyn
    with a less helpful message.

    Raises
    ------
    ValueError
        Naming the scenario and the offending matrix.
    """
    for label in ("M", "K", "D"):
        A = getattr(reduced, label)
        if A.shape != (reduced.n, reduced.n) or not np.all(np.isfinite(A)):
            raise ValueError(f"Scenario {name!r}: ReducedModel.{label} must be a finite {reduced.n}×{reduced.n} matrix")
        if not np.allclose(A, A.T, rtol=1e-10, atol=1e-12 * max(float(np.max(np.abs(A))), 1e-300)):
            raise ValueError(f"Scenario {name!r}: ReducedModel.{label} is not symmetric")
    try:
        np.linalg.cholesky(reduced.M)
    except np.linalg.LinAlgError:
        raise ValueError(f"Scenario {name!r}: ReducedModel.M is not positive definite") from None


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


@dataclass(frozen=True)
class StructureBodies:
    """The reduced structure in its Exudyn system: one body, or one per substructure.

    Attributes
    ----------
    nodes : tuple of int
        `NodeGenericODE2` of each coordinate group.
    node_coords : tuple of ndarray of int
        Reduced coordinates (indices into q) each node holds, in its coordinate order.
    objects : tuple of int
        The `ObjectGenericODE2` of each body (the whole model, or a substructure).
    markers : tuple of int
        A marker on all coordinates of each body, for the wheel–rail constraint.
    body_coords : tuple of ndarray of int
        Reduced coordinates of each body, in its marker's coordinate order.
    n : int
        r, the number of reduced coordinates.
    """

    nodes: tuple[int, ...]
    node_coords: tuple[np.ndarray, ...]
    objects: tuple[int, ...]
    markers: tuple[int, ...]
    body_coords: tuple[np.ndarray, ...]
    n: int

    @property
    def n_bodies(self) -> int:
        return len(self.objects)


def _add_node(mbs: exu.MainSystem, n: int, name: str) -> int:
    zeros = [0.0] * n
    return int(mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=zeros, initialCoordinates=zeros,
                                               initialCoordinates_t=zeros, numberOfODE2Coordinates=n, name=name)))


def _add_body(mbs: exu.MainSystem, nodes: list[int], M: np.ndarray, K: np.ndarray, D: np.ndarray, name: str) -> int:
    n = M.shape[0]
    return int(mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=nodes, massMatrix=matrix_container(M), stiffnessMatrix=matrix_container(K),
        dampingMatrix=matrix_container(_drop_roundoff(D)), forceVector=np.zeros(n),
        jacobianUserFunction=zero_jacobian(n), name=name)))


def add_modal_body(mbs: exu.MainSystem, reduced: ReducedModel) -> StructureBodies:
    """Add ``reduced`` to ``mbs`` as one generic second-order body, at rest and undeformed.

    Its M, K, D (r, r) become the body's mass, stiffness and damping matrices.
    """
    r = reduced.n
    node = _add_node(mbs, r, "frame.q")
    obj = _add_body(mbs, [node], reduced.M, reduced.K, reduced.D, "frame")
    marker = int(mbs.AddMarker(eii.MarkerNodeCoordinates(nodeNumber=node)))
    coords = np.arange(r)
    return StructureBodies((node,), (coords,), (obj,), (marker,), (coords,), r)


def add_substructures(mbs: exu.MainSystem, cms: ComponentModes) -> StructureBodies:
    """Add a component-mode model as one body per substructure sharing interface nodes.

    Every coordinate group of ``cms`` (a substructure's fixed-interface modes, an interface
    node's DOFs) is one node; a substructure's `ObjectGenericODE2` spans its own modes'
    node and its interface nodes, with its Craig–Bampton M, K, D in that order. Exudyn
    adds the bodies' matrices on the shared interface coordinates, which is the assembly
    of the component-mode synthesis.
    """
    nodes = tuple(_add_node(mbs, g.size, f"cms.group{i}") for i, g in enumerate(cms.coordinate_groups))
    group_of = {int(g[0]): i for i, g in enumerate(cms.coordinate_groups)}
    objects, markers = [], []
    for c in cms.components:
        body_nodes = [nodes[group_of[int(g[0])]] for g in c.groups]
        obj = _add_body(mbs, body_nodes, c.M, c.K, c.D, c.name)
        objects.append(obj)
        markers.append(int(mbs.AddMarker(eii.MarkerObjectODE2Coordinates(objectNumber=obj))))
    return StructureBodies(nodes, tuple(cms.coordinate_groups), tuple(objects), tuple(markers),
                           tuple(c.coords for c in cms.components), cms.reduced.n)

