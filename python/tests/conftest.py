"""Shared fixtures: the repository's reference trajectories and the polebench CLI binary."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import warnings

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
FIXTURES = REPO / "tests" / "fixtures"


@pytest.fixture(scope="session")
def reference_cases():
    """CartPole-v1 trajectories recorded from gymnasium (tests/fixtures, as the Rust checks read them)."""
    with open(FIXTURES / "cartpole_v1_trajectories.json") as f:
        return json.load(f)["cases"]


@pytest.fixture(scope="session")
def polebench_bin():
    """The CLI binary: $POLEBENCH_BIN (ci.sh sets it), else target/release/polebench, else skip."""
    path = os.environ.get("POLEBENCH_BIN")
    if path:
        if not os.access(path, os.X_OK):
            pytest.fail(f"POLEBENCH_BIN={path} is not an executable")
        return path
    built = REPO / "target" / "release" / "polebench"
    if built.exists():
        return str(built)
    found = shutil.which("polebench")
    if found:
        return found
    pytest.skip("no polebench CLI: build it with `cargo build --release` or set POLEBENCH_BIN (ci.sh does)")


@pytest.fixture(autouse=True)
def _quiet_step_after_termination():
    # gymnasium (and CartPoleEnv, which mirrors it) warns when a trajectory steps on after termination.
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*step\\(\\).*terminat.*")
        yield
