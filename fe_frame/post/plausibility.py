"""Plausibility of a finished run: what a linear small-deflection model can still mean, and f_EN accelerations.

A run that finishes is not a run that means something: 1e12 kg cars, 1e-3 Pa decks or 1 µm
rail wavelengths integrate happily to metres of deflection and mega-newton contact forces.
`assess` states what the scenario and the result imply and gives every warning as a sentence
naming the quantity, its value and the bound; it also gives the deck accelerations filtered at
f_EN = max(30 Hz, 1.5 f₁, f₃) (EN 1990 A2.4.4.2.1) beside the raw ones. The raw peak carries
every mode the model holds, up to the full FE model's undamped high modes ringing at the
Nyquist rate; the code's criterion (3.5 / 5 m/s²) applies to the filtered one. What it finds is
a `fe_frame.run_metadata.Plausibility`, kept in the run's metadata.

Besides the results, the inputs: a step that does not resolve the deck modes up to f_EN, the
vehicles' modes or a wheel on its Hertz spring (`fe_frame.track.contact_step`), a reduced basis
without a deck mode, vehicles heavier than the deck (`fe_frame.post.input_plausibility`).

Inside `without_filtered_peaks` the filtered accelerations are left out (``filtered_peaks`` empty,
the cut-off and every warning still given): a sweep's worker reduces each run to a table row that
never carries them, and their low-pass cost it a tenth of its time.

The filtered peak may exceed the raw one: the EN low-pass is not a peak-reducing operation.
Where the modes above f_EN pull against the lower ones at the raw peak's instant, removing them
raises the peak, and the steep roll-off of the filter (`fe_frame.post.filters`) rings by a few
per cent (Gibbs). The check then adds a note (``notes``) saying so, with both numbers.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

import numpy as np

from fe_frame.codes.en1990 import deck_cutoff_hz
from fe_frame.fem.modal import participation
from fe_frame.fem.model import StructureModel
from fe_frame.fem.reduced_model import ReducedModel
from fe_frame.post.filters import lowpass
from fe_frame.post.input_plausibility import (
    kept_deck_modes,
    unresolved_deck_modes,
    unresolved_vehicle_modes,
    vehicles_heavier_than_deck,
)
from fe_frame.results import Result, abs_peaks
from fe_frame.run_metadata import Plausibility
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario
from fe_frame.track.contact_step import contact_step_warnings
from fe_frame.track.irregularity import Sinusoid
from fe_frame.vehicles.models import GRAVITY
from fe_frame.vehicles.train import train_matrices

#: A deflection above this fraction of the longest span leaves small-deflection theory [-]
#: (EN 1990 comfort limits are L/600 and below; L/100 is already a failed structure).
DEFLECTION_FRACTION = 1.0 / 100.0
#: A contact force above this multiple of the wheel's static load is not a train on a bridge [-]
#: (measured dynamic increments stay below ~1; impact on a 1 mm dip ~2).
CONTACT_FACTOR = 5.0
#: Points of the deck interpolation per irregularity wavelength the mesh must give [-].
ELEMENTS_PER_WAVELENGTH = 2
#: Steps over which a rail profile's shortest feature (a rounded corner) must be passed [-].
FEATURE_STEPS = 4


#: False inside `without_filtered_peaks`.
_FILTERED_PEAKS: ContextVar[bool] = ContextVar("filtered_peaks", default=True)


@contextmanager
def without_filtered_peaks() -> Iterator[None]:
    """Within the block (this thread), `assess` gives no filtered deck accelerations (module docstring)."""
    token = _FILTERED_PEAKS.set(False)
    try:
        yield
    finally:
        _FILTERED_PEAKS.reset(token)


def longest_span(scenario: Scenario) -> float:
    s = scenario.structure
    return float(max(s.bay_lengths)) if hasattr(s, "bay_lengths") else float(s.length)


def deck_vertical_points(scenario: Scenario, model: StructureModel) -> tuple[str, ...]:
    """Names of ``scenario``'s vertical output points on the deck: where EN 1990's deck-acceleration limits apply."""
    deck = set(int(e) for e in model.mesh.deck_elements)
    return tuple(p.name for p in scenario.outputs
                 if p.direction == "vertical" and p.locate(model.mesh, model.deck)[0] in deck)


def _contact_forces(result: Result, static_loads: np.ndarray) -> list[str]:
    """One warning naming the wheel of the largest |contact force| / static load beyond `CONTACT_FACTOR`,
    and how many wheels exceed it."""
    ratios = []
    for name, w, peak in zip(result.wheel_names, static_loads, abs_peaks(result.contact_force)):
        if w > 0 and peak > CONTACT_FACTOR * w:
            ratios.append((peak / w, name, peak, float(w)))
    if not ratios:
        return []
    _, name, peak, w = max(ratios)
    return [f"wheel {name!r}: max |contact force| = {peak / 1e3:.4g} kN exceeds {CONTACT_FACTOR:g} × its static "
            f"load {w / 1e3:.4g} kN" + (f" ({len(ratios)} of {len(result.wheel_names)} wheels exceed "
                                        f"{CONTACT_FACTOR:g} × theirs)" if len(ratios) > 1 else "")]


def _car_bodies(result: Result) -> list[str]:
    """A warning when a car body's vertical acceleration exceeds g (passenger comfort ends at 1–2 m/s²)."""
    out = [(float(np.max(np.abs(a))), n) for n, a in zip(result.vehicle_dof_names, result.vehicle_acceleration)
           if n.endswith("body.y") and a.size]
    if not out or max(out)[0] <= GRAVITY:
        return []
    peak, name = max(out)
    return [f"{name}: max |acceleration| = {peak:.3g} m/s² exceeds g = {GRAVITY:g} m/s²: no train's body moves so "
            "(EN 1990 comfort ends at 1–2 m/s²); check the vehicle's masses, inertias and springs"]


def assess(result: Result, scenario: Scenario, model: StructureModel, reduced: ReducedModel | None = None
           ) -> Plausibility:
    """Check ``result`` of ``scenario`` on ``model`` (format: module docstring; `fe_frame.backend.finish`
    applies it to every back end's result); ``reduced``: the reduced basis the back end ran on, if any."""
    warnings: list[str] = []
    fatal: list[str] = []
    notes: list[str] = []
    span = longest_span(scenario)
    for name, u in zip(result.point_names, result.displacement):
        peak = float(np.max(np.abs(u))) if u.size else 0.0
        if not np.isfinite(peak) or peak > span:
            fatal.append(f"point {name!r}: max |u| = {peak:.3g} m exceeds the span {span:g} m")
        elif peak > DEFLECTION_FRACTION * span:
            warnings.append(f"point {name!r}: max |u| = {peak:.3g} m exceeds span/{1 / DEFLECTION_FRACTION:g} = "
                            f"{DEFLECTION_FRACTION * span:.3g} m: beyond small-deflection theory")
    tm = train_matrices(scenario.train)
    warnings += _contact_forces(result, tm.static_loads)
    peak_forces = result.contact_force.max(axis=1) if result.contact_force.size else None
    warnings += contact_step_warnings(scenario.contact, tm, scenario.dt, peak_forces)
    warnings += _car_bodies(result)
    warnings += unresolved_vehicle_modes(tm, scenario.dt)
    warnings += vehicles_heavier_than_deck(scenario, tm, model)
    irr = scenario.irregularity
    speed = scenario.max_speed
    if isinstance(irr, Sinusoid):
        period = irr.wavelength / speed
        if period < STEPS_PER_PERIOD * scenario.dt:
            warnings.append(f"irregularity.wavelength = {irr.wavelength:g} m is passed in {period:.3g} s at "
                            f"{speed:g} m/s: fewer than {STEPS_PER_PERIOD} steps of dt = {scenario.dt:g} s "
                            "per wavelength; the rail input is not resolved")
        h = model.min_deck_element()
        if irr.wavelength < ELEMENTS_PER_WAVELENGTH * h:
            warnings.append(f"irregularity.wavelength = {irr.wavelength:g} m is shorter than {ELEMENTS_PER_WAVELENGTH}"
                            f" deck elements ({h:.3g} m each): the deck cannot follow it")
    feature = getattr(irr, "feature_length", None)
    if feature is not None and feature / speed < FEATURE_STEPS * scenario.dt:
        warnings.append(f"the rail profile changes over {feature:g} m (irregularity.smoothing or the spacing of its "
                        f"points), passed in {feature / speed:.3g} s at {speed:g} m/s: fewer than {FEATURE_STEPS} "
                        f"steps of dt = {scenario.dt:g} s; the rail input is sampled, not followed")
    part = participation(model.mesh, model.system, model.modes)
    freqs = model.modes.frequencies_hz
    warnings += kept_deck_modes(reduced, freqs, part.deck_vertical)
    try:
        f_en: float | None = deck_cutoff_hz(freqs, part.deck_vertical)
    except ValueError as exc:  # fewer than three deck modes computed: no f_EN
        f_en = None
        warnings.append(f"no filtered deck accelerations: {exc}")
    warnings += unresolved_deck_modes(freqs, part.deck_vertical, f_en, scenario.dt)
    filtered: dict[str, float] = {}
    if f_en is not None and result.t.size > 2 and _FILTERED_PEAKS.get():
        dt = float(result.t[1] - result.t[0])
        a = lowpass(result.acceleration, dt, f_en)
        filtered = dict(zip((f"{n}.acceleration" for n in result.point_names), abs_peaks(a)))
        notes += _filtered_above_raw(result, filtered, f_en)
    return Plausibility(f_en, filtered, warnings, fatal, notes)


#: A filtered peak above the raw one by more than this relative margin gets a note [-] (the console
#: prints four digits: 0.1 % shows).
ABOVE_RAW = 1e-3


def _filtered_above_raw(result: Result, filtered: dict[str, float], f_en: float) -> list[str]:
    """A note for every point whose filtered acceleration peak exceeds its raw one (module docstring)."""
    out = []
    for name, a in zip(result.point_names, result.acceleration):
        raw = float(np.max(np.abs(a))) if a.size else 0.0
        flt = filtered[f"{name}.acceleration"]
        if flt > raw * (1 + ABOVE_RAW):
            out.append(f"point {name!r}: the acceleration filtered at f_EN = {f_en:.3g} Hz peaks at {flt:.4g} "
                       f"m/s², {100 * (flt / raw - 1):.2g} % above the raw {raw:.4g} m/s²: the low-pass is not a "
                       "peak-reducing operation (the modes above f_EN pulled against the lower ones at the raw peak, "
                       "and its roll-off rings by a few per cent)")
    return out
