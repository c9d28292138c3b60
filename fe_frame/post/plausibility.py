"""Plausibility of a finished run: what a linear small-deflection model can still mean, and f_EN accelerations.

A run that finishes is not a run that means something: 1e12 kg cars, 1e-3 Pa decks or 1 µm
rail wavelengths integrate happily to metres of deflection and mega-newton contact forces.
`assess` states what the scenario and the result imply and gives every warning as a sentence
naming the quantity, its value and the bound; it also gives the deck accelerations filtered at
f_EN = max(30 Hz, 1.5 f₁, f₃) (EN 1990 A2.4.4.2.1) beside the raw ones. The raw peak carries
every mode the model holds, up to the full FE model's undamped high modes ringing at the
Nyquist rate; the code's criterion (3.5 / 5 m/s²) applies to the filtered one. What it finds is
a `fe_frame.run_metadata.Plausibility`, kept in the run's metadata.
"""

from __future__ import annotations

import numpy as np

from fe_frame.codes.en1990 import deck_cutoff_hz
from fe_frame.fem.modal import participation
from fe_frame.fem.model import StructureModel
from fe_frame.post.filters import lowpass
from fe_frame.results import Result
from fe_frame.run_metadata import Plausibility
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario
from fe_frame.track.irregularity import Sinusoid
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


def longest_span(scenario: Scenario) -> float:
    s = scenario.structure
    return float(max(s.bay_lengths)) if hasattr(s, "bay_lengths") else float(s.length)


def assess(result: Result, scenario: Scenario, model: StructureModel) -> Plausibility:
    """Check ``result`` of ``scenario`` on ``model`` (format: module docstring; `fe_frame.backend.finish`
    applies it to every back end's result)."""
    warnings: list[str] = []
    fatal: list[str] = []
    span = longest_span(scenario)
    for name, u in zip(result.point_names, result.displacement):
        peak = float(np.max(np.abs(u))) if u.size else 0.0
        if not np.isfinite(peak) or peak > span:
            fatal.append(f"point {name!r}: max |u| = {peak:.3g} m exceeds the span {span:g} m")
        elif peak > DEFLECTION_FRACTION * span:
            warnings.append(f"point {name!r}: max |u| = {peak:.3g} m exceeds span/{1 / DEFLECTION_FRACTION:g} = "
                            f"{DEFLECTION_FRACTION * span:.3g} m: beyond small-deflection theory")
    W = train_matrices(scenario.train).static_loads
    for name, w, p in zip(result.wheel_names, W, result.contact_force):
        peak = float(np.max(np.abs(p))) if p.size else 0.0
        if w > 0 and peak > CONTACT_FACTOR * w:
            warnings.append(f"wheel {name!r}: max |contact force| = {peak / 1e3:.4g} kN exceeds {CONTACT_FACTOR:g} × "
                            f"its static load {w / 1e3:.4g} kN")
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
    try:
        part = participation(model.mesh, model.system, model.modes)
        f_en: float | None = deck_cutoff_hz(model.modes.frequencies_hz, part.deck_vertical)
    except ValueError as exc:  # fewer than three deck modes computed: no f_EN
        f_en = None
        warnings.append(f"no filtered deck accelerations: {exc}")
    filtered: dict[str, float] = {}
    if f_en is not None and result.t.size > 2:
        dt = float(result.t[1] - result.t[0])
        a = lowpass(result.acceleration, dt, f_en)
        filtered = {f"{n}.acceleration": float(np.max(np.abs(h))) for n, h in zip(result.point_names, a)}
    return Plausibility(f_en, filtered, warnings, fatal)
