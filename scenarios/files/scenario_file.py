"""Scenario descriptions in TOML: structure, train, run, damping, irregularity, outputs.

::

    name = "coaches_on_3_bay_viaduct"

    [structure]                 # a structure description (scenarios/files/structure_file.py)
    name = "table_4_2_viaduct_3_bay"

    [train]                     # the train language (fe_frame/vehicles/train_file.py): a named vehicle × count ...
    vehicle = "lou2005_coach"   # fe_frame.vehicles.library names
    count = 5
    # ... or mixed cars, front to rear (repeated count times):
    # vehicles = ["lou2005_coach", "yang1999_car"]
    # ... or an inline vehicle: [train.vehicle] type = "BogieCoach" (or "SprungMass",
    # "TwoAxleCar", "MovingForce") with that class's fields; or moving forces:
    # loads = [50.0, 50.0]  with  spacing = 1.0  or  positions = [0.0, 1.0]   [N], [m]

    [run]
    speed = 50.0                # [m/s]  (or speed_kmh)
    dt = 0.005                  # time step [s]
    free_vibration = 2.0        # [s] after the last axle leaves (or t_end = ... [s])
    entry = 0.0                 # x of the first axle at t = 0 [m], <= 0
    integrator = "newmark"      # or "wilson" (reference back end)
    n_modes = 20                # modes kept by the Exudyn back end
    max_frequency_hz = 10.0     # optional: refuse a dt that cannot resolve it

    [damping]                   # optional
    type = "rayleigh"           # zeta at modes [i, j]  (or "modal": zeta on the first n_modes)
    zeta = 0.02
    modes = [1, 2]

    [irregularity]              # optional
    type = "sinusoid"           # r(x) = amplitude·sin(2πx/wavelength)
    amplitude = 0.5e-3          # [m]
    wavelength = 5.0            # [m]

    [contact]                   # optional; default model = "constraint" (wheels held on the rail)
    model = "hertz"             # unilateral Hertz: coefficient = C_H [N/m^1.5], or the geometry:
    wheel_radius = 0.46         # [m]   rolling radius
    rail_profile_radius = 0.3   # [m]   rail-head crown radius
    young_modulus = 2.1e11      # [Pa]
    poisson_ratio = 0.3
    # model = "linear" with stiffness = 1e10 [N/m] and damping = 0.0 [N·s/m]: bilateral penalty
    # ("linear" and "hertz" run on the exudyn back end only; any law registered in
    # fe_frame.track.contact_law.CONTACT_LAWS is read by its name)

    [[outputs]]                 # structure points: point = N (thesis numbering), deck_x = x [m],
    name = "p2"                 # or member = i with xi = fraction; direction "vertical" or "horizontal"
    deck_x = 45.0

Every mistake raises ValueError naming the file, the field and its value.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.points import OutputPoint
from fe_frame.scenario import Scenario
from fe_frame.track.contact_law import CONTACT_LAWS, ContactLaw, contact_law
from fe_frame.track.irregularity import Sinusoid
from fe_frame.vehicles.train_file import train_from_mapping
from scenarios.files.structure_file import structure_from_mapping
from scenarios.files.values import (
    RANGES,
    array,
    in_physical_range,
    input_path,
    integer,
    parse_toml,
    read_text,
    real,
    string,
)

_TOP = {"name", "description", "structure", "train", "run", "damping", "irregularity", "outputs", "contact"}
_RUN = {"speed", "speed_kmh", "dt", "free_vibration", "t_end", "entry", "integrator", "n_modes", "max_frequency_hz"}
_OUTPUT = {"name", "direction", "point", "member", "xi", "deck_x"}


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file (format: module docstring)."""
    p = input_path(path, "load_scenario: path")
    return parse_scenario(read_text(p), source=str(p), default_name=p.stem)


def parse_scenario(text: str, *, source: str = "<string>", default_name: str = "scenario") -> Scenario:
    """Parse scenario TOML ``text``; errors are prefixed by ``source``."""
    data = parse_toml(text, source)
    try:
        return scenario_from_mapping(data, default_name=default_name)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{source}: {exc}") from None


def scenario_from_mapping(data: Mapping[str, Any], *, default_name: str = "scenario") -> Scenario:
    """Build a `Scenario` from a parsed description."""
    _keys(data, _TOP, "the top level")
    for table in ("structure", "train", "run"):
        if table not in data:
            raise ValueError(f"[{table}] is missing")
    name = string("name", data.get("name", default_name))
    structure = structure_from_mapping(data["structure"], source="[structure]", label=name).structure
    run = data["run"]
    _keys(run, _RUN, "[run]")
    if "speed" in run and "speed_kmh" in run:
        raise ValueError("[run] give speed [m/s] or speed_kmh, not both")
    if "speed" in run:
        speed = in_physical_range("run.speed", run["speed"], "speed", lo_open=True)
    elif "speed_kmh" in run:
        speed = real("run.speed_kmh", run["speed_kmh"], lo=0.0, hi=3.6 * RANGES["speed"][1], lo_open=True,
                     unit="km/h") / 3.6
    else:
        raise ValueError("run.speed is missing (train speed [m/s], or speed_kmh)")
    if "dt" not in run:
        raise ValueError("run.dt is missing (time step [s])")
    kwargs: dict[str, Any] = {
        "dt": _num("run.dt", run["dt"]),
        "free_vibration": real("run.free_vibration", run.get("free_vibration", 0.0), lo=0.0, unit="s"),
        "entry": real("run.entry", run.get("entry", 0.0), hi=0.0, unit="m"),
        "integrator": string("run.integrator", run.get("integrator", "newmark")),
    }
    if "t_end" in run:
        kwargs["t_end"] = _num("run.t_end", run["t_end"])
    if "n_modes" in run:
        kwargs["n_modes"] = integer("run.n_modes", run["n_modes"])
    if "max_frequency_hz" in run:
        kwargs["max_frequency_hz"] = _num("run.max_frequency_hz", run["max_frequency_hz"])
    train = train_from_mapping(data["train"], where="train")
    return Scenario(
        structure=structure, train=train, speed=speed, damping=_damping(data.get("damping")),
        irregularity=_irregularity(data.get("irregularity")), outputs=_outputs(data.get("outputs", [])),
        name=name, contact=_contact(data.get("contact")), **kwargs,
    )


def _keys(table: Any, allowed: set[str], where: str) -> None:
    if not isinstance(table, Mapping):
        raise ValueError(f"{where} must be a table, got {table!r}")
    for k in table:
        if k not in allowed:
            raise ValueError(f"unknown key {k!r} in {where}; allowed: {', '.join(sorted(allowed))}")


def _num(field: str, value: Any) -> float:
    return real(field, value, lo=0.0, lo_open=True)


def _damping(d: Any) -> Rayleigh | Modal | None:
    if d is None:
        return None
    _keys(d, {"type", "zeta", "modes", "n_modes"}, "[damping]")
    kind = d.get("type")
    if "zeta" not in d:
        raise ValueError("damping.zeta is missing (damping ratio, e.g. 0.02)")
    zeta = in_physical_range("damping.zeta", d["zeta"], "zeta")
    if kind == "rayleigh":
        modes = array("damping.modes", d.get("modes", [1, 2]))
        if len(modes) != 2:
            raise ValueError(f"damping.modes must name two modes [i, j] (1-based), got {modes!r}")
        i, j = (integer(f"damping.modes[{k}]", m) for k, m in enumerate(modes))
        if i == j:
            raise ValueError(f"damping.modes must name two different modes, got {modes!r}")
        return Rayleigh(zeta, (i, j))
    if kind == "modal":
        return Modal(zeta, integer("damping.n_modes", d.get("n_modes", 20)))
    raise ValueError(f"damping.type must be 'rayleigh' or 'modal', got {kind!r}")


def _irregularity(r: Any) -> Sinusoid | None:
    if r is None:
        return None
    _keys(r, {"type", "amplitude", "wavelength", "phase"}, "[irregularity]")
    if r.get("type") != "sinusoid":
        raise ValueError(f"irregularity.type must be 'sinusoid', got {r.get('type')!r}")
    for k in ("amplitude", "wavelength"):
        if k not in r:
            raise ValueError(f"irregularity.{k} is missing")
    return Sinusoid(in_physical_range("irregularity.amplitude", r["amplitude"], "amplitude"),
                    in_physical_range("irregularity.wavelength", r["wavelength"], "wavelength"),
                    real("irregularity.phase", r.get("phase", 0.0), unit="rad"))


def _contact(c: Any) -> ContactLaw:
    if c is None:
        return contact_law("constraint")
    if not isinstance(c, Mapping):
        raise ValueError(f"[contact] must be a table, got {c!r}")
    if "model" not in c:
        raise ValueError(f"contact.model is missing (one of {', '.join(map(repr, CONTACT_LAWS))})")
    return contact_law(c["model"], **{k: v for k, v in c.items() if k != "model"})


def _outputs(items: Any) -> tuple[OutputPoint, ...]:
    if not isinstance(items, list):
        raise ValueError(f"outputs must be an array of tables [[outputs]], got {items!r}")
    out = []
    for i, o in enumerate(items):
        _keys(o, _OUTPUT, f"outputs[{i}]")
        if "name" not in o:
            raise ValueError(f"outputs[{i}].name is missing")
        kw: dict[str, Any] = {"name": string(f"outputs[{i}].name", o["name"])}
        if "direction" in o:
            kw["direction"] = string(f"outputs[{i}].direction", o["direction"])
        for key in ("point", "member"):
            if key in o:
                kw[key] = integer(f"outputs[{i}].{key}", o[key], lo=1 if key == "point" else 0)
        if "xi" in o:
            kw["xi"] = real(f"outputs[{i}].xi", o["xi"], lo=0.0, hi=1.0)
        if "deck_x" in o:
            kw["deck_x"] = real(f"outputs[{i}].deck_x", o["deck_x"], lo=0.0, unit="m")
        out.append(OutputPoint(**kw))
    return tuple(out)
