"""Every implementation of a role meets the shared interface (the rotorpy pattern)."""

from __future__ import annotations

import inspect
import math

import pytest

from ae2ctl.airframe.model import AircraftModel
from ae2ctl.control.ndi import NdiController
from ae2ctl.core.types import InitialState, Inputs, State
from ae2ctl.sim.fdm import Fdm
from ae2ctl.guidance.landing_laws import LandingGuidance
from ae2ctl.guidance.sequence_3211 import ManeuverGuidance
from ae2ctl.guidance.path import plan_landing
from ae2ctl.control.hold import HoldInputs
from ae2ctl.core.roles import Controller, Estimator, Guidance, Sensors
from ae2ctl.core.types import Command, Measurements, Setpoint
from ae2ctl.estimation.truth import FullStatePassThrough
from ae2ctl.sensors.truth import PerfectStateSensor

pytestmark = [pytest.mark.jsbsim]


def _state() -> State:
    return State(x=-1000.0, h=80.0, u=19.97, w=1.1, theta=0.055, Vt=20.0, alpha=0.055, elevator=-0.058, rho=1.225)


def _methods(protocol) -> set[str]:
    return {n for n, v in vars(protocol).items() if callable(v) and not n.startswith("_")}


def test_aircraft_model_implementation(model):
    assert isinstance(model, AircraftModel)
    a = model.aero(20.0, 0.05, 0.0, 0.0, 0.0, 0.0, -0.05, 0.0, 0.0, 1.225)
    assert all(math.isfinite(v) for v in (a.X, a.Y, a.Z, a.L, a.M, a.N, a.Y0, a.L0, a.M0, a.N0))
    assert len(a.dL) == len(a.dM) == len(a.dN) == 3
    T, Mt = model.thrust(0.5)
    assert T == pytest.approx(7.5) and Mt < 0
    assert model.wheel_height_m(0.0) == pytest.approx(0.25)


def test_sensors_and_estimators(root, model):
    """Each sensor model and each estimator the project has (the perfect sensor and its pass-through, the sensor
    suite and the EKF): the role's methods, measurements at the truth's time, a state near the truth."""
    from ae2ctl.scenarios.landing import Scenario, ekf_roles
    from ae2ctl.sensors.suite import SensorSuite
    from ae2ctl.estimation.ekf import EkfEstimator
    fdm = Fdm(root=root)
    start = fdm.initialize(InitialState(), Inputs(0.3))
    suite, ekf = ekf_roles(Scenario(estimator="ekf"), fdm, start, 9.80665, fdm.dt_s, model)
    pairs = ((PerfectStateSensor(), FullStatePassThrough()), (suite, ekf))
    assert [type(s) for s, _ in pairs] == [PerfectStateSensor, SensorSuite]
    assert [type(e) for _, e in pairs] == [FullStatePassThrough, EkfEstimator]
    for sensors, estimator in pairs:
        assert _methods(Sensors) <= set(dir(sensors))
        assert _methods(Estimator) <= set(dir(estimator))
        assert list(inspect.signature(estimator.estimate).parameters) == ["measurements"]  # never the FDM
        for _ in range(3):
            truth = fdm.state()
            m = sensors.measure(fdm, truth)
            assert isinstance(m, Measurements) and m.t == truth.t
            s = estimator.estimate(m)
            fdm.step()
        assert isinstance(s, State) and s.x == pytest.approx(-1200.0, abs=15.0) and s.Vt == pytest.approx(20.0, abs=2)


def test_guidance_implementations(model):
    path = plan_landing(-2000.0, 0.0, 100.0, 4.0, 60.0, 100.0, 0.3, 16.0)
    for guidance in (ManeuverGuidance("pitch", 0.05, 20.0), LandingGuidance(path, model, 20.0, 16.0, 1 / 120)):
        assert _methods(Guidance) <= set(dir(guidance))
        sp = guidance.setpoint(_state(), None)
        assert isinstance(sp, Setpoint)
        assert all(math.isfinite(v) for v in (sp.phi, sp.theta, sp.psi, sp.phi_dot, sp.theta_dot, sp.psi_dot, sp.u))


def test_controller_implementations(model):
    for controller in (HoldInputs(Inputs(0.3)), NdiController(model, 1 / 120)):
        assert _methods(Controller) <= set(dir(controller))
        assert len(inspect.signature(controller.command).parameters) == 3  # (state, setpoint, aero)
        cmd = controller.command(_state(), Setpoint(theta=0.055, u=19.97), None)
        assert isinstance(cmd, Command) and isinstance(cmd.inputs, Inputs)
        assert all(math.isfinite(v) for v in (cmd.inputs.throttle, cmd.inputs.elevator,
                                              cmd.inputs.aileron, cmd.inputs.rudder))


def test_control_and_guidance_do_not_name_an_airplane(root):
    for folder in ("control", "guidance"):
        for path in sorted((root / "ae2ctl" / folder).glob("*.py")):
            code = "\n".join(line for line in path.read_text().splitlines() if not line.strip().startswith("#"))
            assert "ae2" not in code.lower().replace("ae2ctl", ""), path


def test_readme_layout_table_matches_the_tree(root):
    """Every module of the package is named in the developer guide's layout row of its folder, and every name
    exists."""
    import re
    guide = (root / "docs" / "developer.md").read_text()
    layout = guide[guide.index("## Layout"):guide.index("## Speed")]
    rows = {}
    for line in layout.splitlines():
        found = re.match(r"\| `(ae2ctl/[a-z_]+/)` \| (.*) \|$", line)
        if found:
            rows[found.group(1)] = set(re.findall(r"`([a-z_0-9]+\.py)`", found.group(2)))
    folders = {f"ae2ctl/{p.name}/" for p in (root / "ae2ctl").iterdir() if (p / "__init__.py").is_file()}
    assert set(rows) == folders, f"folders in the tree but not the table: {folders - set(rows)}; " \
                                 f"in the table but not the tree: {set(rows) - folders}"
    for folder, named in rows.items():
        modules = {p.name for p in (root / folder).glob("*.py") if p.name != "__init__.py"}
        assert named == modules, f"{folder}: not in docs/developer.md {modules - named}, not in the tree " \
                                 f"{named - modules}"
    top = {p.name for p in (root / "ae2ctl").glob("*.py")}
    # the package's face: the Python API and the role protocols users import (the layout's `ae2ctl/` row)
    facade = {"__init__.py", "__main__.py", "api.py", "roles.py"}
    assert top == facade, f"modules outside a role's folder: {top - facade}"
    assert "| `ae2ctl/` | `api.py`" in layout and "`roles.py`" in layout


def test_a_commanded_deflection_is_where_the_ae2s_servo_settles(root):
    """Inputs are deflections (rad) for every aircraft: the AE-2's servo PWM is the one whose steady deflection is
    the command, so a held command is where each surface comes to rest."""
    fdm = Fdm(root=root)
    fdm.initialize(InitialState(x=0.0, h=300.0, Vt=20.0), Inputs(0.3))
    command = Inputs(0.3, 0.03, -0.02, 0.01)
    fdm.set_inputs(command)
    for _ in range(int(1.0 / fdm.dt_s)):
        fdm.step()
    for surface in ("elevator", "aileron", "rudder"):
        assert math.radians(fdm[f"fcs/{surface}-pos-deg"]) == pytest.approx(getattr(command, surface), abs=1e-5)
