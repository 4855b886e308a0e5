"""The approach from anywhere (ae2ctl.guidance.approach, approach_laws): the planner's closed forms and their
conditions, the path follower, and landings from starts the direct approach refuses."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ae2ctl
from ae2ctl.guidance.approach import TWO_PI, dubins_csc, plan_approach
from ae2ctl.guidance.approach_laws import PathFollower
from ae2ctl.scenarios.landing import Scenario, plan_route
from ae2ctl.scenarios.landing_table import TABLE_STARTS

pytestmark = [pytest.mark.jsbsim]


def _poses_join(segments, tol=1e-6):
    for a, b in zip(segments, segments[1:]):
        end, start = a.pose(a.length_m), b.pose(0.0)
        assert math.hypot(end[0] - start[0], end[1] - start[1]) < tol
        assert abs(math.remainder(end[2] - start[2], TWO_PI)) < 1e-9


@pytest.mark.parametrize("seed", range(40))
def test_a_dubins_path_joins_its_pieces_and_ends_on_the_fix_on_the_runway_heading(seed):
    rng = np.random.default_rng(seed)
    start = (rng.uniform(-5000, 3000), rng.uniform(-3000, 3000), rng.uniform(-math.pi, math.pi))
    R = rng.uniform(50, 250)
    segments = dubins_csc(start, (-1000.0, 0.0, 0.0), R)
    assert [s.kind for s in segments] == ["arc", "line", "arc"]
    first = segments[0].pose(0.0)
    assert math.hypot(first[0] - start[0], first[1] - start[1]) < 1e-6
    assert abs(math.remainder(first[2] - start[2], TWO_PI)) < 1e-9
    _poses_join(segments)
    end = segments[-1].pose(segments[-1].length_m)
    assert math.hypot(end[0] + 1000.0, end[1]) < 1e-6 and abs(math.remainder(end[2], TWO_PI)) < 1e-9
    length = sum(s.length_m for s in segments)
    assert length >= math.hypot(start[0] + 1000.0, start[1]) - 1e-6
    assert all(s.length_m >= -1e-9 for s in segments)
    assert all(s.length_m <= TWO_PI * R + 1e-6 for s in segments if s.kind == "arc")


def test_dubins_closed_cases():
    R = 100.0
    on_axis = dubins_csc((-3000.0, 0.0, 0.0), (-1000.0, 0.0, 0.0), R)
    assert sum(s.length_m for s in on_axis) == pytest.approx(2000.0)
    # flying the other way 2R to the right of the fix's line: one half turn to the left... of length pi R
    u_turn = dubins_csc((-1000.0, 2 * R, math.pi), (-1000.0, 0.0, 0.0), R)
    assert sum(s.length_m for s in u_turn) == pytest.approx(math.pi * R)
    # abeam the fix, flying away: the half turn and the straight back
    back = dubins_csc((-500.0, 2 * R, math.pi), (-1000.0, 0.0, 0.0), R)
    assert sum(s.length_m for s in back) == pytest.approx(500.0 + math.pi * R)


@pytest.mark.parametrize("h0, h_end", [(500.0, 60.0), (30.0, 150.0), (100.0, 100.0), (300.0, 120.0)])
def test_the_height_changes_no_steeper_than_planned_and_orbits_make_room(h0, h_end):
    tan_d, tan_c = math.tan(math.radians(4.5)), math.tan(math.radians(3.0))
    plan = plan_approach(-1500.0, 100.0, h0, 0.0, -2000.0, h_end, 120.0, tan_d, tan_c)
    d = np.linspace(0.0, plan.length_m, 4001)
    h = np.array([plan.height(v)[0] for v in d])
    slope = np.array([plan.height(v)[1] for v in d])
    assert h[0] == pytest.approx(h0) and h[-1] == pytest.approx(h_end)
    assert np.all(slope >= -tan_d - 1e-9) and np.all(slope <= tan_c + 1e-9)
    np.testing.assert_allclose(np.gradient(h, d), slope, atol=2e-3)  # the slope is the height's: continuous
    assert np.all(np.abs(np.diff(slope)) < 0.01)  # rounded corners: it never steps
    horizontal = sum(s.length_m for s in dubins_csc((-1500.0, 100.0, 0.0), (-2000.0, 0.0, 0.0), 120.0))
    needed = abs(h_end - h0) / (tan_d if h_end < h0 else tan_c)
    assert plan.length_m >= needed
    assert plan.orbits == max(0, math.ceil((needed + 2 * plan.corner_m - horizontal) / (TWO_PI * 120.0) - 1e-9))
    assert sum(s.orbit for s in plan.segments) == plan.orbits
    _poses_join(plan.segments)


def test_the_follower_finds_the_distance_flown_along_the_path_and_the_error_across_it():
    plan = plan_approach(-1500.0, 0.0, 400.0, 0.0, -2500.0, 150.0, 100.0, 0.08, 0.05)
    assert plan.orbits >= 2
    follower = PathFollower(plan)
    for d in np.arange(0.0, plan.length_m - 1.0, 5.0):
        x, y, course = plan.pose(d)
        offset = 3.0  # to the right of the path
        found, error, found_course, _orbit = follower.locate(x - offset * math.sin(course), y + offset * math.cos(course))
        assert found == pytest.approx(d, abs=0.05 + 0.05 * offset)
        assert error == pytest.approx(offset, abs=1e-6)
        assert abs(math.remainder(found_course - course, TWO_PI)) < 1e-6
    assert not follower.done
    x, y, _ = plan.pose(plan.length_m)
    follower.locate(x + 1.0, y)
    assert follower.done


def test_the_landing_tables_starts_keep_the_direct_approach():
    from ae2ctl.api import _flying
    _fdm, model = _flying("ae2")
    for start in TABLE_STARTS:
        scenario = Scenario(x0_m=start[0], y0_m=start[1], h0_m=start[2], psi0_deg=start[3], airspeed_mps=start[4])
        _path, _V_td, approach = plan_route(scenario.validated(), model, 1.2, 9.81)
        assert approach is None, start


@pytest.mark.parametrize("start", [dict(x0_m=-1600, y0_m=-60, h0_m=110, psi0_deg=-20, airspeed_mps=19),
                                   dict(x0_m=-1900, y0_m=50, h0_m=140, psi0_deg=30, airspeed_mps=20),
                                   dict(x0_m=-1700, y0_m=0, h0_m=150, psi0_deg=0, airspeed_mps=18),
                                   dict(x0_m=2000, y0_m=1500, h0_m=250, psi0_deg=135,
                                        wind={"speed_mps": 6, "from_deg": 45}),
                                   dict(x0_m=-2000, h0_m=100, psi0_deg=180)],
                         ids=["too high at 1.6 km", "too high at 1.9 km", "too high at 1.7 km", "beyond the runway",
                              "flying away"])
@pytest.mark.slow
def test_starts_the_direct_approach_refuses_land_from_anywhere(start):
    run = ae2ctl.land(**start)
    assert run.summary["approach"]["planned"] == "from anywhere"
    assert run.success, run.failure_reasons


@pytest.mark.slow
def test_an_orbit_is_flown_to_lose_height_and_the_log_says_so():
    run = ae2ctl.land(x0_m=-1500, h0_m=400, airspeed_mps=18)
    assert run.success, run.failure_reasons
    assert run.summary["approach"]["orbits"] >= 1
    log = run.to_dataframe()["phase"]
    phases = list(log[log != log.shift()])  # in the order flown, each stretch once
    assert phases[:2] == ["approach", "orbit"]
    assert phases[-5:] == ["final", "glideslope", "flare", "decrab", "rollout"]
    assert set(phases[2:-5]) <= {"approach"}


@pytest.mark.slow
def test_an_unstable_approach_goes_around_and_lands_from_anywhere():
    """A gate with no glideslope tolerance finds every approach from anywhere unstable: the first one climbs away
    on the runway heading to the final's height, plans the approach from anywhere back to the fix and lands; the
    limit of one go-around lets the second approach through the gate. The direct approach has no gate."""
    from dataclasses import replace

    from ae2ctl.guidance.landing_laws import LandingGains
    from ae2ctl.scenarios.landing import run_landing

    gains = replace(LandingGains(), gate_glideslope_deg=0.0, max_go_arounds=1)
    run = run_landing(Scenario(x0_m=-600.0, h0_m=150.0), None, figures=False, guidance_gains=gains)
    s = run.summary
    assert s["success"], s["failure_reasons"]
    assert s["go_arounds"] == 1 and "not stabilised at the 15 m gate" in s["go_around_reasons"][0]
    log = run.result.log.to_dataframe()
    phases = list(log["phase"][log["phase"] != log["phase"].shift()])
    assert phases[:4] == ["approach", "final", "glideslope", "go-around"]
    assert phases[-5:] == ["final", "glideslope", "flare", "decrab", "rollout"]
    climbing = log[log["phase"] == "go-around"]
    # it climbs to the final's height, losing < 3 m first
    assert climbing["h_m"].iloc[-1] > s["approach"]["fix_h_m"] - 1.0 > 30.0 and climbing["h_m"].min() > 12.0
    assert climbing["psi_deg"].abs().max() < 2.0  # on the runway heading
    assert s["approach"]["planned"] == "from anywhere"
    direct = run_landing(Scenario(), None, figures=False, guidance_gains=gains).summary
    assert direct["approach"]["planned"] == "direct" and direct["go_arounds"] == 0 and direct["success"]


@pytest.mark.slow
def test_a_long_landing_goes_around_and_lands_from_anywhere():
    """A 2 m/s updraft in the flare (from x = 40 m, for 4 s) floats the airplane: without the balked landing it
    touches down far beyond the criteria's 10 m window; with it (the default: still airborne 10 m past the
    touchdown point) it climbs away on the runway heading, the approach is planned again and the second one lands
    within the criteria. A landing that meets the criteria is never sent round: the same start in calm air."""
    from dataclasses import replace

    from ae2ctl.guidance.landing_laws import LandingGains
    from ae2ctl.scenarios.landing import run_landing

    updraft = {"gusts": [{"start_x_m": 40.0, "rise_s": 0.5, "hold_s": 4.0, "fall_s": 0.5, "speed_mps": 0.0,
                          "up_mps": 2.0}]}
    scenario = Scenario(x0_m=-600.0, h0_m=150.0, wind=updraft)
    never = replace(LandingGains(), long_landing_go_around_m=0.0)
    floated = run_landing(scenario, None, figures=False, guidance_gains=never).summary
    assert not floated["success"] and floated["touchdown_x_m"] - floated["target_x_m"] > 10.0
    run = run_landing(scenario, None, figures=False)
    s = run.summary
    assert s["success"], s["failure_reasons"]
    assert s["go_arounds"] == 1 and "a long landing" in s["go_around_reasons"][0]
    log = run.result.log.to_dataframe()
    phases = list(log["phase"][log["phase"] != log["phase"].shift()])
    assert phases[phases.index("go-around") - 1] in ("flare", "decrab")
    assert phases[-5:] == ["final", "glideslope", "flare", "decrab", "rollout"]
    climbing = log[log["phase"] == "go-around"]
    assert climbing["x_m"].iloc[0] > s["target_x_m"] + 10.0 and climbing["h_m"].min() > 0.5
    assert climbing["h_m"].iloc[-1] > 30.0 and climbing["psi_deg"].abs().max() < 2.0
    calm = run_landing(replace(scenario, wind=Scenario().wind), None, figures=False).summary
    assert calm["success"] and calm["go_arounds"] == 0


@pytest.mark.parametrize("flag, value, words", [
    ("--approach-bank-deg", "45", "--approach-bank-deg: 45 is out of range; expected 10..30 deg"),
    ("--final-length-m", "100", "--final-length-m: 100 is out of range; expected 300..5000 m"),
    ("--pattern-height-max-m", "5", "--pattern-height-max-m: 5 is out of range; expected 20..2000 m"),
    ("--gate-height-m", "500", "--gate-height-m: 500 is out of range; expected 0..100 m"),
])
def test_the_approachs_limits_are_checked_like_every_flag(capsys, tmp_path, flag, value, words):
    from test_cli_errors import _error
    line = _error(capsys, "land", flag, value, "--out", str(tmp_path / "o"))
    assert words in line and not (tmp_path / "o").exists()


def test_the_approachs_keys_shape_the_route():
    from ae2ctl.api import _flying
    from ae2ctl.scenarios.landing import setup_landing
    fdm, model = _flying("ae2")
    start = dict(x0_m=-1500.0, h0_m=300.0)
    wide = setup_landing(Scenario(**start), fdm, model)
    tight = setup_landing(Scenario(**start, approach_bank_deg=30.0, final_length_m=800.0,
                                   pattern_height_max_m=100.0), fdm, model)
    g, V = wide.trim.gravity_mps2, 20.0
    assert wide.approach.radius_m == pytest.approx(V * V / (g * math.tan(math.radians(20.0))))
    assert tight.approach.radius_m == pytest.approx(V * V / (g * math.tan(math.radians(30.0))))
    assert tight.path.xg - tight.path.x0 == pytest.approx(800.0) and wide.path.xg - wide.path.x0 == pytest.approx(400.0)
    assert tight.path.h0 <= 100.0 < wide.path.h0


@pytest.mark.slow
def test_a_strong_headwind_lands_within_its_time_limit():
    """8 m/s W20 from ahead (12.7 m/s at 110 m on the log profile): the limit counts the wind as a headwind."""
    run = ae2ctl.land(x0_m=-2500, h0_m=110, wind={"speed_mps": 8, "from_deg": 0})
    assert run.success, run.failure_reasons
    assert run.summary["touchdown_t_s"] < run.summary["duration_limit_s"]


@pytest.mark.slow
def test_the_ekf_flies_the_orbits_and_its_errors_stay_within_their_standard_deviations():
    """Orbits bank for minutes: on the EKF (the default sensor file) the landing from anywhere meets the criteria,
    and through the orbits each logged state's error stays within its standard deviation in the mean square
    (mean (e/sd)^2 below 3: a filter that grew overconfident in the long turn would be far beyond)."""
    run = ae2ctl.land(x0_m=-1500, h0_m=400, airspeed_mps=18, estimator="ekf")
    assert run.success, run.failure_reasons
    log = run.to_dataframe()
    orbit = log[log["phase"] == "orbit"]
    assert len(orbit) > 60 * 120  # over a minute of orbits
    for state, unit in (("x", "m"), ("y", "m"), ("h", "m"), ("phi", "deg"), ("theta", "deg"), ("psi", "deg")):
        error = orbit[f"{state}_est_{unit}"] - orbit[f"{state}_{unit}"]
        if state == "psi":
            error = (error + 180.0) % 360.0 - 180.0
        assert float(((error / orbit[f"{state}_sd_{unit}"]) ** 2).mean()) < 3.0, state


def test_the_gate_judges_the_glideslope_the_centre_line_and_the_speed():
    from ae2ctl.api import _flying
    from ae2ctl.core.types import Setpoint, State
    from ae2ctl.scenarios.landing import build_landing_loop
    fdm, model = _flying("ae2")
    guidance = build_landing_loop(Scenario(), fdm, model).guidance
    path = guidance.path
    x = -150.0
    on_slope = (path.x_aim - x) * math.tan(path.gamma) + guidance.wheel_height_m

    def judged(dh=0.0, y=0.0, du=0.0) -> str:
        return guidance._unstable(State(x=x, y=y, h=on_slope + dh, u_air=16.0 + du), Setpoint(u=16.0))

    metres_per_degree = (path.x_aim - x) * math.radians(1.0)
    assert judged() == "" and judged(dh=0.9 * metres_per_degree) == "" and judged(y=3.9) == ""
    assert judged(du=-1.9) == "" and judged(du=3.9) == ""  # fast by up to 4 m/s only floats
    assert "above the glideslope" in judged(dh=1.1 * metres_per_degree)
    assert "below the glideslope" in judged(dh=-1.1 * metres_per_degree)
    assert "4.1 m off the centre line" in judged(y=-4.1)
    assert "airspeed -2.1 m/s off its schedule" in judged(du=-2.1)
    assert "airspeed +4.1 m/s off its schedule" in judged(du=4.1)


@pytest.mark.slow
def test_the_dispersion_example_refuses_none_of_its_starts():
    """examples/dispersion.toml's 1,000 runs, each checked, trimmed and planned (nothing flown): none refused."""
    from ae2ctl.api import _flying
    from ae2ctl.batch.config import load_config
    from ae2ctl.core.paths import jsbsim_root
    from ae2ctl.scenarios.landing import setup_landing
    fdm, model = _flying("ae2")
    config = load_config(jsbsim_root() / "examples" / "dispersion.toml")
    anywhere = 0
    for run in range(config.runs):
        scenario, _drawn = config.run_scenario(run, Scenario())
        anywhere += setup_landing(scenario, fdm, model, config.criteria_object(None)).approach is not None
    assert anywhere > 100  # the starts the direct approach refused
