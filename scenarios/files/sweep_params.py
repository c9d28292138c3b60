"""How a sweep case's parameters change the base scenario: speed and acceleration, train (cars, spacing), structure
(bays, storeys, the crack's place and depth), damping, run settings and the reduction (method, size).

`apply_params` is what `scenarios.files.sweep_file.SweepFile.case_scenario` calls for every case.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from fe_frame.fem.assembly import DofMap
from fe_frame.fem.deck import DeckPath
from fe_frame.fem.model_cache import mesh_of
from fe_frame.fem.structure_library import crack_at_point
from fe_frame.reduction_choice import METHODS, Reduction
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import Crack, PlaneFrame, Structure
from fe_frame.vehicles.train_file import retrain
from scenarios.backends import BACKENDS

__all__ = ["PARAMETERS", "SPEED_AXES", "STRUCTURE_AXES", "TRAIN_ONLY", "apply_params", "retrain", "speed_axis"]

#: Sweepable parameters: name -> (value type, description with unit).
PARAMETERS: dict[str, tuple[type, str]] = {
    "speed": (float, "train speed V (at t = 0 when the speed changes) [m/s]"),
    "speed_kmh": (float, "train speed V [km/h]"),
    "acceleration": (float, "train acceleration a from the entry speed, < 0 braking [m/s^2]"),
    "spacing": (float, "Lf: distance between the front ends of consecutive vehicles / forces [m]"),
    "cars": (int, "number of vehicles (or moving forces) in the train"),
    "crack_point": (int, "thesis point number of the cracked element centre"),
    "crack_deck_x": (float, "crack position along the deck from its left end [m]"),
    "crack_member": (int, "0-based member index of the crack"),
    "crack_position": (float, "crack distance from its member's start node [m]"),
    "crack_depth": (float, "crack depth ratio a/h [-]"),
    "bays": (int, "number of bays (each as long as the first)"),
    "storeys": (int, "number of storeys (each as high as the first)"),
    "backend": (str, "back end: reference or exudyn"),
    "n_modes": (int, "modes kept by reduced back ends (reduction.n_modes when the scenario has a [reduction] table)"),
    "reduction": (str, "reduction method of reduced back ends: modes, static-correction, craig-bampton or cms"),
    "cutoff_hz": (float, "reduction.cutoff_hz: modes kept up to this frequency [Hz] (per substructure for cms)"),
    "dt": (float, "time step [s]"),
    "free_vibration": (float, "free vibration after the last axle leaves [s]"),
    "integrator": (str, "newmark or wilson"),
    "zeta": (float, "structural damping ratio [-]"),
}

#: The speed parameters and the factor from their unit to m/s: a sweep gives one of them.
SPEED_AXES = {"speed": 1.0, "speed_kmh": 1.0 / 3.6}

_CHOICES = {"backend": BACKENDS, "integrator": ("newmark", "wilson"), "reduction": METHODS}
_CRACK_KEYS = ("crack_point", "crack_deck_x", "crack_member", "crack_position", "crack_depth")
#: Parameters that only change a moving-force train: cases differing in them share one
#: single-force run under superposition.
TRAIN_ONLY = ("spacing", "cars")
#: Parameters that change the structure (and so its model: mesh, matrices, modes); the damping
#: ratio ``zeta`` does not (`fe_frame.fem.model.StructureModel.with_damping`).
STRUCTURE_AXES = ("bays", "storeys", *_CRACK_KEYS)


def apply_params(base: Scenario, params: Mapping[str, Any]) -> Scenario:
    """``base`` with the sweep parameters ``params`` applied (via `dataclasses.replace`).

    Geometry first (bays, storeys), then the crack, the train (cars, spacing) and the
    run settings; ``backend`` is not part of a scenario and is ignored here.
    """
    for k in params:
        if k not in PARAMETERS:
            raise ValueError(f"unknown sweep parameter {k!r}; known: {', '.join(PARAMETERS)}")
    structure = base.structure
    if "bays" in params or "storeys" in params:
        structure = _resize(structure, params.get("bays"), params.get("storeys"))
    if any(k in params for k in _CRACK_KEYS):
        structure = _move_crack(structure, params)
    train = base.train
    if "cars" in params or "spacing" in params:
        train = retrain(train, cars=params.get("cars"), spacing=params.get("spacing"))
    damping = base.damping
    if "zeta" in params:
        if damping is None:
            raise ValueError(f"sweep parameter zeta = {params['zeta']!r} needs a [damping] table in the scenario")
        damping = replace(damping, zeta=float(params["zeta"]))
    run = {k: params[k] for k in ("speed", "acceleration", "dt", "n_modes", "free_vibration", "integrator")
           if k in params}
    if "speed_kmh" in params:
        if "speed" in params:
            raise ValueError("give sweep parameter speed [m/s] or speed_kmh [km/h], not both")
        run["speed"] = float(params["speed_kmh"]) * SPEED_AXES["speed_kmh"]
    if any(k in params for k in ("reduction", "cutoff_hz")) or (base.reduction is not None and "n_modes" in params):
        run["reduction"] = _reduction(base.reduction, params)
        run["n_modes"] = None
    label = ",".join(f"{k}={params[k]}" for k in params)
    return replace(base, structure=structure, train=train, damping=damping,
                   name=f"{base.name}[{label}]" if label else base.name, **run)


def speed_axis(names: Any) -> str | None:
    """The speed parameter among ``names`` (axis names of a sweep): "speed" [m/s], "speed_kmh" [km/h] or None."""
    return next((k for k in SPEED_AXES if k in names), None)


def _reduction(base: Reduction | None, params: Mapping[str, Any]) -> Reduction:
    """The case's `Reduction`: the scenario's (or the default) with the swept method and size.

    A swept method keeps the base's size and tolerance; fields of another method (a cms table's
    interfaces, static-correction's n_static, craig-bampton's boundary_nodes) are dropped.
    """
    red = base if base is not None else Reduction()
    method = params.get("reduction", red.method)
    kw: dict[str, Any] = {"method": method, "tolerance": red.tolerance, "n_modes": red.n_modes,
                          "cutoff_hz": red.cutoff_hz}
    own = {"static-correction": "n_static", "craig-bampton": "boundary_nodes", "cms": "interfaces"}
    if method in own:
        kw[own[method]] = getattr(red, own[method])
    if "n_modes" in params:
        kw.update(n_modes=int(params["n_modes"]), cutoff_hz=None)
    if "cutoff_hz" in params:
        kw.update(cutoff_hz=float(params["cutoff_hz"]), n_modes=None)
    return Reduction(**kw)


def _resize(structure: Structure, bays: int | None, storeys: int | None) -> Structure:
    if not isinstance(structure, PlaneFrame):
        raise ValueError(f"sweep parameters bays/storeys need a frame structure, got {type(structure).__name__}")
    kw: dict[str, Any] = {}
    if bays is not None:
        if bays < 1:
            raise ValueError(f"sweep parameter bays must be >= 1, got {bays!r}")
        kw["bay_lengths"] = (structure.bay_lengths[0],) * bays
    if storeys is not None:
        if storeys < 1:
            raise ValueError(f"sweep parameter storeys must be >= 1, got {storeys!r}")
        kw["storey_heights"] = (structure.storey_heights[0],) * storeys
    return replace(structure, **kw)


def _move_crack(structure: Structure, params: Mapping[str, Any]) -> Structure:
    """Move (or add) the structure's last crack to the location / depth in ``params``."""
    cracks = tuple(structure.cracks)
    old = cracks[-1] if cracks else None
    keep = cracks[:-1] if old is not None else cracks
    if "crack_depth" in params:
        depth = float(params["crack_depth"])
    elif old is not None:
        depth = old.depth_ratio
    else:
        raise ValueError("the structure has no crack to move: give sweep parameter crack_depth (a/h) for the new one")
    plane = old.plane if old is not None else "strain"
    located = [k for k in ("crack_point", "crack_deck_x") if k in params]
    if len(located) > 1 or (located and ("crack_member" in params or "crack_position" in params)):
        raise ValueError("give one crack location: crack_point, crack_deck_x, or crack_member + crack_position")
    bare = replace(structure, cracks=keep)
    if "crack_point" in params:
        new = crack_at_point(bare, int(params["crack_point"]), depth, plane, mesh=mesh_of(bare))
    elif "crack_deck_x" in params:
        new = _crack_on_deck(bare, float(params["crack_deck_x"]), depth, plane)
    elif "crack_member" in params or "crack_position" in params:
        if old is None and not ("crack_member" in params and "crack_position" in params):
            raise ValueError("a new crack needs both crack_member and crack_position")
        member = int(params.get("crack_member", old.member if old else 0))
        position = float(params.get("crack_position", old.position if old else 0.0))
        new = Crack(member, position, depth, plane)
    elif old is not None:
        new = replace(old, depth_ratio=depth)
    else:
        raise ValueError("a new crack needs a location: crack_point, crack_deck_x or crack_member + crack_position")
    return replace(structure, cracks=keep + (new,))


def _crack_on_deck(structure: Structure, x: float, depth: float, plane: str) -> Crack:
    mesh = mesh_of(structure)
    deck = DeckPath.from_mesh(mesh, DofMap.from_mesh(mesh))
    if not 0.0 <= x <= deck.length:
        raise ValueError(f"sweep parameter crack_deck_x = {x!r} m is off the deck (0 .. {deck.length} m)")
    k, xi = deck.locate(x)
    e = int(deck.elements[int(k[0])])
    m = int(mesh.element_member[e])
    j = mesh.members[m].elements.index(e)
    return Crack(m, (j + float(xi[0])) * mesh.element_length(e), depth, plane)
