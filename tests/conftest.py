"""Shared fixtures: the repository root, the AE-2 model, a reusable FDM, a landing's loop built to be tampered with."""

from __future__ import annotations

import os
import subprocess
import sys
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


@pytest.fixture()
def landing_loop_of():
    """A function: scenario -> (fdm, model, loop), the landing's loop built as ``run_landing`` builds it (trimmed,
    planned), not flown: a test replaces a role (sensors, estimator) or wraps a method, then calls ``loop.fly``."""
    def build(scenario):
        from ae2ctl.airframe.model import load_model
        from ae2ctl.scenarios.landing import landing_loop, setup_landing
        from ae2ctl.sim.fdm import Fdm

        fdm = Fdm("ae2")
        model = load_model("ae2", fdm.root)
        return fdm, model, landing_loop(setup_landing(scenario, fdm, model), fdm, model)
    return build


def run_ae2ctl(*args, timeout: float = 300, **kwargs) -> subprocess.CompletedProcess:
    """``python -m ae2ctl ARGS`` in a subprocess of this interpreter, stdout and stderr captured as text (unless
    ``kwargs`` name them; ``kwargs``: subprocess.run's, e.g. ``env``, ``cwd``, ``check``, ``stdout``)."""
    if "stdout" not in kwargs and "stderr" not in kwargs:
        kwargs["capture_output"] = True
    return subprocess.run([sys.executable, "-m", "ae2ctl", *map(str, args)], text=True, timeout=timeout, **kwargs)


@pytest.fixture(scope="session")
def ae2ctl_cli():
    """The one way the tests run the command line: :func:`run_ae2ctl`."""
    return run_ae2ctl
