"""The fast tier's exclusion list names tests that exist (an outdated entry would silently do nothing)."""

from pathlib import Path

import pytest
from conftest import HEAVY, REPO


@pytest.mark.parametrize("prefix", HEAVY)
def test_every_heavy_entry_names_an_existing_test(prefix: str) -> None:
    path, _, name = prefix.partition("::")
    file = REPO / path
    assert file.is_file(), f"{path} does not exist"
    if name:
        assert f"def {name}" in file.read_text(encoding="utf-8"), f"no test starting with {name!r} in {path}"


def test_repo_root_is_found():
    assert (REPO / "pyproject.toml").is_file() and Path(__file__).resolve().parent == REPO / "tests"
