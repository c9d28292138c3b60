"""Every figure kind the tool draws, rendered and checked as a reviewer would.

Each figure is caught where it is saved (`fe_frame.io_safety.save_figure`, which every plotting
module calls) and checked: no matplotlib warning while drawing; every axes that holds data has
labels with a unit in brackets; a legend inside an axes box covers no data point; a colour bar
spans the range of the data it colours. Then what each kind promises: the panels and curves of
the histories, the mode legend and amplitude scale, the EN check's title and refined curves, the
cell map of a coarse grid with its star, the 3-D facets on the colour bar's scale, spectra in mm,
the crack in the crossing GIF.
"""

from __future__ import annotations

import re
import warnings

import matplotlib
import numpy as np
import pytest
import xarray as xr
from matplotlib.collections import PolyCollection, QuadMesh

from fe_frame import HSLM_A, CheckSettings, OutputPoint, Scenario, Section, SimplySupportedBeam, Train, run_check
from fe_frame.fem.damping import Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.post.filters import lowpass
from fe_frame.structure.frames import Crack
from fe_frame.vehicles.library import vehicle_by_name
from fe_frame.vehicles.models import MovingForce
from scenarios.backends import simulate

UNIT = re.compile(r"\[[^\[\]]+\]")


def figures_saver(caught: list):  # noqa: ANN201
    import fe_frame.io_safety as io_safety

    def save(fig, path, **kw):  # noqa: ANN001, ANN202
        out = io_safety.save_figure(fig, path, **kw)
        caught.append(fig)
        return out

    return save


@pytest.fixture()
def figures(monkeypatch: pytest.MonkeyPatch) -> list:
    """Every figure saved while the test runs (drawn, not closed), with warnings turned into errors."""
    import scenarios.check.check_figures as check
    import scenarios.plotting.comparison as comparison
    import scenarios.plotting.histories as histories
    import scenarios.plotting.mode_shapes as mode_shapes
    import scenarios.plotting.numbering as numbering
    import scenarios.plotting.spectra as spectra
    import scenarios.plotting.sweep_maps as sweep_maps
    import scenarios.plotting.thesis_figures as thesis_figures

    caught: list = []
    for module in (check, comparison, histories, mode_shapes, numbering, spectra, sweep_maps, thesis_figures):
        monkeypatch.setattr(module, "save_figure", figures_saver(caught))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield caught


def _data_axes(fig) -> list:  # noqa: ANN001
    return [ax for ax in fig.axes if ax.get_label() != "<colorbar>" and (ax.lines or ax.collections)]


def check_figure(fig) -> None:  # noqa: ANN001
    """What every figure must satisfy (module docstring)."""
    fig.canvas.draw()
    for ax in _data_axes(fig):
        if not ax.axison:
            continue  # mode shapes: drawn on bare axes, the legend and titles carry the scale
        # A shared time axis is labelled once, under the last panel.
        xlabel = next((a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax) if a.get_xlabel()), "")
        for label in (xlabel, ax.get_ylabel()):
            assert UNIT.search(label), f"axis label without a unit: {label!r}"
        legend = ax.get_legend()
        if legend is not None:
            box = legend.get_window_extent()
            if ax.get_window_extent().contains(box.x0, box.y0) and ax.get_window_extent().contains(box.x1, box.y1):
                for line in ax.lines:
                    xy = line.get_transform().transform(np.column_stack(line.get_data()).astype(float))
                    xy = xy[np.all(np.isfinite(xy), axis=1)]
                    inside = (xy[:, 0] > box.x0) & (xy[:, 0] < box.x1) & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1)
                    assert not inside.any(), f"legend covers data of {line.get_label()!r}"


def colorbar_range(fig) -> tuple[float, float]:  # noqa: ANN001
    (cax,) = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert UNIT.search(cax.get_ylabel()), cax.get_ylabel()
    lo, hi = cax.get_ylim()
    return lo, hi


# --- one run's histories -------------------------------------------------------------------------

BEAM = SimplySupportedBeam(20.0, Section(E=3.0e10, A=7.0, I=3.5, mass_per_length=1.8e4, b=4.0, h=1.75), 1.0)
POINTS = (OutputPoint("mid", deck_x=10.0), OutputPoint("quarter", deck_x=5.0))


def test_histories_separate_directions_filter_accelerations_and_summarise_long_trains(figures, tmp_path) -> None:  # noqa: ANN001
    from scenarios.plotting.histories import RAW_GREY, plot_histories

    frame = structure_by_name("table_4_2_viaduct_3_bay")
    outputs = (OutputPoint("deck", deck_x=15.0), OutputPoint("pier", member=0, xi=1.0, direction="horizontal"))
    scenario = Scenario(frame, Train.of(vehicle_by_name("yang1999_car"), 10), speed=40.0, dt=0.005,
                        damping=Rayleigh(zeta=0.02), outputs=outputs, free_vibration=0.2, name="twenty wheels")
    result = simulate(scenario, "reference")
    plot_histories(result, tmp_path / "h.png", outputs=outputs)
    (fig,) = figures
    check_figure(fig)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["vertical displacement [mm]", "horizontal displacement [mm]", "vertical acceleration [m/s²]",
                      "horizontal acceleration [m/s²]", "car-body bounce [mm]", "contact force [kN]"]
    acc = fig.axes[2]
    f_en = result.metadata.plausibility.cutoff_hz
    grey = [ln for ln in acc.lines if ln.get_color() == RAW_GREY and ln.get_xdata().size]
    (filtered,) = [ln for ln in acc.lines if "≤ f_EN" in ln.get_label()]
    np.testing.assert_allclose(grey[0].get_ydata(), result.point("deck", "acceleration"))
    np.testing.assert_allclose(filtered.get_ydata(), lowpass(result.point("deck", "acceleration"), 0.005, f_en))
    # The filtered peak is the one the run reports (summary.json), read off the drawn curve.
    assert np.max(np.abs(filtered.get_ydata())) == pytest.approx(
        result.metadata.plausibility.filtered_peaks["deck.acceleration"], rel=1e-9)
    legend = [t.get_text() for t in fig.axes[5].get_legend().get_texts()]
    assert legend[0] == "envelope of all 20 wheels" and legend[1].endswith(": furthest from rest")
    assert [t.get_text() for t in fig.axes[4].get_legend().get_texts()][0] == "envelope of all 10 car bodies"


def test_moving_force_histories_have_no_car_body_or_contact_panel(figures, tmp_path) -> None:  # noqa: ANN001
    from scenarios.plotting.histories import plot_histories

    scenario = Scenario(BEAM, Train.of(MovingForce(1e5, length=5.0), 3), speed=30.0, dt=0.002, outputs=POINTS,
                        free_vibration=0.3)
    plot_histories(simulate(scenario, "modal"), tmp_path / "h.png", outputs=POINTS)
    (fig,) = figures
    check_figure(fig)
    assert [ax.get_ylabel() for ax in fig.axes] == ["vertical displacement [mm]", "vertical acceleration [m/s²]"]


# --- mode shapes -----------------------------------------------------------------------------------


def test_mode_shapes_have_a_colour_legend_and_an_amplitude_scale(figures, tmp_path) -> None:  # noqa: ANN001
    from fe_frame.fem.modal import participation
    from scenarios.plotting.mode_shapes import plot_modes

    frame = structure_by_name("section_5_1_frame_1_bay")
    cracked = type(frame)(**{**frame.__dict__, "cracks": (Crack(member=1, position=12.0, depth_ratio=0.4),)})
    model = StructureModel.build(cracked, n_modes=6)
    plot_modes(model.mesh, model.system, model.modes, tmp_path / "m.png",
               participation=participation(model.mesh, model.system, model.modes))
    (fig,) = figures
    check_figure(fig)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"deck mode", "sway mode", "undeformed", "fixed support", "crack"} <= set(legend)
    assert "φᵀMφ = 1" in fig.legends[0].get_title().get_text()
    for ax, f in zip(fig.axes, model.modes.frequencies_hz):
        assert f"{f:.4f} Hz" in ax.get_title() and "max |φ| =" in ax.get_title() and "drawn ×" in ax.get_title()


# --- the EN check ----------------------------------------------------------------------------------


def test_check_figures_name_the_trains_that_ran_and_draw_the_refined_curves(figures, tmp_path) -> None:  # noqa: ANN001
    from scenarios.check.en1991_check import plot_check, structure_label

    trains = {n: HSLM_A[n].train() for n in ("HSLM-A1", "HSLM-A4")}
    settings = CheckSettings(300.0, "prestressed-concrete", "ballasted", start_kmh=200.0, step_kmh=10.0)
    result = run_check(BEAM, trains, settings)
    plot_check(result, tmp_path, structure_label(BEAM), parallel=False)  # both figures drawn here, to be read
    acc, dyn = figures
    for fig in (acc, dyn):
        check_figure(fig)
        ax = fig.axes[0]
        assert ax.get_title().startswith("20 m simply supported beam:") and "HSLM-A1, HSLM-A4" in ax.get_title()
        assert ax.get_legend().get_window_extent().x0 > ax.get_window_extent().x1  # beside the axes
    (a1,) = [ln for ln in acc.axes[0].lines if ln.get_label() == "HSLM-A1"]
    np.testing.assert_array_equal(a1.get_xdata(), result.curve(0).speeds_kmh)
    assert a1.get_xdata().size > result.speeds_kmh.size  # the speeds refined around the peaks are drawn
    # Drawn side by side (the second in a forked process), the files are the same to the byte.
    for serial, parallel in zip((tmp_path / "acceleration.png", tmp_path / "dynamic_factor.png"),
                                plot_check(result, tmp_path / "side_by_side", structure_label(BEAM))):
        assert parallel.read_bytes() == serial.read_bytes()


# --- sweep maps ------------------------------------------------------------------------------------


def sweep_table() -> xr.Dataset:
    """A 6 × 3 table (speed × crack depth) as `read_table` gives it, with spectra and comfort."""
    speed, depth, f = np.arange(10.0, 61.0, 10.0), np.array([0.0, 0.2, 0.4]), np.linspace(0.0, 20.0, 41)
    dmf = 1.0 + 0.2 * np.exp(-((speed[:, None] - 30.0) / 8.0) ** 2) * (1 + depth[None, :])
    spec = 1e-4 * np.exp(-((f[None, None, :] - 3.0) / 0.5) ** 2) * dmf[:, :, None]
    return xr.Dataset(
        {"beam_mid.dmf": (("speed", "crack_depth"), dmf), "beam_mid.displacement": (("speed", "crack_depth"),
                                                                                    2e-3 * dmf),
         "spectrum": (("speed", "crack_depth", "frequency"), spec),
         "comfort.a_max_m_s2": (("speed", "crack_depth"), 0.5 * dmf), "span_m": (("speed", "crack_depth"),
                                                                                 np.full(dmf.shape, 35.0))},
        coords={"speed": speed, "crack_depth": depth, "frequency": f}, attrs={"axes": '["speed", "crack_depth"]'})


def test_a_coarse_map_is_drawn_cell_by_cell_with_its_max_star_unclipped(figures, tmp_path) -> None:  # noqa: ANN001
    from scenarios.plotting import sweep_maps as sm

    ds = sweep_table()
    sm.plot_map(ds, "beam_mid.dmf", tmp_path / "map.png", x="speed", y="crack_depth")
    (fig,) = figures
    check_figure(fig)
    ax = fig.axes[0]
    assert any(isinstance(c, QuadMesh) for c in ax.collections)  # cells, not contour triangles
    (star,) = [ln for ln in ax.lines if ln.get_marker() == "*"]
    assert not star.get_clip_on() and (star.get_xdata()[0], star.get_ydata()[0]) == (30.0, 0.4)
    z = ds["beam_mid.dmf"].values
    assert colorbar_range(fig) == pytest.approx((z.min(), z.max()), rel=1e-12)
    assert list(ax.get_yticks()) == [0.0, 0.2, 0.4]


def test_a_fine_map_has_contours_spanning_the_data(figures, tmp_path) -> None:  # noqa: ANN001
    from scenarios.plotting import sweep_maps as sm

    speed, depth = np.linspace(10.0, 60.0, 12), np.linspace(0.0, 0.4, 9)
    z = 1.0 + np.sin(speed[:, None] / 10.0) * depth[None, :]
    ds = xr.Dataset({"p1.dmf": (("speed", "crack_depth"), z)}, coords={"speed": speed, "crack_depth": depth})
    sm.plot_map(ds, "p1.dmf", tmp_path / "map.png", x="speed", y="crack_depth")
    (fig,) = figures
    check_figure(fig)
    assert colorbar_range(fig) == pytest.approx((z.min(), z.max()), rel=1e-12)


def test_surfaces_colour_their_facets_on_the_colour_bar(figures, tmp_path) -> None:  # noqa: ANN001
    from scenarios.plotting import sweep_maps as sm

    ds = sweep_table()
    sm.plot_surface(ds, "beam_mid.displacement", tmp_path / "s.png", x="speed", y="crack_depth")
    sm.plot_spectrum_map(ds, tmp_path / "ss.png", x="speed", surface=True)
    for fig, z in zip(figures, (ds["beam_mid.displacement"].values * 1e3,
                                ds["spectrum"].sel(crack_depth=0.4).values * 1e3)):
        check_figure(fig)
        ax = fig.axes[0]
        lo, hi = colorbar_range(fig)
        assert (lo, hi) == pytest.approx((z.min(), z.max()), rel=1e-12)
        assert ax.get_zlabel() in ("peak |displacement| [mm]", "amplitude [mm]")
        assert ax.zaxis.get_offset_text().get_text() == ""  # nothing to collide with the z label
        (poly,) = [c for c in ax.collections if isinstance(c, PolyCollection)]
        # The facets' colours are the bar's: the brightest facet is within 1/16 of the range of the top colour.
        cmap = matplotlib.colormaps["viridis" if "displacement" in ax.get_zlabel() else "magma"]
        levels = cmap(np.linspace(0.0, 1.0, 256))[:, :3]
        faces = poly.get_facecolor()[:, :3]
        value = np.argmin(np.linalg.norm(faces[:, None, :] - levels[None, :, :], axis=2), axis=1) / 255.0
        assert value.max() > 1 - 1 / 16 and value.min() < 1 / 16


def test_the_other_sweep_figures(figures, tmp_path) -> None:  # noqa: ANN001
    from scenarios.plotting import sweep_maps as sm

    ds = sweep_table()
    sm.plot_curves(ds, "beam_mid.dmf", tmp_path / "c.png", marks={"critical": [31.0]})
    sm.plot_curves(ds.isel(crack_depth=[0]), "beam_mid.dmf", tmp_path / "c1.png")  # one line: no style clash
    sm.plot_spectrum_map(ds, tmp_path / "sm.png", x="speed", mode_frequencies=np.array([3.0, 11.0]))
    sm.plot_comfort(ds, tmp_path / "co.png")
    sm.plot_mean_dmf([{"point": "p1", "Lf_over_L": 0.5, "mean_dmf": 1.1}, {"point": "p1", "Lf_over_L": 1.0,
                                                                           "mean_dmf": 1.3}], tmp_path / "md.png")
    t = np.linspace(0.0, 1.0, 50)
    sm.plot_stored_histories([("largest", t, {"p1.displacement": 1e-3 * np.sin(9 * t)}, 0.6)], tmp_path / "k.png")
    assert len(figures) == 6
    for fig in figures:
        check_figure(fig)
    assert figures[2].axes[1].get_ylabel() == "amplitude [mm]"  # one unit with the case spectrum
    assert colorbar_range(figures[2]) == pytest.approx((ds["spectrum"].sel(crack_depth=0.4).values.min() * 1e3,
                                                        ds["spectrum"].sel(crack_depth=0.4).values.max() * 1e3))


def test_case_spectrum(figures, tmp_path) -> None:  # noqa: ANN001
    from scenarios.plotting.spectra import plot_spectrum

    scenario = Scenario(BEAM, Train.of(MovingForce(1e5), 1), speed=30.0, dt=0.002, outputs=POINTS, free_vibration=1.0)
    result = simulate(scenario, "modal")
    plot_spectrum(result, ["mid", "quarter"], tmp_path / "sp.png", mode_frequencies=np.array([5.0, 20.0, 45.0]))
    (fig,) = figures
    check_figure(fig)
    assert fig.axes[0].get_ylabel() == "amplitude [mm]"


# --- the crossing GIF ------------------------------------------------------------------------------


def test_the_crossing_gif_marks_the_crack(tmp_path) -> None:  # noqa: ANN001
    from PIL import Image

    from scenarios.plotting.animation import animate_crossing, crack_marks

    beam = SimplySupportedBeam(20.0, BEAM.section, 2.0, cracks=(Crack(member=0, position=7.0, depth_ratio=0.5),))
    scenario = Scenario(beam, Train.of(MovingForce(1e5), 1), speed=40.0, dt=0.005, outputs=POINTS,
                        free_vibration=0.1)
    model = StructureModel.build(beam, n_modes=6)
    assert crack_marks(model) == [(0, pytest.approx(7.0 / 20.0), 0.5)]  # member, fraction of its length, a/h
    gif = animate_crossing(scenario, tmp_path / "c.gif", frames=4, model=model)
    frame = np.asarray(Image.open(gif).convert("RGB"), dtype=int)
    orange = np.all(np.abs(frame - np.array([0xE6, 0x7E, 0x22])) < 40, axis=2)
    assert orange.sum() > 20  # the crack's cross (and its legend entry) are drawn


# --- the studies' figure kinds and the numbering --------------------------------------------------


def test_the_study_figure_kinds(figures, tmp_path) -> None:  # noqa: ANN001
    import scenarios.plotting.comparison as comparison
    import scenarios.plotting.numbering as numbering
    import scenarios.plotting.thesis_figures as tf

    t = np.linspace(0.0, 2.0, 200)
    comparison.save_panels(tmp_path / "c.png", [comparison.Panel(
        "deflection", "time t [s]", "deflection [mm]", (comparison.Curve(t, np.sin(5 * t), "ours"),
                                                        comparison.Curve(t, 0.9 * np.sin(5 * t), "thesis", "--")),
        vlines=((1.5, "t_f"),))])
    tf.line_panels([tf.Panel("DMF", "speed V [m/s]", "DMF [-]", [tf.Line(t, 1 + np.sin(t) ** 2, "p1")],
                             marks=[tf.Mark("critical", x=1.0)], shade_from=1.5)], tmp_path / "l.png")
    x, y = np.linspace(0.0, 1.0, 12), np.linspace(0.0, 2.0, 9)
    z = np.sin(3 * x)[None, :] * np.cos(y)[:, None] + 2.0
    tf.surface_contour(x, y, z, tmp_path / "s.png", xlabel="Sv [-]", ylabel="Lf / L [-]", zlabel="DMF [-]",
                       title="DMF")
    tf.map_panels([tf.MapPanel("spectrum", x, y, z, "speed V [m/s]", "frequency [Hz]", "amplitude [mm]")],
                  tmp_path / "m.png")
    numbering.plot_numbering(StructureModel.build(structure_by_name("table_4_2_viaduct_3_bay"), n_modes=2).mesh,
                             tmp_path / "n.png")
    assert len(figures) == 5
    for fig in figures:
        check_figure(fig)

