"""Validation against Neves et al. (2012): moving sprung masses on a simply supported beam.

Thesis §3.1.1.1, Table 3.1, Figs 3.3–3.6. Beam L = 25 m, EI = 2.87e9 × 2.9 N·m²,
m = 2303 kg/m; sprung mass Mv = 5750 kg on kv = 1595 kN/m (massless wheel).

* Figs 3.3–3.4: one sprung mass at 100 km/h — midspan deflection against the moving-force
  model, and the sprung mass's displacement y (from static equilibrium).
* Figs 3.5–3.6: 50 sprung masses at 47.7 km/h, spacing Lf = 3 m, rail irregularity
  r(x) = a0 sin(2πx/λ), a0 = 0.5 mm, λ = 5 m (V/λ = ωv/2π: the rail excites the
  oscillators at resonance) — displacement of the first and the last sprung mass.

Modelling choices the thesis leaves open (stated here, printed with the results):

* The moving force of Fig. 3.3 is the oscillator's weight Mv·g = 56.4 kN, the force the
  sprung mass exerts when it does not bounce. Table 3.1 lists F = 60822 N (Table 2.3's
  value, = 6200 kg·g), which is not this oscillator's weight; its result is reported too.
* The irregularity lies on the beam only (0 ≤ x ≤ L); the approach track is level, so the
  masses arrive at rest. Everywhere, the undamped masses would be driven at resonance for
  up to 11 s before reaching the beam.

Run ``python -m scenarios.validation.neves --out DIR``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import NEVES_SECTION
from fe_frame.post.passage_measures import peak_abs
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.structure.frames import SimplySupportedBeam
from fe_frame.track.irregularity import CallableProfile
from fe_frame.vehicles.models import GRAVITY, MovingForce, SprungMass
from fe_frame.vehicles.train import Train
from scenarios.plotting.comparison import Curve, Panel, save_panels
from scenarios.validation.step_check import check_step, print_step_check_and_plots, validation_parser

L = 25.0  # m, Table 3.1
MV = 5750.0  # kg
KV = 1595e3  # N/m
F_TABLE = 60822.0  # N, Table 3.1's "force"
SPEED_SINGLE = 100.0 / 3.6  # m/s
SPEED_MULTI = 47.7 / 3.6  # m/s
N_MASSES = 50
SPACING = 3.0  # Lf [m]
A0 = 0.5e-3  # m
WAVELENGTH = 5.0  # λ [m]
#: The thesis's stated values (§3.1.1.1): ω1 [rad/s], ωv [rad/s], mass ratio Mv/(mL).
THESIS_OMEGA1, THESIS_OMEGA_V, THESIS_MASS_RATIO = 30.02, 16.66, 0.1

MID = OutputPoint("midspan", deck_x=L / 2)


def deck_sinusoid(a0: float, wavelength: float, length: float) -> CallableProfile:
    """r(x) = a0 sin(2πx/λ) on 0 ≤ x ≤ ``length`` [m], 0 elsewhere (eq. 3.19 on the beam only)."""
    k = 2 * np.pi / wavelength

    def inside(x: np.ndarray) -> np.ndarray:
        return (x >= 0.0) & (x <= length)

    return CallableProfile(
        lambda x: np.where(inside(x), a0 * np.sin(k * x), 0.0),
        lambda x: np.where(inside(x), a0 * k * np.cos(k * x), 0.0),
        lambda x: np.where(inside(x), -a0 * k**2 * np.sin(k * x), 0.0),
    )


def _single(beam: SimplySupportedBeam, model: StructureModel, dt: float) -> dict[str, Result]:
    def go(train: Train) -> Result:
        return run_reference(Scenario(beam, train, SPEED_SINGLE, dt, outputs=(MID,), name="neves-single"),
                             model=model)

    return {
        "vsi": go(Train.of(SprungMass(MV, KV), 1)),
        "force_weight": go(Train.of(MovingForce(MV * GRAVITY), 1)),
        "force_table": go(Train.of(MovingForce(F_TABLE), 1)),
    }


def _multi(beam: SimplySupportedBeam, model: StructureModel, dt: float, n_masses: int) -> Result:
    train = Train.of(SprungMass(MV, KV, length=SPACING), n_masses)
    sc = Scenario(beam, train, SPEED_MULTI, dt, outputs=(MID,), irregularity=deck_sinusoid(A0, WAVELENGTH, L),
                  name="neves-50-masses")
    return run_reference(sc, model=model)


def _peaks(single: dict[str, Result], multi: Result, n_masses: int) -> dict[str, float]:
    last = f"car{n_masses}.body.y"
    return {
        "single.vsi.midspan": peak_abs(single["vsi"].point("midspan")),
        "single.force_weight.midspan": peak_abs(single["force_weight"].point("midspan")),
        "single.force_table.midspan": peak_abs(single["force_table"].point("midspan")),
        "single.sprung_mass_y": peak_abs(single["vsi"].vehicle("car1.body.y")),
        "multi.first_y": peak_abs(multi.vehicle("car1.body.y")),
        "multi.last_y": peak_abs(multi.vehicle(last)),
        "multi.midspan": peak_abs(multi.point("midspan")),
    }


def run(out_dir: str | Path | None = "out/validation_neves", *, element_size: float = 0.5, dt: float = 1e-3,
        n_masses: int = N_MASSES, check_dt: bool = True, verbose: bool = True) -> dict:
    """Run both Neves cases, write Figs 3.3–3.6 as PNGs in ``out_dir`` (None: no plots).

    Parameters
    ----------
    out_dir : str, Path or None
    element_size : float
        Beam element length [m] (0.5 m: 50 elements).
    dt : float
        Time step [s] (1e-3 s: 209 steps per period of mode 1; halving it changes the peaks by
        < 0.03 %).
    n_masses : int
        Sprung masses of the second case (50 in the thesis).
    check_dt : bool
        Rerun at dt/2 and report the change of every peak.
    verbose : bool
        Print the peaks.

    Returns
    -------
    dict
        Peaks [m], the model's ω1, ωv and mass ratio beside the thesis's, ratios, the dt check and
        the plot paths.
    """
    beam = SimplySupportedBeam(L, NEVES_SECTION, element_size)
    model = StructureModel.build(beam)
    single = _single(beam, model, dt)
    multi = _multi(beam, model, dt, n_masses)
    peaks = _peaks(single, multi, n_masses)
    omega_v = float(np.sqrt(KV / MV))
    t_cross = L / SPEED_MULTI
    y1 = multi.vehicle("car1.body.y")
    on1 = multi.t <= t_cross
    out: dict = {
        "omega1_rad_s": float(model.modes.omega[0]), "thesis_omega1_rad_s": THESIS_OMEGA1,
        "omega_v_rad_s": omega_v, "thesis_omega_v_rad_s": THESIS_OMEGA_V,
        "mass_ratio": MV / (NEVES_SECTION.mass_per_length * L), "thesis_mass_ratio": THESIS_MASS_RATIO,
        "excitation_rad_s": 2 * np.pi * SPEED_MULTI / WAVELENGTH,
        "peaks_m": peaks,
        "single_vsi_over_force_weight": peaks["single.vsi.midspan"] / peaks["single.force_weight.midspan"],
        "single_vsi_over_force_table": peaks["single.vsi.midspan"] / peaks["single.force_table.midspan"],
        "multi_first_y_peak_on_beam_m": peak_abs(y1[on1]),
        # Resonant growth of an oscillator on a rigid rail r = a0 sin(ωv t) over the crossing time T:
        # envelope a0·ωv·T/2 (the beam's own deflection comes on top).
        "multi_rigid_rail_envelope_m": A0 * omega_v * t_cross / 2,
        "multi_loss_of_contact": multi.loss_of_contact(),
        "plots": [],
    }
    if out_dir is not None:
        out["plots"] = _plots(Path(out_dir), single, multi, n_masses)
    if check_dt:
        def peaks_at(h: float) -> dict[str, float]:
            return _peaks(_single(beam, model, h), _multi(beam, model, h, n_masses), n_masses)

        out["dt_check"] = check_step(peaks_at, dt, peaks).record()
    if verbose:
        _report(out)
    return out


def _plots(out: Path, single: dict[str, Result], multi: Result, n_masses: int) -> list[str]:
    r = single["vsi"]
    mm = 1e3
    fig33 = Panel(
        f"Fig. 3.3: midspan deflection, one sprung mass at {SPEED_SINGLE * 3.6:.0f} km/h", "time t [s]",
        "midspan deflection [mm]",
        (Curve(r.t, r.point("midspan") * mm, "sprung mass (VSI)"),
         Curve(single["force_weight"].t, single["force_weight"].point("midspan") * mm,
               f"moving force Mv·g = {MV * GRAVITY / 1e3:.1f} kN", "--"),
         Curve(single["force_table"].t, single["force_table"].point("midspan") * mm,
               f"moving force F = {F_TABLE / 1e3:.1f} kN (Table 3.1)", ":")),
    )
    fig34 = Panel("Fig. 3.4: sprung-mass displacement y (from static equilibrium)", "time t [s]", "y [mm]",
                  (Curve(r.t, r.vehicle("car1.body.y") * mm, "sprung mass y"),
                   Curve(r.t, r.point("midspan") * mm, "beam midspan (for reference)", "--", 0.8)))
    p1 = save_panels(out / "fig_3_3_3_4_single_sprung_mass.png", [fig33, fig34],
                     suptitle="Neves et al. (2012) beam, Table 3.1: one sprung mass")
    t_in = lambda k: (k - 1) * SPACING / SPEED_MULTI  # noqa: E731 (entry time of mass k)
    t_cross = L / SPEED_MULTI
    panels = []
    for k, fig in ((1, "3.5"), (n_masses, "3.6")):
        panels.append(Panel(
            f"Fig. {fig}: sprung mass {k} of {n_masses} (V = {SPEED_MULTI * 3.6:.1f} km/h, Lf = {SPACING:g} m)",
            "time t [s]", f"y{k} [mm]",
            (Curve(multi.t, multi.vehicle(f"car{k}.body.y") * mm, f"y{k} (VSI, a0 = {A0 * 1e3:g} mm, "
                   f"λ = {WAVELENGTH:g} m)"),),
            vlines=((t_in(k), "enters the beam"), (t_in(k) + t_cross, "leaves the beam")),
        ))
    panels.append(Panel("beam midspan under the 50 sprung masses", "time t [s]", "midspan deflection [mm]",
                        (Curve(multi.t, multi.point("midspan") * mm, "midspan"),)))
    p2 = save_panels(out / "fig_3_5_3_6_fifty_sprung_masses.png", panels,
                     suptitle="Neves et al. (2012): 50 sprung masses over a sinusoidal rail")
    return [str(p1), str(p2)]


def _report(out: dict) -> None:
    p = out["peaks_m"]
    print("Neves et al. (2012) validation, thesis §3.1.1.1 (Table 3.1)")
    print(f"  omega1 = {out['omega1_rad_s']:.4f} rad/s (thesis {out['thesis_omega1_rad_s']}), "
          f"omega_v = {out['omega_v_rad_s']:.4f} rad/s (thesis {out['thesis_omega_v_rad_s']}), "
          f"Mv/(mL) = {out['mass_ratio']:.4f} (thesis {out['thesis_mass_ratio']})")
    print(f"  one sprung mass at 100 km/h: midspan peak {p['single.vsi.midspan'] * 1e3:.4f} mm; "
          f"moving force Mv*g {p['single.force_weight.midspan'] * 1e3:.4f} mm "
          f"(ratio {out['single_vsi_over_force_weight']:.4f}); "
          f"F = 60822 N {p['single.force_table.midspan'] * 1e3:.4f} mm")
    print(f"  sprung-mass displacement peak {p['single.sprung_mass_y'] * 1e3:.4f} mm")
    print(f"  50 sprung masses at 47.7 km/h: first y1 peak {p['multi.first_y'] * 1e3:.4f} mm "
          f"(on the beam {out['multi_first_y_peak_on_beam_m'] * 1e3:.4f} mm; rigid-rail resonance envelope "
          f"{out['multi_rigid_rail_envelope_m'] * 1e3:.4f} mm), last y peak {p['multi.last_y'] * 1e3:.4f} mm, "
          f"midspan peak {p['multi.midspan'] * 1e3:.4f} mm")
    print("  (the thesis prints no peak values for Figs 3.3-3.6; it reports 'good agreement' with Neves et al.)")
    print_step_check_and_plots(out)


def main(argv: list[str] | None = None) -> None:
    ap = validation_parser(__doc__.splitlines()[0], "out/validation_neves")
    a = ap.parse_args(argv)
    run(a.out, element_size=a.element_size, dt=a.dt, check_dt=not a.no_dt_check)


if __name__ == "__main__":
    main()
