"""Landing in wind on the true state: air-relative speed, the crab, the kick-out, the flare solved again,
the approach from above, the throttle off its limits, and the scenario file replaying a windy run."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from ae2ctl.environment.wind import WindConfig, shear_speed_mps
from ae2ctl.guidance.landing_laws import LandingGains
from ae2ctl.scenarios.landing import LandingCriteria, Scenario, run_landing

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]


@pytest.fixture(scope="module")
def fdm_and_model(root):
    from ae2ctl.airframe.model import load_model
    from ae2ctl.sim.fdm import Fdm
    return Fdm(root=root), load_model("ae2", root)


def _land(fdm_and_model, wind: WindConfig, **kwargs):
    fdm, model = fdm_and_model
    gains = kwargs.pop("guidance_gains", LandingGains())
    return run_landing(replace(Scenario(), wind=wind, **kwargs), None, fdm=fdm, model=model, figures=False,
                       guidance_gains=gains)


@pytest.mark.slow
def test_the_speed_loop_holds_the_airspeed_in_a_headwind(fdm_and_model):
    run = _land(fdm_and_model, WindConfig(speed_mps=6.0, from_deg=0.0))
    log, s = run.result.log, run.summary
    assert s["success"], s["failure_reasons"]
    early = log.column("t_s") < 20.0  # level approach, before the speed ramp
    assert np.abs(log.column("Vt_mps")[early] - 20.0).max() < 0.3  # the airspeed, not the ground speed
    assert log.column("Vg_mps")[early].mean() < 15.0  # over the ground the headwind shows
    assert s["touchdown_Vt_mps"] == pytest.approx(s["path"]["touchdown_speed_mps"], abs=0.4)
    assert abs(s["touchdown_x_m"] - 100.0) < 2.0


@pytest.mark.slow
def test_the_flare_is_solved_again_for_the_ground_speed_the_wind_gives(fdm_and_model):
    run = _land(fdm_and_model, WindConfig(speed_mps=6.0, from_deg=0.0))
    s = run.summary
    V_td = s["path"]["touchdown_speed_mps"]
    # the along-runway wind at the wheels' touchdown height (below 1 m: the 1 m value) is W20's profile at 1 m
    expected = V_td - shear_speed_mps(6.0, 1.0)
    # (0.25 m/s: the 2 s low-pass of the seen wind lags the shear as the airplane descends through it)
    assert s["path"]["flare_ground_speed_mps"] == pytest.approx(expected, abs=0.25)
    assert s["touchdown_sink_mps"] == pytest.approx(0.3, abs=0.03)  # the sink asked for, not the airspeed's


@pytest.mark.slow
def test_an_airplane_fast_in_the_flare_still_descends_and_lands_on_target(fdm_and_model):
    """The wind table's downburst: its decreasing tailwind leaves the AE-2 ~3-4 m/s fast at idle. The flare's
    pitch floor (0 deg, the pitch criterion's bound) lets the nose down to descend: at the thesis's 2 deg it
    could not, and floated 35 m long."""
    from ae2ctl.environment.wind import Downburst
    run = _land(fdm_and_model, WindConfig(downburst=Downburst(x_m=-900.0, max_outflow_mps=6.0, radius_m=400.0,
                                                              height_m=40.0)))
    s, log = run.summary, run.result.log
    flare = np.array(log.text("phase")) == "flare"
    assert log.column("Vt_mps")[flare].max() > s["path"]["touchdown_speed_mps"] + 3.0  # fast, as the case says
    assert s["success"], s["failure_reasons"]
    assert abs(s["touchdown_x_m"] - 100.0) < 3.0


@pytest.mark.slow
def test_the_thrust_lag_lead_does_not_pass_the_turbulences_step_to_step_jitter_to_the_throttle(fdm_and_model):
    """Led through a 0.02 s derivative filter, the throttle's step-to-step changes on the glideslope in W20 =
    3 m/s of turbulence had a standard deviation of 0.032 (0.011 through 0.2 s)."""
    run = _land(fdm_and_model, WindConfig(turbulence="light", turbulence_w20_mps=3.0), seed=1)
    log = run.result.log
    on_glideslope = np.array(log.text("phase")) == "glideslope"
    throttle = log.column("throttle")[on_glideslope]
    assert np.std(np.diff(throttle)) < 0.02


@pytest.mark.slow
def test_the_airplane_crabs_into_a_crosswind_on_the_approach(fdm_and_model):
    run = _land(fdm_and_model, WindConfig(speed_mps=3.0, from_deg=90.0))
    log = run.result.log
    x, phase = log.column("x_m"), np.array(log.text("phase"))
    on_glideslope = (phase == "glideslope") & (x > -1100.0) & (x < -300.0)
    h = log.column("h_m")[on_glideslope]
    crab = np.degrees(np.arcsin([shear_speed_mps(3.0, v) for v in h] / log.column("Vt_mps")[on_glideslope]))
    assert np.abs(log.column("psi_deg")[on_glideslope] - crab).max() < 0.3  # the nose into the wind (from the right)
    assert np.abs(log.column("track_deg")[on_glideslope]).max() < 0.3  # the ground track down the runway
    assert np.abs(log.column("beta_deg")[on_glideslope]).max() < 0.3  # coordinated: no sideslip
    assert np.abs(log.column("phi_deg")[on_glideslope]).max() < 0.5  # wings level
    assert np.abs(log.column("y_m")[on_glideslope]).max() < 0.3


@pytest.mark.slow
def test_the_kick_out_takes_the_drift_below_the_limit(fdm_and_model):
    wind = WindConfig(speed_mps=3.0, from_deg=90.0)
    crabbed = _land(fdm_and_model, wind, guidance_gains=LandingGains(decrab_time_s=0.0)).summary
    kicked = _land(fdm_and_model, wind).summary
    limit = LandingCriteria().max_drift_mps
    assert abs(crabbed["touchdown_drift_mps"]) > limit and not crabbed["success"]  # landing crabbed drifts
    assert any("sideways drift" in r for r in crabbed["failure_reasons"])
    assert abs(kicked["touchdown_drift_mps"]) < 0.7 * limit and kicked["success"], kicked["failure_reasons"]
    assert abs(kicked["touchdown_crab_deg"]) < 0.6 * abs(crabbed["touchdown_crab_deg"])
    assert abs(kicked["touchdown_phi_deg"]) <= LandingCriteria().max_abs_bank_deg


@pytest.mark.slow
def test_a_start_above_the_glideslope_descends_to_it_and_lands(fdm_and_model):
    run = _land(fdm_and_model, WindConfig(), x0_m=-3000.0, h0_m=220.0, airspeed_mps=22.0)  # level: never
    s, path, log = run.summary, run.path, run.result.log
    assert s["success"], s["failure_reasons"]
    assert path.xd > path.x0 and path.xg - path.x0 > 400.0
    x, h = log.column("x_m"), log.column("h_m")
    assert path.xd - path.x0 > 1000.0
    mid = (x > path.x0 + 300.0) & (x < path.xd - 300.0)
    slope = np.polyfit(x[mid], h[mid], 1)[0]
    assert slope == pytest.approx(-(path.h0 - path.hg) / (path.xd - path.x0), rel=0.05)  # it flew the descent


@pytest.mark.slow
def test_a_strong_crosswind_is_a_recorded_failure_with_its_reason(fdm_and_model):
    run = _land(fdm_and_model, WindConfig(speed_mps=8.0, from_deg=90.0))
    s = run.summary
    assert s["success"] is False and s["failure_reasons"]
    assert any("drift" in r or "centre line" in r or "bank" in r for r in s["failure_reasons"]), s["failure_reasons"]


@pytest.mark.slow
def test_the_written_scenario_replays_a_windy_run_exactly(ae2ctl_cli, tmp_path):
    args = ["--wind-speed-mps", "4", "--wind-from-deg", "60", "--turbulence", "light", "--seed", "11",
            "--no-figures"]
    first = ae2ctl_cli("land", *args, "--out", str(tmp_path / "a"), timeout=300)
    assert first.returncode in (0, 1), first.stderr
    text = (tmp_path / "a" / "scenario.toml").read_text()
    assert "seed = 11" in text and "turbulence = 'light'" in text and "speed_mps = 4.0" in text
    again = ae2ctl_cli("land", "--scenario", str(tmp_path / "a" / "scenario.toml"),
                            "--no-figures", "--out", str(tmp_path / "b"), timeout=300)
    assert again.returncode == first.returncode, again.stderr
    a = pd.read_csv(tmp_path / "a" / "log.csv")
    b = pd.read_csv(tmp_path / "b" / "log.csv")
    assert a.shape == b.shape and a.drop(columns="phase").equals(b.drop(columns="phase"))  # bit for bit
    sa = json.loads((tmp_path / "a" / "summary.json").read_text())
    sb = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert sa["touchdown_x_m"] == sb["touchdown_x_m"]


@pytest.mark.slow
def test_gusts_and_a_downburst_in_the_scenario_file_are_flown(ae2ctl_cli, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[wind]\nspeed_mps = 2.0\nfrom_deg = 30.0\n\n[[wind.gusts]]\nstart_x_m = -900.0\nspeed_mps = 3.0\n"
                    "from_deg = 90.0\n\n[wind.downburst]\nx_m = -1500.0\nmax_outflow_mps = 3.0\nradius_m = 300.0\n")
    out = ae2ctl_cli("land", "--scenario", str(path), "--no-figures", "--out",
                          str(tmp_path / "o"), timeout=300)
    assert out.returncode in (0, 1), out.stderr
    log = pd.read_csv(tmp_path / "o" / "log.csv")
    near_gust = log[(log["x_m"] > -880) & (log["x_m"] < -860)]
    assert (near_gust["wind_east_mps"] < -1.0).any()  # the gust from the east blows west
    near_burst = log[(log["x_m"] > -1510) & (log["x_m"] < -1490)]
    assert (near_burst["wind_up_mps"] < -0.3).all()  # the downdraft at the downburst's centre
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["scenario"]["wind"]["gusts"][0]["start_x_m"] == -900.0


@pytest.mark.parametrize("args, words", [
    (("--wind-speed-mps", "-1"), "argument --wind-speed-mps: -1 is out of range; expected 0..25 m/s"),
    (("--wind-from-deg", "400"), "argument --wind-from-deg: 400 is out of range; expected 0..360 deg"),
    (("--turbulence", "wild"), "argument --turbulence: invalid choice: 'wild'"),
    (("--seed", "-3"), "argument --seed: -3 is out of range"),
])
def test_bad_wind_flags_are_one_line_before_anything_runs(ae2ctl_cli, tmp_path, args, words):
    out = ae2ctl_cli("land", *args, "--out", str(tmp_path / "o"), timeout=60)
    assert out.returncode == 2 and words in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()


def test_a_bad_wind_table_names_its_key(ae2ctl_cli, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[wind]\nspeed_mps = 3\n[[wind.gusts]]\nstart_x_m = -500\nhold_s = -2\n")
    out = ae2ctl_cli("land", "--scenario", str(path), "--out", str(tmp_path / "o"), timeout=60)
    assert out.returncode == 2 and "wind.gusts[0].hold_s = -2: expected 0..600" in out.stderr, out.stderr


@pytest.mark.slow
def test_a_reused_fdm_lands_bit_for_bit_as_a_fresh_one_in_wind_and_turbulence(root):
    """What a worker flew before does not reach a run: the initial condition is given whole (Fdm.initialize)."""
    from ae2ctl.airframe.model import load_model
    from ae2ctl.sim.fdm import Fdm

    model = load_model("ae2", root)
    scenario = replace(Scenario(), wind=WindConfig(speed_mps=5.0, from_deg=45.0, turbulence="light"))
    other = replace(Scenario(), x0_m=-1500.0, y0_m=200.0, wind=WindConfig(speed_mps=3.0, from_deg=270.0))
    reused = Fdm(root=root)
    run_landing(other, None, fdm=reused, model=model, figures=False)  # something else flown first
    again = run_landing(scenario, None, fdm=reused, model=model, figures=False).result.log
    fresh = run_landing(scenario, None, fdm=Fdm(root=root), model=model, figures=False).result.log
    for name in ("x_m", "y_m", "h_m", "theta_deg", "phi_deg", "Vt_mps"):
        assert np.array_equal(again.column(name), fresh.column(name)), name


@pytest.mark.parametrize("from_deg", [90.0, 270.0])
@pytest.mark.slow
def test_the_decrab_banks_into_the_wind_and_yaws_faster_than_a_turn_so_it_holds_a_6_mps_crosswind(fdm_and_model,
                                                                                                 from_deg):
    """A 6 m/s W20 crosswind (3.7 m/s at 1 m) lands from either side: the decrab banks into the wind all along (the
    bank that holds the track, not the coordinated turn of its yaw rate, which banked away from the wind and let
    the track turn downwind), with 30 deg/s of heading rate; held to a turn's 15 deg/s the yaw-out outlasts the
    decrab and the airplane touches down drifting."""
    wind = WindConfig(speed_mps=6.0, from_deg=from_deg)
    run = _land(fdm_and_model, wind)
    quick, log = run.summary, run.result.log
    slow = _land(fdm_and_model, wind, guidance_gains=LandingGains(decrab_heading_rate_dps=15.0)).summary
    assert quick["success"], quick["failure_reasons"]
    assert not slow["success"] and any("sideways drift" in r for r in slow["failure_reasons"])
    decrab = np.array(log.text("phase")) == "decrab"
    assert np.abs(log.column("r_cmd_dps")[decrab]).max() > 20.0  # more than a turn's bound was asked for
    into_wind = 1.0 if from_deg == 90.0 else -1.0  # from the right: the right wing low (bank positive)
    assert (into_wind * log.column("phi_cmd_deg")[decrab]).min() > 0.0


def test_a_setpoint_s_heading_rate_bound_replaces_the_controller_s(model):
    from ae2ctl.control.ndi import NdiController, NdiGains
    from ae2ctl.core.types import Setpoint, State
    ctrl = NdiController(model, 1.0 / 120.0, NdiGains())
    s = State(u=20.0, Vt=20.0, psi=math.radians(40.0))  # level, 40 deg right of the heading wanted
    assert math.degrees(ctrl.outer_loop(s, Setpoint(u=20.0))[2]) == pytest.approx(-15.0)
    assert math.degrees(ctrl.outer_loop(s, Setpoint(u=20.0, max_heading_rate=math.radians(30.0)))[2]) == \
        pytest.approx(-30.0)


def test_a_tailwind_flattens_the_glideslope_so_its_descent_through_the_air_is_the_planned_one():
    """Over the ground at V + tailwind, the flattened glideslope's air-relative descent is the scenario's; calm air and
    a headwind keep the scenario's glideslope; never below 3/4 of the scenario's (the AE-2's 4 deg to 3 deg)."""
    from ae2ctl.scenarios.landing import glideslope_in_tailwind_deg, tailwind_mps
    V = 16.0
    flat = glideslope_in_tailwind_deg(4.0, V, 2.0)
    air = math.degrees(math.atan(math.tan(math.radians(flat)) * (V + 2.0) / V))
    assert flat < 4.0 and air == pytest.approx(4.0, abs=1e-9)
    assert glideslope_in_tailwind_deg(4.0, V, 0.0) == 4.0 and glideslope_in_tailwind_deg(4.0, V, -6.0) == 4.0
    assert glideslope_in_tailwind_deg(4.0, V, 6.0) == 3.0  # 2.94 deg, held at 3/4 of 4 deg
    assert glideslope_in_tailwind_deg(3.0, 21.1, 6.0) == pytest.approx(2.34, abs=0.01)  # a stock aircraft's 3 deg
    assert glideslope_in_tailwind_deg(3.0, 21.1, 12.0) == 2.25
    assert glideslope_in_tailwind_deg(4.0, 16.4, 2.0) == pytest.approx(3.57, abs=0.02)  # docs/wind.md
    assert tailwind_mps(6.0, 180.0, 0.0) == pytest.approx(6.0) and tailwind_mps(6.0, 0.0, 0.0) == pytest.approx(-6.0)
    assert tailwind_mps(6.0, 90.0, 90.0) == pytest.approx(-6.0) and abs(tailwind_mps(6.0, 90.0, 0.0)) < 1e-12


@pytest.mark.slow
def test_a_6_mps_tailwind_lands_within_the_criteria_on_a_flattened_glideslope(fdm_and_model):
    """The approach box's worst start in wind (a 6 m/s W20 from behind, 4.6 km out and 429 m up): on the 4 deg
    glideslope it floated 15 m long; on the glideslope flattened for the tailwind it lands within the criteria."""
    fdm, model = fdm_and_model
    scenario = Scenario(x0_m=-4626.0, y0_m=-1550.0, h0_m=429.0, psi0_deg=-179.0, airspeed_mps=21.8,
                        wind=WindConfig(speed_mps=6.0, from_deg=172.0))
    run = run_landing(scenario, fdm=fdm, model=model, figures=False)
    assert run.summary["path"]["glideslope_deg"] == pytest.approx(3.0)
    assert run.summary["success"], run.summary["failure_reasons"]
    assert abs(run.summary["touchdown_x_m"] - run.summary["target_x_m"]) < 5.0
