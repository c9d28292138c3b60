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
    speed = 50.0                # [m/s]  (or speed_kmh): the speed at t = 0
    # acceleration = -1.0       # [m/s²] from that speed (< 0: braking; the train may stop on the deck)
    # speed_profile = [[0.0, 50.0], [20.0, 30.0]]   # or v(t) piecewise linear: [t [s], v [m/s]] pairs
    # speed_profile_kmh = [[0.0, 180.0], [20.0, 108.0]]   # ... in km/h (no speed key then)
    dt = 0.005                  # time step [s]
    free_vibration = 2.0        # [s] after the last axle leaves (or t_end = ... [s])
    entry = 0.0                 # x of the first axle at t = 0 [m], <= 0
    integrator = "newmark"      # or "wilson" (reference back end)
    n_modes = 20                # modes kept by the Exudyn back end
    train_model = "multibody"   # how the Exudyn back end builds the train: "multibody" (the default) or
                                #   "one-matrix" (linear built-in vehicles as one body: cheaper in long sweeps)
    max_frequency_hz = 10.0     # optional: refuse a dt that cannot resolve it
    record_every = 1            # optional: every N-th step written to the histories file (peaks use every step)

    [damping]                   # optional
    type = "rayleigh"           # zeta at modes [i, j]  (or "modal": zeta on the first n_modes)
    zeta = 0.02
    modes = [1, 2]

    [irregularity]              # optional: "sinusoid", "points" (x, r or file), "ramp", "step",
    type = "sinusoid"           # "dipped_joint", "random" (scenarios/files/irregularity_file.py)
    amplitude = 0.5e-3          # [m]
    wavelength = 5.0            # [m]

    [braking]                   # optional: longitudinal forces of the train on the deck
    type = "inertia"            # −(W/g)·a(t) per axle; or "adhesion" (mu, action, axles) or "en1991" (action),
                                #   or "dynamics": the car bodies' own inertia through their links (exudyn only;
                                #   k_/c_primary per axle, k_/c_secondary per bogie, k_/c_coupler [N/m, N·s/m])
    height = 1.5                # rail level above the deck's neutral axis [m] (default 0: at the axis)

    [contact]                   # optional; default model = "constraint" (wheels held on the rail)
    model = "hertz"             # unilateral Hertz: coefficient = C_H [N/m^1.5], or the geometry:
    wheel_radius = 0.46         # [m]   rolling radius
    rail_profile_radius = 0.3   # [m]   rail-head crown radius
    young_modulus = 2.1e11      # [Pa]
    poisson_ratio = 0.3
    # model = "linear" with stiffness = 1e10 [N/m] and damping = 0.0 [N·s/m]: bilateral penalty
    # ("linear" and "hertz" run on the exudyn back end only; any law registered in
    # fe_frame.track.contact_law.CONTACT_LAWS is read by its name)

    [reduction]                 # optional: the reduced structure of the exudyn (and modal) back end
    method = "cms"              # "modes", "static-correction", "craig-bampton" or "cms"
    cutoff_hz = 60.0            # modes up to this [Hz] (per substructure for cms), or n_modes = N;
                                # "auto" or left out: grown until every estimated error is within tolerance
    tolerance = 0.005           # of each quantity's largest peak over the outputs (default 0.5 %)
    # interfaces = [30.0, 60.0] # cms: substructure cuts at these deck x [m] (default: one per bay)
    # n_static = 10             # static-correction: static residual vectors
    # boundary_nodes = 5        # craig-bampton: deck nodes of the boundary
    # window = "moving"         # cms, exudyn back end: the passage in segments on the bays the train reaches
    # lead_bays = 4             #   plus lead_bays each side, the rest as superelements (long viaducts)

    [[outputs]]                 # structure points: point = N (thesis numbering), deck_x = x [m],
    name = "p2"                 # or member = i with xi = fraction; direction "vertical" or "horizontal"
    deck_x = 45.0

    [[outputs]]                 # a member end force [N]: channel <name>.force
    name = "base0"
    member = 0                  # 0-based member index
    force = "horizontal"        # or "vertical" (global x / y force on the member)
    end = "bottom"              # "start", "end", "bottom", "top"

Every mistake raises ValueError naming the file, the field and its value.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.member_forces import COMPONENTS, ENDS, MemberForce
from fe_frame.fem.points import OutputPoint
from fe_frame.ranges import choice
from fe_frame.reduction_choice import AUTO, Reduction
from fe_frame.scenario import TRAIN_MODELS, Scenario
from fe_frame.track.contact_law import CONTACT_LAWS, ContactLaw, contact_law
from fe_frame.track.profiles import wheel_path
from fe_frame.vehicles.longitudinal import ACTIONS, LONGITUDINAL_TYPES, LongitudinalForce
from fe_frame.vehicles.motion import SpeedProfile, check_speed_profile
from fe_frame.vehicles.train_file import train_from_mapping
from scenarios.files.irregularity_file import irregularity_from_mapping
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

_TOP = {"name", "description", "structure", "train", "run", "damping", "irregularity", "outputs", "contact",
        "reduction", "braking"}
_REDUCTION = {"method", "n_modes", "cutoff_hz", "n_static", "boundary_nodes", "interfaces", "tolerance", "window",
              "lead_bays"}
_RUN = {"speed", "speed_kmh", "dt", "free_vibration", "t_end", "entry", "integrator", "n_modes", "max_frequency_hz",
        "record_every", "train_model", "acceleration", "speed_profile", "speed_profile_kmh"}
_OUTPUT = {"name", "direction", "point", "member", "xi", "deck_x"}
_FORCE = {"name", "member", "force", "end"}
#: The links of the train's own longitudinal dynamics ([braking] type = "dynamics"), as `TrainDynamics` names them.
_LINKS = ("k_primary", "c_primary", "k_secondary", "c_secondary", "k_coupler", "c_coupler")
_BRAKING = {"inertia": {"height"}, "adhesion": {"mu", "action", "axles", "height"}, "en1991": {"action", "height"},
            "dynamics": {"height", *_LINKS}}


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file (format: module docstring)."""
    p = input_path(path, "load_scenario: path")
    return parse_scenario(read_text(p), source=str(p), default_name=p.stem)


def parse_scenario(text: str, *, source: str = "<string>", default_name: str = "scenario") -> Scenario:
    """Parse scenario TOML ``text``; errors are prefixed by ``source`` (files it names are read beside it)."""
    data = parse_toml(text, source)
    try:
        return scenario_from_mapping(data, default_name=default_name, base_dir=source_dir(source))
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{source}: {exc}") from None


def source_dir(source: str) -> Path:
    """The folder of a file the text was read from (``source``), or the working folder for a string."""
    return Path(source).parent if source and not source.startswith("<") else Path.cwd()


def scenario_from_mapping(data: Mapping[str, Any], *, default_name: str = "scenario",
                          base_dir: Path | None = None) -> Scenario:
    """Build a `Scenario` from a parsed description (``base_dir``: where a profile file is looked for)."""
    _keys(data, _TOP, "the top level")
    for table in ("structure", "train", "run"):
        if table not in data:
            raise ValueError(f"[{table}] is missing")
    name = string("name", data.get("name", default_name))
    structure = structure_from_mapping(data["structure"], source="[structure]", label=name).structure
    run = data["run"]
    _keys(run, _RUN, "[run]")
    given = [k for k in ("speed", "speed_kmh", "speed_profile", "speed_profile_kmh") if k in run]
    if len(given) > 1:
        raise ValueError(f"[run] give one of speed [m/s], speed_kmh, speed_profile, speed_profile_kmh, got "
                         f"{' and '.join(given)}")
    profile = _speed_profile(run)
    acceleration = 0.0
    if "acceleration" in run:
        if profile is not None:
            raise ValueError("[run] give acceleration or a speed profile, not both")
        acceleration = in_physical_range("run.acceleration", run["acceleration"], "acceleration")
    if "speed" in run:
        speed = in_physical_range("run.speed", run["speed"], "speed", lo_open=acceleration <= 0)
    elif "speed_kmh" in run:
        speed = real("run.speed_kmh", run["speed_kmh"], lo=0.0, hi=3.6 * RANGES["speed"][1],
                     lo_open=acceleration <= 0, unit="km/h") / 3.6
    elif profile is not None:
        speed = float(SpeedProfile(0.0, *zip(*profile)).velocity(0.0))  # the profile's speed at t = 0
    else:
        raise ValueError("run.speed is missing (train speed [m/s], or speed_kmh, speed_profile, speed_profile_kmh)")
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
    if "record_every" in run:
        kwargs["record_every"] = integer("run.record_every", run["record_every"])
    if "train_model" in run:
        kwargs["train_model"] = choice("run.train_model", run["train_model"], TRAIN_MODELS)
    train = train_from_mapping(data["train"], where="train")
    if "reduction" in data:
        if "n_modes" in run:
            raise ValueError("give run.n_modes or a [reduction] table, not both (reduction.n_modes holds the count)")
        kwargs["reduction"] = reduction_from_mapping(data["reduction"])
    if profile is not None:
        kwargs["speed_profile"] = profile
    outputs, forces = _outputs(data.get("outputs", []))
    scenario = Scenario(
        structure=structure, train=train, speed=speed, damping=_damping(data.get("damping")), outputs=outputs,
        member_forces=forces, name=name, contact=_contact(data.get("contact")), acceleration=acceleration,
        longitudinal=_braking(data.get("braking")), **kwargs,
    )
    irregularity = irregularity_from_mapping(data.get("irregularity"), base_dir=base_dir or Path.cwd(),
                                             wheel_path=lambda: wheel_path(scenario))
    return scenario if irregularity is None else replace(scenario, irregularity=irregularity)


def _speed_profile(run: Mapping[str, Any]) -> tuple[tuple[float, float], ...] | None:
    """``speed_profile`` [[t, v], …] in m/s (or ``speed_profile_kmh`` in km/h) as checked (t [s], v [m/s]) pairs."""
    for key, scale in (("speed_profile", 1.0), ("speed_profile_kmh", 1 / 3.6)):
        if key in run:
            rows = array(f"run.{key}", run[key])
            pairs = []
            for k, tv in enumerate(rows):
                pair = array(f"run.{key}[{k}]", tv)
                if len(pair) != 2:
                    raise ValueError(f"run.{key}[{k}] must be a pair [t [s], v [{'m/s' if scale == 1 else 'km/h'}]], "
                                     f"got {tv!r}")
                v = real(f"run.{key}[{k}][1]", pair[1], unit="m/s" if scale == 1.0 else "km/h")
                pairs.append((real(f"run.{key}[{k}][0]", pair[0], unit="s"), v * scale))
            return check_speed_profile(pairs, f"run.{key}")
    return None


def _braking(b: Any) -> LongitudinalForce | None:
    if b is None:
        return None
    if not isinstance(b, Mapping):
        raise ValueError(f"[braking] must be a table, got {b!r}")
    kind = b.get("type")
    if kind not in _BRAKING:
        raise ValueError(f"braking.type must be one of {', '.join(map(repr, _BRAKING))}, got {kind!r}")
    _keys(b, _BRAKING[kind] | {"type"}, f"[braking] of type {kind!r}")
    kw: dict[str, Any] = {}
    if "height" in b:
        kw["height"] = real("braking.height", b["height"], unit="m")
    if "action" in b:
        action = string("braking.action", b["action"])
        if action not in ACTIONS:
            raise ValueError(f"braking.action must be 'braking' or 'traction', got {action!r}")
        kw["action"] = action
    for key in _LINKS:
        if key in b:  # the range is TrainDynamics's, checked at construction
            kw[key] = real(f"braking.{key}", b[key], unit="N/m" if key.startswith("k") else "N·s/m")
    if kind == "adhesion":
        if "mu" not in b:
            raise ValueError("braking.mu is missing (adhesion coefficient μ: F = μ·W per braking axle)")
        kw["mu"] = in_physical_range("braking.mu", b["mu"], "friction", lo_open=True)
        if "axles" in b:
            kw["axles"] = tuple(integer(f"braking.axles[{i}]", a, lo=0)
                                for i, a in enumerate(array("braking.axles", b["axles"])))
    return LONGITUDINAL_TYPES[kind](**kw)


def reduction_from_mapping(table: Any) -> Reduction:
    """A ``[reduction]`` table as a `fe_frame.reduction_choice.Reduction` (every field checked by name)."""
    _keys(table, _REDUCTION, "[reduction]")
    kw: dict[str, Any] = {"method": string("reduction.method", table.get("method", "modes"))}
    for key in ("n_modes", "n_static", "boundary_nodes"):
        if key in table:
            v = table[key]
            kw[key] = v if v == AUTO else integer(f"reduction.{key}", v)
    if "cutoff_hz" in table:
        v = table["cutoff_hz"]
        kw["cutoff_hz"] = v if v == AUTO else _num("reduction.cutoff_hz", v)
    if "interfaces" in table:
        kw["interfaces"] = tuple(real(f"reduction.interfaces[{i}]", x, lo=0.0, lo_open=True, unit="m")
                                 for i, x in enumerate(array("reduction.interfaces", table["interfaces"])))
    if "tolerance" in table:
        kw["tolerance"] = real("reduction.tolerance", table["tolerance"], lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    if "window" in table:
        kw["window"] = string("reduction.window", table["window"])
    if "lead_bays" in table:
        kw["lead_bays"] = integer("reduction.lead_bays", table["lead_bays"])
    return Reduction(**kw)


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


def _contact(c: Any) -> ContactLaw:
    if c is None:
        return contact_law("constraint")
    if not isinstance(c, Mapping):
        raise ValueError(f"[contact] must be a table, got {c!r}")
    if "model" not in c:
        raise ValueError(f"contact.model is missing (one of {', '.join(map(repr, CONTACT_LAWS))})")
    return contact_law(c["model"], **{k: v for k, v in c.items() if k != "model"})


def _outputs(items: Any) -> tuple[tuple[OutputPoint, ...], tuple[MemberForce, ...]]:
    if not isinstance(items, list):
        raise ValueError(f"outputs must be an array of tables [[outputs]], got {items!r}")
    out, forces = [], []
    for i, o in enumerate(items):
        if isinstance(o, Mapping) and "force" in o:
            forces.append(_member_force(o, f"outputs[{i}]"))
            continue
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
    return tuple(out), tuple(forces)


def _member_force(o: Mapping[str, Any], where: str) -> MemberForce:
    """A member end force: ``force`` = "horizontal" | "vertical" at ``end`` of ``member``."""
    _keys(o, _FORCE, f"{where} (a member force)")
    for key in ("name", "member"):
        if key not in o:
            raise ValueError(f"{where}.{key} is missing (a member force needs name, member, force)")
    component = string(f"{where}.force", o["force"])
    if component not in COMPONENTS:
        raise ValueError(f"{where}.force must be one of {', '.join(map(repr, COMPONENTS))}, got {component!r}")
    end = string(f"{where}.end", o.get("end", "bottom"))
    if end not in ENDS:
        raise ValueError(f"{where}.end must be one of {', '.join(map(repr, ENDS))}, got {end!r}")
    return MemberForce(string(f"{where}.name", o["name"]), integer(f"{where}.member", o["member"], lo=0), end,
                       component)
