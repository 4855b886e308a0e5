"""ae2ctl from Python: land(), its result, the scenario's methods and the roles a user plugs in."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import ae2ctl
from ae2ctl.scenarios.landing import run_landing

pytestmark = [pytest.mark.dask, pytest.mark.jsbsim, pytest.mark.subprocess]


@pytest.fixture(scope="module")
def default_run():
    return ae2ctl.land()


@pytest.mark.slow
def test_land_flies_the_default_landing_as_the_engine_does(default_run, fdm, model):
    engine = run_landing(ae2ctl.Scenario(), None, fdm=fdm, model=model, figures=False).summary
    assert default_run.success and default_run.failure_reasons == []
    for key in ("touchdown_x_m", "touchdown_sink_mps", "touchdown_theta_deg", "touchdown_t_s"):
        assert default_run.summary[key] == engine[key], key


@pytest.mark.slow
def test_the_result_s_scenario_replays_the_run_bit_for_bit(default_run):
    windy = ae2ctl.land(x0_m=-1500, wind={"speed_mps": 4, "from_deg": 90}, seed=5)
    assert windy.scenario.x0_m == -1500.0 and windy.scenario.wind.speed_mps == 4.0
    again = ae2ctl.land(windy.scenario)
    pd.testing.assert_frame_equal(again.to_dataframe(), windy.to_dataframe(), check_exact=True)


@pytest.mark.slow
def test_the_dataframe_is_log_csv(default_run, tmp_path):
    out = default_run.save(tmp_path / "run", figures=False)
    written = pd.read_csv(out / "log.csv")
    frame = default_run.to_dataframe()
    assert list(frame.columns) == list(written.columns)
    pd.testing.assert_frame_equal(frame, written, check_exact=False, check_dtype=False, rtol=1e-8, atol=1e-9)
    assert {p.name for p in out.iterdir()} >= {"scenario.toml", "log.csv", "summary.json"}
    assert ae2ctl.Scenario.from_toml(out / "scenario.toml") == default_run.scenario


@pytest.mark.slow
def test_a_controller_with_only_the_protocol_s_member_wrapping_the_default_flies_bit_for_bit(default_run):
    roles = ae2ctl.default_roles()

    class Wrapped:
        def __init__(self, inner):
            self.inner, self.calls = inner, 0

        def command(self, state, setpoint, aero):
            self.calls += 1
            return self.inner.command(state, setpoint, aero)

    wrapped = Wrapped(roles.controller)
    run = ae2ctl.land(controller=wrapped)
    assert wrapped.calls > 10000
    pd.testing.assert_frame_equal(run.to_dataframe(), default_run.to_dataframe(), check_exact=True)


@pytest.mark.slow
def test_a_guidance_with_the_landing_protocol_s_members_flies_bit_for_bit(default_run):
    inner = ae2ctl.default_roles().guidance

    class Wrapped:
        def setpoint(self, state, aero):
            return inner.setpoint(state, aero)

        def touchdown(self, state):
            inner.touchdown(state)

        path = property(lambda self: inner.path)
        flare_ground_speed_mps = property(lambda self: inner.flare_ground_speed_mps)
        flare_problem = property(lambda self: inner.flare_problem)

    run = ae2ctl.land(guidance=Wrapped())
    pd.testing.assert_frame_equal(run.to_dataframe(), default_run.to_dataframe(), check_exact=True)
    assert run.summary["path"] == default_run.summary["path"]


def test_a_role_missing_a_member_is_a_user_error_naming_it():
    class OnlySetpoint:
        def setpoint(self, state, aero):
            raise AssertionError("never flown")

    with pytest.raises(ae2ctl.UserError, match="guidance OnlySetpoint: lacks touchdown, path, flare_ground_speed_mps, "
                                               "flare_problem"):
        ae2ctl.land(guidance=OnlySetpoint())


@pytest.mark.parametrize("keys, words", [
    ({"x0_m": "far"}, "x0_m = 'far': expected a number"),
    ({"x0_m": 5000}, "--x0-m 5000: expected -20000..3000"),
    ({"x0": -1500}, "unknown keys x0; expected some of"),
    ({"wind": {"speed_mps": -3}}, "wind"),
    ({"estimator": "kalman"}, "estimator = 'kalman': expected one of truth, ekf"),
])
def test_bad_keys_raise_the_command_line_s_one_line_error(keys, words):
    with pytest.raises(ae2ctl.UserError, match=words.replace("(", r"\(").replace(".", r"\.")) as caught:
        ae2ctl.land(**keys)
    assert "\n" not in str(caught.value)


def test_scenario_replace_and_to_toml():
    s = ae2ctl.Scenario().replace(h0_m=80, wind={"speed_mps": 3, "from_deg": 270})
    assert s.h0_m == 80.0 and s.wind.from_deg == 270.0 and s.x0_m == ae2ctl.Scenario().x0_m
    assert "h0_m = 80.0" in s.to_toml() and "from_deg = 270.0" in s.to_toml()


@pytest.mark.parametrize("script, words", [
    ("land_and_plot.py", ["calm: within the criteria", "4 m/s crosswind from the right: within the criteria",
                          "approaches.png"]),
    ("wrap_a_role.py", ["pushed: pitch up to", "within the criteria: touchdown"]),
    ("own_pid_controller.py", ["NDI (thesis)  : within the criteria", "own PID       : within the criteria"]),
    ("own_flare.py", ["exponential flare (thesis) : within the criteria", "sink-rate flare            : within the criteria"]),
    ("own_estimator.py", ["EKF                  : within the criteria", "complementary filter : within the criteria",
                          "largest errors: roll"]),
    ("batch_with_pandas.py", ["landings within the criteria", "worst_drift_mps"]),
])
@pytest.mark.slow
def test_the_python_examples_run_and_say_what_they_show(tmp_path, script, words):
    import subprocess
    import sys
    from pathlib import Path
    path = Path(__file__).resolve().parent.parent / "examples" / script
    done = subprocess.run([sys.executable, str(path), str(tmp_path)], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    for w in words:
        assert w in done.stdout, done.stdout
    if script == "land_and_plot.py":
        assert (tmp_path / "approaches.png").stat().st_size > 10000
    if script == "batch_with_pandas.py":  # a script's batch at its top level (no __main__ guard), a folder given
        assert (tmp_path / "report.md").exists() and (tmp_path / "results.csv").exists()


@pytest.mark.slow
def test_a_batch_from_a_dict_in_python():
    from ae2ctl import batch
    frame = batch.run({"runs": 2, "seed": 4, "scenario": {"h0_m": 60.0},
                       "vary": {"x0_m": {"uniform": [-1650, -1500]}}}, workers=1, progress=False)
    assert list(frame["run"]) == [0, 1] and frame["success"].all()
    assert frame["x0_m"].between(-1650, -1500).all()


def test_fly_maneuver_and_trim_from_python():
    m = ae2ctl.fly_maneuver("pitch", amplitude_deg=3.0, unit_s=2.0)
    assert m.success and m.tracking["worst_settling_time_s"] < 3.0
    assert {"t_s", "theta_deg", "theta_cmd_deg"} <= set(m.to_dataframe().columns)
    t = ae2ctl.trim(20.0)
    assert t["airspeed_mps"] == pytest.approx(20.0) and 0.0 < t["throttle"] < 1.0 and "alpha_deg" in t


def test_a_users_role_that_raises_on_a_state_ends_as_a_recorded_failure():
    """An estimator whose state the on-board model cannot use (no airspeed: a division by zero in the model) ends
    the landing as a failure naming the exception, with no traceback out of land()."""
    from ae2ctl.roles import State

    class NoAirspeed:
        def estimate(self, measurements):
            return State(t=measurements.t, h=100.0, Vt=0.0)

    run = ae2ctl.land(ae2ctl.Scenario(estimator="ekf"), estimator=NoAirspeed())
    assert not run.success
    assert run.failure_reasons == ["the on-board model, the guidance or the controller failed at t = 0.00 s "
                                   "(ZeroDivisionError: float division by zero)"]


@pytest.mark.slow
def test_a_slower_log_keeps_every_tenth_of_a_second_and_the_same_landing():
    """log_rate_hz = 10: one row in 12 of JSBSim's steps, the landing itself unchanged bit for bit."""
    full = ae2ctl.land(x0_m=-1500.0, h0_m=60.0)
    light = ae2ctl.land(x0_m=-1500.0, h0_m=60.0, log_rate_hz=10)
    rows, few = full.to_dataframe(), light.to_dataframe()
    assert list(few.columns) == list(rows.columns)
    assert len(few) == pytest.approx(len(rows) / 12, abs=2)
    assert np.allclose(np.diff(few.t_s.to_numpy()[:50]), 0.1)
    for key in ("touchdown_x_m", "touchdown_y_m", "touchdown_sink_mps", "touchdown_t_s"):
        assert light.summary[key] == full.summary[key], key
    with pytest.raises(ae2ctl.UserError, match="--log-rate-hz 7: expected a rate that divides"):
        ae2ctl.land(log_rate_hz=7)


@pytest.mark.slow
def test_a_wrapped_landing_guidance_flies_bit_for_bit_as_the_default():
    from ae2ctl.roles import WrappedLandingGuidance
    keys = {"x0_m": -1500.0, "h0_m": 60.0, "wind": {"speed_mps": 3.0, "from_deg": 90.0}}
    default = ae2ctl.land(**keys)
    wrapped = ae2ctl.land(guidance=WrappedLandingGuidance(ae2ctl.default_roles(ae2ctl.Scenario(**keys)).guidance),
                          **keys)
    for key in ("touchdown_x_m", "touchdown_y_m", "touchdown_sink_mps", "touchdown_drift_mps", "touchdown_t_s"):
        assert wrapped.summary[key] == default.summary[key], key
    assert wrapped.summary["path"] == default.summary["path"]
