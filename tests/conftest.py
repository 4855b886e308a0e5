"""Shared fixtures: the repository root, the AE-2 model, a reusable FDM."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
os.environ.setdefault("JSBSIM_DEBUG", "0")


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def model():
    from ae2ctl.airframe.model import load_model
    return load_model("ae2", ROOT)


@pytest.fixture()
def fdm():
    from ae2ctl.sim.fdm import Fdm
    return Fdm("ae2", root=ROOT)


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true",
                     help="rewrite tests/golden/* from this run instead of comparing with them")


@pytest.fixture()
def update_golden(request) -> bool:
    return bool(request.config.getoption("--update-golden"))
