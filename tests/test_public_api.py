"""The public API: every exported name resolves, and importing fe_frame pulls in neither Exudyn nor scenarios."""

import subprocess
import sys

import pytest

import exudyn_models
import fe_frame
import scenarios


@pytest.mark.parametrize("package", [fe_frame, exudyn_models, scenarios], ids=lambda p: p.__name__)
def test_every_exported_name_resolves(package):
    assert package.__all__, f"{package.__name__} exports nothing"
    missing = [n for n in package.__all__ if getattr(package, n, None) is None]
    assert not missing, missing
    assert sorted(package.__all__) == sorted(set(package.__all__)), "duplicate names in __all__"


def test_fe_frame_works_without_exudyn_and_scenarios():
    code = ("import sys, fe_frame; bad = [m for m in ('exudyn', 'exudyn_models', 'scenarios', 'matplotlib') "
            "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_importing_scenarios_is_light():
    """``import scenarios`` loads its names on first use: the CLI and sweep workers start fast."""
    code = ("import sys, scenarios; heavy = [m for m in ('exudyn', 'matplotlib', 'xarray', 'dask') "
            "if m in sys.modules]; print(heavy); sys.exit(1 if heavy else 0)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_scenarios_simulate_is_the_function_even_after_its_module_is_imported():
    import scenarios.backends  # noqa: F401 (a submodule named like an export would shadow it)

    assert callable(scenarios.simulate) and scenarios.simulate is scenarios.backends.simulate
