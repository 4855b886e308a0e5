"""Path planning (4.1-4.8): the closed-form flare, its junction with the glideslope, geometry errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ae2ctl.core.errors import UserError
from ae2ctl.guidance.path import plan_landing, solve_flare


@pytest.mark.parametrize("gamma_deg, x_aim, x_td, sink, V", [
    (3.0, 60.0, 100.0, 0.3, 16.0), (4.0, 60.0, 100.0, 0.3, 16.1), (5.0, 0.0, 150.0, 0.5, 18.0),
    (4.0, -50.0, 10.0, 0.1, 14.0), (3.5, 100.0, 101.0, 0.9, 16.0),
])
def test_flare_meets_glideslope_and_touchdown_conditions(gamma_deg, x_aim, x_td, sink, V):
    path = plan_landing(-3000.0, 0.0, 100.0, gamma_deg, x_aim, x_td, sink, V)
    f = path.flare
    tan_g = math.tan(math.radians(gamma_deg))
    # (4.5)-(4.6): height and slope continuous at the junction, from both sides
    h_gs, slope_gs = (x_aim - f.xf) * tan_g, -tan_g
    h_fl = f.hc + (f.hf - f.hc)
    slope_fl = -f.kx * (f.hf - f.hc)
    assert abs(h_fl - h_gs) < 1e-9 and abs(slope_fl - slope_gs) < 1e-9
    before, after = path.height(f.xf - 1e-7), path.height(f.xf)
    assert abs(before[0] - after[0]) < 1e-9 * max(1.0, f.hf) + 1e-7 * tan_g
    assert abs(before[1] - after[1]) < 1e-9
    # (4.7): on the ground at the touchdown point; (4.8): the sink rate there at the touchdown speed
    h_td, slope_td = path.height(x_td)
    assert abs(h_td) < 1e-9
    assert -slope_td * V == pytest.approx(sink, rel=1e-9)
    assert f.hc < 0 < f.hf and f.kx > 0 and f.xf < x_td


def test_path_phases_and_approach_line():
    path = plan_landing(-2000.0, 150.0, 100.0, 4.0, 60.0, 100.0, 0.3, 16.0)
    assert path.phase(-1999.0) == "approach" and path.phase(-500.0) == "glideslope" and path.phase(50.0) == "flare"
    assert path.cross_track(-2000.0)[0] == pytest.approx(150.0)
    assert path.cross_track(path.xg)[0] == pytest.approx(0.0, abs=1e-9)
    (xc, delta, a), = path.corners()  # the level approach meets the glideslope at xg, the corner rounded over +-a
    assert xc == path.xg and a == 75.0 and delta == pytest.approx(-math.tan(math.radians(4.0)))
    assert path.height(path.xg)[0] == pytest.approx(100.0 + delta * a / 4.0)  # a parabola below the corner
    assert path.height(path.xg - a) == (100.0, 0.0)  # the straight segments are untouched outside it
    assert path.height(path.xg + a)[0] == pytest.approx((60.0 - path.xg - a) * math.tan(math.radians(4.0)))
    slopes = np.array([path.height(x)[1] for x in np.linspace(path.xg - 2 * a, path.xg + 2 * a, 20001)])
    assert np.abs(np.diff(slopes)).max() < 1e-5  # no step in the slope, so none in the pitch command
    xs = np.linspace(-2000, 100, 5000)
    heights = np.array([path.height(x)[0] for x in xs])
    assert (np.diff(heights) <= 1e-12).all()  # never climbs


@pytest.mark.parametrize("kwargs, words", [
    (dict(gamma_deg=2.0), "--glideslope-deg"),  # below 3/4 of the 3 deg floor (a tailwind flattens to 2.25)
    (dict(gamma_deg=5.5), "--glideslope-deg"),
    (dict(sink=1.2), "--touchdown-sink-mps"),  # the 4 deg glideslope sinks at 16 tan 4 = 1.12 m/s
    (dict(sink=0.0), "--touchdown-sink-mps"),
    (dict(x_td=40.0), "--touchdown-x-m"),      # short of the ground intercept at 60 m
    (dict(x0=-600.0, h0=100.0), "too high to descend"),  # no room to descend at 5 deg, level off, meet it
    (dict(h0=2.0), "--h0-m"),                  # below the flare
])
def test_geometry_errors_name_the_parameter(kwargs, words):
    args = dict(x0=-2000.0, y0=0.0, h0=100.0, gamma_deg=4.0, x_aim=60.0, x_td=100.0, sink=0.3, V=16.0)
    args.update(kwargs)
    with pytest.raises(UserError, match=words):
        plan_landing(args["x0"], args["y0"], args["h0"], args["gamma_deg"], args["x_aim"], args["x_td"],
                     args["sink"], args["V"])


def test_flare_needs_a_slower_sink_than_the_glideslope():
    with pytest.raises(UserError):
        solve_flare(math.radians(4.0), 60.0, 100.0, 16.0 * math.tan(math.radians(4.0)), 16.0)


def test_guidance_keeps_inverse_sine_arguments_in_range(model):
    from ae2ctl.core.types import State
    from ae2ctl.guidance.landing_laws import LandingGuidance

    path = plan_landing(-3000.0, 0.0, 100.0, 4.0, 60.0, 100.0, 0.3, 16.0)
    guidance = LandingGuidance(path, model, 20.0, 16.0, 1 / 120)
    for y, h, r in ((3000.0, 100.0, 0.0), (-3000.0, 100.0, 0.0), (0.0, 900.0, 0.0), (0.0, -50.0, 0.0),
                    (0.0, 100.0, 2.0)):
        s = State(x=-2500.0, y=y, h=h, u=19.97, w=1.1, r=r, theta=0.055, Vt=20.0, alpha=0.055, rho=1.225,
                  x_dot=19.97)
        sp = guidance.setpoint(s)
        assert all(math.isfinite(v) for v in (sp.psi, sp.theta, sp.phi))
        assert abs(sp.psi) <= math.pi / 2 + 0.06  # asin in [-90, 90] deg less the small by/ay angle
        assert math.radians(-10.0) - 1e-12 <= sp.theta <= math.radians(15.0) + 1e-12
        assert abs(sp.phi) <= math.radians(30.0) + 1e-12


def test_a_start_above_the_glideslope_descends_levels_off_and_meets_it():
    """x0 -1600 m, h0 100 m: level at h0 the glideslope would be met 230 m ahead; the plan descends instead."""
    path = plan_landing(-1600.0, 0.0, 100.0, 4.0, 60.0, 100.0, 0.3, 16.0)
    tan_g, tan_d = math.tan(math.radians(4.0)), math.tan(math.radians(5.0))
    assert path.xg - path.x0 > 400.0  # the alignment margin of section 4.1.1
    assert path.xg - path.xd == pytest.approx(300.0, abs=1e-6)  # level flight to slow down in
    assert path.hg == pytest.approx((path.x_aim - path.xg) * tan_g, rel=1e-12)  # on the glideslope
    a = 75.0
    assert path.height(path.x0 + a)[1] == pytest.approx(-tan_d)  # descending at 5 deg past the rounded start
    assert path.height(path.xd + a) == pytest.approx((path.hg, 0.0))  # level
    assert path.height(path.xg + a)[1] == pytest.approx(-tan_g)  # on the glideslope
    slopes = np.array([path.height(x)[1] for x in np.linspace(path.x0, path.xg + 2 * a, 40001)])
    assert np.abs(np.diff(slopes)).max() < 1e-4  # every corner rounded
    assert path.xg < path.flare.xf - 50.0


def test_at_is_the_three_queries_in_one():
    for args in ((-2000.0, 150.0, 100.0), (-3000.0, -200.0, 220.0)):
        path = plan_landing(*args, 4.0, 60.0, 100.0, 0.3, 16.0)
        for x in np.linspace(path.x0, path.x_td + 20.0, 2001):
            assert path.at(x) == (*path.cross_track(x), *path.height(x), path.phase(x))


@pytest.mark.parametrize("fraction", [0.0, -0.5, 1.5, float("nan")])
def test_a_flare_floor_ramp_outside_its_range_is_refused(model, fraction):
    from ae2ctl.guidance.landing_laws import LandingGains, LandingGuidance

    path = plan_landing(-3000.0, 0.0, 100.0, 4.0, 60.0, 100.0, 0.3, 16.0)
    with pytest.raises(UserError, match="flare_floor_ramp_fraction"):
        LandingGuidance(path, model, 20.0, 16.0, 1 / 120, LandingGains(flare_floor_ramp_fraction=fraction))
