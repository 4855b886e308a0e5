"""Runs that go wrong end as recorded failures with their reason, and keep their log."""

from __future__ import annotations

import json
import math

from ae2ctl.core.types import Command, InitialState, Inputs
from ae2ctl.estimation.truth import FullStatePassThrough
from ae2ctl.sensors.truth import PerfectStateSensor
from ae2ctl.scenarios.open_loop import run_open_loop
from ae2ctl.control.hold import HoldInputs
from ae2ctl.sim.loop import Envelope, simulate
import pytest

pytestmark = [pytest.mark.jsbsim]


def test_open_loop_into_the_ground_is_a_failure_with_its_reason(fdm, tmp_path):
    run = run_open_loop(20.0, 100.0, 60.0, {"h_m": -95.0, "theta_deg": -15.0}, tmp_path, fdm=fdm)
    assert not run.result.success
    assert run.result.failure_reasons[0].startswith("hit the ground at t = ")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["success"] is False and summary["failure_reasons"] == run.result.failure_reasons
    assert (tmp_path / "log.csv").stat().st_size > 0 and run.result.end_time_s < 60.0


def test_divergence_is_a_failure_with_its_reason(fdm):
    # the AE-2 is benign open loop: a held aileron rolls it past a tightened envelope's bank limit
    fdm.initialize(InitialState(x=0.0, h=100.0, Vt=20.0, alpha=0.056, theta=0.056), Inputs(0.37, -0.8, 3.0, 0.0))
    result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), None, HoldInputs(Inputs(0.37, -0.8, 3.0, 0.0)),
                      30.0, envelope=Envelope(phi_max=math.radians(20.0)))
    assert not result.success
    assert result.failure_reasons[0].startswith("diverged: bank") and "beyond +/-20 deg" in result.failure_reasons[0]
    assert abs(result.log.column("phi_deg")[-1]) > 20.0 and result.end_time_s < 30.0


class NanController:
    """A broken controller: NaN commands after one second."""

    def command(self, state, setpoint, aero=None):
        bad = math.nan if state.t > 1.0 else 0.0
        return Command(Inputs(0.37 if bad == 0.0 else bad, bad, bad, bad))


def test_nan_is_a_failure_with_its_reason(fdm):
    fdm.initialize(InitialState(x=0.0, h=100.0, Vt=20.0, alpha=0.056, theta=0.056), Inputs(0.37))
    result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), None, NanController(), 10.0)
    assert not result.success
    assert result.failure_reasons[0].startswith("NaN in the state at t = ")
    assert result.log.rows > 120  # the log up to the failure is kept
