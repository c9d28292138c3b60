"""A passage run on the window of a viaduct (fe_frame.reduction.viaduct_window) against the full component-mode run.

The same scenario on the Exudyn back end, once with every bay as its own Craig–Bampton body and
once with only the bays the wheels reach plus `LEAD_BAYS` each side (the rest statically condensed onto
the window's edges). What the window must keep, within 0.5 % of each quantity's peak (the accuracy
asked of a reduction in this project): the peak deck deflection, the deflection and the EN 1990
low-passed acceleration histories at points on the bays the wheels reach, and every wheel's contact
force. Measured: 10 bays, 1 s: 0.07 % (deflection), 0.43 % (acceleration), 0.008 % (contact); 30 bays, 2 s:
0.09 %, 0.21 %, 0.004 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from exudyn_models.backend import ExudynSystem
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import VIADUCT_SECTION
from fe_frame.post.filters import lowpass
from fe_frame.reduction.component_modes import component_modes
from fe_frame.reduction.viaduct_window import reached_components, run_window
from fe_frame.scenario import Scenario
from fe_frame.structure.frames import PlaneFrame
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.train import Train

#: EN 1990 A2.4.4.2.1 low-pass for deck accelerations: max(30 Hz, 1.5 f1, f3) is 30 Hz for these viaducts.
F_EN_HZ = 30.0
#: Bays kept beyond those the wheels reach (3 left 0.64 % in the 10-bay accelerations).
LEAD_BAYS = 4


def _compare(bays: int, t_end: float) -> dict[str, float]:
    """Errors of the windowed run against the full one, each over its quantity's peak [-]."""
    damping = Rayleigh(0.02)
    st = PlaneFrame.regular(bays=bays, storeys=1, bay_length=25.0, storey_height=25.0, section=VIADUCT_SECTION,
                            element_size=2.5)
    model = StructureModel.build(st, damping, n_modes=2)
    cms = component_modes(model, max_frequency_hz=30.0)
    f_top = float(cms.reduced.omega.max()) / (2 * np.pi)
    dt = 0.002 / max(1, math.ceil(0.002 * 10.0 * f_top))
    probe = Scenario(st, Train.of(vehicle_by_name("lou2005_coach"), 5), speed=50.0, dt=dt, damping=damping,
                     t_end=t_end, name=f"{bays} bays")
    lo, hi = reached_components(cms, probe)
    # Midspan and quarter points of every bay a wheel reaches.
    points = tuple(OutputPoint(f"bay{b + 1}.{q}", deck_x=25.0 * (b + q / 4))
                   for b in range(lo, hi + 1) for q in (1, 2, 3))
    sc = Scenario(st, probe.train, speed=50.0, dt=dt, damping=damping, outputs=points, t_end=t_end, name=probe.name)
    window = run_window(model, cms, sc, lead_bays=LEAD_BAYS)
    assert window.reduced.n < cms.reduced.n
    full = ExudynSystem(sc, model=model, substructures=cms).run()
    win = ExudynSystem(sc, model=model, substructures=window).run()
    a_full, a_win = (lowpass(r.acceleration, dt, F_EN_HZ) for r in (full, win))
    w_peak = np.abs(full.displacement).max()
    return {
        "peak deflection": abs(np.abs(win.displacement).max() - w_peak) / w_peak,
        "deflection": np.abs(win.displacement - full.displacement).max() / w_peak,
        "acceleration": np.abs(a_win - a_full).max() / np.abs(a_full).max(),
        "contact": np.abs(win.contact_force - full.contact_force).max() / np.abs(full.contact_force).max(),
    }


def test_window_matches_the_full_viaduct_on_ten_bays() -> None:
    errors = _compare(10, 1.0)
    assert max(errors.values()) < 5e-3, errors


@pytest.mark.slow
def test_window_matches_the_full_viaduct_on_thirty_bays() -> None:
    errors = _compare(30, 2.0)
    assert max(errors.values()) < 5e-3, errors
