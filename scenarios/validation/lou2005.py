"""Validation against Lou et al. (2005): one 10-DOF coach on a simply supported beam.

Thesis §3.3.2.1, Table 3.3, Fig. 3.15: beam L = 32 m, E = 29.43 GPa, I = 2.88 m⁴, m = 12 t/m,
damping ratio ζ = 0.02 (Rayleigh on modes 1 and 2, as Lou et al.); coach mv = 41.75 t,
Jv = 2.08e6 kg·m², bogies mb = 3.04 t, Jb = 3930 kg·m², wheelsets mw = 1.78 t, primary
kp = 1.18 MN/m, cp = 39.2 kN·s/m, secondary ks = 0.53 MN/m, cs = 90.2 kN·s/m, d1 = d2 = 8.75 m,
Lb = 1.25 m, Ld = 3 m. Outputs: (a) the car body's centre-of-gravity displacement,
(b) the beam's midspan deflection. The thesis integrates with Wilson-θ (θ = 1.4).

The thesis does not state the speed of Fig. 3.15 (nor does it give A, which does not enter
the bending response of a beam under vertical loads; 8.7 m² is used). The script therefore
runs a set of speeds (default 100, 200 and 300 km/h) and plots them all.

Run ``python -m scenarios.validation.lou2005 --out DIR``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import LOU_SECTION
from fe_frame.post.passage_measures import (
    bogie_coach_axle_loads,
    dynamic_magnification_factor,
    max_static_response,
    peak_abs,
)
from fe_frame.results import Result
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.structure.frames import SimplySupportedBeam
from fe_frame.vehicles.models import BogieCoach
from fe_frame.vehicles.train import Train
from scenarios.plotting.comparison import Curve, Panel, save_panels
from scenarios.validation.step_check import check_step, print_step_check_and_plots, validation_parser

L = 32.0  # m
ZETA = 0.02
COACH = BogieCoach(mv=4.175e4, Jv=2.08e6, mb=3.04e3, Jb=3.93e3, mw=1.78e3, kp=1.18e6, cp=3.92e4, ks=5.3e5,
                   cs=9.02e4, d1=8.75, d2=8.75, Lb=1.25, Ld=3.0)  # Table 3.3
SPEEDS_KMH = (100.0, 200.0, 300.0)
MID = OutputPoint("midspan", deck_x=L / 2)
FREE_VIBRATION = 0.5  # s after the last axle leaves


def _runs(beam: SimplySupportedBeam, model: StructureModel, dt: float, speeds_kmh: Sequence[float]
          ) -> dict[float, Result]:
    return {
        v: run_reference(Scenario(beam, Train.of(COACH, 1), v / 3.6, dt, damping=Rayleigh(ZETA), outputs=(MID,),
                                  integrator="wilson", free_vibration=FREE_VIBRATION, name=f"lou2005-{v:g}kmh"),
                         model=model)
        for v in speeds_kmh
    }


def _peaks(runs: dict[float, Result]) -> dict[str, float]:
    p = {}
    for v, r in runs.items():
        p[f"{v:g}kmh.midspan"] = peak_abs(r.point("midspan"))
        p[f"{v:g}kmh.body.y"] = peak_abs(r.vehicle("car1.body.y"))
    return p


def run(out_dir: str | Path | None = "out/validation_lou2005", *, element_size: float = 0.5, dt: float = 1e-3,
        speeds_kmh: Sequence[float] = SPEEDS_KMH, check_dt: bool = True, verbose: bool = True) -> dict:
    """Run the Lou et al. (2005) coach at ``speeds_kmh`` and write Fig. 3.15 in ``out_dir`` (None: no plot).

    Parameters
    ----------
    out_dir : str, Path or None
    element_size : float
        Beam element length [m].
    dt : float
        Time step [s] (1e-3 s: 245 steps per period of mode 1; halving it changes the peaks by
        < 0.01 %).
    speeds_kmh : sequence of float
        Coach speeds [km/h].
    check_dt : bool
        Rerun at dt/2 and report the change of every peak.
    verbose : bool
        Print the peaks.

    Returns
    -------
    dict
        Peaks [m] per speed, axle loads (eq. 5.2–5.3) [N], static maximum [m], DMF per speed, f1 [Hz],
        dt check, plots.
    """
    beam = SimplySupportedBeam(L, LOU_SECTION, element_size)
    model = StructureModel.build(beam, Rayleigh(ZETA))
    runs = _runs(beam, model, dt, speeds_kmh)
    peaks = _peaks(runs)
    static = max_static_response(model, Train.of(COACH, 1), MID)
    out: dict = {
        "f1_hz": float(model.modes.frequencies_hz[0]),
        "axle_loads_N": bogie_coach_axle_loads(COACH),
        "static_max_m": static.value,
        "peaks": peaks,
        "dmf": {v: float(dynamic_magnification_factor(peaks[f"{v:g}kmh.midspan"], static.value))
                for v in speeds_kmh},
        "loss_of_contact": {v: r.loss_of_contact() for v, r in runs.items()},
        "plots": [],
    }
    if out_dir is not None:
        out["plots"] = [_plot(Path(out_dir), runs)]
    if check_dt:
        out["dt_check"] = check_step(lambda h: _peaks(_runs(beam, model, h, speeds_kmh)), dt, peaks).record()
    if verbose:
        _report(out)
    return out


def _plot(out: Path, runs: dict[float, Result]) -> str:
    mm = 1e3
    styles = ("-", "--", ":", "-.")
    body = tuple(Curve(r.t, r.vehicle("car1.body.y") * mm, f"V = {v:g} km/h", styles[k % 4])
                 for k, (v, r) in enumerate(runs.items()))
    mid = tuple(Curve(r.t, r.point("midspan") * mm, f"V = {v:g} km/h", styles[k % 4])
                for k, (v, r) in enumerate(runs.items()))
    panels = [
        Panel("Fig. 3.15 (a): car-body centre of gravity (from static equilibrium)", "time t [s]",
              "body displacement [mm]", body),
        Panel(f"Fig. 3.15 (b): beam midspan deflection, ζ = {ZETA} (Rayleigh)", "time t [s]",
              "midspan deflection [mm]", mid),
    ]
    return str(save_panels(out / "fig_3_15_lou2005_coach.png", panels,
                           suptitle="Lou et al. (2005), Table 3.3: one 10-DOF coach on a 32 m beam (Wilson-θ)"))


def _report(out: dict) -> None:
    p = out["peaks"]
    p1, p2 = out["axle_loads_N"]
    print("Lou et al. (2005) validation, thesis §3.3.2.1 (Table 3.3, Fig. 3.15)")
    print(f"  f1 = {out['f1_hz']:.4f} Hz; axle loads (eq. 5.2-5.3) P1 = {p1 / 1e3:.3f} kN, P2 = {p2 / 1e3:.3f} kN; "
          f"static maximum at midspan {out['static_max_m'] * 1e3:.4f} mm")
    for v, dmf in out["dmf"].items():
        print(f"  V = {v:g} km/h: midspan peak {p[f'{v:g}kmh.midspan'] * 1e3:.4f} mm (DMF {dmf:.4f}), "
              f"car-body peak {p[f'{v:g}kmh.body.y'] * 1e3:.4f} mm; loss of contact: "
              f"{out['loss_of_contact'][v] or 'none'}")
    print("  (the thesis states neither the speed nor a peak value for Fig. 3.15)")
    print_step_check_and_plots(out)


def main(argv: list[str] | None = None) -> None:
    ap = validation_parser(__doc__.splitlines()[0], "out/validation_lou2005")
    ap.add_argument("--speeds", type=float, nargs="+", default=list(SPEEDS_KMH), help="coach speeds [km/h]")
    a = ap.parse_args(argv)
    run(a.out, element_size=a.element_size, dt=a.dt, speeds_kmh=a.speeds, check_dt=not a.no_dt_check)


if __name__ == "__main__":
    main()
