"""Test configuration: the non-interactive Matplotlib backend, shared designs."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib

matplotlib.use("Agg")

import pytest

from aselin import load_design

ROOT = Path(__file__).resolve().parents[1]
DESIGNS = ROOT / "designs"
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def literature():
    return load_design(DESIGNS / "literature.toml")


@pytest.fixture(scope="session")
def binary():
    return load_design(DESIGNS / "binary.toml")


@pytest.fixture(scope="session")
def baseline():
    return load_design(DESIGNS / "baseline.toml")
