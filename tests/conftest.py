"""Shared fixtures: the repository root, the AE-2 model, a reusable FDM, a landing's loop built to be tampered with;
the markers' check.

Markers (pyproject.toml): ``jsbsim`` (builds or flies a JSBSim FDM), ``dask`` (starts a Dask client or cluster or
submits to one), ``subprocess`` (starts a process: the command line, a script, a Dask scheduler), ``slow`` (more than
about a second on one core, fixtures included; left out of the development lane ``pytest -m "not slow"``). The first
three are checked: a test that uses what one stands for without carrying it fails at teardown, naming the marker (a
module's ``pytestmark`` marks all its tests). With ``AE2CTL_MARKER_REPORT=FILE`` the check is replaced by a survey:
one JSON line per test, naming what it used.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
os.environ.setdefault("JSBSIM_DEBUG", "0")

USED: set[str] = set()  # the checked markers the running test needed (its setup, call and teardown)


def _record_use() -> None:
    """Wrap what the checked markers stand for so that using it is recorded in :data:`USED`.

    Recorded on every use, not only the first, so that a test reusing another's cached FDM or client is checked
    as it would be alone: ``jsbsim`` on building a ``jsbsim.FGFDMExec`` or an ``Fdm`` and on initialising one
    (every flight starts so), ``dask`` on a client, a local cluster or a submission, ``subprocess`` on any
    ``subprocess.Popen`` (an audit hook).
    """
    import distributed
    import jsbsim

    from ae2ctl.sim import fdm

    def recording(function, name: str):
        def wrapper(*args, **kwargs):
            USED.add(name)
            return function(*args, **kwargs)
        return wrapper

    jsbsim.FGFDMExec = recording(jsbsim.FGFDMExec, "jsbsim")
    for method in ("__init__", "initialize", "initialize_for_identification"):
        setattr(fdm.Fdm, method, recording(getattr(fdm.Fdm, method), "jsbsim"))
    for cls, method in ((distributed.Client, "__init__"), (distributed.LocalCluster, "__init__"),
                        (distributed.Client, "submit")):
        setattr(cls, method, recording(getattr(cls, method), "dask"))

    def audit(event: str, args) -> None:
        if event == "subprocess.Popen":
            USED.add("subprocess")
    sys.addaudithook(audit)


_record_use()


def pytest_configure(config) -> None:
    """Before any test (and before xdist's workers start), the EKF's compiled core is compiled into numba's cache or
    loaded from it: every worker and every process a test starts then loads it instead of compiling it again."""
    if not hasattr(config, "workerinput"):
        from ae2ctl.estimation.ekf import compile_core
        compile_core()


def pytest_runtest_setup(item):
    USED.clear()


@pytest.fixture(autouse=True)
def _markers_checked(request):
    """Fail a test that needed a checked marker it does not carry (after it ran: its result stands beside)."""
    yield
    report = os.environ.get("AE2CTL_MARKER_REPORT")
    if report:  # a survey of what each test uses (one JSON line per test), instead of the check
        with open(report, "a") as out:
            out.write(json.dumps({"test": request.node.nodeid, "uses": sorted(USED)}) + "\n")
        return
    missing = sorted(name for name in USED if request.node.get_closest_marker(name) is None)
    if missing:
        pytest.fail(f"{request.node.nodeid} needs the marker(s) {', '.join(missing)} (pytestmark or "
                    f"@pytest.mark.<name>): it used what they stand for", pytrace=False)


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
