"""Shared test fixtures and the tiers of the suite.

Tiers (markers in pyproject.toml): the default run is everything but ``slow``; ``-m "not slow and not
heavy"`` is the fast edit-test loop (under two minutes on 2 cores); ``-m slow`` the long studies.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: The thesis's numbers as the project's steering repository keeps them (beside the checkout).
SHARED_THESIS_JSON = REPO.parent / "shared" / "reference" / "thesis.json"


@pytest.fixture(scope="session")
def shared_thesis_json() -> dict:
    """``../shared/reference/thesis.json`` parsed; the test is skipped, saying where it looked, when it is absent."""
    if not SHARED_THESIS_JSON.exists():
        pytest.skip(f"{SHARED_THESIS_JSON} is absent: this test compares the package's copy of the thesis's numbers "
                    "with the steering repository's file, which lies beside a checkout of the project")
    return json.loads(SHARED_THESIS_JSON.read_text(encoding="utf-8"))
