"""Landing the AE-2 in JSBSim: from anywhere, on its own gear, within the criteria."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from ae2ctl.scenarios.landing import LandingCriteria, Scenario, load_criteria, load_scenario, run_landing, scenario_toml
from ae2ctl.scenarios.landing_table import TABLE_STARTS, landing_table, table_markdown

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]

SUMMARY_KEYS = ("touchdown_x_m", "touchdown_y_m", "touchdown_sink_mps", "touchdown_theta_deg", "touchdown_phi_deg",
                "touchdown_Vt_mps", "touchdown_psi_deg", "target_x_m", "target_sink_mps", "success",
                "failure_reasons")


def test_table_starts_cover_the_issue_ranges():
    x0, y0, h0, psi0, V = zip(*TABLE_STARTS)
    assert len(TABLE_STARTS) >= 12
    assert min(x0) == -3000 and max(x0) == -1500 and min(y0) == -300 and max(y0) == 300
    assert min(psi0) == -90 and max(psi0) == 90 and min(h0) == 60 and max(h0) == 150
    assert min(V) == 15 and max(V) == 22


@pytest.mark.slow
def test_every_table_start_lands_within_the_criteria(tmp_path):
    rows = landing_table(out_dir=tmp_path)
    print("\n" + table_markdown(rows, Scenario().touchdown_x_m))
    failed = [(r["x0_m"], r["y0_m"], r["h0_m"], r["psi0_deg"], r["airspeed_mps"], r["failure_reasons"])
              for r in rows if not r["success"]]
    assert not failed, failed
    c = LandingCriteria()
    for r in rows:  # the criteria, asserted here as numbers too
        assert abs(r["touchdown_x_m"] - 100.0) <= c.max_along_error_m
        assert abs(r["touchdown_y_m"]) <= c.max_cross_error_m
        assert 0.0 < r["touchdown_sink_mps"] <= c.max_sink_mps
        assert c.pitch_range_deg[0] <= r["touchdown_theta_deg"] <= c.pitch_range_deg[1]
        assert abs(r["touchdown_phi_deg"]) <= c.max_abs_bank_deg
    assert len(pd.read_csv(tmp_path / "table.csv")) == len(TABLE_STARTS)
    for i in range(1, len(TABLE_STARTS) + 1):  # the throttle off its limits outside the flare (speed managed)
        log = pd.read_csv(tmp_path / f"{i:02d}" / "log.csv")
        pinned = ((log["throttle_cmd"] <= 0.0) | (log["throttle_cmd"] >= 1.0)) & log["phase"].isin(
            ["approach", "glideslope"])
        runs = pinned.astype(int).groupby((~pinned).cumsum()).sum()
        assert runs.max() * (log["t_s"].iloc[1] - log["t_s"].iloc[0]) <= 2.0, (i, runs.max())


@pytest.mark.slow
def test_land_default_writes_everything(ae2ctl_cli, tmp_path):
    out = ae2ctl_cli("land", "--out", str(tmp_path), timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "SUCCESS" in out.stdout and "touchdown" in out.stdout
    assert len(out.stdout.splitlines()) <= 24  # one screen
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in summary
    assert summary["success"] is True and summary["failure_reasons"] == []
    log = pd.read_csv(tmp_path / "log.csv")
    for column in ("h_cmd_m", "y_cmd_m", "phase"):
        assert column in log.columns
    assert {"approach", "glideslope", "flare", "rollout"} <= set(log["phase"])
    td = log[log["phase"] == "rollout"].iloc[0]
    assert td["x_m"] == pytest.approx(summary["touchdown_x_m"], abs=0.5)
    for name in ("trajectory_3d.png", "paths.png", "flare.png", "states.png", "controls.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    # the run's scenario file flies the same landing again
    again = load_scenario(tmp_path / "scenario.toml")
    assert again == Scenario()


@pytest.mark.slow
def test_scenario_file_and_flags(tmp_path, root):
    path = tmp_path / "s.toml"
    path.write_text(scenario_toml(Scenario(x0_m=-2500.0, y0_m=-120.0, psi0_deg=40.0)))
    s = load_scenario(path, {"h0_m": 120.0})
    assert (s.x0_m, s.y0_m, s.psi0_deg, s.h0_m) == (-2500.0, -120.0, 40.0, 120.0)
    run = run_landing(s, None, figures=False)
    assert run.summary["success"], run.summary["failure_reasons"]
    assert run.result.touchdown is not None


@pytest.mark.slow
def test_criteria_from_the_scenario_file(ae2ctl_cli, tmp_path):
    path = tmp_path / "strict.toml"
    path.write_text("x0_m = -2000.0\n[criteria]\nmax_along_error_m = 20.0\npitch_range_deg = [9.0, 12.0]\n")
    out = ae2ctl_cli("land", "--scenario", str(path), "--no-figures", "--out",
                          str(tmp_path / "o"), timeout=300)
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["criteria"]["max_along_error_m"] == 20.0
    assert summary["criteria"]["pitch_range_deg"] == [9.0, 12.0]
    # guidance holds the flare's pitch within 2..8 deg (LandingGains): no touchdown can meet 9..12 deg,
    # so the file's criterion, not the default 0..8, decides, and the run says why
    assert out.returncode == 1 and summary["success"] is False
    assert any("outside 9..12 deg" in r for r in summary["failure_reasons"]), summary["failure_reasons"]
    assert load_criteria(tmp_path / "o" / "scenario.toml").pitch_range_deg == (9.0, 12.0)


@pytest.mark.parametrize("content, words", [
    ("[criteria]\nmax_sink_mps = -1\n", "criteria.max_sink_mps"),
    ("[criteria]\nwobble = 1\n", "unknown criteria wobble"),
    ("x0_m = -2000\nspeed = 3\n", "unknown keys speed"),
    ("x0_m = 'far'\n", "x0_m = 'far'"),
    ("x0_m = = 2\n", "not valid TOML"),
])
def test_bad_scenario_file(ae2ctl_cli, tmp_path, content, words):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    out = ae2ctl_cli("land", "--scenario", str(path), "--out",
                          str(tmp_path / "o"), timeout=60)
    assert out.returncode == 2 and words in out.stderr and len(out.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("args, words", [
    (("--glideslope-deg", "6"), "--glideslope-deg: 6 is out of range; expected 3..5 deg"),
    (("--touchdown-sink-mps", "1.5"), "--touchdown-sink-mps"),
    (("--touchdown-x-m", "20"), "--touchdown-x-m"),
    (("--x0-m", "-300", "--h0-m", "10"), "--h0-m 10: below the safe height of 15 m"),
    (("--airspeed-mps", "40"), "--airspeed-mps"),
    (("--h0-m", "abc"), "--h0-m"),
])
def test_bad_geometry_is_refused_before_any_simulation(ae2ctl_cli, tmp_path, args, words):
    out_dir = tmp_path / "o"
    out = ae2ctl_cli("land", *args, "--out", str(out_dir), timeout=60)
    assert out.returncode == 2 and words in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert not out_dir.exists()  # nothing ran, nothing was written


@pytest.mark.slow
def test_touchdown_is_jsbsim_weight_on_wheels(root):
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm(root=root)
    run = run_landing(Scenario(), None, fdm=fdm, figures=False)
    td = run.result.touchdown
    assert td is not None and not td.struck
    # the CG is at the wheel height above the runway when JSBSim's gear first carries weight
    assert td.state.h == pytest.approx(0.25 * math.cos(td.state.theta) + 0.10 * math.sin(td.state.theta), abs=0.02)
    log = run.result.log
    airborne = log.column("t_s") < td.state.t
    assert abs(log.column("phi_deg")[airborne]).max() < 0.05  # a straight-in approach stays wings level
    phase = log.text("phase")
    first_rollout = phase.index("rollout")
    assert log.column("t_s")[first_rollout] == pytest.approx(td.state.t)
    assert log.column("throttle")[first_rollout + 1:].max() == 0.0  # idle on the rollout


@pytest.mark.slow
def test_the_autopilot_at_a_lower_rate_holds_its_inputs_between_its_steps_and_lands():
    from dataclasses import replace
    run = run_landing(replace(Scenario(), control_rate_hz=40.0), None, figures=False)
    assert run.summary["success"], run.summary["failure_reasons"]
    p_cmd = run.result.log.column("p_cmd_dps")[:300]
    changes = np.flatnonzero(np.diff(p_cmd) != 0.0) + 1  # rows where a new command appears
    assert len(changes) > 50 and set(np.diff(changes)) == {3}  # every third JSBSim step: 40 Hz of 120 Hz
    assert run.summary["scenario"]["control_rate_hz"] == 40.0


@pytest.mark.parametrize("rate", ["50", "7", "200"])
def test_a_control_rate_that_does_not_divide_jsbsims_is_refused(ae2ctl_cli, tmp_path, rate):
    out = ae2ctl_cli("land", "--control-rate-hz", rate, "--out", str(tmp_path / "o"), timeout=60)
    assert out.returncode == 2 and "--control-rate-hz" in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
