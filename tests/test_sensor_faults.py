"""Sensor faults the EKF survives: each injected into the default landing flown on the EKF (seeded),
which must still meet every touchdown criterion (or end as a recorded failure with its reason)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from ae2ctl.core.errors import UserError
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.sensors.suite import SensorFaults, parse_sensor_faults

pytestmark = [pytest.mark.jsbsim]

# the default landing: glideslope from t ~ 33 s to the flare at t ~ 118 s, touchdown at t ~ 123 s
FAULTS = {
    "gnss_dropout_10s_on_the_glideslope": SensorFaults(gnss_dropout_s=(80.0, 90.0)),
    "gnss_dropout_into_the_flare": SensorFaults(gnss_dropout_s=(110.0, 120.0)),
    "rangefinder_spike_in_the_flare": SensorFaults(rangefinder_spike_t_s=119.0, rangefinder_spike_m=3.0),
    "rangefinder_spike_reading_zero": SensorFaults(rangefinder_spike_t_s=117.0, rangefinder_spike_m=-2.5),
    "airspeed_frozen_on_the_glideslope": SensorFaults(pitot_frozen_from_s=60.0),
}


@pytest.mark.parametrize("name", sorted(FAULTS))
@pytest.mark.slow
def test_the_landing_on_the_ekf_survives(name):
    run = run_landing(replace(Scenario(), estimator="ekf", sensor_faults=FAULTS[name]), None, figures=False)
    s = run.summary
    assert s["success"], s["failure_reasons"]


@pytest.mark.slow
def test_a_rejected_spike_is_counted():
    """The spike is rejected by the innovation gate, not fused."""
    from ae2ctl.studies.consistency import record_landing
    run = record_landing(replace(Scenario(), sensor_faults=SensorFaults(rangefinder_spike_t_s=119.0,
                                                                        rangefinder_spike_m=3.0)))
    assert run.rejected["rangefinder"] >= 1


@pytest.mark.parametrize("table, message", [
    ({"gnss_dropout_s": [10.0, 5.0]}, "expected [start, end] s, 0 <= start < end"),
    ({"gnss_dropout_s": 3.0}, "expected [start, end]"),
    ({"pitot_frozen_from_s": -1.0}, "expected a number in 0..7200 s"),
    ({"lidar_dropout_s": [1.0, 2.0]}, "sensor_faults.lidar_dropout_s is unknown"),
])
def test_bad_fault_tables_are_one_clear_error(table, message):
    with pytest.raises(UserError) as info:
        parse_sensor_faults(table)
    assert message in str(info.value)


def test_faults_without_the_ekf_are_refused():
    with pytest.raises(UserError, match="estimator = 'ekf'"):
        replace(Scenario(), sensor_faults=SensorFaults(pitot_frozen_from_s=1.0)).validated()


def test_a_diverged_filter_ends_the_run_as_a_recorded_failure_with_its_log(landing_loop_of):
    """An IMU that starts reporting NaN makes the state NaN: the run ends, failed, with the reason, log kept."""
    import math as _math

    from ae2ctl.core.types import Reading

    scenario = replace(Scenario(), estimator="ekf")
    fdm, model, loop = landing_loop_of(scenario)
    sensors = loop.sensors

    class BrokenImu:
        def measure(self, fdm_, truth):
            m = sensors.measure(fdm_, truth)
            if truth.t > 5.0:
                m.readings = [Reading("imu", r.t_valid_s, (_math.nan,) * 6) if r.kind == "imu" else r
                              for r in m.readings]
            return m
    loop.sensors = BrokenImu()
    result = loop.fly(fdm, model, scenario.rollout_s)
    assert not result.success
    assert any("EKF diverged" in reason for reason in result.failure_reasons), result.failure_reasons
    assert 5.0 < result.log.last("t_s") < 6.0 and result.log.rows > 600


# the faults of issue 18: each lands within the criteria or ends as a recorded failure whose reason names it
HARD_FAULTS = {
    "gnss_lost_30s_from_the_glideslope_into_the_flare": SensorFaults(gnss_dropout_s=(90.0, 120.0)),
    "airspeed_frozen_from_the_start": SensorFaults(pitot_frozen_from_s=0.0),
    "magnetometer_10_deg_off": SensorFaults(magnetometer_offset_deg=10.0),
    "no_rangefinder_at_all": SensorFaults(rangefinder_dropout_s=(0.0, 7200.0)),
    "rangefinder_stuck_on_the_glideslope": SensorFaults(rangefinder_stuck_from_s=100.0),
}


@pytest.mark.parametrize("name", sorted(HARD_FAULTS))
@pytest.mark.slow
def test_a_hard_fault_lands_or_fails_naming_itself(name):
    import math
    faults = HARD_FAULTS[name]
    s = run_landing(replace(Scenario(), estimator="ekf", sensor_faults=faults), None, figures=False).summary
    assert all(math.isfinite(s[k]) for k in ("touchdown_x_m", "touchdown_sink_mps")) or s["failure_reasons"]
    if not s["success"]:
        assert any(faults.description() in r for r in s["failure_reasons"]), s["failure_reasons"]


@pytest.mark.slow
def test_a_stuck_rangefinder_is_found_and_no_longer_fused():
    s = run_landing(replace(Scenario(), estimator="ekf", sensor_faults=SensorFaults(rangefinder_stuck_from_s=100.0)),
                    None, figures=False).summary
    found = s["estimator"]["rangefinder_failed_at_s"]
    assert found is not None and 100.0 <= found <= 100.0 + 6 / 20.0 + 0.01  # five repeats at 20 Hz after the first
    assert s["estimator"]["rejected_readings"]["rangefinder"] > 100


@pytest.mark.parametrize("table, message", [
    ({"magnetometer_offset_deg": 400.0}, "magnetometer_offset_deg = 400.0: expected a number in -180..180 deg"),
    ({"rangefinder_stuck_from_s": -2.0}, "rangefinder_stuck_from_s = -2.0: expected a number in 0..7200 s"),
])
def test_the_new_fault_keys_are_checked_like_the_others(table, message):
    with pytest.raises(UserError) as info:
        parse_sensor_faults(table)
    assert message in str(info.value)
