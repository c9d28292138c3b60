"""The cases of the reduction study: thesis frames, trains, damping and deck output points, by key."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.points import OutputPoint
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train, train_matrices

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
    train : str
        "forces:<F>x<n>@<Lf>" (n forces F [N] every Lf [m]), "axle-forces:<vehicle>x<n>"
        (the vehicle's static axle loads as moving forces) or "<vehicle>x<n>" (named vehicles).
    resonance_length : float
        L_f [m]: the repeat length of the loads; V = f_dom·L_f (k = 1).
    damping : str
        "none", "rayleigh-<zeta>" (modes 1, 2) or "modal-<zeta>" (every mode).
    storeys : int
        N of the frame (for the N + 1 check).
    source : str
        Where the thesis uses this pairing.
    """

    key: str
    structure: str
    train: str
    resonance_length: float
    damping: str
    storeys: int
    source: str


def _cases() -> tuple[StudyCase, ...]:
    out = []
    # §2.3.1.3: 10 forces of 50 N on the 1 m steel frames; Lf of the thesis's first resonance.
    for n, lf in ((1, 0.72), (2, 1.1), (3, 1.28), (4, 1.28)):
        out.append(StudyCase(f"steel_{n}bay_forces", f"table_2_1_frame_{n}_bay", f"forces:50x10@{lf}", lf, "none", 1,
                             "§2.3.1.3 (10 forces, F = 50 N)"))
    # §2.4: forces F = 60822 N every 15 m (L = 0.5) on the 30 m storey frames, undamped.
    for n in range(1, 5):
        out.append(StudyCase(f"storey{n}_forces", f"table_2_3_storey_frame_{n}", "forces:60822x5@15", 15.0, "none", n,
                             "§2.4 (forces every 15 m)"))
    # §5.1: 26 m oscillators on the cracked 35 m bay frames, undamped.
    for n in range(1, 4):
        out.append(StudyCase(f"cracked{n}bay_oscillators", f"section_5_1_cracked_frame_{n}_bay",
                             "section_5_1_oscillatorx5", 26.0, "none", 1, "§5.1 (oscillators, crack at point 11)"))
    # §4.2: 10-DOF coaches on the viaducts, Rayleigh 2 %.
    for n in range(1, 4):
        out.append(StudyCase(f"viaduct{n}bay_coaches", f"table_4_2_viaduct_{n}_bay", "lou2005_coachx3", 23.5,
                             "rayleigh-0.02", 1, "§4.2 (10-DOF coaches)"))
    # §5.2: coaches on the cracked storey frames, modal damping 2 % on every mode.
    for n in range(1, 4):
        out.append(StudyCase(f"cracked{n}storey_coaches", f"section_5_2_cracked_storey_frame_{n}_storey",
                             "lou2005_coachx3", 23.5, "modal-0.02", n, "§5.2 (10-DOF coaches, crack at the top beam)"))
    # §4.1 and the other train models on the 3-bay viaduct.
    out.append(StudyCase("viaduct3bay_cars", "table_4_2_viaduct_3_bay", "yang1999_carx3", 25.0, "rayleigh-0.025", 1,
                         "§4.1 (4-DOF cars)"))
    out.append(StudyCase("viaduct3bay_axleforces", "table_4_2_viaduct_3_bay", "axle-forces:lou2005_coachx3", 23.5,
                         "rayleigh-0.02", 1, "§4.2 train as moving forces"))
    out.append(StudyCase("viaduct3bay_oscillators", "table_4_2_viaduct_3_bay", "section_5_1_oscillatorx5", 26.0,
                         "none", 1, "§5.1 oscillators on the §4.2 frame"))
    return tuple(out)


CASES: tuple[StudyCase, ...] = _cases()

#: The cases of ``--quick``: one of each family that runs in seconds.
QUICK_KEYS = ("storey2_forces", "cracked1bay_oscillators", "viaduct1bay_coaches")


def case_by_key(key: str) -> StudyCase:
    for c in CASES:
        if c.key == key:
            return c
    raise ValueError(f"case {key!r} is unknown; known: {', '.join(c.key for c in CASES)}")


def build_train(spec: str) -> Train:
    """The train of a `StudyCase.train` string."""
    if spec.startswith("forces:"):
        load_count, lf = spec[len("forces:"):].split("@")
        load, count = load_count.split("x")
        return Train.moving_forces([float(load)] * int(count), spacing=float(lf))
    if spec.startswith("axle-forces:"):
        name, count = spec[len("axle-forces:"):].rsplit("x", 1)
        tm = train_matrices(Train.of(vehicle_by_name(name), int(count)))
        return Train.moving_forces(list(tm.static_loads), positions=list(tm.wheel_s - tm.wheel_s.min()))
    name, count = spec.rsplit("x", 1)
    return Train.of(vehicle_by_name(name), int(count))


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


