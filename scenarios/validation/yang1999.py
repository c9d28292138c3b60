"""Validation against Yang et al. (1999): five 2-axle 4-DOF cars on a simply supported beam.

Thesis §3.2.2.1, Table 3.2, Fig. 3.11: beam L = 30 m, E = 29.43 GPa, A = 7.94 m², I = 8.72 m⁴,
m = 36 t/m, Rayleigh damping ζ = 0.025 (modes 1 and 2); cars mv = 48 t, Jv = 2.5e6 kg·m²,
mw = 5 t per wheelset, k = 1500 kN/m and c = 85 kN·s/m per axle, axle distance 18 m, car
length 25 m (Ld = 3.5 m, d1 = d2 = 9 m); V = 140 km/h. Output: midspan deflection.

The thesis integrates this model with Wilson-θ (θ = 1.4); the script runs Wilson-θ and
Newmark side by side, and the moving-force model with the cars' static axle loads.
At 140 km/h = 38.9 m/s the car spacing d = 25 m meets the resonance condition
V = f1·d/k of eq. 2.20 for k = 3 (f1 = 4.66 Hz: V₃ = 38.8 m/s); the script prints it.

Run ``python -m scenarios.validation.yang1999 --out DIR``.
"""

from __future__ import annotations

from pathlib import Path

from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import YANG_SECTION
from fe_frame.post.passage_measures import (
    critical_speeds,
    dynamic_magnification_factor,
    max_static_response,
    peak_abs,
    train_axle_loads,
)
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.structure.frames import SimplySupportedBeam
from fe_frame.vehicles.models import TwoAxleCar
from fe_frame.vehicles.train import Train
from scenarios.plotting.comparison import Curve, Panel, save_panels
from scenarios.validation.step_check import check_step, print_step_check_and_plots, validation_parser

L = 30.0  # m
ZETA = 0.025
SPEED = 140.0 / 3.6  # m/s
N_CARS = 5
CAR = TwoAxleCar(mv=48e3, Jv=25e5, mw=5000.0, k=1500e3, c=85e3, d1=9.0, d2=9.0, Ld=3.5)  # Table 3.2
MID = OutputPoint("midspan", deck_x=L / 2)
FREE_VIBRATION = 1.0  # s after the last axle leaves


def _runs(beam: SimplySupportedBeam, model: StructureModel, dt: float, n_cars: int) -> dict[str, Result]:
    train = Train.of(CAR, n_cars)
    s, W = train_axle_loads(train)
    forces = Train.moving_forces(list(W), positions=list(s - s.min()))
    common = dict(damping=Rayleigh(ZETA), outputs=(MID,), free_vibration=FREE_VIBRATION)
    out = {}
    for integ in ("wilson", "newmark"):
        out[integ] = run_reference(Scenario(beam, train, SPEED, dt, integrator=integ, name=f"yang1999-{integ}",
                                            **common), model=model)
    out["forces"] = run_reference(Scenario(beam, forces, SPEED, dt, name="yang1999-forces", **common), model=model)
    return out


def _peaks(r: dict[str, Result]) -> dict[str, float]:
    p = {f"{k}.midspan": peak_abs(v.point("midspan")) for k, v in r.items()}
    w = r["wilson"]
    p["wilson.body.y"] = max(peak_abs(w.vehicle(n)) for n in w.vehicle_dof_names if n.endswith("body.y"))
    p["wilson.body.theta"] = max(peak_abs(w.vehicle(n)) for n in w.vehicle_dof_names if n.endswith("body.theta"))
    return p


def run(out_dir: str | Path | None = "out/validation_yang1999", *, element_size: float = 0.5, dt: float = 1e-3,
        n_cars: int = N_CARS, check_dt: bool = True, verbose: bool = True) -> dict:
    """Run the Yang et al. (1999) case and write Fig. 3.11 as a PNG in ``out_dir`` (None: no plot).

    Parameters
    ----------
    out_dir : str, Path or None
    element_size : float
        Beam element length [m].
    dt : float
        Time step [s] (1e-3 s: 215 steps per period of mode 1; halving it changes the peaks by
        < 0.03 %).
    n_cars : int
        Cars in the train (5 in the thesis).
    check_dt : bool
        Rerun at dt/2 and report the change of every peak.
    verbose : bool
        Print the peaks.

    Returns
    -------
    dict
        Peaks [m, rad], static maximum [m], DMF, f1, the k = 3 resonance speed, dt check, plots.
    """
    beam = SimplySupportedBeam(L, YANG_SECTION, element_size)
    model = StructureModel.build(beam, Rayleigh(ZETA))
    runs = _runs(beam, model, dt, n_cars)
    peaks = _peaks(runs)
    static = max_static_response(model, Train.of(CAR, n_cars), MID)
    f1 = float(model.modes.frequencies_hz[0])
    out: dict = {
        "f1_hz": f1,
        "peaks": peaks,
        "static_max_m": static.value,
        "dmf": float(dynamic_magnification_factor(peaks["wilson.midspan"], static.value)),
        "resonance_speeds_m_s": [float(v) for v in critical_speeds(f1, CAR.length, 3)],
        "speed_m_s": SPEED,
        "wilson_vs_newmark": abs(peaks["wilson.midspan"] - peaks["newmark.midspan"]) / peaks["newmark.midspan"],
        "vsi_over_forces": peaks["wilson.midspan"] / peaks["forces.midspan"],
        "loss_of_contact": runs["wilson"].loss_of_contact(),
        "plots": [],
    }
    if out_dir is not None:
        out["plots"] = [_plot(Path(out_dir), runs, n_cars)]
    if check_dt:
        out["dt_check"] = check_step(lambda h: _peaks(_runs(beam, model, h, n_cars)), dt, peaks).record()
    if verbose:
        _report(out)
    return out


def _plot(out: Path, runs: dict[str, Result], n_cars: int) -> str:
    mm = 1e3
    r = runs["wilson"]
    p1 = Panel(
        f"Fig. 3.11: midspan deflection, {n_cars} cars at {SPEED * 3.6:.0f} km/h, ζ = {ZETA}", "time t [s]",
        "midspan deflection [mm]",
        (Curve(r.t, r.point("midspan") * mm, "4-DOF cars, Wilson-θ (θ = 1.4)"),
         Curve(runs["newmark"].t, runs["newmark"].point("midspan") * mm, "4-DOF cars, Newmark", "--"),
         Curve(runs["forces"].t, runs["forces"].point("midspan") * mm, "moving forces (static axle loads)", ":")),
        vlines=((r.t_leave, "last axle leaves"),),
    )
    bodies = tuple(Curve(r.t, r.vehicle(f"car{k}.body.y") * mm, f"car {k}")
                   for k in sorted({1, (n_cars + 1) // 2, n_cars}))
    p2 = Panel("car-body bounce (from static equilibrium)", "time t [s]", "body displacement [mm]", bodies,
               vlines=((r.t_leave, "last axle leaves"),))
    return str(save_panels(out / "fig_3_11_yang1999_midspan.png", [p1, p2],
                           suptitle="Yang et al. (1999), Table 3.2: 30 m beam, five 2-axle cars"))


def _report(out: dict) -> None:
    p = out["peaks"]
    print("Yang et al. (1999) validation, thesis §3.2.2.1 (Table 3.2, Fig. 3.11)")
    print(f"  f1 = {out['f1_hz']:.4f} Hz; resonance speeds f1*d/k (d = 25 m, k = 1..3): "
          + ", ".join(f"{v:.2f}" for v in out["resonance_speeds_m_s"]) + f" m/s; V = {out['speed_m_s']:.2f} m/s")
    print(f"  midspan peak: Wilson-theta {p['wilson.midspan'] * 1e3:.4f} mm, "
          f"Newmark {p['newmark.midspan'] * 1e3:.4f} mm "
          f"(differ by {100 * out['wilson_vs_newmark']:.3f} %), moving forces {p['forces.midspan'] * 1e3:.4f} mm")
    print(f"  static maximum under the train {out['static_max_m'] * 1e3:.4f} mm -> DMF {out['dmf']:.4f}")
    print(f"  car bodies (largest over the cars): bounce peak {p['wilson.body.y'] * 1e3:.4f} mm, pitch peak "
          f"{p['wilson.body.theta'] * 1e3:.4f} mrad; loss of contact: {out['loss_of_contact'] or 'none'}")
    print("  (the thesis prints no peak value for Fig. 3.11; it reports 'good agreement' with Yang et al.)")
    print_step_check_and_plots(out)


def main(argv: list[str] | None = None) -> None:
    ap = validation_parser(__doc__.splitlines()[0], "out/validation_yang1999")
    a = ap.parse_args(argv)
    run(a.out, element_size=a.element_size, dt=a.dt, check_dt=not a.no_dt_check)


if __name__ == "__main__":
    main()
