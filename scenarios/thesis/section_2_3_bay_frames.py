"""Thesis §2.3: multi-bay steel frames under a moving force and a series of ten (Figs 2.8–2.22).

``python -m scenarios.thesis.section_2_3_bay_frames [--backend exudyn|reference] [--quick] [--out DIR]``
(or ``vsi study 2.3``) runs, through the sweep engine:

1. **Impact factor** (Fig. 2.8): one 50 N force over the Table 2.1 frames of 1–3 bays with
   top beams L1 = 1, 1.5, 2 m; I = (Rd − Rs)/Rs at every top-beam centre over the speed
   parameter Sv = πV/(ω₂L1) = 0.01 … 1 (eq. 2.17). Rs is the static deflection under the
   force at that point (§2.3.1.1). Rd is taken three ways: while the force is on the
   point's own beam (the reading the thesis's statements fit, see the study's findings),
   while it is anywhere on the frame, and over the whole run with 0.08 s of free vibration.
2. **Top-beam length** (Fig. 2.9): the force at 10 m/s over 1–4 bays, 0.125 m elements.
3. **Ten forces** (Figs 2.10–2.22): N = 10 forces of 50 N at spacing Lf over the 1–3-bay
   frames (L1 = 1 m), V = 1 … 100 m/s. DMF = Rd / Rs with Rs the deflection under 10·F at
   the point (§2.3.1.3). Every spacing of a speed comes from one single-force run by
   superposition. Lf = 0 and the thesis's resonance spacings run at 1 m/s steps (the
   resonance and cancellation speeds are read there); the map spacings (0, 0.2, … 2 m and
   0.02 m steps in 0.60 … 0.74 m) at V = 1, 3, … 99 m/s: Sv × Lf/L1 × DMF surfaces and
   contours, the mean DMF over speeds (eq. 2.19) and its minimum. Then time and frequency
   responses at the resonance and cancellation speeds.

The cancellation speeds of the thesis (Sv = 0.331, 0.494, 0.588 for 1, 2, 3 bays) are not
the simply supported beam's 1/(2i − 1) for more than one bay: mode 2 of an n-bay frame
bends the n top beams as a chain of alternating half-sines, and one force crossing the
whole chain (time T = nL1/V) leaves it at rest when ω₂T = (n + 2m)π, i.e. at
Sv_m = n/(n + 2m), m = 1, 2, … (1/3, 1/2, 3/5 for m = 1).
`scenarios.thesis.bay_frames_force_series.chain_cancellation_sv` gives it;
the measured speed is the minimum of the single-force free vibration of mode 2 near it.

This module runs the study; each figure family is a module of its own: the parameters and
grids (`scenarios.thesis.bay_frames_parameters`), 1. `~scenarios.thesis.bay_frames_impact_factor`,
2. `~scenarios.thesis.bay_frames_beam_length`, 3. `~scenarios.thesis.bay_frames_force_series`
and their time and frequency responses `~scenarios.thesis.bay_frames_histories`.
"""

from __future__ import annotations

from scenarios.thesis.bay_frames_beam_length import length_figure, length_sweeps
from scenarios.thesis.bay_frames_force_series import SeriesResult, series_comparisons, series_figures, series_sweep
from scenarios.thesis.bay_frames_histories import history_figures, history_sweep
from scenarios.thesis.bay_frames_impact_factor import impact_comparisons, impact_figure, impact_finding, impact_sweep
from scenarios.thesis.bay_frames_parameters import DT, FULL, QUICK, SMALL_EFFECT, STEPS_PER_PERIOD, Grid
from scenarios.thesis.compare import Figure, SweepTiming, ThesisStudyResult
from scenarios.thesis.sweeps import StudySettings, StudySweep
from scenarios.thesis.template import study_command, study_runner

KEY = "2.3"
TITLE = "§2.3 Multi-bay frames under moving forces (Figs 2.8–2.22)"


def _study(settings: StudySettings, result: ThesisStudyResult) -> None:
    """The §2.3 study's sweeps, numbers and figures into ``result``.

    Quick grids: coarse grids (1–2 bays, L1 = 1 m, a few speeds; smoke tests).
    """
    grid = QUICK if settings.quick else FULL
    fig_dir = settings.figures
    sweeps: list[StudySweep] = []

    curves = {}
    for n, L1 in grid.if_frames:
        c, sw = impact_sweep(n, L1, grid, settings)
        curves[(n, L1)] = c
        sweeps.append(sw)
    comps, nums = impact_comparisons(curves)
    result.comparisons.extend(comps)
    result.numbers["impact_factor"] = nums
    result.figures.append(Figure(impact_figure(curves, fig_dir / "2_3_impact_factor.png"),
                                 "Impact factor over Sv, 1–3 bays, L1 = 1, 1.5, 2 m (thesis Fig. 2.8)"))

    runs, sws = length_sweeps(grid, settings)
    sweeps += sws
    result.figures.append(Figure(length_figure(runs, fig_dir / "2_3_beam_length.png"),
                                 "Centre deflection of the last top beam, L1 = 1, 1.5, 2 m (thesis Fig. 2.9)"))

    series: dict[int, SeriesResult] = {}
    for n in grid.series_bays:
        r, sws = series_sweep(n, grid, settings)
        series[n] = r
        sweeps += sws
    comps, nums, finds = series_comparisons(series)
    result.comparisons.extend(comps)
    result.numbers["series"] = nums
    result.findings.extend(finds)
    result.figures.extend(series_figures(series, fig_dir))
    for _, r in sorted(series.items()):
        sw, _, _ = history_sweep(r, settings)
        sweeps.append(sw)
        figs, finds = history_figures(r, sw, fig_dir)
        result.figures.extend(figs)
        result.findings.extend(finds)

    result.assumptions.extend(_assumptions(grid))
    result.findings.insert(0, impact_finding(curves))
    result.sweeps.extend(SweepTiming(s.name, s.n_cases, s.n_run, s.wall_time_s) for s in sweeps)


def _assumptions(grid: Grid) -> list[str]:
    return [
        f"Time step {DT} s for the L1 = 1 m frames (the thesis gives none): {STEPS_PER_PERIOD} steps per period of "
        "mode 2; the impact-factor runs of the L1 = 1.5, 2 m frames keep that many steps per period of their mode 2.",
        "Impact factor: Rs = static deflection at the point under F applied there (thesis §2.3.1.1); Rd of point j "
        "= largest deflection while the force is on beam j (see the findings; the other two readings are given "
        "in the notes and the figure).",
        "Impact-factor speeds on a grid of Sv (step 0.01 below 0.12 and in 0.40 … 0.90, 0.02 elsewhere), i.e. "
        "V = Sv·ω₂·L1/π with each frame's own ω₂, instead of V = 1, 2, … m/s.",
        "Series: Rs = static deflection at the point under 10·F there (thesis: 'the load is applied separately to the "
        "centre of each beam and taken as 10 × F'); Rd over the whole run (0.1 s of free vibration).",
        "Series spacings: the thesis's surface grid Lf = 0, 0.2, …, 2 m, its 0.02 m step only in 0.60 … 0.74 m "
        "(where the mean-DMF minimum lies), at V = 1, 3, … 99 m/s; the mean DMF (eq. 2.19) is over those 50 speeds "
        "(the thesis: V = 1 … 100). Lf = 0 and the thesis's resonance spacings at V = 1 … 100 m/s in 1 m/s steps, "
        "where the thesis reads speeds.",
        "Resonance speed at a given Lf: the largest DMF within ±15 % of f₂·Lf (the thesis reads it on the k = 1 line).",
        "Cancellation speed: the least mode-2 free vibration after one force (the Lf = 0 row: one 500 N force), "
        "within ±25 % of the chain-mode value Sv = n/(n + 2).",
        f"'Small dynamic effect' = |I| ≤ {SMALL_EFFECT} (the thesis gives no level).",
        "No structural damping (none is given for Table 2.1).",
    ]


run = study_runner(KEY, TITLE, _study)
main = study_command(KEY)


if __name__ == "__main__":
    raise SystemExit(main())

