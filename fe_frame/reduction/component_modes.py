"""Component-mode synthesis: the frame split into substructures, each reduced by Craig–Bampton.

The frame is cut at *interface nodes* on the deck (by default every deck node where a
column meets the deck, except the deck ends: one substructure per bay, its deck beam and
the column at its right end, the first bay also the leftmost column). Each substructure s
is reduced on its own element matrices K_s, M_s by Craig–Bampton (Craig & Bampton 1968):

    u_s = [u_i; u_b] = [Φ_i  Ψ; 0  I] [η_s; u_b],   Ψ = −K_ii⁻¹ K_ib,

with Φ_i the fixed-interface normal modes (interface DOFs held) up to a cut-off frequency
and Ψ the static constraint modes of its interface DOFs u_b. The reduced coordinates of
the assembly are q = (η_0, η_1, …, u_b of every interface node); a substructure's
matrices live on its own η_s and the u_b of the interface nodes it touches, and the
assembled M, K, D are their sum on the shared interface coordinates. A deck element lies
inside one substructure, so the deflection under a wheel depends only on that
substructure's coordinates: the number of coordinates a wheel couples to is fixed by the
bay, not by the length of the viaduct.

Damping must be Rayleigh (or none): C = αM + βK assembles element by element, so
D_s = α M_s + β K_s summed over the substructures is exactly Tᵀ C T. Modal damping
(a global low-rank term) has no substructure split and is refused.

A crack located exactly on an interface node (at an element end) would be attributed to
one substructure by the mesh's element choice alone; such a split is refused, naming the
crack. Output points need no treatment: they are read through the global basis T, which
is exact on interface nodes too.

The whole assembly is also returned as one `ReducedModel` (kind "component-modes", basis
T on the free DOFs), so the reference back end integrates exactly the same equations.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from fe_frame.fem.assembly import element_matrices
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel

#: Relative tolerance on positions [-, of the deck length] when matching interface x to nodes.
POSITION_TOL = 1e-9


@dataclass(frozen=True)
class Component:
    """One substructure of a `ComponentModes` model.

    Attributes
    ----------
    name : str
        "bay1", "bay2", … in deck order.
    elements : ndarray of int
        Mesh elements it holds.
    coords : ndarray of int, shape (n_s,)
        Its reduced coordinates in q: its fixed-interface modes, then its interface DOFs.
    groups : tuple of ndarray of int
        ``coords`` split into the coordinate groups of `ComponentModes.coordinate_groups`.
    M, K, D : ndarray, shape (n_s, n_s)
        Its Craig–Bampton mass [kg-ish: mass-normalised modes], stiffness and damping.
    fixed_interface_hz : ndarray
        Frequencies of the fixed-interface modes kept [Hz].
    """

    name: str
    elements: np.ndarray
    coords: np.ndarray
    groups: tuple[np.ndarray, ...]
    M: np.ndarray
    K: np.ndarray
    D: np.ndarray
    fixed_interface_hz: np.ndarray

    @property
    def n_modes(self) -> int:
        return int(self.fixed_interface_hz.size)


@dataclass(frozen=True)
class ComponentModes:
    """A frame as Craig–Bampton substructures sharing interface coordinates.

    Attributes
    ----------
    reduced : ReducedModel
        The assembly as one reduced model (kind "component-modes").
    components : tuple of Component
    interface_nodes : ndarray of int
        Mesh nodes on the interfaces, left to right.
    coordinate_groups : tuple of ndarray of int
        Partition of q: each component's fixed-interface modes (if any), then each
        interface node's free DOFs.
    deck_component : ndarray of int, shape (n_deck_elements,)
        The component holding each deck element.
    """

    reduced: ReducedModel
    components: tuple[Component, ...]
    interface_nodes: np.ndarray
    coordinate_groups: tuple[np.ndarray, ...]
    deck_component: np.ndarray


def _deck_nodes(model: StructureModel) -> tuple[np.ndarray, np.ndarray]:
    """Deck node indices and their x [m], left to right."""
    mesh, deck = model.mesh, model.deck
    els = np.asarray(deck.elements)
    nodes = np.r_[mesh.elements[els, 0], mesh.elements[els[-1], 1]]
    return nodes, deck.x_start


def interface_nodes(model: StructureModel, interfaces: Sequence[float] | None = None) -> np.ndarray:
    """Mesh nodes of the interfaces: at deck x ``interfaces`` [m], or every interior column joint.

    Raises
    ------
    ValueError
        If an interface x is not an interior deck node (naming ``interfaces[i]`` and its value).
    """
    nodes, x = _deck_nodes(model)
    L = model.deck.length
    if interfaces is not None:
        _check_interfaces(interfaces)
    if interfaces is None:
        deck_set = set(np.asarray(model.deck.elements).tolist())
        touching = np.zeros(model.mesh.n_nodes, dtype=bool)
        for e in range(model.mesh.n_elements):
            if e not in deck_set:
                touching[model.mesh.elements[e]] = True
        return nodes[1:-1][touching[nodes[1:-1]]]
    out = []
    for i, xi in enumerate(interfaces):
        j = int(np.argmin(np.abs(x - float(xi))))
        if not 0 < j < nodes.size - 1 or abs(x[j] - float(xi)) > POSITION_TOL * L:
            raise ValueError(f"interfaces[{i}] = {xi!r} m is not an interior deck node "
                             f"(deck nodes lie at 0, {x[1]:.6g}, … {L:.6g} m)")
        out.append(nodes[j])
    return np.unique(np.asarray(out, dtype=int))


def _check_interfaces(interfaces: Sequence[float]) -> None:
    """Refuse an interface list that is not a non-empty sequence of distinct numbers, naming the entry."""
    if isinstance(interfaces, (str, bytes)) or not isinstance(interfaces, Sequence | np.ndarray):
        raise ValueError(f"interfaces must be a sequence of deck x [m] (or None), got {interfaces!r}")
    values = list(interfaces)
    if not values:
        raise ValueError("interfaces = [] names no interface; give deck x [m], or None for one substructure per bay")
    for i, xi in enumerate(values):
        if isinstance(xi, (bool, np.bool_)) or not isinstance(xi, (int, float, np.integer, np.floating)):
            raise ValueError(f"interfaces[{i}] must be a deck x [m], got {xi!r} ({type(xi).__name__})")
    for i, xi in enumerate(values):
        if values.index(xi) != i:
            raise ValueError(f"interfaces[{i}] = {xi!r} m repeats interfaces[{values.index(xi)}]")


def _check_cracks(model: StructureModel, iface: np.ndarray) -> None:
    mesh = model.mesh
    on = set(iface.tolist())
    for e, crack in ((e, c) for e, cs in mesh.cracks.items() for c in cs):
        for end, at in ((0, crack.xi <= POSITION_TOL), (1, crack.xi >= 1.0 - POSITION_TOL)):
            node = int(mesh.elements[e, end])
            if at and node in on:
                xy = mesh.nodes[node]
                raise ValueError(
                    f"the crack in element {e} (point {e + 1}, member {int(mesh.element_member[e])}) lies on the "
                    f"substructure interface node at ({xy[0]:.6g}, {xy[1]:.6g}) m; move the crack or the interface")


def _components(model: StructureModel, iface: np.ndarray) -> list[np.ndarray]:
    """Element sets of the substructures, in deck order (deckless parts merged to their left bay)."""
    mesh = model.mesh
    parent = np.arange(mesh.n_elements)

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = int(parent[a])
        return a

    cut = set(iface.tolist())
    by_node: dict[int, list[int]] = {}
    for e, (a, b) in enumerate(mesh.elements):
        for n in (int(a), int(b)):
            by_node.setdefault(n, []).append(e)
    for n, els in by_node.items():
        if n not in cut:
            for e in els[1:]:
                parent[find(e)] = find(els[0])
    roots = np.array([find(e) for e in range(mesh.n_elements)])
    deck = np.asarray(model.deck.elements)
    deck_roots = list(dict.fromkeys(roots[deck].tolist()))  # deck order
    for r in set(roots.tolist()) - set(deck_roots):
        touched = {n for e in np.flatnonzero(roots == r) for n in mesh.elements[e].tolist()} & cut
        # Merge into the leftmost deck component sharing one of its interface nodes.
        owner = next(d for d in deck_roots if any(n in touched for e in np.flatnonzero(roots == d)
                                                   for n in mesh.elements[e].tolist()))
        roots[roots == r] = owner
    return [np.flatnonzero(roots == d) for d in deck_roots]


def _local_matrices(model: StructureModel, elements: np.ndarray, free: np.ndarray):  # noqa: ANN202
    """K_s, M_s of ``elements`` on free DOFs ``free`` (indices into the free-DOF vector)."""
    mesh, index = model.mesh, model.system.dofs.index
    pos = {int(f): i for i, f in enumerate(free)}
    K = np.zeros((free.size, free.size))
    M = np.zeros_like(K)
    for e in elements:
        ke, me = element_matrices(mesh, int(e))
        d = index[mesh.element_dofs(int(e))]
        keep = np.flatnonzero(d >= 0)
        loc = np.array([pos[int(d[k])] for k in keep])
        K[np.ix_(loc, loc)] += ke[np.ix_(keep, keep)]
        M[np.ix_(loc, loc)] += me[np.ix_(keep, keep)]
    return K, M


def _with_static_vectors(model: StructureModel, els: np.ndarray, interior: np.ndarray, chol, Kii: np.ndarray,
                         Mii: np.ndarray, lam: np.ndarray, phi: np.ndarray, n_vectors: int):  # noqa: ANN001, ANN202
    """``lam``, ``phi`` with the substructure's leading static residual vectors appended (Ritz-diagonalised).

    Unit vertical loads at the nodes and element centres of the substructure's deck, with its
    interface DOFs held: the static shapes K_ii⁻¹F not in its fixed-interface modes (the static
    correction of `fe_frame.reduction.static_vectors`, inside one substructure). An SVD keeps the
    leading ``n_vectors``; they are made M_ii-orthonormal to the modes and among themselves and
    diagonalised in (K_ii, M_ii), so every coordinate of the substructure stays a Ritz mode.
    """
    deck = model.deck
    pos = {int(e): k for k, e in enumerate(deck.elements)}
    ks = sorted(pos[int(e)] for e in els if int(e) in pos)
    if not ks:
        return lam, phi
    x0, x1 = deck.x_start[ks], deck.x_start[np.asarray(ks) + 1]
    xs = np.unique(np.concatenate([x0, 0.5 * (x0 + x1), x1]))
    F = np.column_stack([deck.point_loads(x, 1.0)[interior] for x in xs])
    R = sla.cho_solve(chol, F)
    if phi.shape[1]:
        R = R - phi @ ((phi.T @ F) / lam[:, None])
    U, sv, _ = np.linalg.svd(R, full_matrices=False)
    if sv.size == 0 or sv[0] == 0:
        return lam, phi
    V = U[:, : min(n_vectors, int(np.count_nonzero(sv > sv[0] * 1e-10)))]
    for _ in range(2):  # M_ii-orthogonal to the modes, twice for round-off
        V = V - phi @ (phi.T @ (Mii @ V))
    G = V.T @ Mii @ V
    g, Q = np.linalg.eigh(0.5 * (G + G.T))
    ok = g > g.max() * 1e-12
    V = V @ (Q[:, ok] / np.sqrt(g[ok]))
    mu, W = np.linalg.eigh(0.5 * (V.T @ Kii @ V + (V.T @ Kii @ V).T))
    return np.r_[lam, mu], np.hstack([phi, V @ W])


def component_modes(
    model: StructureModel,
    *,
    max_frequency_hz: float,
    interfaces: Sequence[float] | None = None,
    max_modes: int | None = None,
    static_vectors: int = 0,
) -> ComponentModes:
    """Split ``model`` at its interfaces and reduce each substructure by Craig–Bampton.

    Parameters
    ----------
    model : StructureModel
        Its damping must be Rayleigh or none.
    max_frequency_hz : float
        Each substructure keeps its fixed-interface modes up to this frequency [Hz]
        (the selection rule's cut-off, `fe_frame.reduction.mode_selection.Band.cutoff_hz`).
        0 keeps none: the constraint modes alone, a static condensation on the interfaces. A
        positive cut-off below every fixed-interface mode is refused (it gives the same).
    interfaces : sequence of float, optional
        Deck x [m] of the interface nodes, distinct; default every interior deck node with a column.
    max_modes : int, optional
        Keep at most the lowest ``max_modes`` fixed-interface modes of each substructure (below the cut-off).
    static_vectors : int
        Add to each substructure up to this many static residual vectors of unit vertical loads on its
        deck (`_with_static_vectors`): interior static shapes with the interfaces held, so the
        substructures stay apart.

    Raises
    ------
    ValueError
        For modal damping, a non-positive cut-off, an interface off the deck nodes, or a
        crack on an interface node.
    """
    if (isinstance(max_frequency_hz, bool) or not isinstance(max_frequency_hz, (int, float, np.integer, np.floating))
            or not np.isfinite(max_frequency_hz) or max_frequency_hz < 0):
        raise ValueError(f"max_frequency_hz must be a frequency >= 0 [Hz], got {max_frequency_hz!r}")
    if max_modes is not None and (isinstance(max_modes, bool) or int(max_modes) != max_modes or max_modes < 1):
        raise ValueError(f"max_modes must be an integer >= 1, got {max_modes!r}")
    damping = model.damping
    if damping.d.size:
        raise ValueError("component-mode synthesis needs Rayleigh damping or none (C = αM + βK assembles by "
                         f"substructure); the model's damping has a modal part of rank {damping.d.size}")
    iface = interface_nodes(model, interfaces)
    _check_cracks(model, iface)
    mesh, index = model.mesh, model.system.dofs.index
    iface_dofs = [index[3 * n: 3 * n + 3] for n in iface]
    iface_dofs = [d[d >= 0] for d in iface_dofs]
    parts = _components(model, iface)
    lam_max = (2 * np.pi * max_frequency_hz) ** 2
    locals_, n_modes, lowest_hz = [], [], []
    for els in parts:
        nodes = np.unique(mesh.elements[els])
        free = index[(3 * nodes[:, None] + np.arange(3)).ravel()]
        free = free[free >= 0]
        mine = [k for k, n in enumerate(iface) if n in set(nodes.tolist())]
        b = np.concatenate([iface_dofs[k] for k in mine]) if mine else np.zeros(0, dtype=int)
        i = np.setdiff1d(free, b)
        order = np.r_[i, b].astype(int)
        K, M = _local_matrices(model, els, order)
        ni = i.size
        Kii, Kib, Mii = K[:ni, :ni], K[:ni, ni:], M[:ni, :ni]
        # Only the modes below the cut-off (the interior DOFs all carry mass: consistent beam mass).
        lam, phi = sla.eigh(Kii, Mii, subset_by_value=(-np.inf, lam_max), driver="gvx")
        if max_modes is not None:
            lam, phi = lam[: int(max_modes)], phi[:, : int(max_modes)]
        if lam.size == 0 and max_frequency_hz > 0:
            lam1 = sla.eigh(Kii, Mii, subset_by_index=[0, 0], eigvals_only=True)[0]
            lowest_hz.append(float(np.sqrt(max(lam1, 0.0)) / (2 * np.pi)))
        chol = sla.cho_factor(Kii)
        if static_vectors:
            lam, phi = _with_static_vectors(model, els, i, chol, Kii, Mii, lam, phi, int(static_vectors))
        keep = np.ones(lam.size, dtype=bool)
        T = np.zeros((order.size, int(keep.sum()) + b.size))
        T[:ni, : keep.sum()] = phi[:, keep]
        T[:ni, keep.sum():] = -sla.cho_solve(chol, Kib)
        T[ni:, keep.sum():] = np.eye(b.size)
        locals_.append((els, order, mine, T.T @ M @ T, T.T @ K @ T, T, np.sqrt(lam[keep]) / (2 * np.pi)))
        n_modes.append(int(keep.sum()))
    if sum(n_modes) == 0 and max_frequency_hz > 0:  # constraint modes alone: asked for with 0, else a mistake
        raise ValueError(f"max_frequency_hz = {max_frequency_hz!r} Hz lies below every fixed-interface mode (the "
                         f"lowest is {min(lowest_hz):.4g} Hz): no substructure keeps a mode; raise the cut-off")
    # Global coordinates: every component's modes, then the interface DOFs node by node.
    start = np.r_[0, np.cumsum(n_modes)]
    mode_groups = [np.arange(start[s], start[s + 1]) for s in range(len(parts))]
    off = int(start[-1])
    iface_groups = []
    for d in iface_dofs:
        iface_groups.append(np.arange(off, off + d.size))
        off += d.size
    r = off
    n_free = model.system.dofs.n_free
    basis = np.zeros((n_free, r))
    Mg, Kg = np.zeros((r, r)), np.zeros((r, r))
    components, a, bta = [], damping.alpha, damping.beta
    for s, (els, order, mine, Ms, Ks, T, f_hz) in enumerate(locals_):
        groups = ([mode_groups[s]] if n_modes[s] else []) + [iface_groups[k] for k in mine]
        coords = np.concatenate(groups) if groups else np.zeros(0, dtype=int)
        Ms, Ks = 0.5 * (Ms + Ms.T), 0.5 * (Ks + Ks.T)
        Mg[np.ix_(coords, coords)] += Ms
        Kg[np.ix_(coords, coords)] += Ks
        ni = order.size - sum(iface_dofs[k].size for k in mine)
        basis[np.ix_(order[:ni], coords)] = T[:ni]
        components.append(Component(f"bay{s + 1}", els, coords, tuple(groups), Ms, Ks, a * Ms + bta * Ks, f_hz))
    for d, g in zip(iface_dofs, iface_groups):
        basis[d, g] = 1.0
    omega = np.sqrt(np.maximum(sla.eigh(Kg, Mg, eigvals_only=True), 0.0))
    reduced = ReducedModel(M=Mg, K=Kg, D=a * Mg + bta * Kg, basis=basis, dofs=model.system.dofs, deck=model.deck,
                           kind="component-modes", omega=omega, mode_numbers=np.zeros(0, dtype=int))
    deck_component = np.empty(np.asarray(model.deck.elements).size, dtype=int)
    pos = {int(e): k for k, e in enumerate(model.deck.elements)}
    for s, c in enumerate(components):
        for e in c.elements:
            if int(e) in pos:
                deck_component[pos[int(e)]] = s
    return ComponentModes(reduced, tuple(components), iface, tuple(mode_groups[s] for s in range(len(parts))
                                                                   if n_modes[s]) + tuple(iface_groups),
                          deck_component)
