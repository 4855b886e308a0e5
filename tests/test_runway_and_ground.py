"""Runway frame round trips, and the AE-2 sitting and rolling on JSBSim's ground."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ae2ctl.core.types import InitialState, Inputs
from ae2ctl.sim.fdm import Fdm
from ae2ctl.scenarios.common import initial_from_trim, inputs_from_trim
from ae2ctl.sim.runway import Runway
from ae2ctl.analysis.trim import trim_jsbsim

pytestmark = [pytest.mark.jsbsim]


@pytest.mark.parametrize("runway", [Runway(), Runway(48.1, 11.6, 500.0, 263.0), Runway(-33.9, 151.2, 3.0, 160.0)])
def test_runway_geodetic_round_trip(runway):
    rng = np.random.default_rng(7)
    for x, y, h in rng.uniform([-5000, -1000, -1], [2000, 1000, 500], (200, 3)):
        back = runway.to_runway(*runway.to_geodetic(x, y, h))
        assert back == pytest.approx((x, y, h), abs=1e-7)


def test_runway_origin_and_axes():
    rw = Runway(13.0, 77.6, 0.0, 90.0)  # runway pointing east
    lat, lon, _ = rw.to_geodetic(100.0, 0.0, 0.0)
    assert lat == pytest.approx(math.radians(13.0)) and lon > math.radians(77.6)
    lat, lon, _ = rw.to_geodetic(0.0, 100.0, 0.0)  # right of an east-pointing runway is south
    assert lat < math.radians(13.0) and lon == pytest.approx(math.radians(77.6))


def test_jsbsim_position_in_runway_frame(root):
    runway = Runway(13.0, 77.6, 20.0, 30.0)
    fdm = Fdm(root=root, runway=runway)
    trim = trim_jsbsim(fdm, 20.0, 100.0)
    start = fdm.initialize(initial_from_trim(trim, x=-1000.0, y=50.0), inputs_from_trim(trim))
    assert (start.x, start.y, start.h) == pytest.approx((-1000.0, 50.0, 100.0), abs=1e-6)
    assert start.psi == pytest.approx(0.0, abs=1e-9)
    # the runway's elevation is in the air, not in JSBSim's ground (see ae2ctl.sim.runway): at 100 m above a
    # runway 20 m up, the ISA density at 120 m
    isa_rho_120m = 1.225 * (1.0 - 2.25577e-5 * 120.0) ** 4.25588
    assert fdm["atmosphere/rho-slugs_ft3"] * 515.3788183931961 == pytest.approx(isa_rho_120m, rel=2e-4)
    for _ in range(1200):
        fdm.step()
    end = fdm.state()
    travelled = math.hypot(end.x - start.x, end.y - start.y)
    assert travelled == pytest.approx(fdm["position/distance-from-start-mag-mt"], rel=2e-3)
    assert end.x - start.x == pytest.approx(end.u * 10.0, rel=5e-3)
    assert abs(end.y - start.y) < 0.1  # along the runway axis (Earth rotation drifts it by centimetres)


def _settle_on_ground(fdm: Fdm, speed: float, seconds: float):
    fdm.initialize(InitialState(x=0.0, h=0.25, Vt=speed), Inputs())
    states, wow, struck = [], [], []
    for _ in range(int(seconds * 120)):
        fdm.step()
        states.append(fdm.state())
        contacts = fdm.contacts()
        wow.append(contacts.wheels_on_ground)
        struck.extend(contacts.struck)
    return states, wow, struck


def test_sits_on_runway_without_chatter_or_sinking(fdm):
    states, wow, struck = _settle_on_ground(fdm, 0.0, 10.0)
    h = np.array([s.h for s in states])
    assert not struck
    assert all(wow[120:]), "a wheel left the ground after the first second"
    late = h[-600:]
    assert late.max() - late.min() < 1e-4, "the airplane still moves vertically after 5 s"
    assert 0.2 < late.mean() < 0.25  # CG 0.25 m above the wheels, about 1-2 cm of compression
    assert abs(states[-1].h_dot) < 1e-3


def test_rolls_straight_and_slows_without_bouncing(fdm):
    states, wow, struck = _settle_on_ground(fdm, 10.0, 8.0)
    speed = np.array([s.u for s in states])
    assert not struck
    assert all(wow[60:]), "the airplane bounced off the runway"
    assert speed[-1] < speed[0] and (np.diff(speed[120:]) <= 1e-9).all()
    assert abs(states[-1].y) < 0.5 and abs(math.degrees(states[-1].psi)) < 2.0
    assert all(math.isfinite(s.h) for s in states)
