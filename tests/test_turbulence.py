"""The project's Dryden turbulence (ae2ctl.environment.turbulence) against MIL-F-8785C: the discretisation's exact
stationary statistics, then sampled series at three heights against the standard's intensities and spectra (level,
half-power frequency, slope), and in JSBSim: the gusts the airplane feels, the log's columns, the seed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, signal

from ae2ctl.environment.turbulence import (DrydenTurbulence, first_order_step, low_altitude_scales, roll_gust_sd_rps,
                                           second_order_step, spectrum)

W20_LIGHT = 15 * 0.514444
V = 16.0
SPAN = 2.0
HEIGHTS_M = (1.0, 30.0, 150.0)  # below the 10 ft clip, the glideslope, the pattern


@pytest.mark.parametrize("dt_over_T", [1e-5, 1e-3, 0.05, 1.0, 20.0])
def test_the_steps_keep_unit_variance_whatever_the_step(dt_over_T):
    a, c = first_order_step(dt_over_T)
    assert a * a + c * c == pytest.approx(1.0, abs=1e-15)
    e, g, l11, l21, l22 = second_order_step(dt_over_T)
    Phi = e * np.array([[1.0, 0.0], [g, 1.0]])
    L = np.array([[l11, 0.0], [l21, l22]])
    stationary = np.array([[1.0, 0.5], [0.5, 0.5]])
    assert np.allclose(Phi @ stationary @ Phi.T + L @ L.T, stationary, rtol=0, atol=1e-12)
    # and the output (sqrt 3 x1 + (1 - sqrt 3) x2) / sqrt 2 has unit variance
    c_out = np.array([math.sqrt(3.0), 1.0 - math.sqrt(3.0)]) / math.sqrt(2.0)
    assert c_out @ stationary @ c_out == pytest.approx(1.0, abs=1e-15)


def test_the_scales_are_mil_f_8785c_low_altitude():
    s = low_altitude_scales(W20_LIGHT, 30.0)
    h_ft = 30.0 / 0.3048
    k = 0.177 + 0.000823 * h_ft
    assert s.sigma_w_mps == pytest.approx(0.1 * W20_LIGHT)
    assert s.sigma_u_mps == pytest.approx(0.1 * W20_LIGHT / k ** 0.4) and s.sigma_v_mps == s.sigma_u_mps
    assert s.L_w_m == pytest.approx(30.0) and s.L_u_m == pytest.approx(h_ft / k ** 1.2 * 0.3048)
    assert low_altitude_scales(W20_LIGHT, 0.5) == low_altitude_scales(W20_LIGHT, 3.048)  # clipped at 10 ft


def test_the_rolling_gust_is_about_half_of_yeagers_near_the_ground_for_a_2_m_span():
    s = low_altitude_scales(W20_LIGHT, 1.0)
    sigma_p = roll_gust_sd_rps(s, SPAN)
    quad = integrate.quad(lambda w: spectrum("p", w, s, V, SPAN), 0, np.inf)[0]
    assert sigma_p ** 2 == pytest.approx(quad, rel=1e-6)
    yeager = 1.9 * s.sigma_w_mps / math.sqrt(s.L_w_m * SPAN)
    assert math.degrees(sigma_p) == pytest.approx(18.3, abs=0.3)  # the issue's ~18 deg/s, JSBSim's ~34
    assert sigma_p / yeager == pytest.approx(0.53, abs=0.02)


def _variance(component: str, s, span: float = SPAN) -> float:
    return integrate.quad(lambda w: spectrum(component, w, s, V, span), 0, np.inf, limit=400)[0]


def _series(h_m: float, dt_s: float, n: int, seed: int = 3) -> np.ndarray:
    return DrydenTurbulence(W20_LIGHT, SPAN, dt_s, seed).series(h_m, V, n)


def _half_power_rps(freq_rps: np.ndarray, psd: np.ndarray, level: float) -> float:
    """The first frequency where ``psd`` falls below half of ``level``."""
    below = np.nonzero(psd < 0.5 * level)[0]
    return float(freq_rps[below[0]])


COLUMN = {"u": 0, "v": 1, "w": 2, "p": 3, "q": 4, "r": 5}


@pytest.mark.parametrize("h_m", HEIGHTS_M)
@pytest.mark.parametrize("component", ["u", "v", "w"])
@pytest.mark.slow
def test_the_linear_gusts_follow_the_standards_spectra_at_three_heights(component, h_m):
    """6,000 correlation times L/V each (20 steps per L/V): the variance's estimate scatters by ~2 %; the
    spectrum's (Welch, 48 segments of 125 L/V) by ~15 % per bin, averaged over the band."""
    s = low_altitude_scales(W20_LIGHT, h_m)
    L = {"u": s.L_u_m, "v": s.L_v_m, "w": s.L_w_m}[component]
    T = L / V
    dt = T / 20.0
    n = 20 * 6000
    x = _series(h_m, dt, n)[:, COLUMN[component]]
    sigma2 = {"u": s.sigma_u_mps, "v": s.sigma_v_mps, "w": s.sigma_w_mps}[component] ** 2
    assert np.var(x) == pytest.approx(sigma2, rel=0.12)
    assert np.var(x) == pytest.approx(_variance(component, s), rel=0.12)
    f_hz, psd_hz = signal.welch(x, fs=1.0 / dt, nperseg=n // 48)
    omega, measured = 2 * np.pi * f_hz[1:], psd_hz[1:] / (2 * np.pi)  # one-sided, per rad/s
    expected = spectrum(component, omega, s, V, SPAN)
    band = (omega > 0.2 / T) & (omega < 5.0 / T)
    assert np.mean(measured[band] / expected[band]) == pytest.approx(1.0, abs=0.1)
    # half-power frequency: the standard's (u: V/L; v, w: 2.06 V/L) against the measured, smoothed over 5 bins
    smooth = np.convolve(measured, np.ones(5) / 5, mode="same")
    low = float(np.mean(measured[omega < 0.15 / T]))
    fine = np.linspace(0.01 / T, 20.0 / T, 20000)
    standard_half = _half_power_rps(fine, spectrum(component, fine, s, V, SPAN), float(spectrum(component, 0.0, s, V,
                                                                                                  SPAN)))
    assert standard_half * T == pytest.approx(1.0 if component == "u" else 2.058, rel=0.01)
    assert _half_power_rps(omega, smooth, low) == pytest.approx(standard_half, rel=0.25)
    # slope well above the break (the standard's -2), below a fifth of the Nyquist frequency
    high = (omega > 6.0 / T) & (omega < 0.2 * np.pi / dt)
    slope = np.polyfit(np.log(omega[high]), np.log(measured[high]), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.25)


@pytest.mark.parametrize("h_m", HEIGHTS_M)
@pytest.mark.slow
def test_the_rotational_gusts_follow_the_standards_spectra_at_three_heights(h_m):
    """At the simulation's 120 Hz: p, q and r over ~4,000 of their span's time constants 4b/(pi V)."""
    s = low_altitude_scales(W20_LIGHT, h_m)
    dt = 1.0 / 120.0
    Tb = 4.0 * SPAN / (math.pi * V)
    n = int(4000 * Tb / dt) * 4
    x = _series(h_m, dt, n, seed=5)
    for component in ("p", "q", "r"):
        column = x[:, COLUMN[component]]
        assert np.var(column) == pytest.approx(_variance(component, s), rel=0.12), component
    p = x[:, COLUMN["p"]]
    assert math.sqrt(np.var(p)) == pytest.approx(roll_gust_sd_rps(s, SPAN), rel=0.06)
    f_hz, psd_hz = signal.welch(p, fs=1.0 / dt, nperseg=n // 64)
    omega, measured = 2 * np.pi * f_hz[1:], psd_hz[1:] / (2 * np.pi)
    expected = spectrum("p", omega, s, V, SPAN)
    band = (omega > 0.2 / Tb) & (omega < 3.0 / Tb)
    assert np.mean(measured[band] / expected[band]) == pytest.approx(1.0, abs=0.1)
    high = (omega > 5.0 / Tb) & (omega < 0.1 * np.pi / dt)
    slope = np.polyfit(np.log(omega[high]), np.log(measured[high]), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.3)
    # the signs: q_g is the lagged -dw_g/dx (w down), r_g the lagged +dv_g/dx (v right); their correlation with the
    # raw sampled rates is diluted by the rates' high-frequency content (about -0.22 and +0.22 here)
    rate = lambda c: np.gradient(x[:, COLUMN[c]], dt)  # noqa: E731
    assert np.corrcoef(x[:, COLUMN["q"]], rate("w"))[0, 1] < -0.15
    assert np.corrcoef(x[:, COLUMN["r"]], rate("v"))[0, 1] > 0.15


def test_a_seed_reproduces_the_series_bit_for_bit():
    a = _series(30.0, 1 / 120, 500, seed=11)
    b = _series(30.0, 1 / 120, 500, seed=11)
    c = _series(30.0, 1 / 120, 500, seed=12)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
