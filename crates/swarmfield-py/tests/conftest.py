"""Shared paths and helpers of the Python tests (run from anywhere: paths are absolute)."""

import os
import pathlib
import shutil

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENARIOS = ROOT / "scenarios"
BROKEN = ROOT / "crates" / "swarmfield-cli" / "tests" / "broken"


def cli_binary():
    """The `swarmfield` command to compare with: $SWARMFIELD_BIN, the workspace's release
    build, or one on PATH; None when there is none."""
    for candidate in (os.environ.get("SWARMFIELD_BIN"), ROOT / "target" / "release" / "swarmfield", shutil.which("swarmfield")):
        if candidate and pathlib.Path(candidate).is_file():
            return str(candidate)
    return None


@pytest.fixture
def cli():
    binary = cli_binary()
    if binary is None:
        pytest.skip("no swarmfield binary (cargo build --release -p swarmfield-cli)")
    return binary
