"""The sensor suite's statistics (mean, standard deviation, rate, delay) and its data file's checks."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ae2ctl.core.errors import UserError
from ae2ctl.core.paths import jsbsim_root
from ae2ctl.core.types import State
from ae2ctl.sensors.config import load_sensor_config, sensor_file
from ae2ctl.sensors.suite import SensorFaults, SensorSuite

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]

DT = 1.0 / 120.0
REFERENCE = sensor_file("ae2", jsbsim_root())


class _FakeFdm:
    """What the suite reads from an FDM besides the true state: the specific force (ft/s^2)."""

    class _Node:
        def __init__(self, value):
            self._value = value

        def get_double_value(self):
            return self._value

    class _PM:
        def get_node(self, name, _create):
            return _FakeFdm._Node({"x": 1.0, "y": 0.0, "z": -32.174}[name.split("-")[2]])

    class _Exec:
        def get_property_manager(self):
            return _FakeFdm._PM()

    exec = _Exec()


def _fly(seconds: float, seed: int = 4, faults: SensorFaults | None = None, h: float = 20.0, phi: float = 0.0,
         theta: float = 0.0, config=None):
    config = config or load_sensor_config(REFERENCE, 120.0)
    suite = SensorSuite(config, seed, faults=faults)
    fdm = _FakeFdm()
    readings = []
    for k in range(int(round(seconds / DT))):
        truth = State(t=k * DT, x=10.0, y=-2.0, h=h, Vt=17.0, p=0.01, q=-0.02, r=0.03, phi=phi, theta=theta, psi=0.3,
                      x_dot=17.0, y_dot=0.5, h_dot=-1.0, rho=1.2)
        readings += [(k * DT, r) for r in suite.measure(fdm, truth).readings]
    return config, suite, readings


def _of(readings, kind):
    return [(t, r) for t, r in readings if r.kind == kind]


def test_rates_and_delays_are_those_of_the_data_file():
    config, _suite, readings = _fly(20.0)
    for kind, c in (("imu", config.imu), ("gnss_position", config.gnss), ("baro", config.baro),
                    ("pitot", config.pitot), ("magnetometer", config.magnetometer), ("rangefinder", config.rangefinder)):
        got = _of(readings, kind)
        assert len(got) == pytest.approx(20.0 * c.rate_hz, abs=2), kind
        delays = [t - r.t_valid_s for t, r in got]
        assert np.allclose(delays, c.delay_s, atol=1e-9), kind  # to the sample: no step more, none less


def test_noise_has_the_configured_standard_deviation_and_no_mean_error():
    config, suite, readings = _fly(60.0)
    pitot = np.array([r.values[0] for _t, r in _of(readings, "pitot")])
    assert pitot.mean() == pytest.approx(17.0, abs=4 * config.pitot.noise_sd_mps / math.sqrt(len(pitot)))
    assert pitot.std() == pytest.approx(config.pitot.noise_sd_mps, rel=0.1)
    mag = np.degrees(np.array([r.values[0] for _t, r in _of(readings, "magnetometer")]) - 0.3)
    assert mag.std() == pytest.approx(config.magnetometer.noise_sd_deg, rel=0.1)
    gyro = np.array([r.values[0] for _t, r in _of(readings, "imu")]) - 0.01 - suite.gyro_bias[0]
    expected = config.imu.gyro_noise_density_rps_rthz * math.sqrt(config.imu.rate_hz)
    assert gyro.std() == pytest.approx(expected, rel=0.15)  # the bias walks a little during the minute
    rng = np.array([r.values[0] for _t, r in _of(readings, "rangefinder")])
    expected = config.rangefinder.noise_sd_m + config.rangefinder.noise_fraction_of_range * 20.0
    assert rng.std() == pytest.approx(expected, rel=0.15)


@pytest.mark.slow
def test_gnss_position_error_is_a_gauss_markov_process_of_its_sd_and_correlation_time():
    """Over 300 receivers (seeds): the error 5 s apart correlates as exp(-5/30) = 0.846 (the estimate's sd is about
    0.02 here; a correlation time 30 % off gives 0.79 or 0.88), with the data file's sd (1.5 m) at both times."""
    config = load_sensor_config(REFERENCE, 120.0)
    first, later = [], []
    for seed in range(300):
        suite = SensorSuite(config, seed)
        fdm = _FakeFdm()
        for k in range(int(round(5.0 / DT)) + 1):
            suite.measure(fdm, State(t=k * DT, x=10.0, h=20.0, Vt=17.0, rho=1.2))
            if k == 0:
                first.append(suite.gnss_error[0])
        later.append(suite.gnss_error[0])
    first, later = np.array(first), np.array(later)
    expected = math.exp(-5.0 / config.gnss.position_correlation_time_s)
    assert np.corrcoef(first, later)[0, 1] == pytest.approx(expected, abs=0.04)
    for e in (first, later):
        assert e.std() == pytest.approx(config.gnss.position_sd_horizontal_m, rel=0.12)  # 300 samples: sd 4 %


def test_the_barometers_offset_at_the_start_is_drawn_with_the_sd_the_filter_assumes():
    """Over 1,000 barometers (seeds) the offset at the start has the data file's offset_sd_m (1 m; the estimate's sd
    is 2 % here) and no mean, and the EKF's prior on its baro bias is that variance: a filter that assumes an offset
    the sensors never have is pessimistic about its height (the NEES above the rangefinder's range)."""
    from ae2ctl.estimation import kinematics as K
    from ae2ctl.estimation.ekf import EkfTuning, initial_covariance

    config = load_sensor_config(REFERENCE, 120.0)
    offsets = np.array([SensorSuite(config, seed).baro_drift for seed in range(1000)])
    assert config.baro.offset_sd_m == 1.0
    assert offsets.std() == pytest.approx(config.baro.offset_sd_m, rel=0.08)
    assert abs(offsets.mean()) < 0.1
    assert initial_covariance(config, EkfTuning())[K.BBARO, K.BBARO] == pytest.approx(config.baro.offset_sd_m ** 2)


def test_a_sensor_file_without_the_baro_offset_takes_its_default(tmp_path):
    """offset_sd_m is the one optional key: a file written before it reads as 1 m."""
    text = REFERENCE.read_text()
    path = tmp_path / "sensors.toml"
    path.write_text("\n".join(line for line in text.splitlines() if not line.startswith("offset_sd_m")))
    assert load_sensor_config(path, 120.0).baro.offset_sd_m == 1.0


@pytest.mark.slow
def test_the_imu_biases_walk_at_the_data_files_rate():
    """Over 2 s the gyro and accelerometer biases wander by walk x sqrt(2 s) (a random walk), per axis: 400
    IMUs, 1,200 samples a kind, the sd's estimate within 2 % (a walk 20 % off fails)."""
    import dataclasses
    base = load_sensor_config(REFERENCE, 120.0)
    config = dataclasses.replace(base, imu=dataclasses.replace(base.imu, gyro_bias_walk_rps_rts=1e-3,
                                                               accel_bias_walk_mps2_rts=1e-2))
    gyro, accel = [], []
    for seed in range(400):
        suite = SensorSuite(config, seed)
        g0, a0 = list(suite.gyro_bias), list(suite.accel_bias)
        fdm = _FakeFdm()
        for k in range(int(round(2.0 / DT))):
            suite.measure(fdm, State(t=k * DT, h=20.0, Vt=17.0, rho=1.2))
        gyro += [b - b0 for b, b0 in zip(suite.gyro_bias, g0)]
        accel += [b - b0 for b, b0 in zip(suite.accel_bias, a0)]
    for changes, walk in ((gyro, 1e-3), (accel, 1e-2)):
        assert np.std(changes) == pytest.approx(walk * math.sqrt(2.0), rel=0.1)
        assert abs(np.mean(changes)) < 4 * walk * math.sqrt(2.0) / math.sqrt(len(changes))


@pytest.mark.parametrize("phi_deg, theta_deg", [(0.0, 0.0), (25.0, 0.0), (0.0, 12.0), (-20.0, 8.0)])
def test_the_rangefinder_measures_the_slant_range_of_a_banked_and_pitched_airplane(phi_deg, theta_deg):
    """The beam along the body's z axis meets flat ground at h / (cos(phi) cos(theta))."""
    config, _suite, readings = _fly(30.0, h=10.0, phi=math.radians(phi_deg), theta=math.radians(theta_deg))
    ranges = np.array([r.values[0] for _t, r in _of(readings, "rangefinder")])
    slant = 10.0 / (math.cos(math.radians(phi_deg)) * math.cos(math.radians(theta_deg)))
    sd = config.rangefinder.noise_sd_m + config.rangefinder.noise_fraction_of_range * slant
    assert ranges.mean() == pytest.approx(slant, abs=4 * sd / math.sqrt(len(ranges)))
    assert ranges.std() == pytest.approx(sd, rel=0.15)


def test_the_same_seed_gives_the_same_readings_and_another_seed_others():
    a = [r.values for _t, r in _fly(2.0, seed=9)[2]]
    b = [r.values for _t, r in _fly(2.0, seed=9)[2]]
    c = [r.values for _t, r in _fly(2.0, seed=10)[2]]
    assert a == b and a != c


def test_the_rangefinder_reads_nothing_out_of_range():
    _config, _suite, readings = _fly(2.0, h=60.0)
    assert not _of(readings, "rangefinder")


def test_faults_are_injected():
    faults = SensorFaults(gnss_dropout_s=(1.0, 3.0), rangefinder_spike_t_s=2.0, rangefinder_spike_m=5.0,
                          pitot_frozen_from_s=1.0)
    _config, _suite, readings = _fly(4.0, faults=faults)
    assert not [1 for _t, r in _of(readings, "gnss_position") if 1.0 <= r.t_valid_s < 3.0]
    assert max(r.values[0] for _t, r in _of(readings, "rangefinder")) > 24.0
    frozen = {r.values[0] for _t, r in _of(readings, "pitot") if r.t_valid_s >= 1.0}
    assert len(frozen) == 1


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "sensors.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace("noise_sd_mps = 0.7", "noise_sd_mps = -0.7"), "entry 'pitot.noise_sd_mps' is -0.7"),
    (lambda t: t.replace("rate_hz = 20.0\ndelay_s = 0.0\nnoise_sd_m = 0.5", "rate_hz = 500.0\ndelay_s = 0.0\nnoise_sd_m = 0.5"),
     "entry 'baro.rate_hz' is 500: expected at most the simulation's rate"),
    (lambda t: t + "\n[lidar]\nrate_hz = 5.0\n", "unknown sensor [lidar]"),
    (lambda t: t.replace("noise_sd_deg = 1.5", "noise_sd_deg = 'big'"), "is 'big': expected a number in 0.01..30"),
    (lambda t: t.replace("[imu]", "[imu"), "not valid TOML"),
    (lambda t: t.replace("max_range_m = 40.0", "max_range_m = 0.0"), "is 0: expected 1..500"),
    (lambda t: t.replace("velocity_sd_mps = 0.2", "velocity_sd = 0.2"), "entry 'gnss.velocity_sd' is unknown"),
])
def test_a_bad_sensor_file_is_one_clear_error(tmp_path, edit, message):
    path = _write(tmp_path, edit(REFERENCE.read_text()))
    with pytest.raises(UserError, match=None) as info:
        load_sensor_config(path, 120.0)
    assert message in str(info.value) and str(path) in str(info.value)


def test_a_bad_sensor_file_stops_the_cli_before_anything_runs(ae2ctl_cli, tmp_path):
    """The JSBSim root copied with a broken sensors.toml: one line, exit 2."""
    import shutil
    root = tmp_path / "root"
    for sub in ("aircraft", "systems", "scripts"):
        shutil.copytree(jsbsim_root() / sub, root / sub)
    bad = root / "aircraft" / "ae2" / "sensors.toml"
    bad.write_text(bad.read_text().replace("noise_sd_m = 0.5", "noise_sd_m = -1"))
    out = ae2ctl_cli("land", "--estimator", "ekf", "--no-figures", "--out",
                          str(tmp_path / "run"), env={"AE2CTL_ROOT": str(root),
                                                                                         "PATH": "/usr/bin:/bin"})
    assert out.returncode == 2, out.stderr
    assert "baro.noise_sd_m" in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "run" / "summary.json").exists()


@pytest.mark.parametrize("old, new, message", [
    ("position_sd_horizontal_m = 1.5", "position_sd_horizontal_m = 1e30", "'gnss.position_sd_horizontal_m' is 1e+30"),
    ("position_sd_horizontal_m = 1.5", "position_sd_horizontal_m = 0.0", "'gnss.position_sd_horizontal_m' is 0"),
    ("noise_sd_deg = 1.5", "noise_sd_deg = 1e6", "'magnetometer.noise_sd_deg' is 1e+06: expected 0.01..30"),
    ("gyro_turn_on_bias_max_dps = 0.5", "gyro_turn_on_bias_max_dps = 1000.0", "'imu.gyro_turn_on_bias_max_dps' is 1000"),
    ("gyro_turn_on_bias_max_dps = 0.5", "gyro_turn_on_bias_max_dps = 1e6", "'imu.gyro_turn_on_bias_max_dps' is 1e+06"),
    ("rate_hz = 5.0", "rate_hz = 1e-9", "'gnss.rate_hz' is 1e-09: expected 0.5..100"),
    ("rate_hz = 120.0", "rate_hz = 0.001", "'imu.rate_hz' is 0.001: expected 10..1000"),
    ("position_correlation_time_s = 30.0", "position_correlation_time_s = 1e-300",
     "'gnss.position_correlation_time_s' is 1e-300: expected 0.1..3600"),
    ("noise_sd_mps = 0.7", "noise_sd_mps = 1e200", "'pitot.noise_sd_mps' is 1e+200"),
    ("noise_sd_mps = 0.7", "noise_sd_mps = 1.7e308", "'pitot.noise_sd_mps' is 1.7e+308"),
    ("gyro_noise_density_rps_rthz = 3.4e-4", "gyro_noise_density_rps_rthz = 1e6", "'imu.gyro_noise_density_rps_rthz' is 1e+06"),
])
def test_a_sensor_value_beyond_any_real_sensor_is_refused_before_it_flies(tmp_path, old, new, message):
    text = REFERENCE.read_text()
    assert old in text
    path = _write(tmp_path, text.replace(old, new, 1))
    with pytest.raises(UserError) as info:
        load_sensor_config(path, 120.0)
    assert message in str(info.value), str(info.value)


@pytest.mark.parametrize("name", ["/dev/zero", "/dev/urandom", "fifo"])
def test_a_sensor_file_that_is_a_device_or_a_pipe_is_refused_without_reading_it(tmp_path, name):
    import os
    path = tmp_path / name if name == "fifo" else Path(name)
    if name == "fifo":
        os.mkfifo(path)
    with pytest.raises(UserError, match="not a regular file"):
        load_sensor_config(path, 120.0)
