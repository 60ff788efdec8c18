"""Shared test fixtures.

`shared_data` is the folder of real files no one here wrote (../shared/data beside
the checkout). On a user's fresh clone it may be absent and those tests skip with
a reason; in CI (CI=true) its absence is a failure, never a skip.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

# Shared machines are noisy: no per-example deadline anywhere. CI replays the same
# examples every run, so a red CI is reproducible, never a lucky draw.
settings.register_profile("genios", deadline=None)
settings.register_profile("genios-ci", deadline=None, derandomize=True, print_blob=True)
settings.load_profile("genios-ci" if os.environ.get("CI") == "true" else "genios")

REPO_ROOT = Path(__file__).resolve().parent.parent
SHARED_DATA = Path(os.environ.get("GENIOS_SHARED_DATA", REPO_ROOT.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    if not (SHARED_DATA / "README.md").is_file():
        message = f"real test data folder {SHARED_DATA} is absent"
        if os.environ.get("CI") == "true":
            pytest.fail(message + " (CI must have it)")
        pytest.skip(message + "; set GENIOS_SHARED_DATA to run these tests")
    return SHARED_DATA


@pytest.fixture(scope="session")
def dialog_logs(shared_data: Path) -> Path:
    return shared_data / "slocum" / "dialog_logs"


@pytest.fixture(scope="session")
def goto_files(shared_data: Path) -> Path:
    return shared_data / "slocum" / "goto"
