"""Sweep files: a scenario file with a ``[sweep]`` table, its axes, its cases and their scenarios.

::

    name = "forces_on_1_bay_frame"
    [structure]
    name = "table_2_1_frame_1_bay"
    [train]
    loads = [50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0, 50.0]
    spacing = 1.0
    [run]
    speed = 10.0
    dt = 2e-4
    free_vibration = 0.1
    [[outputs]]
    name = "p1"
    point = 6

    [sweep]                     # every key is a parameter: a list or range is an axis,
    speed = {start = 5.0, stop = 100.0, step = 5.0}    # [m/s]  (or {start, stop, num})
    spacing = [0.0, 0.5, 1.0, 1.5, 2.0]                 # Lf [m]
    backend = "reference"       # a single value is a constant applied to every case

    [sweep.options]             # post-processing and execution (all optional)
    dmf_points = ["p1"]         # DMF / impact factor at these outputs (default: every vertical one)
    static = "crossing"         # Rs: max static response as the train crosses, or "lumped"
                                # (the whole train's load at the point, thesis §2.3.1.3)
    fft_point = "p1"            # FFT of its free vibration (default: first DMF point)
    histories = ["p1.displacement"]   # channels kept per case (Result.columns() names)
    spectrum_bins = 200         # free-vibration spectrum kept per case on a fixed grid ...
    spectrum_f_max = 150.0      # ... up to this frequency [Hz] (default 1.25 × the 6th mode)
    superposition = "auto"      # moving forces: the modal fast path ("on", "off": the sweep's back end)
    span = 1.0                  # L₁ of Sv and Lf/L [m] (default: the first bay)

The cases are the product of the axes, in the order the axes are written (the last
varies fastest). Parameters (`PARAMETERS`): speed [m/s] or speed_kmh [km/h], acceleration (from that speed
[m/s²]), spacing (Lf, distance between the
front ends of consecutive vehicles or forces), cars (number of vehicles or forces; the
train's sequence is repeated), crack_point (thesis point number) / crack_deck_x (x on the
deck) / crack_member + crack_position (member index, distance from its start), crack_depth
(a/h), bays, storeys (every bay / storey as the first), backend, n_modes, reduction (the method
of ``[reduction]``: modes, static-correction, craig-bampton, cms), cutoff_hz (its cut-off), dt,
free_vibration, integrator, zeta (damping ratio). Crack parameters move the structure's
last crack (a structure without cracks gets one; its depth then comes from crack_depth).

Each case is identified by a hash of the base scenario, the options and its parameter
values: changing a range keeps the cases already computed.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections import OrderedDict
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, replace
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np

from fe_frame.scenario import Scenario
from fe_frame.solver.moving_load_run import is_moving_force_train, not_applicable_reason
from fe_frame.vehicles.models import MovingForce
from scenarios.files.scenario_file import scenario_from_mapping, source_dir
from scenarios.files.sweep_checks import validate_cases
from scenarios.files.sweep_options import SweepOptions
from scenarios.files.sweep_params import (
    _CHOICES,
    PARAMETERS,
    apply_params,
)
from scenarios.files.values import input_path, parse_toml, read_text

#: Cases a sweep may have unless ``max_cases`` says otherwise (`parse_sweep`): 10⁵ cases of 10 ms are
#: 17 minutes, and a grid is checked case by case before any runs.
MAX_CASES = 100_000
_OPTION_KEYS = {"dmf_points", "static", "fft_point", "histories", "spectrum_bins", "spectrum_f_max",
                "superposition", "span", "n_frequencies"}


@dataclass(frozen=True)
class Axis:
    """One swept parameter: ``name`` (a `PARAMETERS` key) and its ``values``."""

    name: str
    values: tuple[Any, ...]


@dataclass(frozen=True)
class Case:
    """One case of a sweep.

    Attributes
    ----------
    index : tuple of int
        Position in the axes' grid.
    params : dict
        Axis name -> value of this case (constants excluded).
    case_id : str
        16 hex digits hashing the base scenario, the options, the constants and ``params``.
    """

    index: tuple[int, ...]
    params: dict[str, Any]
    case_id: str


@dataclass(frozen=True)
class SweepFile:
    """A parsed sweep file.

    Attributes
    ----------
    scenario : Scenario
        The base scenario (the file without its ``[sweep]`` table).
    axes : tuple of Axis
    constants : dict
        Parameters given a single value, applied to every case.
    options : SweepOptions
    text : str
        The file's text (stored beside the results).
    digest : str
        Hash of everything but the axes (part of every case id).
    scenario_data : dict
        The parsed file without its ``[sweep]`` table.
    """

    scenario: Scenario
    axes: tuple[Axis, ...]
    constants: dict[str, Any]
    options: SweepOptions
    text: str
    digest: str = field(repr=False, default="")
    scenario_data: Mapping[str, Any] = field(repr=False, default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    @property
    def n_cases(self) -> int:
        return int(np.prod(self.shape)) if self.axes else 1

    @property
    def axis_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    def case(self, index: tuple[int, ...]) -> Case:
        """The case at grid position ``index``."""
        params = {a.name: a.values[i] for a, i in zip(self.axes, index)}
        return Case(tuple(index), params, case_id(self.digest, {**self.constants, **params}))

    def cases(self) -> Iterator[Case]:
        """Every case, lazily (memory does not grow with the number of cases)."""
        for index in product(*(range(n) for n in self.shape)):
            yield self.case(index)

    def backend_of(self, params: Mapping[str, Any]) -> str:
        """The back end of a case: its parameter, else the sweep's constant, else "reference"."""
        return str(params.get("backend", self.constants.get("backend", "reference")))

    def case_backend(self, scenario: Scenario, params: Mapping[str, Any]) -> str:
        """The back end a case runs on: "modal" (the moving-load fast path) for moving forces unless the
        ``superposition`` option is "off" or the case has what that path does not model (braking forces,
        member forces) or the reduction is not normal modes, else `backend_of`."""
        normal_modes = scenario.reduction is None or scenario.reduction.method == "modes"
        if self.options.superposition != "off" and is_moving_force_train(scenario.train) and normal_modes and (
                self.options.superposition == "on" or not_applicable_reason(scenario) is None):
            return "modal"
        return self.backend_of(params)

    def case_scenario(self, params: Mapping[str, Any]) -> Scenario:
        """The scenario of the case with parameters ``params`` (constants applied first), kept per process
        (`SCENARIO_CACHE_SIZE`): the checks of the sweep, its plan and a serial run ask for every case's in turn."""
        merged = {**self.constants, **params}
        try:
            key = (id(self.scenario), tuple((k, type(v), v) for k, v in merged.items()))  # 1 and 1.0 name apart
            hit = _SCENARIOS.get(key)
        except TypeError:  # a value that is not hashable: not kept
            return apply_params(self.scenario, merged)
        if hit is not None and hit[0] is self.scenario:
            _SCENARIOS.move_to_end(key)
            return hit[1]
        scenario = apply_params(self.scenario, merged)
        _SCENARIOS[key] = (self.scenario, scenario)  # the base held: its id stays its own
        while len(_SCENARIOS) > SCENARIO_CACHE_SIZE:
            _SCENARIOS.popitem(last=False)
        return scenario

    def with_constant(self, name: str, value: Any) -> SweepFile:
        """A copy with parameter ``name`` held at ``value`` (e.g. the CLI's --backend)."""
        constants = _held(self.constants, self.axis_names, {name: value})
        sweep = replace(self, constants=constants, digest=_digest(self.scenario_data, self.options, constants))
        validate_cases(sweep)  # e.g. --backend modal for a train with mass
        return sweep


#: Case scenarios kept by `SweepFile.case_scenario` (a few kB each).
SCENARIO_CACHE_SIZE = 4096
_SCENARIOS: OrderedDict[tuple, tuple[Scenario, Scenario]] = OrderedDict()


def case_id(digest: str, params: Mapping[str, Any]) -> str:
    """16-hex-digit identity of a case: hash of ``digest`` and the canonical JSON of ``params``."""
    blob = json.dumps({"base": digest, "params": {k: params[k] for k in sorted(params)}}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def load_sweep(path: str | Path, *, max_cases: int = MAX_CASES) -> SweepFile:
    """Read a sweep file (format: module docstring); more than ``max_cases`` cases are refused."""
    p = input_path(path, "load_sweep: path")
    return parse_sweep(read_text(p), source=str(p), default_name=p.stem, max_cases=max_cases)


def parse_sweep(text: str, *, source: str = "<string>", default_name: str = "sweep",
                max_cases: int = MAX_CASES, held: Mapping[str, Any] | None = None) -> SweepFile:
    """Parse sweep TOML ``text``; errors are prefixed by ``source`` and name the field and value. ``held``: parameters
    fixed besides the file's constants (as `SweepFile.with_constant` fixes one; the cases are checked once)."""
    data = parse_toml(text, source)
    try:
        return sweep_from_mapping(data, text=text, default_name=default_name, base_dir=source_dir(source),
                                  max_cases=max_cases, held=held)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{source}: {exc}") from None


def sweep_from_mapping(data: Mapping[str, Any], *, text: str = "", default_name: str = "sweep",
                       base_dir: Path | None = None, max_cases: int = MAX_CASES,
                       held: Mapping[str, Any] | None = None) -> SweepFile:
    """Build a `SweepFile` from a parsed description (``base_dir``: where files it names are read).

    A sweep of more than ``max_cases`` cases (``vsi sweep --max-cases``) is refused before any axis
    is built or any case checked: an axis of 10⁷ values would take minutes to check.
    """
    if "sweep" not in data:
        raise ValueError("[sweep] is missing: a sweep file is a scenario file with a [sweep] table of parameters")
    table = data["sweep"]
    if not isinstance(table, Mapping):
        raise ValueError(f"sweep must be a table, got {table!r}")
    scenario_data = {k: v for k, v in data.items() if k != "sweep"}
    base = scenario_from_mapping(scenario_data, default_name=default_name, base_dir=base_dir)
    options = _options(table.get("options", {}))
    axes: list[Axis] = []
    constants: dict[str, Any] = {}
    for key, spec in table.items():
        if key == "options":
            continue
        if key not in PARAMETERS:
            raise ValueError(f"unknown sweep parameter {key!r}; known: {', '.join(PARAMETERS)} (and [sweep.options])")
        if key == "speed_kmh" and "speed" in table:
            raise ValueError("[sweep] give speed [m/s] or speed_kmh [km/h], not both")
        if isinstance(spec, list) or isinstance(spec, Mapping):
            n = _axis_length(key, spec)
            total = n * math.prod(len(a.values) for a in axes)
            if total > max_cases:
                sizes = " × ".join([f"{a.name}[{len(a.values)}]" for a in axes] + [f"{key}[{n}]"])
                raise ValueError(f"the sweep has at least {total} cases ({sizes}), more than max_cases = "
                                 f"{max_cases}; sweep fewer values, or raise the limit (vsi sweep --max-cases N)")
            values = _axis_values(key, spec)
            axes.append(Axis(key, values))
        else:
            constants[key] = _check_value(key, spec, f"sweep.{key}")
    constants = _held(constants, tuple(a.name for a in axes), held or {})
    sweep = SweepFile(base, tuple(axes), constants, options, text,
                      _digest(scenario_data, options, constants), scenario_data)
    _validate(sweep)
    return sweep


def _held(constants: Mapping[str, Any], axis_names: tuple[str, ...], held: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(constants)  # the constants with the parameters held fixed (none of them an axis)
    for name, value in held.items():
        if name in axis_names:
            raise ValueError(f"{name} is an axis of this sweep ({', '.join(axis_names)}); "
                             f"it cannot also be fixed to {value!r}")
        out[name] = _check_value(name, value, f"sweep.{name}")
    return out


def _digest(scenario_data: Mapping[str, Any], options: SweepOptions, constants: Mapping[str, Any]) -> str:
    blob = json.dumps({"scenario": scenario_data, "options": options.__dict__, "constants": constants},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def _options(table: Any) -> SweepOptions:
    if not isinstance(table, Mapping):
        raise ValueError(f"sweep.options must be a table, got {table!r}")
    for k in table:
        if k not in _OPTION_KEYS:
            raise ValueError(f"unknown key {k!r} in [sweep.options]; allowed: {', '.join(sorted(_OPTION_KEYS))}")
    kw = dict(table)
    for key in ("dmf_points", "histories"):
        if key in kw:
            v = kw[key]
            if not isinstance(v, list) or not all(isinstance(s, str) for s in v):
                raise ValueError(f"sweep.options.{key} must be a list of names, got {v!r}")
            kw[key] = tuple(v)
    return SweepOptions(**kw)


def _round(v: float) -> float:
    # Range arithmetic (start + i·step) leaves 0.30000000000000004 behind; 12 significant
    # digits keep values, coordinates and case hashes clean and reproducible.
    return float(f"{v:.12g}")


def _axis_length(key: str, spec: Any) -> int:
    """The number of values of axis ``key`` given as ``spec``, counted without building them (0 if malformed:
    `_axis_values` then says what is wrong)."""
    if isinstance(spec, list):
        return len(spec)
    step, num = spec.get("step"), spec.get("num")
    try:
        if num is not None and step is None:
            return max(0, int(num))
        if step is not None and num is None and step > 0:
            return max(0, int(math.floor((spec["stop"] - spec["start"]) / step + 1e-9)) + 1)
    except (TypeError, KeyError, ValueError, OverflowError):
        pass
    return 0


def _axis_values(key: str, spec: Any) -> tuple[Any, ...]:
    where = f"sweep.{key}"
    if isinstance(spec, list):
        if not spec:
            raise ValueError(f"{where} must hold at least one value, got []")
        values = tuple(_check_value(key, v, f"{where}[{i}]") for i, v in enumerate(spec))
    else:
        allowed = {"start", "stop", "step", "num"}
        for k in spec:
            if k not in allowed:
                raise ValueError(f"unknown key {k!r} in {where}; a range takes start, stop and step or num")
        if "start" not in spec or "stop" not in spec or (("step" in spec) == ("num" in spec)):
            raise ValueError(f"{where} must be a list or a range {{start, stop, step}} or {{start, stop, num}}, "
                             f"got {dict(spec)!r}")
        start, stop = spec["start"], spec["stop"]
        for k in ("start", "stop", "step"):
            v = spec.get(k, 0.0)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{where}.{k} must be a finite number, got {v!r}")
        if "step" in spec:
            step = spec["step"]
            if not step > 0:
                raise ValueError(f"{where}.step must be > 0, got {step!r}")
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            if n < 1:
                raise ValueError(f"{where}: stop = {stop!r} is below start = {start!r}")
            raw = [start + i * step for i in range(n)]
        else:
            num = spec["num"]
            if isinstance(num, bool) or not isinstance(num, int) or num < 1:
                raise ValueError(f"{where}.num must be an integer >= 1, got {num!r}")
            raw = list(np.linspace(start, stop, num))
        if PARAMETERS[key][0] is int:
            if not all(float(v).is_integer() for v in raw):
                raise ValueError(f"{where} must give whole numbers for {key}, got {dict(spec)!r}")
            raw = [int(round(v)) for v in raw]
        else:
            raw = [_round(v) for v in raw]
        values = tuple(_check_value(key, v, where) for v in raw)
    if len(set(values)) != len(values):
        raise ValueError(f"{where} repeats values: {list(values)}")
    return values


def _check_value(key: str, value: Any, where: str) -> Any:
    kind = PARAMETERS[key][0]
    if kind is str:
        if not isinstance(value, str):
            raise ValueError(f"{where} must be a string, got {value!r}")
        if key in _CHOICES and value not in _CHOICES[key]:
            raise ValueError(f"{where} must be one of {', '.join(_CHOICES[key])}, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where} must be a finite number ({PARAMETERS[key][1]}), got {value!r}")
    if kind is int:
        if not float(value).is_integer():
            raise ValueError(f"{where} must be a whole number ({PARAMETERS[key][1]}), got {value!r}")
        return int(value)
    return _round(float(value))


def _validate(sweep: SweepFile) -> None:
    """Refuse a sweep with a bad option or a case that cannot run, before any case runs (`validate_cases`)."""
    opts = sweep.options
    names = [o.name for o in sweep.scenario.outputs]
    for key in ("dmf_points",):
        for n in getattr(opts, key) or ():
            if n not in names:
                raise ValueError(f"sweep.options.{key} names {n!r}, which is not an output; outputs: {names}")
    if opts.fft_point is not None and opts.fft_point not in names:
        raise ValueError(f"sweep.options.fft_point = {opts.fft_point!r} is not an output; outputs: {names}")
    if opts.superposition == "on" and not all(isinstance(v, MovingForce) for v in sweep.scenario.train.vehicles):
        raise ValueError("sweep.options.superposition = 'on' needs a train of moving forces only")
    validate_cases(sweep)
