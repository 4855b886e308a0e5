"""The closed forms the turbulence study holds its landings against (ae2ctl.analysis.gust_response), each checked
against a simulation of what it claims."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ae2ctl.analysis.gust_response import (contact_sink, contact_sink_cdf, heave_rate_per_s,
                                           held_attitude_climb_rate_sd, largest_climb_rate_sd)
from ae2ctl.airframe.model import load_model
from ae2ctl.environment.turbulence import DrydenTurbulence, low_altitude_scales


def test_the_held_attitude_climb_rate_is_the_dryden_w_gust_through_the_heave_lag():
    """A sampled Dryden w series (the simulation's own model, 1 m up: L_w clipped at 10 ft) through the heave mode's
    first-order lag, discretised exactly, has the standard deviation the spectrum's integral gives."""
    dt, V, Z_w = 1.0 / 120.0, 16.0, 4.6
    scales = low_altitude_scales(7.7, 1.0)
    w = DrydenTurbulence(7.7, 2.0, dt, seed=5).series(1.0, V, 120_000)[:, 2]
    a = math.exp(-Z_w * dt)
    climb = np.empty_like(w)
    y = 0.0
    for k, gust in enumerate(w.tolist()):
        y = a * y + (1.0 - a) * gust
        climb[k] = y
    expected = held_attitude_climb_rate_sd(scales.sigma_w_mps, scales.L_w_m, V, Z_w)
    assert np.std(climb[2000:]) == pytest.approx(expected, rel=0.06)
    assert np.std(w) == pytest.approx(scales.sigma_w_mps, rel=0.06)
    assert expected < 0.8 * scales.sigma_w_mps  # the lag keeps some of the gust out, not most


def test_the_held_attitude_climb_rate_goes_from_none_to_the_whole_gust_with_the_heave_rate():
    slow = held_attitude_climb_rate_sd(0.77, 3.05, 16.0, 1e-3)
    fast = held_attitude_climb_rate_sd(0.77, 3.05, 16.0, 1e4)
    assert slow < 0.02 and fast == pytest.approx(0.77, rel=0.01)


def test_the_ae2_heaves_in_about_a_fifth_of_a_second_at_its_touchdown_speed():
    Z_w = heave_rate_per_s(load_model("ae2"), 16.1, math.radians(6.0))
    assert 0.15 < 1.0 / Z_w < 0.3


@pytest.mark.parametrize("sd", [0.2, 0.5])
def test_the_first_touch_has_the_crossing_rate_weighted_sink(sd):
    """Wheels closing the last metre at a mean descent of 0.3 m/s whose rate is a Gauss-Markov process of standard
    deviation sd (correlated over 0.2 s): the sink at the first touch has Rice's mean and 95th percentile (10 %)."""
    rng = np.random.default_rng(1)
    n, dt, tau, mu = 3000, 0.002, 0.2, 0.3
    a = math.exp(-dt / tau)
    b = math.sqrt(1.0 - a * a)
    h = np.ones(n)
    v = mu + sd * rng.standard_normal(n)
    touched = np.zeros(n, dtype=bool)
    sink = np.zeros(n)
    for _ in range(int(60.0 / dt)):
        v = mu + (v - mu) * a + b * sd * rng.standard_normal(n)
        h -= v * dt
        now = (h <= 0.0) & ~touched
        sink[now] = v[now]
        touched |= now
        if touched.all():
            break
    assert touched.all()
    mean, p95 = contact_sink(mu, sd)
    assert np.mean(sink) == pytest.approx(mean, rel=0.1)
    assert np.percentile(sink, 95) == pytest.approx(p95, rel=0.1)
    assert mean > mu + 0.5 * sd  # the first touch is biased to the downward swings


def test_the_contact_sink_distribution_is_a_distribution():
    mean, p95 = contact_sink(0.3, 0.45)
    assert contact_sink_cdf(p95, 0.3, 0.45) == pytest.approx(0.95, abs=1e-6)
    assert contact_sink_cdf(0.0, 0.3, 0.45) == 0.0 and contact_sink_cdf(50.0, 0.3, 0.45) == pytest.approx(1.0)
    steady_mean, steady_p95 = contact_sink(0.3, 1e-3)
    assert steady_mean == pytest.approx(0.3, abs=0.01) and steady_p95 == pytest.approx(0.3, abs=0.01)


def test_the_largest_climb_rate_scatter_meets_the_binding_criterion_exactly():
    sd = largest_climb_rate_sd(0.3, 0.4, 0.8)
    mean, p95 = contact_sink(0.3, sd)
    assert max(mean - 0.4, p95 - 0.8) == pytest.approx(0.0, abs=1e-4)
    assert mean <= 0.4 + 1e-4 and p95 <= 0.8 + 1e-4
    assert largest_climb_rate_sd(0.5, 0.4, 0.8) == 0.0  # a steady 0.5 m/s descent already misses a 0.4 mean


def _climb_rate_near_touchdown(gain: float, seeds=range(1, 5)) -> tuple[float, float]:
    """(sd, mean contact sink) of the climb rate over the last 2 s before each touchdown of the default landing in
    light turbulence, pooled over ``seeds``, with the pitch law's ``gust_angle_gain``."""
    import ae2ctl

    rates, sinks = [], []
    for seed in seeds:
        run = ae2ctl.land(seed=seed, wind={"turbulence": "light"}, gust_angle_gain=gain)
        t_td = run.summary["touchdown_t_s"]
        log = run.to_dataframe()
        rates.append(log[(log["t_s"] > t_td - 2.0) & (log["t_s"] < t_td)]["h_dot_mps"].to_numpy())
        sinks.append(run.summary["touchdown_sink_mps"])
    return float(np.std(np.concatenate(rates))), float(np.mean(sinks))


@pytest.mark.slow
@pytest.mark.jsbsim
def test_turning_the_nose_into_the_vertical_gust_steadies_the_descent_near_the_ground():
    """The pitch law's answer to a vertical gust (LandingGains.gust_angle_gain, design note N32): over the same four
    light-turbulence landings, turning the nose down by the gust's angle of attack leaves less climb-rate scatter
    near the ground, and a slower touchdown, than the thesis's law, which holds the attitude and heaves with it."""
    thesis_sd, thesis_sink = _climb_rate_near_touchdown(0.0)
    gust_sd, gust_sink = _climb_rate_near_touchdown(1.0)
    assert gust_sd < 0.85 * thesis_sd, (gust_sd, thesis_sd)
    assert gust_sink < thesis_sink - 0.2, (gust_sink, thesis_sink)


def test_the_gust_gain_is_checked_like_every_flag(capsys, tmp_path):
    """--gust-angle-gain (scenario key gust_angle_gain) out of its range: one line naming it, before anything runs."""
    from test_cli_errors import _error
    line = _error(capsys, "land", "--gust-angle-gain", "5", "--out", str(tmp_path / "o"))
    assert "--gust-angle-gain: 5 is out of range; expected 0..2" in line and not (tmp_path / "o").exists()
