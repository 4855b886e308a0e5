"""The landing flown on the EKF from the command line: the estimate's columns, its figures, a replay."""

from __future__ import annotations

import json

import pandas as pd
import pytest

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]


def _land(ae2ctl_cli, out, *flags):
    return ae2ctl_cli("land", "--estimator", "ekf", "--out", str(out), *flags)


@pytest.fixture(scope="module")
def ekf_run(ae2ctl_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("ekf") / "run"
    done = _land(ae2ctl_cli, out)
    assert done.returncode == 0, done.stdout + done.stderr
    return out


@pytest.mark.slow
def test_the_default_landing_on_the_ekf_meets_the_criteria(ekf_run):
    summary = json.loads((ekf_run / "summary.json").read_text())
    assert summary["success"], summary["failure_reasons"]
    assert summary["scenario"]["estimator"] == "ekf"


@pytest.mark.slow
def test_the_log_has_each_estimate_and_its_standard_deviation(ekf_run):
    log = pd.read_csv(ekf_run / "log.csv")
    for column in ("x_est_m", "h_est_m", "theta_est_deg", "wind_north_est_mps", "h_sd_m", "theta_sd_deg",
                   "alpha_est_deg", "Vt_est_mps"):
        assert column in log.columns
    flying = log[log.h_m > 1.0]
    # what the controller flew on is close to the truth: height to decimetres once the rangefinder reads
    near = flying[flying.h_m < 30.0]
    assert (near.h_est_m - near.h_m).abs().max() < 0.3
    assert (flying.theta_est_deg - flying.theta_deg).abs().iloc[600:].max() < 1.5
    # and the filter's sigma covers its error most of the time, a sigma that is small where the rangefinder reads
    # (a filter that claimed a metre there would cover any error)
    inside = ((flying.h_est_m - flying.h_m).abs() <= 3 * flying.h_sd_m).mean()
    assert inside > 0.95
    assert ((flying.h_est_m - flying.h_m).abs() <= flying.h_sd_m).mean() > 0.6
    assert near.h_sd_m.max() < 0.1 and flying.h_sd_m.max() < 2.0


@pytest.mark.slow
def test_the_figures_show_the_estimation_errors_and_the_wind_estimate(ekf_run):
    summary = json.loads((ekf_run / "summary.json").read_text())
    names = {p.rsplit("/", 1)[-1] for p in summary["figures"]}
    assert {"estimation_errors.png", "wind_estimate.png"} <= names
    assert (ekf_run / "estimation_errors.png").stat().st_size > 10_000


@pytest.mark.slow
def test_the_written_scenario_replays_the_run_exactly(ae2ctl_cli, ekf_run, tmp_path):
    again = tmp_path / "again"
    done = ae2ctl_cli("land", "--scenario", str(ekf_run / "scenario.toml"),
                           "--no-figures", "--out", str(again))
    assert done.returncode == 0, done.stderr
    assert (again / "log.csv").read_bytes() == (ekf_run / "log.csv").read_bytes()


@pytest.mark.slow
def test_another_seed_gives_other_sensor_noise(ae2ctl_cli, ekf_run, tmp_path):
    other = tmp_path / "other"
    done = _land(ae2ctl_cli, other, "--seed", "2", "--no-figures")
    assert done.returncode in (0, 1), done.stderr
    a = pd.read_csv(ekf_run / "log.csv").h_est_m.iloc[:100]
    b = pd.read_csv(other / "log.csv").h_est_m.iloc[:100]
    assert not a.equals(b)


@pytest.mark.slow
def test_a_downburst_on_the_approach_is_estimated_as_vertical_wind_and_landed_on_the_ekf():
    """The wind table's downburst (6 m/s outflow, R 400 m, at x = -900 m) on the EKF with RTK positioning: the
    filter's vertical wind follows the downdraft (a tight prior on it, 0.1 m/s over 2 s, lagged it by ~1 m/s and then
    read an updraft that was not there, the pitch estimate 2.6-3.1 deg low, and the landing failed on sink), the
    pitch estimate stays within a degree, and the landing meets every criterion."""
    from ae2ctl.environment.wind import Downburst, WindConfig
    from ae2ctl.scenarios.landing import Scenario, run_landing
    wind = WindConfig(downburst=Downburst(x_m=-900.0, max_outflow_mps=6.0, radius_m=400.0, height_m=40.0))
    scenario = Scenario(wind=wind, estimator="ekf", sensor_file="aircraft/ae2/sensors_rtk.toml")
    run = run_landing(scenario, None, figures=False)
    assert run.summary["success"], run.summary["failure_reasons"]
    log = pd.DataFrame(run.result.log.array(), columns=run.result.log.columns)
    inside = log[(log["x_m"] > -1400.0) & (log["x_m"] < -400.0)]  # the downburst's outflow
    assert inside["wind_up_mps"].min() < -0.5  # there is a downdraft to follow
    error = inside["wind_up_est_mps"] - inside["wind_up_mps"]
    assert float((error ** 2).mean() ** 0.5) < 0.3, float((error ** 2).mean() ** 0.5)
    assert float((inside["theta_est_deg"] - inside["theta_deg"]).abs().max()) < 1.0
