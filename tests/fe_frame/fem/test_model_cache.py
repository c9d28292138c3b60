"""Damping applied to a solved model without re-meshing or re-solving, and the one structure-model cache.

The eigen-solution depends on the structure, the mass model and the number of modes, not on the
damping: a sweep over the damping ratio (a sweep file's ``zeta`` axis, the EN check over bridge
types) solves the eigenproblem once. Solves are counted as calls of
`fe_frame.fem.modal.lowest_eigenpairs` (fixture ``count_eigen_solves`` of tests/conftest.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import FRAME_SWEEP

from fe_frame.codes.en1991_settings import CheckSettings
from fe_frame.codes.hslm import HSLM_A
from fe_frame.dynamic_check.en1991_sweep import run_check
from fe_frame.fem.damping import Modal, Rayleigh
from fe_frame.fem.model import StructureModel
from fe_frame.fem.model_cache import mesh_of, solved_model, structure_model
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.structure.frames import SimplySupportedBeam
from fe_frame.structure.section import Section
from scenarios.files.sweep_file import parse_sweep
from scenarios.sweep.engine import run_sweep
from scenarios.sweep.table import read_table

FRAME = structure_by_name("table_2_1_frame_1_bay")


@pytest.mark.parametrize("damping", [None, Rayleigh(0.02), Rayleigh(0.05, (2, 5)), Modal(0.03, 8), Modal(0.01, 30)])
def test_with_damping_gives_what_build_gives(damping) -> None:  # noqa: ANN001
    """The same modes and damping matrices, to the bit, as building the damped model afresh; and the
    damping is what was asked: ζ at Rayleigh's two modes, ζ on every mode of modal damping."""
    built = StructureModel.build(FRAME, damping)
    applied = StructureModel.solve(FRAME, 20).with_damping(damping)
    assert np.array_equal(built.modes.omega, applied.modes.omega)
    assert np.array_equal(built.modes.shapes, applied.modes.shapes)
    for f in ("alpha", "beta"):
        assert getattr(built.damping, f) == getattr(applied.damping, f)
    assert np.array_equal(built.damping.U, applied.damping.U) and np.array_equal(built.damping.d, applied.damping.d)
    ratios = applied.damping.modal_ratios(applied.modes, applied.system.M)
    if isinstance(damping, Rayleigh):
        i, j = damping.modes
        assert ratios[[i - 1, j - 1]] == pytest.approx([damping.zeta] * 2, rel=1e-12)
    elif isinstance(damping, Modal):
        assert ratios[: damping.n_modes] == pytest.approx([damping.zeta] * damping.n_modes, rel=1e-10)


def test_damping_shares_the_solved_model_and_extends_its_modes_once(count_eigen_solves) -> None:  # noqa: ANN001
    base = StructureModel.solve(FRAME, 20)
    assert count_eigen_solves["n"] == 1
    damped = [base.with_damping(Rayleigh(z)) for z in (0.01, 0.02, 0.05)]
    assert count_eigen_solves["n"] == 1  # no solve for damping
    assert all(m.mesh is base.mesh and m.system is base.system and m.modes is base.modes for m in damped)
    modal = [base.with_damping(Modal(z, 30)) for z in (0.01, 0.02)]  # more modes than solved
    assert count_eigen_solves["n"] == 2  # extended once, for both
    assert modal[0].modes is modal[1].modes and modal[0].modes.n_modes == 30
    assert modal[0].reduced(30).n == 30 and count_eigen_solves["n"] == 2


def test_the_cache_keys_on_what_fixes_the_eigen_solution(count_eigen_solves) -> None:  # noqa: ANN001
    a = structure_model(FRAME, Rayleigh(0.02))
    b = structure_model(FRAME, Rayleigh(0.05))
    assert a.modes is b.modes and count_eigen_solves["n"] == 1
    assert structure_model(FRAME, None, n_modes=12).modes.n_modes == 12 and count_eigen_solves["n"] == 2
    cracked = structure_model(structure_by_name("section_5_1_cracked_frame_1_bay"))
    assert cracked.modes is not a.modes and count_eigen_solves["n"] == 3
    assert solved_model(FRAME, 20, "lumped").system.M.nnz < a.system.M.nnz  # the mass model is part of the key
    assert a.mesh is mesh_of(FRAME)


SWEEP = FRAME_SWEEP.format(train="loads = [50.0, 50.0, 50.0]\nspacing = 0.72", sweep="""zeta = [0.005, 0.02, 0.08]
speed = [40.0, 43.0]
[sweep.options]
spectrum_bins = 0
superposition = "{superposition}"
""")


@pytest.mark.parametrize("superposition", ["auto", "off"])
def test_a_sweep_over_the_damping_ratio_solves_the_eigenproblem_once(tmp_path, count_eigen_solves,  # noqa: ANN001
                                                                       superposition: str) -> None:
    """Three damping ratios × two speeds on the modal fast path and on the reference back end: one solve
    (before: one per damping ratio). More damping, smaller resonant peaks (the thesis frame resonates
    near 43 m/s with Lf = 0.72 m)."""
    sweep = parse_sweep(SWEEP.format(superposition=superposition))
    summary = run_sweep(sweep, tmp_path / "s", workers=1, progress=False)
    assert summary.n_ok == 6 and count_eigen_solves["n"] == 1
    peaks = read_table(tmp_path / "s")["p1.displacement"].sel(speed=43.0).values
    assert peaks[0] > peaks[1] > peaks[2]


def test_the_en_check_over_bridge_types_solves_once_per_structure(count_eigen_solves) -> None:  # noqa: ANN001
    """EN 1991-2 checks of one span for three bridge types (three damping ratios): the band search and the
    kept modes are solved by the first check only (before: three solves per check)."""
    beam = SimplySupportedBeam(20.0, Section(E=3.5e10, A=6.0, I=1.2, mass_per_length=1.4e4), 1.0)
    trains = {"HSLM-A1": HSLM_A["HSLM-A1"].train()}
    results = []
    for kind in ("steel-composite", "prestressed-concrete", "reinforced-concrete"):
        settings = CheckSettings(200.0, kind, "ballasted", start_kmh=200.0, step_kmh=20.0)
        results.append(run_check(beam, trains, settings))
        if len(results) == 1:
            first = count_eigen_solves["n"]
    assert first <= 2 and count_eigen_solves["n"] == first
    zetas = [r.damping_moving_forces for r in results]
    assert len(set(zetas)) == 3
    # Less damping, larger resonant accelerations (the order of Table 6.6's ζ).
    order = np.argsort(zetas)
    peak = [float(results[k].peak_acceleration.max()) for k in order]
    assert peak[0] > peak[1] > peak[2]


@pytest.fixture()
def count_meshes(monkeypatch):  # noqa: ANN001, ANN201
    """Counts the frames meshed (calls of `fe_frame.fem.mesh.mesh_plane_frame`) from an empty cache."""
    import fe_frame.fem.mesh as mesh
    from fe_frame.fem import model_cache

    model_cache.clear()
    counter = {"n": 0}
    real = mesh.mesh_plane_frame

    def counting(frame):  # noqa: ANN001, ANN202
        counter["n"] += 1
        return real(frame)

    monkeypatch.setattr(mesh, "mesh_plane_frame", counting)
    yield counter
    model_cache.clear()


def test_a_file_reader_meshes_each_structure_once(count_meshes) -> None:  # noqa: ANN001
    """A scenario with two cracks placed by point: the bare frame (where the points lie) and the cracked
    one are meshed once each, and the run's model reuses the mesh (before: four meshes to read, one to run)."""
    from scenarios.files.scenario_file import parse_scenario

    text = """[structure]
name = "table_2_1_frame_1_bay"
[[structure.cracks]]
point = 3
depth_ratio = 0.2
[[structure.cracks]]
point = 9
depth_ratio = 0.3
[train]
loads = [50.0]
[run]
speed = 10.0
dt = 5e-4
"""
    sc = parse_scenario(text)
    assert count_meshes["n"] == 2
    structure_model(sc.structure, sc.damping)
    assert count_meshes["n"] == 2


def test_checking_every_sweep_case_meshes_each_distinct_structure_once(count_meshes) -> None:  # noqa: ANN001
    sweep = parse_sweep(SWEEP.format(superposition="auto").replace(
        "[sweep]\n", "[sweep]\ncrack_point = [2, 4, 6, 8, 10]\ncrack_depth = 0.3\n"))
    assert sweep.n_cases == 30
    assert count_meshes["n"] == 1 + 5  # the intact frame, then one per crack point


def test_reduced_models_are_kept_per_count_and_each_damping_gets_its_own() -> None:
    # A sweep asks for the same normal-mode model once per case: made once per count. Models that differ
    # only in damping share the cache's dict, yet each gets the reduced damping of its own ζ.
    light = StructureModel.solve(FRAME, 20).with_damping(Rayleigh(0.01))
    heavy = light.with_damping(Rayleigh(0.05))
    r = light.reduced(6)
    assert light.reduced(6) is r and light.reduced(4) is not r
    h = heavy.reduced(6)
    assert h is not r and light.reduced(6) is not h
    zeta_light = np.diag(light.reduced(6).D) / (2 * light.reduced(6).omega)
    zeta_heavy = np.diag(h.D) / (2 * h.omega)
    np.testing.assert_allclose(zeta_light[:2], 0.01, rtol=1e-9)  # ζ at Rayleigh's two modes
    np.testing.assert_allclose(zeta_heavy[:2], 0.05, rtol=1e-9)
