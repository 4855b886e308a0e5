"""The loop's parts each on their own: the failure checks, the roles on board at the autopilot's rate, the log by
column name; and a landing built once, in one direction (checked, trimmed and planned once)."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from ae2ctl.core.errors import EstimationFailed
from ae2ctl.core.types import Command, InitialState, Inputs, Setpoint, State
from ae2ctl.sim.checks import Envelope, RunChecks, nan_or_diverged
from ae2ctl.sim.fdm import STATE_ROW_COLUMNS
from ae2ctl.sim.log import COMMAND_FIELDS, SETPOINT_FIELDS, LoopLog
from ae2ctl.sim.onboard import OnBoard

pytestmark = [pytest.mark.jsbsim]


def _level(**values) -> State:
    s = State()
    for name, value in {**dict(h=100.0, Vt=20.0, alpha=0.05, theta=0.05), **values}.items():
        setattr(s, name, value)
    return s


def test_the_checks_name_a_nan_and_each_envelope_limit():
    env = Envelope()
    assert nan_or_diverged(_level(), env) is None
    assert nan_or_diverged(_level(q=math.nan), env).startswith("NaN in the state")
    assert nan_or_diverged(_level(phi=math.radians(80.0)), env).startswith("diverged: bank 80.0 deg")
    assert nan_or_diverged(_level(theta=math.radians(-50.0)), env).startswith("diverged: pitch -50.0 deg")
    assert nan_or_diverged(_level(alpha=math.radians(31.0)), env).startswith("diverged: alpha")
    assert nan_or_diverged(_level(Vt=70.0), env).startswith("diverged: airspeed 70.0 m/s")


def test_the_checks_record_the_touchdown_of_a_landing_and_refuse_ground_contact_otherwise(fdm):
    fdm.initialize(InitialState(x=0.0, h=0.6, Vt=12.0, alpha=0.1, theta=0.1), Inputs(0.0))
    for step in range(240):
        fdm.step()
    truth = fdm.state()
    assert fdm.wheels_on_ground()
    seen = []
    landing = RunChecks(fdm, landing=True, on_touchdown=seen.append)
    assert landing.check(1, truth) is None and landing.touchdown_step == 1 and seen == [truth]
    assert landing.touchdown is not None and landing.touchdown.state.h == pytest.approx(truth.h)
    other = RunChecks(fdm, landing=False)
    assert other.check(1, truth).startswith("hit the ground at t = ")


class _Counting:
    """Sensors, estimator, guidance and controller in one: counts its calls, fails when told."""

    def __init__(self, fail_at: int | None = None, error: Exception = ValueError("bad")) -> None:
        self.calls, self.fail_at, self.error = 0, fail_at, error

    def measure(self, fdm, truth):
        return truth

    def estimate(self, measurements):
        self.calls += 1
        if self.calls == self.fail_at:
            raise self.error
        return measurements

    def setpoint(self, state, aero):
        return Setpoint(phi=0.1 * self.calls, phase="approach")

    def command(self, state, setpoint, aero):
        return Command(Inputs(0.5), p_cmd=float(self.calls))


def test_the_roles_on_board_run_every_nth_step_and_hold_their_command_between():
    roles = _Counting()
    onboard = OnBoard(roles, roles, roles, roles, every=4)
    truth = _level()
    for step in range(12):
        assert onboard.update(step, None, truth) is None
    assert roles.calls == 3 and onboard.command.p_cmd == 3.0 and onboard.setpoint.phi == pytest.approx(0.3)
    with pytest.raises(ValueError, match="control_every 0"):
        OnBoard(roles, roles, roles, roles, every=0)


@pytest.mark.parametrize("error, starts", [(ValueError("bad"), "the sensors or the estimator failed at t = "),
                                           (EstimationFailed("the filter gave up"), "the filter gave up")])
def test_a_role_that_fails_is_a_reason_and_the_last_command_stays(error, starts):
    roles = _Counting(fail_at=2, error=error)
    onboard = OnBoard(roles, roles, roles, roles)
    truth = _level()
    assert onboard.update(0, None, truth) is None
    reason = onboard.update(1, None, truth)
    assert reason.startswith(starts) and onboard.command.p_cmd == 1.0


def test_the_log_takes_each_value_by_its_columns_name():
    log_of = LoopLog(STATE_ROW_COLUMNS, True, object())
    state_row = tuple(float(i) for i in range(len(STATE_ROW_COLUMNS)))
    setpoint = Setpoint(phi=0.01, theta=0.02, psi=0.03, u=17.0, h_cmd=40.0, y_cmd=-2.0, phase="flare")
    command = Command(Inputs(0.42), p_cmd=0.04, q_cmd=0.05, r_cmd=0.06, elevator_cmd=0.07, aileron_cmd=0.08,
                      rudder_cmd=0.09, throttle_cmd=0.43, saturated=True)
    log_of.record(state_row, setpoint, command)
    log = log_of.log
    for i, name in enumerate(STATE_ROW_COLUMNS):
        expected = math.degrees(i) if name.endswith(("_deg", "_dps")) else float(i)
        assert log.last(name) == pytest.approx(expected), name
    expected = {"throttle": 0.42, "p_cmd_dps": 0.04, "q_cmd_dps": 0.05, "r_cmd_dps": 0.06, "elevator_cmd_deg": 0.07,
                "aileron_cmd_deg": 0.08, "rudder_cmd_deg": 0.09, "throttle_cmd": 0.43, "saturated": 1.0,
                "phi_cmd_deg": 0.01, "theta_cmd_deg": 0.02, "psi_cmd_deg": 0.03, "u_cmd_mps": 17.0, "h_cmd_m": 40.0,
                "y_cmd_m": -2.0}
    assert set(expected) == set(COMMAND_FIELDS) | set(SETPOINT_FIELDS)
    for name, value in expected.items():
        assert log.last(name) == pytest.approx(math.degrees(value) if name.endswith(("_deg", "_dps")) else value), name
    assert log.text("phase") == ["flare"]


def test_a_landing_is_checked_trimmed_and_planned_once(monkeypatch, tmp_path):
    import ae2ctl.scenarios.landing as landing
    from ae2ctl.scenarios.landing_scenario import Scenario

    counts = {"validated": 0, "trim_jsbsim": 0, "plan_landing": 0, "landing_loop": 0}

    def counting(name, function):
        def counted(*args, **kwargs):
            counts[name] += 1
            return function(*args, **kwargs)
        return counted

    monkeypatch.setattr(Scenario, "validated", counting("validated", Scenario.validated))
    monkeypatch.setattr(landing, "trim_jsbsim", counting("trim_jsbsim", landing.trim_jsbsim))
    monkeypatch.setattr(landing, "plan_landing", counting("plan_landing", landing.plan_landing))
    monkeypatch.setattr(landing, "landing_loop", counting("landing_loop", landing.landing_loop))
    fdm = landing.Fdm("ae2")
    scenario = replace(Scenario(), estimator="ekf", max_duration_s=3.0)
    run = landing.run_landing(scenario, tmp_path / "run", fdm=fdm, figures=False)
    assert counts == {"validated": 1, "trim_jsbsim": 1, "plan_landing": 1, "landing_loop": 1}
    assert (tmp_path / "run" / "summary.json").exists() and run.summary["duration_limit_s"] == 3.0
