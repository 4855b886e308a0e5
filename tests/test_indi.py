"""The incremental inversion (ae2ctl.control.indi) against its defining equations, on the model itself as the plant
(ae2ctl.analysis.model_plant, RK4), and against the thesis's NDI when the model is wrong.

As in test_ndi_model_plant, the plant and the controller run at 1 kHz with ideal servos, so that what is checked is
the law. INDI's error dynamics are the NDI's only as its measurement filter gets fast: the measured acceleration
is late by the filter, and the airframe's own rate damping acts through that delay (the closed loop is
omega_dot = nu + (1 - H) f(x)); with the filter at 400 rad/s the designed rate is met to 10 %.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from ae2ctl.analysis.model_plant import ModelPlant
from ae2ctl.analysis.trim import trim_model
from ae2ctl.control.filters import SecondOrderLowPass
from ae2ctl.control.indi import IndiController, IndiGains
from ae2ctl.control.ndi import NdiController, NdiGains
from ae2ctl.core.types import Inputs, State
from ae2ctl.scenarios.common import initial_from_trim

DT = 1.0 / 1000.0
GAINS = NdiGains(rate_cmd_derivative_tau_s=0.002, surface_cmd_derivative_tau_s=0.002, k_rate_integral=0.0)
FAST = IndiGains(filter_frequency_rad_s=400.0)


@pytest.fixture()
def trimmed(model):
    trim = trim_model(model, 20.0)
    ic = initial_from_trim(trim)
    s = State(x=ic.x, h=ic.h, u=20.0 * math.cos(trim.alpha), w=20.0 * math.sin(trim.alpha), theta=trim.theta,
              Vt=20.0, alpha=trim.alpha, elevator=trim.elevator)
    return trim, s


def rate_response(model, trim, s0, controller, index: int, rate_cmd_dps: float, seconds: float,
                  disturbance_Nm: tuple[float, float, float] = (0.0, 0.0, 0.0), disturbance_from_s: float = 0.0,
                  controller_model=None):
    """The rate loop alone on the model plant holding ``rate_cmd_dps`` on axis ``index``: (t s, rate error rad/s).
    ``controller_model``: the model the controller's aerodynamics are taken from (default the plant's)."""
    commands = [0.0, 0.0, 0.0]
    commands[index] = math.radians(rate_cmd_dps)
    plant = ModelPlant(model, DT, ideal_servos=True)
    plant.set_state(s0, trim.throttle * model.max_thrust_N)
    controller.reset(s0, trim.throttle)
    inner = controller_model or model
    t, err = [], []
    for _ in range(int(seconds / DT)):
        if plant.t >= disturbance_from_s:
            plant.disturbance_moment_Nm = disturbance_Nm
        s = plant.state()
        aero = inner.aero(s.Vt, s.alpha, s.beta, s.p, s.q, s.r, s.elevator, s.aileron, s.rudder, s.rho)
        controller._d_rate.reset()  # constant rate commands: their derivatives are zero
        demand, failed = controller.inner_loop(s, aero, *commands, trim.throttle * model.max_thrust_N)
        assert not failed
        t.append(s.t)
        err.append((s.p, s.q, s.r)[index] - commands[index])
        plant.step(Inputs(trim.throttle), tuple(demand))
    return np.array(t), np.array(err)


def fitted_rate(t: np.ndarray, error: np.ndarray, t0: float, t1: float) -> float:
    window = (t >= t0) & (t <= t1)
    slope, _ = np.polyfit(t[window], np.log(np.abs(error[window])), 1)
    return -slope


def test_the_filter_is_the_second_order_low_pass_and_its_derivative():
    """A unit step: y = 1 - exp(-zeta w t) (cos(wd t) + zeta w / wd sin(wd t)), y' = w^2/wd exp(-zeta w t) sin(wd t)."""
    w, zeta, dt = 40.0, 0.7071, 1.0 / 120.0
    f = SecondOrderLowPass(2, w, zeta, dt)
    f.reset((0.0, 3.0))
    wd = w * math.sqrt(1.0 - zeta * zeta)
    for k in range(1, 40):
        f((1.0, 3.0))
        t = k * dt
        decay = math.exp(-zeta * w * t)
        assert f.values[0] == pytest.approx(1.0 - decay * (math.cos(wd * t) + zeta * w / wd * math.sin(wd * t)),
                                            abs=1e-12)
        assert f.rates[0] == pytest.approx(w * w / wd * decay * math.sin(wd * t), abs=1e-10)
    assert f.values[1] == pytest.approx(3.0, abs=1e-12) and f.rates[1] == pytest.approx(0.0, abs=1e-10)


def test_the_demand_is_the_measured_deflection_plus_the_inverted_acceleration_increment(model, trimmed):
    """One step off trim, by the equations: G (delta* - delta_f) = nu - omega_dot_f + c7 arm (T - T_f) e_q."""
    trim, s0 = trimmed
    ctrl = IndiController(model, DT, GAINS)
    ctrl.reset(s0, trim.throttle)
    s = copy.copy(s0)
    s.p, s.q, s.r, s.aileron, s.rudder = 0.05, -0.02, 0.01, 0.01, -0.02
    thrust = trim.throttle * model.max_thrust_N + 3.0  # the thrust moved too: its moment's increment enters
    aero = model.aero(s.Vt, s.alpha, s.beta, s.p, s.q, s.r, s.elevator, s.aileron, s.rudder, s.rho)
    ctrl._d_rate.reset()
    demand, failed = ctrl.inner_loop(s, aero, 0.1, 0.0, 0.0, thrust)
    assert not failed
    c = model.inertia.c
    G = np.array([[c[3] * aero.dL[j] + c[4] * aero.dN[j] for j in range(3)],
                  [c[7] * aero.dM[j] for j in range(3)],
                  [c[4] * aero.dL[j] + c[9] * aero.dN[j] for j in range(3)]])
    filtered = SecondOrderLowPass(7, IndiGains().filter_frequency_rad_s, IndiGains().filter_damping, DT)
    filtered.reset((s0.p, s0.q, s0.r, s0.elevator, s0.aileron, s0.rudder, ctrl._thrust.value))
    filtered((s.p, s.q, s.r, s.elevator, s.aileron, s.rudder, thrust))
    omega_dot_f = np.array(filtered.rates[:3])
    nu = -GAINS.k_p * (np.array([s.p, s.q, s.r]) - np.array([0.1, 0.0, 0.0]))
    thrust_term = np.array([0.0, c[7] * model.thrust_offset_above_cg_m * (thrust - filtered.values[6]), 0.0])
    increment = np.array(demand) - np.array(filtered.values[3:6])
    np.testing.assert_allclose(G @ increment, nu - omega_dot_f + thrust_term, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("index", [0, 1, 2])
def test_with_a_fast_filter_the_rate_error_decays_with_the_ndi_gain(model, trimmed, index):
    trim, s0 = trimmed
    t, err = rate_response(model, trim, s0, IndiController(model, DT, GAINS, FAST), index, 5.0, 1.0)
    rate = fitted_rate(t, err, 0.1, 0.6)
    assert rate == pytest.approx(GAINS.k_p, rel=0.10), f"axis {index}: fitted {rate:.3f} 1/s, designed 5"


@pytest.mark.parametrize("index", [0, 1, 2])
@pytest.mark.slow
def test_a_step_moment_is_rejected_where_the_ndi_keeps_its_error(model, trimmed, index):
    """0.5 N m on one axis from 0.2 s, the default filter: the NDI without its integral settles at the
    disturbance's acceleration over k; INDI's peak is under a fifth of that and its error returns to zero."""
    trim, s0 = trimmed
    moment = [0.0, 0.0, 0.0]
    moment[index] = 0.5
    runs = {}
    for name, ctrl in (("ndi", NdiController(model, DT, GAINS)), ("indi", IndiController(model, DT, GAINS))):
        t, err = rate_response(model, trim, s0, ctrl, index, 0.0, 3.0, tuple(moment), 0.2)
        runs[name] = err
    ndi_settled = abs(runs["ndi"][-1])
    assert ndi_settled > math.radians(3.0)
    assert np.max(np.abs(runs["indi"])) < 0.2 * ndi_settled
    assert abs(runs["indi"][-1]) < 0.01 * ndi_settled


@pytest.mark.slow
def test_the_aerodynamic_moments_can_be_wrong_the_control_effectiveness_is_what_it_needs(model, trimmed):
    """The controller's model with its moments 30 % off (its control derivatives kept): NDI's rate error settles
    away from zero; INDI's response is the one it has with the exact model."""
    trim, s0 = trimmed

    class WrongMoments:
        def aero(self, *args, **kwargs):
            a = model.aero(*args, **kwargs)
            return a._replace(L0=1.3 * a.L0 + 0.05, M0=1.3 * a.M0 + 0.05, N0=1.3 * a.N0 + 0.05)

    _, exact = rate_response(model, trim, s0, IndiController(model, DT, GAINS), 0, 5.0, 1.5)
    _, wrong = rate_response(model, trim, s0, IndiController(model, DT, GAINS), 0, 5.0, 1.5,
                             controller_model=WrongMoments())
    np.testing.assert_array_equal(wrong, exact)
    _, ndi_wrong = rate_response(model, trim, s0, NdiController(model, DT, GAINS), 0, 5.0, 1.5,
                                 controller_model=WrongMoments())
    assert abs(ndi_wrong[-1]) > 20 * abs(exact[-1])


def test_indi_gains_are_checked():
    with pytest.raises(ValueError, match="filter_frequency_rad_s"):
        IndiGains(filter_frequency_rad_s=0.0)
    with pytest.raises(ValueError, match="filter_damping"):
        IndiGains(filter_damping=math.nan)
