"""Shared test fixtures and the tiers of the suite.

Tiers (markers in pyproject.toml): the default run is everything but ``slow``; ``-m "not slow and not
heavy"`` is the fast edit-test loop (under two minutes on 2 cores); ``-m slow`` the long studies.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: The thesis's numbers as the project's steering repository keeps them (beside the checkout).
SHARED_THESIS_JSON = REPO.parent / "shared" / "reference" / "thesis.json"


@pytest.fixture(scope="session")
def structure_model():  # noqa: ANN201
    """`fe_frame.fem.model_cache.structure_model`: one solved model per structure for the whole session.

    Call it as ``structure_model(structure, damping, n_modes=...)``; it gives what
    `StructureModel.build` gives, meshing and solving each structure once.
    """
    from fe_frame.fem.model_cache import structure_model

    return structure_model


@pytest.fixture()
def count_eigen_solves(monkeypatch: pytest.MonkeyPatch) -> dict:
    """Counts the eigenproblems solved (calls of `fe_frame.fem.modal.lowest_eigenpairs`) from an empty
    model cache: ``count_eigen_solves["n"]``."""
    import fe_frame.fem.modal as modal
    from fe_frame.fem import model_cache

    model_cache.clear()
    counter = {"n": 0}
    real = modal.lowest_eigenpairs

    def counting(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        counter["n"] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(modal, "lowest_eigenpairs", counting)
    yield counter
    model_cache.clear()


@pytest.fixture(scope="session")
def shared_thesis_json() -> dict:
    """``../shared/reference/thesis.json`` parsed; the test is skipped, saying where it looked, when it is absent."""
    if not SHARED_THESIS_JSON.exists():
        pytest.skip(f"{SHARED_THESIS_JSON} is absent: this test compares the package's copy of the thesis's numbers "
                    "with the steering repository's file, which lies beside a checkout of the project")
    return json.loads(SHARED_THESIS_JSON.read_text(encoding="utf-8"))


# --- sweeps over the Table 2.1 frame ------------------------------------------------------------


def frame_sweep_toml(name: str, sweep: str, *, forces: int = 1, free_vibration: float = 0.05, outputs: str = "",
                     options: str = "") -> str:
    """A sweep file over the Table 2.1 one-bay steel frame under ``forces`` forces of 50 N, 1 m apart.

    The thesis's §2.3.1.3 set-up with its 1 m steel frame: moving-force cases of a few hundred
    steps each, so that a sweep test runs in seconds. ``sweep`` is the body of the ``[sweep]``
    table (its axes), ``options`` that of ``[sweep.options]``, ``outputs`` more ``[[outputs]]``
    tables after the deck point ``p1`` (thesis point 6, the top-beam centre).
    """
    loads = ", ".join(["50.0"] * forces)
    spacing = "spacing = 1.0\n" if forces > 1 else ""
    text = (f'name = "{name}"\n[structure]\nname = "table_2_1_frame_1_bay"\n[train]\nloads = [{loads}]\n{spacing}'
            f"[run]\nspeed = 10.0\ndt = 5e-4\nfree_vibration = {free_vibration}\n"
            f'[[outputs]]\nname = "p1"\npoint = 6\n{outputs}[sweep]\n{sweep}\n')
    return text + (f"[sweep.options]\n{options}\n" if options else "")


def sweep_rows(out: Path) -> list[dict[str, str]]:
    """The rows of ``out/sweep.csv`` without ``wall_time_s``, the one column two runs of a case do not share."""
    from scenarios.sweep.table import read_rows

    rows = read_rows(out / "sweep.csv")
    for r in rows:
        r.pop("wall_time_s")
    return rows


def assert_same_tables(a: Path, b: Path) -> None:
    """The sweep tables in folders ``a`` and ``b`` hold the same cases and numbers.

    Numbers from other processes or threads may differ in the last bits of BLAS sums: 1e-12
    relative is far below any physical digit, yet catches a different case.
    """
    ra, rb = sweep_rows(a), sweep_rows(b)
    assert [r["case_id"] for r in ra] == [r["case_id"] for r in rb]
    for x, y in zip(ra, rb):
        assert x.keys() == y.keys()
        for k in x:
            if x[k] != y[k]:
                assert float(x[k]) == pytest.approx(float(y[k]), rel=1e-12, abs=1e-300), (x["case_id"], k)


def on_each_case(monkeypatch: pytest.MonkeyPatch, before) -> None:  # noqa: ANN001
    """Call ``before(scenario)`` as each sweep case's result comes back from its back end (in the worker).

    ``before`` may raise an ``Exception`` (that case fails, the others go on) or KeyboardInterrupt (the
    sweep stops there, as Ctrl-C stops it). It wraps `scenarios.sweep.case.simulate_batch`, the batch
    hook every case goes through.
    """
    from scenarios.sweep import case as sweep_case

    real = sweep_case.simulate_batch

    def batch(scenarios, backend, model):  # noqa: ANN001, ANN202
        for i, result in real(scenarios, backend, model):
            try:
                before(scenarios[i])
            except Exception as exc:  # noqa: BLE001 - the case's failure
                result = exc
            yield i, result

    monkeypatch.setattr(sweep_case, "simulate_batch", batch)


def stored_cases(out: Path) -> dict[str, str]:
    """Case id → status of every case stored in sweep folder ``out`` (`scenarios.sweep.store.scan`)."""
    from scenarios.sweep.store import scan

    return {cid: entry.status for cid, entry in scan(out)[0].items()}


def drop_cases(out: Path, case_ids: set[str]) -> None:
    """Remove the records of ``case_ids`` from the store of ``out`` (their batches rewritten without them)."""
    from scenarios.sweep.store import batch_file, load_arrays, scan, write_batch

    stored, _ = scan(out)
    for path in {batch_file(out, cid) for cid in case_ids}:
        keep = [dict(e.record, arrays=load_arrays(e)) for cid, e in stored.items()
                if e.batch == path and cid not in case_ids]
        path.unlink()
        path.with_suffix(".npz").unlink(missing_ok=True)
        if keep:
            write_batch(out, keep)


# --- regression pins ------------------------------------------------------------------------------


def at_path(data: object, path: str) -> object:
    """The value at ``path`` ("a/b/0/c": keys and list indices) inside nested dicts and lists."""
    for part in path.split("/"):
        data = data[int(part)] if isinstance(data, (list, tuple)) else data[part]  # type: ignore[index]
    return data


def assert_pins(data: object, pins: Mapping[str, tuple[float, float]], where: str) -> None:
    """Every ``path: (value, rel)`` of ``pins`` holds in ``data`` to the relative tolerance ``rel``.

    A NaN pin asks for a NaN; every mismatch is reported at once, each with its path.
    """
    bad = []
    for path, (pinned, rel) in pins.items():
        ours = float(at_path(data, path))  # type: ignore[arg-type]
        same = math.isnan(ours) if math.isnan(pinned) else ours == pytest.approx(pinned, rel=rel, abs=0.0)
        if not same:
            bad.append(f"{where}/{path}: {ours!r}, pinned {pinned!r} (rel {rel:g})")
    assert not bad, "\n".join(bad)


#: A sweep file on the Table 2.1 one-bay frame (point 6: midspan), Rayleigh 2 %, 6 modes; fill in the
#: ``[train]`` table's lines and the ``[sweep]`` table's lines (axes, constants, ``[sweep.options]``).
FRAME_SWEEP = """name = "frame_sweep"
[structure]
name = "table_2_1_frame_1_bay"
[train]
{train}
[run]
speed = 10.0
dt = 5e-4
free_vibration = 0.05
n_modes = 6
[damping]
type = "rayleigh"
zeta = 0.02
[[outputs]]
name = "p1"
point = 6
[sweep]
{sweep}
"""


#: Tests of the default suite left out of the fast tier (``-m "not slow and not heavy"``): the
#: studies and end-to-end commands that take seconds each (measured on 2 idle cores: the default
#: suite 2.3 min, the fast tier ~1 min). Node-id prefixes, relative to the repository root.
HEAVY = (
    "tests/scenarios/reduction_study/test_reduction_study.py",
    "tests/scenarios/thesis/test_thesis_studies.py",
    "tests/scenarios/validation/test_validation_scripts.py",
    "tests/scenarios/cli/test_cli_modes.py::test_frequency_tables_command_line_with_plots",
    "tests/scenarios/cli/test_cli_check.py",
    "tests/scenarios/plotting/test_plotting_process.py::test_vsi_check_draws_its_figures_in_the_plotting_process",
    "tests/scenarios/cli/test_cli_sweep.py::test_vsi_plot_draws_the_maps_and_one_case",
    "tests/scenarios/sweep/test_sweep_post.py::test_a_speed_sweep_finds_resonance",
    "tests/scenarios/sweep/test_sweep_dask.py",
    "tests/fe_frame/codes/test_en1991.py",
    "tests/fe_frame/reduction/test_mode_selection.py::test_default_rule_meets_half_a_percent",
    "tests/fe_frame/reduction/test_default_mode_selection.py",
    "tests/exudyn_models/test_exudyn_crosscheck.py::test_exudyn_matches_reference",
    "tests/exudyn_models/test_exudyn_crosscheck.py::test_reduced_matches_full_fe",
    "tests/scenarios/plotting/test_figures.py::test_histories_separate_directions_filter_accelerations_and_summarise",
    "tests/scenarios/plotting/test_figures.py::test_the_other_sweep_figures",
    "tests/fe_frame/solver/test_accelerating_load.py",
    "tests/exudyn_models/test_exudyn_varying_speed.py::test_deck_ramp_accelerating_against_the_modal_solution_and_between_back_ends",
    "tests/scenarios/cli/test_cli_interface.py::test_vsi_sweep_says_which_back_end_it_runs_on",
    "tests/scenarios/cli/test_cli_plot_case.py",
    "tests/scenarios/sweep/test_sweep_post.py::test_the_example_sweep_flags_its_outlier_frequencies",
    "tests/exudyn_models/test_train_dynamics.py::test_stiff_links_are_the_rigid_train_and_default_links_modulate_it",
    "tests/scenarios/files/test_moving_window_option.py::test_the_window_runs_on_the_exudyn_back_end_and_is_refused",
    "tests/exudyn_models/test_moving_window.py::test_a_whole_passage_on_the_moving_window_matches_the_full_viaduct",
    "tests/exudyn_models/test_moving_window.py::test_the_superposition_is_as_accurate_as_the_single_run",
)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    heavy = pytest.mark.heavy
    for item in items:
        if item.nodeid.startswith(HEAVY):
            item.add_marker(heavy)
