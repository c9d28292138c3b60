"""The part of a component-mode viaduct a run reaches, with the rest condensed onto its edges.

A passage of a few seconds over a long viaduct loads only the bays its wheels cross in that
time; the bays beyond are moved only through the interfaces at the ends of that stretch. This
module keeps the substructures of a `ComponentModes` model whose deck a wheel reaches during the
run, plus ``lead_bays`` on either side (the *window*), with all their coordinates, and replaces
each stretch outside the window by a static condensation of that stretch onto the one interface
node it shares with the window (Guyan 1965): with u_e the edge interface's coordinates and u_o all
other coordinates of the stretch (its bays' fixed-interface modes, its inner interfaces),

    u_o = T_o u_e,   T_o = −K_oo⁻¹ K_oe,
    K_c = K_ee + K_eo T_o,   M_c = [I; T_o]ᵀ M [I; T_o],   D_c = [I; T_o]ᵀ D [I; T_o].

The physics: the stretch beyond the window answers the edge's motion with its exact static
stiffness (a continuous deck on its piers: the vertical and rotational restraint of the deck
ahead, and the sway stiffness of all its piers, since the axially stiff deck carries them along)
and with the inertia of that static shape (the deck ahead translating with the sway, the near
bays following the edge rotation). What is left out is only the stretch's own vibration, its
fixed-interface modes excited by the edge motion — small when the edge is ``lead_bays`` bays from
the nearest wheel, because a bay's static influence on its neighbours decays by a factor of five to
six per bay on a continuous deck on piers (measured on the thesis's viaduct section, 25 m bays).
The windowed model is a Galerkin projection of the full component-mode model, q = R q_w (identity on
the window, T_o on each condensed stretch), so it stays symmetric and positive definite, its highest
frequency does not exceed the full model's (a step valid for one is valid for the other), and its
static response to loads inside the window is the full model's exactly.

Measured against the full component-mode model (5 coaches at 50 m/s, 2 s, 10, 20 and 40 bays of
25 m, ``lead_bays`` = 4; `benchmarks/bench_long_viaduct.py`): the peak deck deflection within
0.02 %, the deflection and 30 Hz low-passed acceleration histories at the points of the bays the
wheels reach within 0.07 % and 0.3 % of their peaks, the contact forces within 0.007 %; with
``lead_bays`` = 3 the accelerations reach up to 0.64 %. The bays further away do vibrate: waves run
along the periodic deck, and their own response (≈1 % of the peak deflection, a few % of the peak
acceleration at 10 bays) is what the condensation leaves out. Output points and member forces
that read a condensed stretch's own coordinates are therefore refused: put them inside the window.

`window_projection` can also keep each stretch's own dynamics: its fixed-edge modes ψ (K_oo ψ = ω² M_oo ψ)
up to a frequency, u_o = T_o u_e + Ψ η, a Craig–Bampton superelement on the edge (M_ηη = I, K_ηη = Ω²,
no stiffness coupling to the edge, the inertia coupling Ψᵀ(M_oo T_o + M_oe)). With every fixed-edge mode it
is the full model in another basis; `exudyn_models.moving_window` runs whole passages on such windows (or on
static ones), the state handed from one to the next through the projection P (q_w = P q, P R = I) or a
quasi-static restart, what a window cannot take carried by the whole model's free vibration.

Its cost does not grow with the viaduct: the window holds the bays the train reaches in the run
(its length plus the distance it travels, plus 2·``lead_bays``) and each condensed stretch adds
one interface node, however many bays it holds. A run long enough for the train to cross the
whole viaduct keeps every bay.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from fe_frame.fem.model import StructureModel
from fe_frame.reduction.component_modes import Component, ComponentModes
from fe_frame.scenario import Scenario


def stretch_matrices(cms: ComponentModes, members: range) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """The coordinates (indices into q, ascending) of the components ``members`` and their assembled (M, K, D)."""
    coords = np.unique(np.concatenate([cms.components[s].coords for s in members]))
    pos = {int(c): i for i, c in enumerate(coords)}
    mats = [np.zeros((coords.size, coords.size)) for _ in range(3)]
    for s in members:
        c = cms.components[s]
        loc = np.array([pos[int(k)] for k in c.coords])
        for A, B in zip(mats, (c.M, c.K, c.D)):
            A[np.ix_(loc, loc)] += B
    return coords, (mats[0], mats[1], mats[2])


def condense_stretch(cms: ComponentModes, members: range, keep: np.ndarray, modes_hz: float | None = None,
                     ) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], tuple]:
    """Static condensation of the components ``members`` onto their coordinates in ``keep``, with the stretch's
    fixed-edge modes up to ``modes_hz`` [Hz] (none if None).

    Returns the stretch's edge coordinates e (indices into q); its other coordinates o, T_o (n_o, n_e), the
    modes Ψ (n_o, m) (mass-normalised on M_oo) and their frequencies [Hz]; its (M, K, D) on (η, e), the modal
    coordinates η first: the projection u_o = T_o u_e + Ψ η (module notes).
    """
    coords, (M, K, D) = stretch_matrices(cms, members)
    is_edge = np.isin(coords, keep)
    e, o = np.flatnonzero(is_edge), np.flatnonzero(~is_edge)
    T_o = -sla.cho_solve(sla.cho_factor(K[np.ix_(o, o)]), K[np.ix_(o, e)])
    if modes_hz is None or o.size == 0:
        psi, hz = np.zeros((o.size, 0)), np.zeros(0)
    else:
        w2, psi = sla.eigh(K[np.ix_(o, o)], M[np.ix_(o, o)], subset_by_value=(-np.inf, (2 * np.pi * modes_hz) ** 2))
        hz = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
    m = hz.size
    T = np.zeros((coords.size, m + e.size))
    T[e, m:] = np.eye(e.size)
    T[np.ix_(o, np.arange(m, m + e.size))] = T_o
    T[o, :m] = psi
    Mc, Kc, Dc = (0.5 * (X + X.T) for X in (T.T @ M @ T, T.T @ K @ T, T.T @ D @ T))
    # Exact where exact arithmetic gives it (round-off there would make the modal block dense for the solver):
    # ΨᵀM_ooΨ = I, ΨᵀK_ooΨ = diag(ω²), and no stiffness coupling of the modes with the edge (K_oo T_o = −K_oe).
    Mc[:m, :m], Kc[:m, :m] = np.eye(m), np.diag((2 * np.pi * hz) ** 2)
    Kc[:m, m:] = Kc[m:, :m] = 0.0
    return coords[e], (coords[o], T_o, psi, hz), (Mc, Kc, Dc)


def kept_coordinates(cms: ComponentModes, first: int, last: int) -> np.ndarray:
    """The coordinates of ``cms`` (indices into q, ascending) the window of components ``first`` … ``last`` keeps:
    window coordinate j is full coordinate j of the result."""
    return np.unique(np.concatenate([cms.components[s].coords for s in range(first, last + 1)]))


def window_modes(cms: ComponentModes, first: int, last: int) -> ComponentModes:
    """``cms`` with its components ``first`` … ``last`` (0-based, inclusive) kept and the rest condensed.

    Each stretch outside the window becomes one component named "bays<i>-<j> condensed" on the
    window's edge interface coordinates (module notes). Coordinates of the result: the window's, in
    their order in ``cms``.

    Raises
    ------
    ValueError
        If ``first`` … ``last`` is not a non-empty range of ``cms``'s components.
    """
    return window_projection(cms, first, last).window


@dataclass(frozen=True)
class WindowProjection:
    """A window of a component-mode model and its maps to and from the full model's coordinates.

    Attributes
    ----------
    window : ComponentModes
        The windowed model: the kept coordinates of ``cms`` in their order, then each condensed stretch's
        modal coordinates (the stretch behind the window first).
    R : ndarray, shape (r, r_w)
        q = R q_w: the identity on the kept coordinates, T_o (and Ψ on the modal coordinates) on each stretch's.
    P : ndarray, shape (r_w, r)
        q_w = P q for any q in the span of R (P R = I): the kept coordinates, and each stretch's modal ones
        as the mass projection η = Ψᵀ M_oo (q_o − T_o q_e) of its residual.
    kept : ndarray of int
        The kept coordinates (indices into q), ascending.
    """

    window: ComponentModes
    R: np.ndarray
    P: np.ndarray
    kept: np.ndarray


def window_projection(cms: ComponentModes, first: int, last: int, *, stretch_modes_hz: float | None = None,
                      sparse_basis: sp.csr_matrix | None = None) -> WindowProjection:
    """`window_modes` and its projection, each stretch outside keeping its fixed-edge modes up to ``stretch_modes_hz``.

    With ``stretch_modes_hz`` None the stretches are static condensations (`window_modes`); with a frequency
    [Hz] each is a Craig–Bampton superelement on its edge (module notes), its modal coordinates one more node.
    ``sparse_basis``: ``cms.reduced.basis`` as a CSR matrix, for callers that build many windows of one model
    (its conversion is most of a window's cost otherwise: 40 ms of 120 ms, 40 bays of 1 m elements).

    Raises
    ------
    ValueError
        If ``first`` … ``last`` is not a non-empty range of ``cms``'s components.
    """
    S = len(cms.components)
    if not (0 <= first <= last < S):
        raise ValueError(f"window bays first = {first!r}, last = {last!r} must satisfy 0 <= first <= last < {S}")
    keep = kept_coordinates(cms, first, last)
    stretches = [range(0, first)] * (first > 0) + [range(last + 1, S)] * (last < S - 1)
    condensed = [condense_stretch(cms, members, keep, stretch_modes_hz) for members in stretches]
    n_full, n_k = cms.reduced.n, keep.size
    n_w = n_k + sum(c[1][3].size for c in condensed)
    new_index = np.full(n_full, -1, dtype=int)
    new_index[keep] = np.arange(n_k)
    R, P = np.zeros((n_full, n_w)), np.zeros((n_w, n_full))
    R[keep, np.arange(n_k)] = P[np.arange(n_k), keep] = 1.0
    by_members = {}
    modal_groups = []
    start = n_k
    for members, (edge, (inner, T_o, psi, hz), mats) in zip(stretches, condensed):
        eta = np.arange(start, start + hz.size)
        start += hz.size
        R[np.ix_(inner, new_index[edge])] = T_o
        R[np.ix_(inner, eta)] = psi
        proj = psi.T @ cms.reduced.M[np.ix_(inner, inner)]  # the stretch's M_oo: its own components only
        P[np.ix_(eta, inner)] = proj
        P[np.ix_(eta, edge)] = -proj @ T_o
        groups = ((eta,) if eta.size else ()) + tuple(
            new_index[g] for g in cms.coordinate_groups if np.isin(g, edge).all())
        if eta.size:
            modal_groups.append(eta)
        lo, hi = members.start + 1, members.stop
        by_members[members.start] = (Component(f"bays{lo}-{hi} condensed", np.concatenate(
            [cms.components[s].elements for s in members]), np.concatenate([eta, new_index[edge]]), groups,
            *mats, hz), members)
    components: list[Component] = []
    component_of = np.empty(S, dtype=int)

    def add_stretch(at: int) -> None:
        if at in by_members:
            component, members = by_members[at]
            component_of[list(members)] = len(components)
            components.append(component)

    add_stretch(0)
    for s in range(first, last + 1):
        c = cms.components[s]
        component_of[s] = len(components)
        components.append(Component(c.name, c.elements, new_index[c.coords], tuple(new_index[g] for g in c.groups),
                                    c.M, c.K, c.D, c.fixed_interface_hz))
    add_stretch(last + 1)
    full = cms.reduced
    # RᵀMR, RᵀKR, RᵀDR assembled from the window's components (the kept ones and the superelements): the same to
    # round-off, without three products of the full model's size.
    M, K, D = (np.zeros((n_w, n_w)) for _ in range(3))
    for c in components:
        at = np.ix_(c.coords, c.coords)
        for A, B in zip((M, K, D), (c.M, c.K, c.D)):
            A[at] += B
    M, K, D = (0.5 * (X + X.T) for X in (M, K, D))
    omega = np.sqrt(np.maximum(sla.eigh(K, M, eigvals_only=True), 0.0))
    # A component's modes live on its own DOFs: the basis is sparse, and its product with R cheap that way.
    basis = np.asarray((sp.csr_matrix(full.basis) if sparse_basis is None else sparse_basis) @ R)
    reduced = type(full)(M=M, K=K, D=D, basis=basis, dofs=full.dofs, deck=full.deck, kind=full.kind,
                         omega=omega, mode_numbers=full.mode_numbers, dynamic_hz=full.dynamic_hz)
    n_if = cms.interface_nodes.size
    n_modal = len(cms.coordinate_groups) - n_if
    # Modal groups before the interface groups, as in `ComponentModes.coordinate_groups`.
    groups = (tuple(new_index[g] for g in cms.coordinate_groups[:n_modal] if np.isin(g, keep).all())
              + tuple(modal_groups)
              + tuple(new_index[g] for g in cms.coordinate_groups[n_modal:] if np.isin(g, keep).all()))
    interfaces = [n for n, g in zip(cms.interface_nodes, cms.coordinate_groups[n_modal:]) if np.isin(g, keep).all()]
    window = ComponentModes(reduced, tuple(components), np.asarray(interfaces, dtype=int), groups,
                            component_of[cms.deck_component])
    return WindowProjection(window, R, P, keep)


def reached_components(cms: ComponentModes, scenario: Scenario,
                       interval: tuple[float, float] | None = None) -> tuple[int, int]:
    """The first and last component (0-based) whose deck any wheel of ``scenario`` reaches during its run
    (or during ``interval`` = (t0, t1) [s] of it).

    The train's front never moves back, so the wheels cover [x_lead(t0) − s_max, x_lead(t1) − s_min]
    over t0 ≤ t ≤ t1 (the run: 0 ≤ t ≤ `Scenario.duration`), clipped to the deck.

    Raises
    ------
    ValueError
        If ``cms``'s deck is not the scenario's, or no wheel reaches the deck during the run.
    """
    deck = cms.reduced.deck
    L = deck.length
    if not np.isclose(L, scenario.deck_length(), rtol=1e-9):
        raise ValueError(f"scenario {scenario.name!r}: its deck is {scenario.deck_length():.6g} m long, the "
                         f"component-mode model's {L:.6g} m")
    motion, s = scenario.motion, scenario.wheel_s
    t0, t1 = (0.0, scenario.duration(L)) if interval is None else interval
    x_lo = float(motion.position(t0)) - float(s.max())
    x_hi = float(motion.position(t1)) - float(s.min())
    if x_hi < 0.0 or x_lo > L:
        raise ValueError(f"scenario {scenario.name!r}: no wheel reaches the deck in t = {t0:.6g} … {t1:.6g} s "
                         f"(wheels over "
                         f"[{x_lo:.6g}, {x_hi:.6g}] m, deck [0, {L:.6g}] m); nothing to window")
    x0, x1 = deck.x_start[:-1], deck.x_start[1:]
    touched = np.flatnonzero((x1 >= max(x_lo, 0.0)) & (x0 <= min(x_hi, L)))
    comps = cms.deck_component[touched]
    return int(comps.min()), int(comps.max())


def run_window(model: StructureModel, cms: ComponentModes, scenario: Scenario, *, lead_bays: int) -> ComponentModes:
    """The window of ``scenario``'s run on ``cms``: the bays its wheels reach, ``lead_bays`` more each side.

    Parameters
    ----------
    model : StructureModel
        The structure ``cms`` reduces (its output and member-force operators).
    cms : ComponentModes
        The full component-mode model of the scenario's structure.
    scenario : Scenario
        Its train, motion and duration set the bays reached.
    lead_bays : int
        Substructures kept beyond the last (and before the first) one a wheel reaches, ≥ 1.

    Returns
    -------
    ComponentModes
        To run as ``substructures=`` of `exudyn_models.backend.ExudynSystem` (or its ``reduced`` on
        the reference back end); ``cms`` itself when the window holds every bay.

    Raises
    ------
    ValueError
        For ``lead_bays`` not an integer ≥ 1, an output point or member force of the scenario that reads
        a condensed stretch (naming it and the window), or as `reached_components`.
    """
    if isinstance(lead_bays, bool) or not isinstance(lead_bays, (int, np.integer)) or lead_bays < 1:
        raise ValueError(f"lead_bays must be an integer >= 1, got {lead_bays!r}")
    lo, hi = reached_components(cms, scenario)
    first, last = max(0, lo - int(lead_bays)), min(len(cms.components) - 1, hi + int(lead_bays))
    if first == 0 and last == len(cms.components) - 1:
        return cms
    window = window_modes(cms, first, last)
    condensed = np.setdiff1d(np.arange(cms.reduced.n), kept_coordinates(cms, first, last))
    for what, items, rows in (("output point", scenario.outputs, model.output_matrix(scenario.outputs)),
                              ("member force", scenario.member_forces, model.force_matrix(scenario.member_forces))):
        rows = np.asarray(rows @ cms.reduced.basis)
        if not rows.size:
            continue
        reads = np.abs(rows[:, condensed]).max(axis=1, initial=0.0) > 1e-12 * np.abs(rows).max(axis=1)
        for item, bad in zip(items, reads):
            if bad:
                raise ValueError(
                    f"scenario {scenario.name!r}: {what} {item.name!r} lies outside the window of bays {first + 1}-"
                    f"{last + 1} (the bays its wheels reach, lead_bays = {lead_bays} more each side), where the "
                    "condensed viaduct has no dynamics of its own; move it inside or run the full model")
    return window
