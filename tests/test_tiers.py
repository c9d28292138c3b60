"""The suite's own machinery: the fast tier's exclusion list names tests that exist (an outdated entry would
silently do nothing), and the shared pin check fails where it should."""

from pathlib import Path

import pytest
from conftest import HEAVY, REPO, assert_pins, at_path


@pytest.mark.parametrize("prefix", HEAVY)
def test_every_heavy_entry_names_an_existing_test(prefix: str) -> None:
    path, _, name = prefix.partition("::")
    file = REPO / path
    assert file.is_file(), f"{path} does not exist"
    if name:
        assert f"def {name}" in file.read_text(encoding="utf-8"), f"no test starting with {name!r} in {path}"


def test_repo_root_is_found():
    assert (REPO / "pyproject.toml").is_file() and Path(__file__).resolve().parent == REPO / "tests"


def test_pins_fail_outside_their_tolerance_and_name_every_miss():
    data = {"a": {"b": [1.0, 2.0]}, "c": float("nan")}
    assert at_path(data, "a/b/1") == 2.0
    assert_pins(data, {"a/b/0": (1.0 + 9e-10, 1e-9), "c": (float("nan"), 1e-9)}, "d")
    with pytest.raises(AssertionError) as err:
        assert_pins(data, {"a/b/0": (1.0 + 2e-9, 1e-9), "a/b/1": (2.0, 0.0), "c": (1.0, 1.0)}, "d")
    assert "d/a/b/0" in str(err.value) and "d/c" in str(err.value) and "d/a/b/1" not in str(err.value)
