"""The back-end registry of `scenarios.backends`: names, options passed through, a new back end in one call."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from fe_frame.fem.model import StructureModel
from fe_frame.fem.points import OutputPoint
from fe_frame.fem.structure_library import structure_by_name
from fe_frame.scenario import Scenario
from fe_frame.solver.reference import run_reference
from fe_frame.vehicles.models import MovingForce
from fe_frame.vehicles.train import Train
from scenarios.backends import BACKENDS, check_backend, simulate
from scenarios.cli.main import build_parser

#: One 100 kN force over the 32 m Lou beam: a run of 0.6 s in ~600 steps on every back end.
SCENARIO = Scenario(structure_by_name("lou_beam"), Train.of(MovingForce(1e5), 1), speed=30.0, dt=0.002,
                    free_vibration=0.1, outputs=(OutputPoint("mid", deck_x=16.0),), n_modes=4, name="force")


@pytest.fixture(scope="module")
def model() -> StructureModel:
    return StructureModel.build(SCENARIO.structure)


def test_the_built_in_back_ends_in_their_order() -> None:
    assert list(BACKENDS) == ["reference", "exudyn", "modal"]
    assert check_backend("modal") == "modal"
    with pytest.raises(ValueError, match="sweep.backend must be one of 'reference', 'exudyn', 'modal', got 'ansys'"):
        check_backend("ansys", field="sweep.backend")


def test_an_unknown_back_end_or_option_is_refused_by_name(model: StructureModel) -> None:
    with pytest.raises(ValueError, match="backend must be one of 'reference', 'exudyn', 'modal', got 'ansys'"):
        simulate(SCENARIO, "ansys", model=model)
    with pytest.raises(ValueError, match="back end 'reference' has no option 'spectral_radius'; its options: "
                                         "reduced, record_every, keep_coordinates"):
        simulate(SCENARIO, "reference", model=model, spectral_radius=0.8)
    with pytest.raises(ValueError, match="back end 'modal' has no option 'keep_coordinates'"):
        simulate(SCENARIO, "modal", model=model, keep_coordinates=True)


def test_reference_options_reach_it(model: StructureModel) -> None:
    """``keep_coordinates``: the output matrix maps the kept free DOFs onto the point history (exactly: the
    history is that product);
    ``record_every = 2``: every other sample of the full record, bit for bit."""
    full = simulate(SCENARIO, "reference", model=model, keep_coordinates=True)
    u = full.metadata.extras.coordinates
    assert u.shape == (model.system.dofs.n_free, full.t.size)
    np.testing.assert_allclose(model.output_matrix(SCENARIO.outputs) @ u, full.displacement, rtol=0, atol=1e-15)
    half = simulate(SCENARIO, "reference", model=model, record_every=2)
    np.testing.assert_array_equal(half.t, full.t[::2])
    np.testing.assert_array_equal(half.displacement, full.displacement[:, ::2])


def test_exudyn_options_reach_it(model: StructureModel) -> None:
    """``n_modes`` sets the reduced structure, ``spectral_radius`` the generalised-α ρ∞. ρ∞ = 0.8 against 0.9
    damps only the highest kept mode's content: the peak deflection moves by < 0.1 % (measured 2e-6)."""
    a = simulate(SCENARIO, "exudyn", model=model, n_modes=3)
    b = simulate(SCENARIO, "exudyn", model=model, n_modes=3, spectral_radius=0.8)
    assert a.metadata.backend == b.metadata.backend == "exudyn-modal-3" and a.metadata.n_structure_dofs == 3
    assert (a.metadata.extras.spectral_radius, b.metadata.extras.spectral_radius) == (0.9, 0.8)
    pa, pb = (np.max(np.abs(r.point("mid"))) for r in (a, b))
    assert pb == pytest.approx(pa, rel=1e-3) and not np.array_equal(a.acceleration, b.acceleration)


class HalfStep:
    """A back end of the test: the reference at dt/``refine`` (any class with a name and a run function)."""

    name = "half-step"

    @staticmethod
    def run(scenario: Scenario, *, model: StructureModel | None = None, refine: int = 2):  # noqa: ANN205
        return run_reference(dataclasses.replace(scenario, dt=scenario.dt / refine), model=model)


def test_a_new_back_end_registers_in_one_call(model: StructureModel) -> None:
    """Registered, it runs by name with its own option, and the command line accepts it. Halving dt moves
    the sampled peak deflection by < 0.1 % (measured 5e-4: Newmark's O(dt²) error and the finer samples)."""
    BACKENDS.register("half-step", HalfStep)
    try:
        assert list(BACKENDS)[-1] == "half-step" and check_backend("half-step") == "half-step"
        r = simulate(SCENARIO, "half-step", model=model, refine=2)
        assert r.t[1] == pytest.approx(SCENARIO.dt / 2)
        ref = simulate(SCENARIO, "reference", model=model)
        assert np.max(np.abs(r.point("mid"))) == pytest.approx(np.max(np.abs(ref.point("mid"))), rel=1e-3)
        assert r.metadata.plausibility is not None  # the reference's own run finished it
        with pytest.raises(ValueError, match="back end 'half-step' has no option 'n_modes'; its options: refine"):
            simulate(SCENARIO, "half-step", model=model, n_modes=3)
        assert build_parser().parse_args(["run", "--backend", "half-step"]).backend == "half-step"
    finally:
        BACKENDS.unregister("half-step")
    assert "half-step" not in BACKENDS


def test_a_back_end_without_its_name_is_refused_when_looked_up() -> None:
    BACKENDS.register("nameless", "fe_frame.solver.reference:run_reference")
    BACKENDS.register("misnamed", "fe_frame.solver.reference:ReferenceBackend")
    try:
        with pytest.raises(TypeError, match="backend 'nameless': .* lacks name, run .fe_frame.backend.Backend."):
            simulate(SCENARIO, "nameless")
        with pytest.raises(TypeError, match="backend 'misnamed': .* has name = 'reference', not the name it is "):
            simulate(SCENARIO, "misnamed")
    finally:
        BACKENDS.unregister("nameless")
        BACKENDS.unregister("misnamed")


def test_listing_and_checking_back_ends_does_not_import_exudyn() -> None:
    code = ("import sys\nimport scenarios.backends as b\nb.check_backend('exudyn'); names = list(b.BACKENDS)\n"
            "print(names, [m for m in ('exudyn', 'exudyn_models') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "['reference', 'exudyn', 'modal'] []", out.stdout + out.stderr
