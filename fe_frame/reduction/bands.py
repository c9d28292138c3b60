"""The frequency band a passage excites: the start of every reduction rule (`fe_frame.reduction.mode_selection`).

    f_cut = max(κ·f_EN, 1.5·f_dom, 1.5·V/a_min, 1.5·V/l_e)

- f_EN = max(30 Hz, 1.5·f₁, f₃) of the deck (EN 1990 A2.4.4.2.1(4)P), the band in which
  deck accelerations count, and κ = `BAND_FACTOR` = 1.94. The EN filter
  (`fe_frame.post.filters.lowpass`: gain 1 up to f_EN, zero above 1.1·f_EN) would let a
  band up to 1.0955·f_EN suffice for the free vibration of the modes left out, but not in
  a coupled run: the moving wheels modulate modes above the filter band into it. Measured
  on the 20 cases of ``tests/fe_frame/reduction`` with κ = 1.0955: filtered contact force
  off by 5.3 % (2-bay viaduct, coaches) and 23 % (3-bay viaduct, cars), filtered deck
  acceleration by 0.6–1.2 % (storey frames, 3-bay viaduct with oscillators); with κ = 1.94
  every case is within 0.5 %. The per-quantity error estimate (`fe_frame.reduction.truncation`)
  sees that modulation directly, in the histories of the modes left out; the band is where it
  starts adding modes;
- f_dom, the mode carrying most of the static deck deflection under the train (the
  resonating deck mode of thesis §2.4/§4: mode 2 of the 1-storey frame, N + 1 of the
  N-storey frame);
- V/a_min, the passing frequency of the two closest axles (a bogie), and V/l_e, the
  frequency at which a wheel crosses deck elements: the consistent load vector of a
  moving point load has kinks at every node, so the full FE model is forced at
  k·V/l_e. Above 1.5 times an excitation frequency a mode answers quasi-statically.

All modes of the band are kept, deck modes or not: a sway mode is cheap and carries the
horizontal response of the columns.
"""

from __future__ import annotations

import numpy as np

from fe_frame.codes.en1990 import deck_cutoff_hz
from fe_frame.fem.modal import Modes, participation
from fe_frame.fem.model import StructureModel
from fe_frame.reduction.selection_result import Band
from fe_frame.reduction.static_vectors import StaticLoadCases
from fe_frame.scenario import STEPS_PER_PERIOD, Scenario
from fe_frame.vehicles.train import train_matrices

#: κ: every mode up to κ·f_EN is kept (module notes: the measured margin for coupled runs).
BAND_FACTOR = 1.94

#: Modes answering above this multiple of an excitation frequency are quasi-static
#: (dynamic amplification 1/(1 − (f_exc/f)²) ≤ 1.8 there; its excess is in ε_s's margin).
EXCITATION_MARGIN = 1.5

#: Modes are first computed up to twice this [Hz] to find the deck modes that fix f_EN
#: (EN's floor is 30 Hz); `modes_up_to` extends them as the band requires.
EN_BAND_GUESS_HZ = 30.0

#: Static-residual candidates (and the modes the rules may add) are the computed modes up to this
#: multiple of f_cut.
CANDIDATE_SPAN = 10.0


def modes_up_to(model: StructureModel, f_hz: float) -> Modes:
    """The model's modes, extended (if needed) until one lies above ``f_hz`` or all are computed."""
    modes = model.modes
    row_mass = np.asarray(abs(model.system.M).sum(axis=1)).ravel()
    n_dyn = int(np.count_nonzero(row_mass))
    n = modes.n_modes
    while modes.frequencies_hz[-1] <= f_hz and n < n_dyn:
        n = min(2 * n, n_dyn)
        modes = model.lowest_modes(n)  # solved once per count for every model of this eigen-solution
    return modes


def passage_band(model: StructureModel, scenario: Scenario, cases: StaticLoadCases) -> tuple[Modes, Band]:
    """The modes up to `CANDIDATE_SPAN` times the band's cut-off, and the band (module notes)."""
    # Modes up to a first guess of the band find the deck modes that fix f_EN; then as far
    # as the band and the candidates (up to CANDIDATE_SPAN·f_cut) reach.
    modes = modes_up_to(model, 2 * EN_BAND_GUESS_HZ)
    band = _band(model, scenario, modes, cases)
    modes = modes_up_to(model, CANDIDATE_SPAN * band.cutoff_hz)
    return modes, _band(model, scenario, modes, cases)


def _band(model: StructureModel, scenario: Scenario, modes: Modes, cases: StaticLoadCases) -> Band:
    part = participation(model.mesh, model.system, modes)
    f_en = deck_cutoff_hz(modes.frequencies_hz, part.deck_vertical)
    shapes, amps = cases.modal_contributions(modes)
    contrib = np.max(np.abs(shapes), axis=0) * np.max(np.abs(amps), axis=1)
    k_dom = int(np.argmax(contrib))
    f = modes.frequencies_hz
    s = np.unique(np.round(train_matrices(scenario.train).wheel_s, 9))
    gaps = np.diff(s)
    gaps = gaps[gaps > 1e-9]
    speed = scenario.max_speed  # the largest speed on the deck: a changing speed excites up to it
    f_axle = float(speed / gaps.min()) if gaps.size else 0.0
    f_elem = float(speed / model.min_deck_element())
    cut = max(
        BAND_FACTOR * f_en,
        EXCITATION_MARGIN * float(f[k_dom]),
        EXCITATION_MARGIN * f_axle,
        EXCITATION_MARGIN * f_elem,
    )
    return Band(f_en, float(f[k_dom]), k_dom + 1, f_axle, f_elem, cut, 1.0 / (STEPS_PER_PERIOD * scenario.dt))
