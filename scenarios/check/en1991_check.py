"""An EN 1991-2 dynamic check of one bridge and its one-page report.

`check_scenario` runs `fe_frame.dynamic_check.en1991_sweep.run_check` on a scenario's structure with the ten
HSLM-A Universal Trains and/or the scenario's own train (and any extra trains), with a
progress bar; `write_report` writes DIR/report.md (one page: settings, verdict, figures,
table), DIR/acceleration.png (peak deck acceleration vs speed per train, the HSLM envelope
and the limit), DIR/dynamic_factor.png (y_dyn/y_stat vs speed) and DIR/check.json.

Built-in checks (`BUILTIN_CHECKS`) pair a scenario with its check settings; the default is
the thesis's 3-bay viaduct (the structure and coaches of ``vsi run``'s default scenario).
"""

from __future__ import annotations

import json
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fe_frame.codes.en1990 import COMFORT_LEVELS, comfort_level
from fe_frame.codes.en1991 import DESIGN_SPEED_FACTOR
from fe_frame.codes.en1991_settings import CheckResult, CheckSettings
from fe_frame.codes.hslm import HSLM_A
from fe_frame.dynamic_check.en1991_sweep import run_check
from fe_frame.io_safety import make_folder, write_text
from fe_frame.scenario import Scenario
from fe_frame.vehicles.train import Train
from scenarios.check.check_figures import import_plotting, plot_check
from scenarios.data import BUILTIN_DIR, CHECK_BUILTIN_DIR


@dataclass(frozen=True)
class BuiltinCheck:
    """A scenario file and the settings it is checked with."""

    scenario: Path
    settings: CheckSettings
    description: str


BUILTIN_CHECKS: dict[str, BuiltinCheck] = {
    "thesis_viaduct": BuiltinCheck(
        BUILTIN_DIR / "coaches_3_bay_viaduct.toml",
        # The thesis gives no line speed or material class; 200 km/h (upgraded line) and a
        # reinforced-concrete frame are this check's assumptions, printed in the report.
        CheckSettings(line_speed_kmh=200.0, bridge_type="reinforced-concrete", track="ballasted",
                      start_kmh=100.0, step_kmh=5.0),
        "the thesis's 3-bay viaduct frame (Table 4.3, 3 × 30 m bays) with 5 Lou (2005) coaches",
    ),
    "ss_beam_25m": BuiltinCheck(
        CHECK_BUILTIN_DIR / "ss_beam_25m.toml",
        CheckSettings(line_speed_kmh=300.0, bridge_type="prestressed-concrete", track="ballasted",
                      start_kmh=150.0, step_kmh=5.0),
        "a simply supported 25 m prestressed-concrete span (f1 = 5 Hz) with an ICE 3",
    ),
}
DEFAULT_CHECK = "thesis_viaduct"


def select_trains(scenario: Scenario, which: str, extra: dict[str, Train] | None = None) -> dict[str, Train]:
    """The trains to run: ``which`` "hslm", "own" (the scenario's train) or "all"; plus ``extra``."""
    if which not in ("hslm", "own", "all"):
        raise ValueError(f"trains must be 'hslm', 'own' or 'all', got {which!r}")
    trains: dict[str, Train] = {}
    if which in ("hslm", "all"):
        trains.update({name: ut.train() for name, ut in HSLM_A.items()})
    if which in ("own", "all"):
        trains[f"{scenario.name} train"] = scenario.train
    for name, t in (extra or {}).items():
        if name in trains:
            raise ValueError(f"train name {name!r} is used twice")
        trains[name] = t
    return trains


def check_scenario(
    scenario: Scenario,
    settings: CheckSettings,
    *,
    trains: str = "all",
    extra: dict[str, Train] | None = None,
    workers: int = 1,
    progress_bar: bool = True,
    irregularity=None,  # noqa: ANN001 (callable r(x, derivative))
    preload_plotting: bool = False,
) -> CheckResult:
    """Run the EN 1991-2 sweep on ``scenario``'s structure (its damping and speed are not used).

    ``preload_plotting`` imports the plotting library (`plot_check`'s) in a thread once the first
    runs have finished, while the rest run: `write_report` then finds it loaded. Not before: the
    check's worker processes are forked when the runs start, and a fork copies no other thread.
    """
    if not isinstance(scenario, Scenario):
        raise ValueError(f"check_scenario: scenario must be a fe_frame.Scenario, got {scenario!r}")
    if not isinstance(settings, CheckSettings):
        raise ValueError(f"check_scenario: settings must be a fe_frame.codes.en1991_settings.CheckSettings, "
                         f"got {settings!r}")
    chosen = select_trains(scenario, trains, extra)
    bars: list = []
    preload: list[threading.Thread] = []

    def progress(done: int, total: int) -> None:
        if preload_plotting and done > 0 and not preload:
            preload.append(threading.Thread(target=import_plotting, name="import-plotting", daemon=True))
            preload[0].start()
        if not progress_bar:
            return
        if not bars:
            from tqdm import tqdm

            bars.append(tqdm(total=total, unit="run", desc=f"vsi check {scenario.name}"))
        bars[0].update(done - bars[0].n)

    try:
        return run_check(scenario.structure, chosen, settings, workers=workers, progress=progress,
                         irregularity=irregularity)
    finally:
        for bar in bars:
            bar.close()
        for thread in preload:
            thread.join()


# --- report --------------------------------------------------------------------------------


def structure_label(structure) -> str:  # noqa: ANN001 (any Structure)
    """A short name of a structure for a figure title: "3-bay frame, 3 × 30 m" or "25 m simply supported beam"."""
    if hasattr(structure, "bay_lengths"):
        bays = structure.bay_lengths
        spans = f"{len(bays)} × {bays[0]:g} m" if len(set(bays)) == 1 else " + ".join(f"{b:g}" for b in bays) + " m"
        storeys = f", {structure.n_storeys} storeys" if structure.n_storeys > 1 else ""
        return f"{structure.n_bays}-bay frame{storeys}, {spans}"
    words = {"SimplySupportedBeam": "simply supported beam", "Cantilever": "cantilever"}
    return f"{structure.length:g} m {words.get(type(structure).__name__, type(structure).__name__)}"


def describe_structure(structure) -> str:  # noqa: ANN001 (any Structure)
    """One line: kind, spans [m], deck section EI [N·m²] and m [kg/m], element size [m]."""
    if hasattr(structure, "bay_lengths"):
        sec = structure.beam_section
        kind = (f"plane frame, {structure.n_bays} bay(s) of {', '.join(f'{b:g}' for b in structure.bay_lengths)} m, "
                f"{structure.n_storeys} storey(s) of {', '.join(f'{h:g}' for h in structure.storey_heights)} m")
    else:
        sec = structure.section
        kind = f"{type(structure).__name__}, {structure.length:g} m"
    cracks = f", {len(structure.cracks)} crack(s)" if structure.cracks else ""
    return (f"{kind}; deck EI = {sec.E * sec.I:.4g} N·m², m = {sec.mass_per_length:.4g} kg/m; "
            f"elements ≤ {structure.element_size:g} m{cracks}")


def report_markdown(result: CheckResult, *, title: str, description: str, acc_png: str, dyn_png: str,
                    structure=None) -> str:  # noqa: ANN001
    """The one-page Markdown report of ``result`` (``structure``: described in the settings table if given)."""
    s, b = result.settings, result.basis
    v = result.speeds_kmh
    limit = s.acceleration_limit
    a_max, i, v_max, x_max = result.max_acceleration()
    verdict = "PASSES" if result.passes_acceleration() else "FAILS"
    dyn = [result.curve_dynamic_factor(r) for r in range(len(result.train_names))]
    k = int(np.argmax([d.max() for d in dyn]))
    m = int(np.argmax(dyn[k]))
    lines = [
        f"# EN 1991-2 dynamic check: {title}",
        "",
        f"{description}.",
        "",
        f"**Deck acceleration {verdict}**: max {a_max:.2f} m/s² ({result.train_names[i]} at {v_max:g} km/h, "
        f"x = {x_max:.1f} m) against {limit:g} m/s² ({s.track.value} track, "
        f"EN 1990 A2.4.4.2.1). Largest dynamic factor y_dyn/y_stat = {dyn[k][m]:.3f} "
        f"(φ'_dyn = {dyn[k][m] - 1:.3f}; {result.train_names[k]} at {result.curve(k).speeds_kmh[m]:g} km/h).",
        "",
        "| setting | value |",
        "| --- | --- |",
        *([f"| structure | {describe_structure(structure)} |"] if structure is not None else []),
        f"| speeds | {v[0]:g} … {v[-1]:g} km/h in steps of {s.step_kmh:g} (1.2 × line speed {s.line_speed_kmh:g} km/h, "
        f"EN 1991-2 §6.4.6.2){_refinement_text(result)} |",
        f"| damping | {s.bridge_type.value}, span {result.span:g} m: ζ = {result.damping_vehicles * 100:.3f} % "
        f"(Table 6.6); moving forces ζ + Δζ = {result.damping_moving_forces * 100:.3f} % (eq. 6.13) |",
        f"| modes | f1 = {b.f1_hz:.3f} Hz, f3 = {b.f3_hz:.3f} Hz (deck modes); cut-off max(30, 1.5 f1, f3) = "
        f"{b.cutoff_hz:.2f} Hz; {b.n_keep} modes kept, accelerations low-pass filtered at the cut-off |",
        f"| solver | {_solver_text(result)}; {result.settings.points_per_span} deck points per span, "
        f"{s.free_vibration:g} s free vibration |",
        "",
        f"![peak deck acceleration]({acc_png})",
        "",
        f"![dynamic factor]({dyn_png})",
        "",
        "| train | max a [m/s²] | at [km/h] | y_stat [mm] | max y_dyn/y_stat | at [km/h] | car body [m/s²] |",
        "| --- | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for r, name in enumerate(result.train_names):
        c = result.curve(r)
        ja, jd = int(np.argmax(c.peak_acceleration)), int(np.argmax(dyn[r]))
        body = c.car_body_acceleration
        if np.all(np.isnan(body)):
            comfort = "—"
        else:
            jb = int(np.nanargmax(body))
            comfort = f"{body[jb]:.2f} at {c.speeds_kmh[jb]:g} km/h ({comfort_level(body[jb])})"
        flag = " **>**" if c.peak_acceleration[ja] > limit else ""
        lines.append(
            f"| {name} | {c.peak_acceleration[ja]:.2f}{flag} | {c.speeds_kmh[ja]:g} | "
            f"{result.static_displacement[r].max() * 1e3:.2f} | {dyn[r][jd]:.3f} | {c.speeds_kmh[jd]:g} | {comfort} |"
        )
    levels = ", ".join(f"{n} ≤ {a:g}" for a, n in COMFORT_LEVELS)
    lines += [
        "",
        f"Car-body comfort (vehicle-model trains only): max vertical acceleration over body centres and bogie "
        f"pivots, EN 1990 Table A2.9 levels {levels} m/s². Static deflections: the train's static axle loads at "
        "every position (influence line, full FE model). Accelerations: max over the deck points of |a| after "
        f"the low-pass; max design speed = {DESIGN_SPEED_FACTOR:g} × line speed.",
        "",
    ]
    return "\n".join(lines)


def _solver_text(result: CheckResult) -> str:
    """The report's words on the route each kind of train took, and its time step."""
    routes = []
    if result.moving_forces.any():
        routes.append(f"moving forces: modal fast path (exact recursion), Δt = {result.dt_moving_forces * 1e3:.3f} ms")
    if not result.moving_forces.all():
        routes.append(f"vehicle models: reference back end (Newmark), Δt = {result.dt * 1e3:.3f} ms")
    return f"normal modes; {'; '.join(routes)}"


def _refinement_text(result: CheckResult) -> str:
    """The report's words on the speeds refined around the peaks (empty without refinement)."""
    if not result.curves:
        return ""
    n = sum(int(c.refined.sum()) for c in result.curves)
    grid = float(result.peak_acceleration.max())
    best = result.max_acceleration()[0]
    return (f"; {n} speeds added by bisecting the grid around each train's peaks until the peak could rise "
            f"< {result.settings.refine_tolerance:.1%} more: the largest acceleration {grid:.3f} m/s² on the grid, "
            f"{best:.3f} m/s² refined ({best / grid - 1:+.2%})")


def write_report(result: CheckResult, out: str | Path, *, title: str, description: str, structure=None,  # noqa: ANN001
                 plotting=None) -> Path:  # noqa: ANN001 (a PlottingProcess)
    """Write report.md, acceleration.png, dynamic_factor.png and check.json into ``out``; returns report.md.

    ``title`` names the check (the scenario); the figures are titled by the structure (``structure``'s
    kind and spans, else ``title``) and the trains that ran. ``plotting``, a
    `scenarios.plotting.plotting_process.PlottingProcess` holding `scenarios.check.check_figures`,
    draws the figures (else this process does).
    """
    d = make_folder(out)
    label = structure_label(structure) if structure is not None else title
    acc_png, dyn_png = plotting.call(plot_check, result, d, label) if plotting is not None else plot_check(result, d,
                                                                                                          label)
    md = report_markdown(result, title=title, description=description, acc_png=acc_png.name, dyn_png=dyn_png.name,
                         structure=structure)
    write_text(d / "check.json", json.dumps(result.to_dict(), indent=1))
    write_text(d / "report.md", md)
    return d / "report.md"
