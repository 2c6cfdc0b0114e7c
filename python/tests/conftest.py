"""Shared paths and helpers of the Python package's tests."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "examples" / "scenarios"
PAPER = SCENARIOS / "paper_1dof"


def sea_binary() -> pathlib.Path:
    """The `sea` command the tests run: SEA_BIN, else the one of the Rust tests' build
    (target/tests/sea, `cargo test --workspace --profile tests`), built if missing."""
    path = pathlib.Path(os.environ.get("SEA_BIN", ROOT / "target" / "tests" / "sea"))
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--profile", "tests", "--bin", "sea"], cwd=ROOT, check=True
        )
    return path


@pytest.fixture(scope="session")
def sea_bin() -> pathlib.Path:
    return sea_binary()


@pytest.fixture
def tmp(tmp_path) -> pathlib.Path:
    return tmp_path
