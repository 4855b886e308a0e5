"""Wind models against their defining formulas and statistics, set in JSBSim through the environment role."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ae2ctl.airframe.model import load_model
from ae2ctl.analysis.trim import trim_jsbsim
from ae2ctl.control.ndi import NdiController
from ae2ctl.environment.wind import (Downburst, Gust, WindConfig, WindField, from_to_ned, parse_wind,
                                     shear_speed_mps)
from ae2ctl.estimation.truth import FullStatePassThrough
from ae2ctl.guidance.sequence_3211 import ManeuverGuidance, Sequence3211
from ae2ctl.scenarios.common import initial_from_trim, inputs_from_trim
from ae2ctl.sensors.truth import PerfectStateSensor
from ae2ctl.sim.fdm import Fdm
from ae2ctl.sim.loop import simulate
from ae2ctl.sim.runway import Runway

pytestmark = [pytest.mark.jsbsim]

FT = 0.3048


def _fly(wind: WindConfig, seconds: float, h_m: float = 30.0, seed: int = 1, runway: Runway | None = None,
         x0_m: float = -3000.0):
    """Trimmed level flight under the NDI holding attitude and speed, in ``wind``; returns the log."""
    fdm = Fdm(runway=runway)
    model = load_model()
    trim = trim_jsbsim(fdm, 20.0, h_m)
    field = WindField(wind, seed, fdm.runway.heading_deg)
    initial = initial_from_trim(trim, x=x0_m)
    start = fdm.initialize(initial, inputs_from_trim(trim), field.mean_wind_ned(initial.x, 0.0, initial.h))
    controller = NdiController(model, fdm.dt_s, gravity_mps2=trim.gravity_mps2)
    controller.reset(start, trim.throttle)
    guidance = ManeuverGuidance("pitch", trim.theta, start.u_air, 0.0, Sequence3211(start_s=1e9))
    result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), guidance, controller, seconds, model=model,
                      environment=field)
    assert result.success, result.failure_reasons
    return result.log


# --- mean wind and its shear (MIL-F-8785C) ------------------------------------------------------------------

def test_shear_profile_is_logarithmic_with_w20_at_20_ft():
    assert shear_speed_mps(5.0, 6.1) == pytest.approx(5.0, rel=1e-12)
    for h in (2.0, 10.0, 30.0, 100.0):
        assert shear_speed_mps(5.0, h) == pytest.approx(5.0 * math.log(h / 0.046) / math.log(6.1 / 0.046), rel=1e-12)
    assert shear_speed_mps(5.0, 0.3) == shear_speed_mps(5.0, 1.0) == pytest.approx(5.0 * math.log(1 / 0.046)
                                                                                   / math.log(6.1 / 0.046))


def test_direction_is_where_the_wind_blows_from():
    north, east = from_to_ned(5.0, 0.0)  # a north wind blows towards the south
    assert (north, east) == pytest.approx((-5.0, 0.0), abs=1e-12)
    north, east = from_to_ned(5.0, 90.0)  # an east wind blows towards the west
    assert (north, east) == pytest.approx((0.0, -5.0), abs=1e-12)


def test_jsbsim_gets_the_sheared_mean_wind_at_the_airplanes_height():
    log = _fly(WindConfig(speed_mps=6.0, from_deg=90.0), 10.0, h_m=15.0)
    h = log.column("h_m")[1:]  # the wind set before a step acts at that step: compare with the height before it
    east = log.column("wind_east_mps")[1:]
    expected = np.array([-shear_speed_mps(6.0, x) for x in log.column("h_m")[:-1]])
    assert np.abs(east - expected).max() < 1e-9
    assert np.abs(log.column("wind_north_mps")).max() < 1e-9 and h.min() > 5.0
    assert log.column("Vt_mps")[0] == pytest.approx(20.0, abs=1e-9)  # started trimmed relative to the air


# --- turbulence: the project's Dryden (default) and JSBSim's, seeded, low-altitude scales at any runway elevation -

LIGHT = WindConfig(speed_mps=0.0, turbulence="light")
LIGHT_JSBSIM = WindConfig(speed_mps=0.0, turbulence="light", turbulence_model="jsbsim")


@pytest.mark.parametrize("wind", [LIGHT, LIGHT_JSBSIM], ids=["dryden", "jsbsim"])
def test_a_seed_reproduces_the_turbulence_bit_for_bit_and_another_changes_it(wind):
    a = _fly(wind, 5.0, seed=7).column("wind_up_mps")
    b = _fly(wind, 5.0, seed=7).column("wind_up_mps")
    c = _fly(wind, 5.0, seed=8).column("wind_up_mps")
    assert np.array_equal(a, b) and np.abs(a).max() > 0.01
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("wind", [LIGHT, LIGHT_JSBSIM], ids=["dryden", "jsbsim"])
def test_the_log_holds_the_turbulence_alone_as_the_airplane_felt_it(wind):
    """turb_*: the total wind's columns less the mean wind (none here, and no gust), step for step; the rotational
    gusts in deg/s."""
    log = _fly(replace(wind, speed_mps=4.0, from_deg=60.0), 5.0, seed=3)
    h = log.column("h_m")
    for axis, sign in (("north", 1.0), ("east", 1.0)):
        mean = np.array([sign * v for v in (from_to_ned(shear_speed_mps(4.0, x), 60.0)[0 if axis == "north" else 1]
                                            for x in h)])
        turbulence = log.column(f"wind_{axis}_mps")[1:] - mean[:-1]  # the mean wind set at the step before
        assert np.abs(turbulence - log.column(f"turb_{axis}_mps")[1:]).max() < 1e-9
    assert np.abs(log.column("wind_up_mps") - log.column("turb_up_mps")).max() < 1e-12
    assert 1.0 < np.degrees(np.std(np.radians(log.column("turb_p_dps")))) < 60.0


def test_the_ae2_feels_the_rotational_gusts_through_its_aerodynamic_rates():
    """The generated aerodynamics take p-bar = b/(2V) (p_aero - p_gust); JSBSim's own turbulence is off."""
    fdm = Fdm()
    trim = trim_jsbsim(fdm, 20.0, 30.0)
    fdm.initialize(initial_from_trim(trim), inputs_from_trim(trim))
    field = WindField(LIGHT, 1)
    field.start(fdm)
    assert field.rotational_gusts_felt and fdm.exec["atmosphere/turb-type"] == 0.0
    ex = fdm.exec
    for _ in range(30):
        field.update(fdm, fdm.state())
        ex.run()
    p_g, q_g, r_g = field._written[3:]
    assert abs(p_g) > 1e-4
    ex.suspend_integration()  # a pass of every model at dt = 0: the rates stay where they were read
    ex.run()
    for name, ratio, gust in (("p", "aero/bi2vel", p_g), ("q", "aero/ci2vel", q_g), ("r", "aero/bi2vel", r_g)):
        rate = ex[f"velocities/{name}-aero-rad_sec"]
        assert ex[f"aero/ae2/{name}-bar"] == pytest.approx(ex[ratio] * (rate - gust), rel=1e-12, abs=1e-15)


def test_a_stock_aircraft_gets_the_linear_gusts_only():
    fdm = Fdm("c172p")
    ex = fdm.exec
    ex["ic/h-agl-ft"], ex["ic/vc-kts"] = 300.0, 90.0
    ex.run_ic()
    field = WindField(LIGHT, 1)
    field.start(fdm)
    assert not field.rotational_gusts_felt
    field.update(fdm, fdm.state())
    fdm.exec.run()
    assert fdm.exec["atmosphere/total-wind-down-fps"] != 0.0  # the gusts, through atmosphere/gust-*-fps


@pytest.mark.parametrize("elevation_m", [0.0, 1500.0])
@pytest.mark.slow
def test_turbulence_intensity_is_mil_f_8785c_low_altitude_at_any_runway_elevation(elevation_m):
    """sigma_w = 0.1 W20 below 1000 ft above the ground (W20 = 15 kt for light); above a 1500 m runway too.

    Eight seeded flights of 150 s, 1,200 s in all, about 800 of the vertical gust's correlation times L_w / V: the
    sds' estimates scatter by about 2.5 % (1,200 s flown at once gave 1.006-1.013 and 0.986-1.025 of the standard's
    over three seeds), so 10 % fails a 20 % error."""
    logs = [_fly(LIGHT, 150.0, h_m=30.0, seed=seed, runway=Runway(elevation_m=elevation_m)) for seed in range(1, 9)]
    column = lambda name: np.concatenate([log.column(name) for log in logs])  # noqa: E731
    w20_fps = 15 * 0.514444 / FT
    sigma_w_expected = 0.1 * w20_fps * FT
    sigma_w = float(np.sqrt(np.mean(column("wind_up_mps") ** 2)))  # the turbulence has no mean
    assert sigma_w == pytest.approx(sigma_w_expected, rel=0.1)
    h_ft = float(np.mean(column("h_m"))) / FT
    sigma_u_expected = sigma_w_expected / (0.177 + 0.000823 * h_ft) ** 0.4
    horizontal = np.hypot(column("wind_north_mps"), column("wind_east_mps"))
    sigma_h = float(np.sqrt(np.mean(horizontal ** 2) / 2.0))  # u and v share sigma_u
    assert sigma_h == pytest.approx(sigma_u_expected, rel=0.1)


# --- a 1-cosine gust triggered by the airplane's position ---------------------------------------------------

def test_a_cosine_gust_starts_where_the_airplane_passes_its_point():
    gust = Gust(start_x_m=-2900.0, rise_s=1.0, hold_s=0.5, fall_s=1.0, speed_mps=4.0, from_deg=180.0, up_mps=-1.0)
    log = _fly(WindConfig(gusts=(gust,)), 12.0)
    t, x = log.column("t_s"), log.column("x_m")
    north, up = log.column("wind_north_mps"), log.column("wind_up_mps")
    start = int(np.argmax(x >= gust.start_x_m))  # the step at which the airplane passes -2900 m
    assert np.abs(north[: start + 1]).max() < 1e-12  # nothing before
    t0 = t[start]
    for i in range(start + 1, len(t)):
        elapsed = t[i] - t0 - (t[1] - t[0])  # JSBSim starts the profile on the step after the trigger
        if 0 <= elapsed <= 1.0:
            factor = (1 - math.cos(math.pi * elapsed)) / 2
        elif elapsed <= 1.5:
            factor = 1.0
        elif elapsed <= 2.5:
            factor = (1 - math.cos(math.pi * (1 - (elapsed - 1.5)))) / 2
        else:
            factor = 0.0
        assert north[i] == pytest.approx(4.0 * factor, abs=0.02)  # from the south: towards north
        assert up[i] == pytest.approx(-1.0 * factor, abs=0.02)
    assert north.max() == pytest.approx(4.0, abs=1e-6)


# --- the downburst (Oseguera and Bowles 1988) ------------------------------------------------------------------

DB = Downburst(x_m=0.0, y_m=0.0, max_outflow_mps=12.0, radius_m=600.0, height_m=40.0)


def test_downburst_conserves_mass():
    rng = np.random.default_rng(5)
    d = 1e-3
    for _ in range(100):
        x, y, h = rng.uniform(-2000, 2000), rng.uniform(-2000, 2000), rng.uniform(5, 300)
        div = ((DB.velocity(x + d, y, h)[0] - DB.velocity(x - d, y, h)[0])
               + (DB.velocity(x, y + d, h)[1] - DB.velocity(x, y - d, h)[1])
               + (DB.velocity(x, y, h + d)[2] - DB.velocity(x, y, h - d)[2])) / (2 * d)
        assert abs(div) < 1e-6


def test_downburst_peaks_where_its_parameters_say():
    rs = np.linspace(100, 2000, 1901)
    hs = np.linspace(1, 200, 200)
    best = max((math.hypot(*DB.velocity(r, 0.0, h)[:2]), r, h) for r in rs[::10] for h in hs)
    assert best[0] == pytest.approx(12.0, rel=1e-3)
    assert best[1] == pytest.approx(1.1209 * 600.0, rel=0.02) and best[2] == pytest.approx(40.0, abs=1.5)
    assert DB.velocity(0.0, 0.0, 100.0)[2] < 0.0  # a downdraft at the centre, tending to -lambda (z* - eps) aloft
    assert DB.velocity(0.0, 0.0, 5000.0)[2] == pytest.approx(-DB.lam_per_s * (DB.z_star_m - DB.eps_m), rel=1e-9)
    assert DB.velocity(-700.0, 0.0, 40.0)[0] < 0.0  # outflow: away from the centre
    assert DB.velocity(0.0, 0.0, 0.0)[2] == 0.0  # no flow through the ground


def test_jsbsim_flies_through_the_downburst_model():
    db = Downburst(x_m=-2800.0, y_m=50.0, max_outflow_mps=6.0, radius_m=300.0, height_m=30.0)
    log = _fly(WindConfig(downburst=db), 10.0)
    x, y, h = log.column("x_m"), log.column("y_m"), log.column("h_m")
    for i in range(1, len(x), 50):  # the runway points north: its x is north, its y east
        radial_x, radial_y, up = db.velocity(x[i - 1], y[i - 1], h[i - 1])
        assert (log.column("wind_north_mps")[i], log.column("wind_east_mps")[i], log.column("wind_up_mps")[i]) == \
            pytest.approx((radial_x, radial_y, up), abs=1e-9)


# --- bad input ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("table, words", [
    ({"speed_mps": -1}, "wind.speed_mps = -1: expected 0..25"),
    ({"from_deg": 400}, "wind.from_deg = 400: expected 0..360"),
    ({"turbulence": "wild"}, "wind.turbulence = 'wild': expected one of none, light, moderate, severe"),
    ({"downburst": {"x_m": -500, "radius_m": 0}}, "wind.downburst.radius_m = 0: expected 50..5000"),
    ({"gusts": [{"start_x_m": -500, "rise_s": -1}]}, "wind.gusts[0].rise_s = -1: expected 0.05..60"),
    ({"gusts": [{"speed_mps": 3}]}, "wind.gusts[0].start_x_m is missing"),
    ({"gust": []}, "wind.gust: unknown key"),
])
def test_bad_wind_is_named_with_its_range(table, words):
    from ae2ctl.core.errors import UserError
    with pytest.raises(UserError) as info:
        parse_wind(table)
    assert words in str(info.value)


# --- a runway that does not point north, several gusts -----------------------------------------------------------

@pytest.mark.parametrize("heading_deg", [30.0, 250.0])
def test_the_wind_in_the_runway_frame_follows_the_runways_heading(heading_deg):
    """A wind from the runway's own heading is a pure headwind (-x), one from 90 deg to its right a pure wind
    from the right (-y: it blows towards the left), whatever way the runway points."""
    from ae2ctl.core.types import InitialState, Inputs
    fdm = Fdm(runway=Runway(heading_deg=heading_deg))
    for offset_deg, expected_xy in ((0.0, (-5.0, 0.0)), (90.0, (0.0, -5.0)), (180.0, (5.0, 0.0))):
        field = WindField(WindConfig(speed_mps=5.0, from_deg=(heading_deg + offset_deg) % 360.0), 1, heading_deg)
        initial = InitialState(x=-2000.0, h=6.1, Vt=20.0)
        state = fdm.initialize(initial, Inputs(0.5), field.mean_wind_ned(initial.x, initial.y, initial.h))
        assert (state.wind_x, state.wind_y) == pytest.approx(expected_xy, abs=1e-6), offset_deg


def test_a_downbursts_outflow_is_placed_and_turned_with_the_runway():
    """The downburst's centre and outflow are in the runway frame: on a runway pointing east (90 deg), the point
    700 m past the centre along the runway is 700 m east of it, and its outflow blows east."""
    field = WindField(WindConfig(downburst=DB), 1, 90.0)
    ux, uy, up = DB.velocity(700.0, 0.0, 40.0)
    assert ux > 5.0 and uy == 0.0
    n, e, d = field.mean_wind_ned(700.0, 0.0, 40.0)
    assert (n, e, d) == pytest.approx((0.0, ux, -up), abs=1e-12)
    n, e, d = field.mean_wind_ned(0.0, 700.0, 40.0)  # 700 m right of an east-pointing runway: south of the centre
    assert (n, e) == pytest.approx((-ux, 0.0), abs=1e-12)


def test_several_gusts_start_in_the_order_the_airplane_meets_them():
    """Two gusts listed in reverse order: the nearer starts first, with its own direction, and the second when the
    airplane passes its point, with its own."""
    near = Gust(start_x_m=-2950.0, rise_s=0.5, hold_s=0.5, fall_s=0.5, speed_mps=3.0, from_deg=180.0)
    far = Gust(start_x_m=-2850.0, rise_s=0.5, hold_s=0.5, fall_s=0.5, speed_mps=2.0, from_deg=90.0)
    log = _fly(WindConfig(gusts=(far, near)), 9.0)
    x, north, east = log.column("x_m"), log.column("wind_north_mps"), log.column("wind_east_mps")
    first, second = int(np.argmax(x >= near.start_x_m)), int(np.argmax(x >= far.start_x_m))
    assert 0 < first < second
    assert np.abs(east[:second + 1]).max() < 1e-12 and north[first:second].max() == pytest.approx(3.0, abs=1e-6)
    assert east[second:].min() == pytest.approx(-2.0, abs=1e-6)  # from the east: towards the west
    assert np.abs(north[second + 1 + int(0.1 / (log.column("t_s")[1] - log.column("t_s")[0])):]).max() < 1e-9
