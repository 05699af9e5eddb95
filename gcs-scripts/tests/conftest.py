"""Shared fixtures of the end-to-end suite: where the x4 binary is."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def x4_bin() -> pathlib.Path:
    """The release x4 binary built by scripts/test-all.sh (or X4_BIN)."""
    path = pathlib.Path(os.environ.get("X4_BIN", ROOT / "target" / "release" / "x4"))
    if not path.exists():
        pytest.fail(f"x4 binary not found at {path}; run: cargo build --release -p x4-cli")
    return path
