"""The cases of the reduction study: thesis frames, trains, damping and deck output points, by key."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.points import OutputPoint
from fe_frame.vehicles.real_trains import axle_load_train
from fe_frame.vehicles.train import Train
from fe_frame.vehicles.train_file import train_from_mapping

# --- cases ------------------------------------------------------------------------------


@dataclass(frozen=True)
class StudyCase:
    """One frame, one train, one speed (found from the frame's dominant deck mode).

    Attributes
    ----------
    key : str
        Short name used in tables and file names.
    structure : str
        `fe_frame.fem.structure_library` name.
    train : mapping
        The train in the train language of a scenario's ``[train]`` (`fe_frame.vehicles.train_file`),
        e.g. ``{"loads": [50.0] * 10, "spacing": 0.72}`` or ``{"vehicle": "lou2005_coach", "count": 3}``.
    resonance_length : float
        L_f [m]: the repeat length of the loads; V = f_dom·L_f (k = 1).
    damping : str
        "none", "rayleigh-<zeta>" (modes 1, 2) or "modal-<zeta>" (every mode).
    storeys : int
        N of the frame (for the N + 1 check).
    source : str
        Where the thesis uses this pairing.
    axle_loads : bool
        Run the train's static axle loads as moving forces (`fe_frame.vehicles.real_trains.axle_load_train`).
    """

    key: str
    structure: str
    train: Mapping[str, Any]
    resonance_length: float
    damping: str
    storeys: int
    source: str
    axle_loads: bool = field(default=False)


def _forces(load: float, count: int, spacing: float) -> dict[str, Any]:
    return {"loads": [load] * count, "spacing": spacing}


def _cars(vehicle: str, count: int) -> dict[str, Any]:
    return {"vehicle": vehicle, "count": count}


def _cases() -> tuple[StudyCase, ...]:
    out = []
    # §2.3.1.3: 10 forces of 50 N on the 1 m steel frames; Lf of the thesis's first resonance.
    for n, lf in ((1, 0.72), (2, 1.1), (3, 1.28), (4, 1.28)):
        out.append(StudyCase(f"steel_{n}bay_forces", f"table_2_1_frame_{n}_bay", _forces(50.0, 10, lf), lf, "none", 1,
                             "§2.3.1.3 (10 forces, F = 50 N)"))
    # §2.4: forces F = 60822 N every 15 m (L = 0.5) on the 30 m storey frames, undamped.
    for n in range(1, 5):
        out.append(StudyCase(f"storey{n}_forces", f"table_2_3_storey_frame_{n}", _forces(60822.0, 5, 15.0), 15.0,
                             "none", n, "§2.4 (forces every 15 m)"))
    # §5.1: 26 m oscillators on the cracked 35 m bay frames, undamped.
    for n in range(1, 4):
        out.append(StudyCase(f"cracked{n}bay_oscillators", f"section_5_1_cracked_frame_{n}_bay",
                             _cars("section_5_1_oscillator", 5), 26.0, "none", 1,
                             "§5.1 (oscillators, crack at point 11)"))
    # §4.2: 10-DOF coaches on the viaducts, Rayleigh 2 %.
    for n in range(1, 4):
        out.append(StudyCase(f"viaduct{n}bay_coaches", f"table_4_2_viaduct_{n}_bay", _cars("lou2005_coach", 3), 23.5,
                             "rayleigh-0.02", 1, "§4.2 (10-DOF coaches)"))
    # §5.2: coaches on the cracked storey frames, modal damping 2 % on every mode.
    for n in range(1, 4):
        out.append(StudyCase(f"cracked{n}storey_coaches", f"section_5_2_cracked_storey_frame_{n}_storey",
                             _cars("lou2005_coach", 3), 23.5, "modal-0.02", n,
                             "§5.2 (10-DOF coaches, crack at the top beam)"))
    # §4.1 and the other train models on the 3-bay viaduct.
    out.append(StudyCase("viaduct3bay_cars", "table_4_2_viaduct_3_bay", _cars("yang1999_car", 3), 25.0,
                         "rayleigh-0.025", 1, "§4.1 (4-DOF cars)"))
    out.append(StudyCase("viaduct3bay_axleforces", "table_4_2_viaduct_3_bay", _cars("lou2005_coach", 3), 23.5,
                         "rayleigh-0.02", 1, "§4.2 train as moving forces", axle_loads=True))
    out.append(StudyCase("viaduct3bay_oscillators", "table_4_2_viaduct_3_bay", _cars("section_5_1_oscillator", 5),
                         26.0, "none", 1, "§5.1 oscillators on the §4.2 frame"))
    return tuple(out)


CASES: tuple[StudyCase, ...] = _cases()

#: The cases of ``--quick``: one of each family that runs in seconds.
QUICK_KEYS = ("storey2_forces", "cracked1bay_oscillators", "viaduct1bay_coaches")


def case_by_key(key: str) -> StudyCase:
    for c in CASES:
        if c.key == key:
            return c
    raise ValueError(f"case {key!r} is unknown; known: {', '.join(c.key for c in CASES)}")


def build_train(case: StudyCase) -> Train:
    """The train of ``case``: its description read by the train language's one parser."""
    train = train_from_mapping(case.train, where=f"case {case.key}: train")
    return axle_load_train(train) if case.axle_loads else train


def train_label(train: Mapping[str, Any], axle_loads: bool = False) -> str:
    """A short name of a case's train description for tables, e.g. "10 × 50 N every 0.72 m", "3 × lou2005_coach"."""
    if "loads" in train:
        label = f"{len(train['loads'])} × {train['loads'][0]:g} N every {train['spacing']:g} m"
    else:
        label = f"{train.get('count', 1)} × {train['vehicle']}"
    return label + (" as axle loads" if axle_loads else "")


def build_damping(spec: str, n_free: int) -> Rayleigh | Modal | None:
    """The damping of a `StudyCase.damping` string; "modal-ζ" damps all ``n_free`` modes."""
    if spec == "none":
        return None
    kind, zeta = spec.split("-")
    if kind == "rayleigh":
        return Rayleigh(float(zeta), (1, 2))
    if kind == "modal":
        return Modal(float(zeta), n_free)
    raise ValueError(f"damping {spec!r} is unknown: use 'none', 'rayleigh-<zeta>' or 'modal-<zeta>'")


def deck_points(length: float, element: float) -> tuple[OutputPoint, ...]:
    """Vertical output points at the inner deck nodes and the element centres."""
    xs = np.union1d(np.arange(0.0, length + 1e-9, element), np.arange(element / 2, length, element))
    xs = xs[(xs > 1e-9) & (xs < length - 1e-9)]
    return tuple(OutputPoint(f"deck_{x:.4g}", deck_x=float(x)) for x in xs)


