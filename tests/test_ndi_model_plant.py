"""Each NDI loop's error decays as exp(-k t) with its designed k, with the model itself as the plant.

The design is continuous-time, so the plant (ae2ctl.plant, RK4) and the controller run at 1 kHz with
a 2 ms command-derivative filter: what is checked is the control law, not the 120 Hz sampling
(the JSBSim tests at 120 Hz check the tracking the user gets). The surfaces follow their demands
at once (ideal servos) for the rate and attitude loops; the actuator loop is checked on its own.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ae2ctl.control.ndi import NdiController, NdiGains
from ae2ctl.core.types import Inputs
from ae2ctl.core.types import Setpoint
from ae2ctl.analysis.model_plant import ModelPlant
from ae2ctl.scenarios.common import initial_from_trim
from ae2ctl.core.types import State
from ae2ctl.analysis.trim import trim_model

DT = 1.0 / 1000.0
# the laws as the thesis prints them (first-order error dynamics); the rate integral is tested on its own below
GAINS = NdiGains(rate_cmd_derivative_tau_s=0.002, surface_cmd_derivative_tau_s=0.002, k_rate_integral=0.0)


def fitted_rate(t: np.ndarray, error: np.ndarray, t0: float, t1: float) -> float:
    """-slope of log|error| over [t0, t1] (least squares)."""
    window = (t >= t0) & (t <= t1)
    slope, _ = np.polyfit(t[window], np.log(np.abs(error[window])), 1)
    return -slope


@pytest.fixture()
def trimmed(model):
    trim = trim_model(model, 20.0)
    ic = initial_from_trim(trim)
    s = State(x=ic.x, h=ic.h, u=20.0 * math.cos(trim.alpha), w=20.0 * math.sin(trim.alpha), theta=trim.theta,
              Vt=20.0, alpha=trim.alpha, elevator=trim.elevator)
    return trim, s


def fly(model, trim, s0, setpoint_at, seconds, ideal=True, record=None):
    plant = ModelPlant(model, DT, ideal_servos=ideal)
    plant.set_state(s0, trim.throttle * model.max_thrust_N)
    ctrl = NdiController(model, DT, GAINS)
    ctrl.reset(s0, trim.throttle)
    out = []
    for _ in range(int(seconds / DT)):
        s = plant.state()
        sp = setpoint_at(s)
        cmd = ctrl.command(s, sp)
        out.append(record(s, sp, cmd))
        plant.step(cmd.inputs, (cmd.elevator_cmd, cmd.aileron_cmd, cmd.rudder_cmd))
    return np.array(out)


@pytest.mark.parametrize("axis, k", [("theta", 2.0), ("phi", 2.0), ("psi", 2.0)])
@pytest.mark.slow
def test_outer_loop_error_decays_with_its_gain(model, trimmed, axis, k):
    trim, s0 = trimmed
    step = math.radians(4.0)

    def setpoint(s):
        sp = Setpoint(theta=trim.theta, u=s0.u)
        setattr(sp, axis, getattr(sp, axis) + step)
        return sp

    rec = fly(model, trim, s0, setpoint, 4.0,
              record=lambda s, sp, c: (s.t, getattr(s, axis) - getattr(sp, axis)))
    rate = fitted_rate(rec[:, 0], rec[:, 1], 1.5, 3.5)  # after the inner loop's exp(-5 t) has died out
    assert rate == pytest.approx(k, rel=0.10), f"{axis}: fitted {rate:.3f} 1/s, designed {k}"


def rate_step_response(model, trim, s0, index: int, gains: NdiGains, seconds: float):
    """The inner loop alone on the model plant, asked for a constant 5 deg/s on axis ``index``:
    (times s, that axis's rate error rad/s)."""
    ctrl_rates = [0.0, 0.0, 0.0]
    ctrl_rates[index] = math.radians(5.0)
    plant = ModelPlant(model, DT, ideal_servos=True)
    plant.set_state(s0, trim.throttle * model.max_thrust_N)
    ctrl = NdiController(model, DT, gains)
    ctrl.reset(s0, trim.throttle)
    t, err = [], []
    for _ in range(int(seconds / DT)):
        s = plant.state()
        aero = model.aero(s.Vt, s.alpha, s.beta, s.p, s.q, s.r, s.elevator, s.aileron, s.rudder, s.rho)
        ctrl._d_rate.reset()  # constant rate commands: their derivatives are zero
        demand, failed = ctrl.inner_loop(s, aero, *ctrl_rates, trim.throttle * model.max_thrust_N)
        assert not failed
        t.append(s.t)
        err.append((s.p, s.q, s.r)[index] - ctrl_rates[index])
        plant.step(Inputs(trim.throttle), tuple(demand))
    return np.array(t), np.array(err)


@pytest.mark.parametrize("index, k", [(0, 5.0), (1, 5.0), (2, 5.0)])
def test_inner_loop_rate_error_decays_with_its_gain(model, trimmed, index, k):
    trim, s0 = trimmed
    t, err = rate_step_response(model, trim, s0, index, GAINS, 1.2)
    rate = fitted_rate(t, err, 0.1, 0.8)
    assert rate == pytest.approx(k, rel=0.10), f"rate {index}: fitted {rate:.3f} 1/s, designed {k}"


@pytest.mark.slow
def test_velocity_loop_error_decays_with_its_gain(model, trimmed):
    trim, s0 = trimmed
    rec = fly(model, trim, s0, lambda s: Setpoint(theta=trim.theta, u=s0.u + 1.0), 5.0,
              record=lambda s, sp, c: (s.t, s.u - sp.u))
    rate = fitted_rate(rec[:, 0], rec[:, 1], 0.5, 4.0)
    assert rate == pytest.approx(1.0, rel=0.10), f"u: fitted {rate:.3f} 1/s, designed 1"


@pytest.mark.slow
def test_without_thrust_lag_lead_the_speed_error_decays_at_k_over_1_minus_k_tau(model, trimmed):
    """The law as printed (3.30) ignores the thrust lag: the measured rate is then k_u/(1 - k_u tau)."""
    from dataclasses import replace
    trim, s0 = trimmed
    plant = ModelPlant(model, DT, ideal_servos=True)
    plant.set_state(s0, trim.throttle * model.max_thrust_N)
    ctrl = NdiController(model, DT, replace(GAINS, compensate_thrust_lag=False))
    ctrl.reset(s0, trim.throttle)
    t, err = [], []
    for _ in range(int(5.0 / DT)):
        s = plant.state()
        cmd = ctrl.command(s, Setpoint(theta=trim.theta, u=s0.u + 1.0))
        t.append(s.t)
        err.append(s.u - s0.u - 1.0)
        plant.step(cmd.inputs, (cmd.elevator_cmd, cmd.aileron_cmd, cmd.rudder_cmd))
    rate = fitted_rate(np.array(t), np.array(err), 0.5, 4.0)
    k, tau = 1.0, model.thrust_lag_s
    assert rate == pytest.approx(k / (1.0 - k * tau), rel=0.02), f"u without the lead: fitted {rate:.3f} 1/s"


def test_actuator_controller_makes_the_servo_first_order_with_k_delta(model):
    ctrl = NdiController(model, DT, GAINS)
    b, a = model.servo_b_per_s, model.servo_a_per_s
    delta, target = 0.0, math.radians(1.0)
    t, err = [], []
    sub = 10  # integrate the servo (2.46) finely between controller steps
    for k in range(int(0.4 / DT)):
        ctrl._d_single[0].reset(target * 180 / math.pi)  # a held command: zero derivative
        u = ctrl.actuator(0, delta, target) * (180 / math.pi) * (-b / a)  # the PWM of the commanded deflection
        t.append(k * DT)
        err.append(delta - target)
        for _ in range(sub):
            delta_deg = delta * 180 / math.pi
            delta_deg += DT / sub * (b * delta_deg + a * u)
            delta = delta_deg * math.pi / 180
    rate = fitted_rate(np.array(t), np.array(err), 0.02, 0.3)
    assert rate == pytest.approx(20.0, rel=0.10), f"servo: fitted {rate:.3f} 1/s, designed k_delta = 20"
    # Fig. 3.4: a 1 deg command reaches about 0.99 deg at 0.22 s
    assert 1.0 + np.interp(0.22, t, err) / target == pytest.approx(0.9931, abs=0.01)


@pytest.mark.parametrize("index", [0, 1, 2])
@pytest.mark.slow
def test_with_the_rate_integral_the_error_follows_its_second_order_dynamics(model, trimmed, index):
    """e'' + k e' + k_i e = 0 with e(0) = e0, e'(0) = -k e0 (the integral starts at zero), to 3 % of e0."""
    trim, s0 = trimmed
    k, ki = 5.0, 2.0
    t, err = rate_step_response(model, trim, s0, index, replace(GAINS, k_rate_integral=ki), 3.0)
    r1, r2 = np.roots([1.0, k, ki])
    e0 = err[0]
    # e = A exp(r1 t) + B exp(r2 t), A + B = e0, A r1 + B r2 = -k e0
    B = (-k * e0 - r1 * e0) / (r2 - r1)
    A = e0 - B
    assert np.max(np.abs(err - (A * np.exp(r1 * t) + B * np.exp(r2 * t)))) < 0.03 * abs(e0)


def test_the_rate_integral_is_bounded_and_holds_while_a_demand_is_clipped(model, trimmed):
    trim, s0 = trimmed
    ctrl = NdiController(model, DT, replace(GAINS, k_rate_integral=2.0, rate_integral_limit_dps=1.0))
    ctrl.reset(s0, trim.throttle)
    aero = model.aero(s0.Vt, s0.alpha, s0.beta, s0.p, s0.q, s0.r, s0.elevator, s0.aileron, s0.rudder, s0.rho)
    for _ in range(5000):  # a 1 rad/s pitch-rate error held for 5 s: far beyond the bound
        ctrl.inner_loop(s0, aero, 0.0, -1.0, 0.0, trim.throttle * model.max_thrust_N)
    assert ctrl._rate_integral[1] == pytest.approx(math.radians(1.0))
    ctrl._command.saturated = True  # the throttle clipped at idle (a glide): the rate loop is not, the integral moves
    moving = list(ctrl._rate_integral)
    ctrl.inner_loop(s0, aero, 0.0, 1.0, 0.0, trim.throttle * model.max_thrust_N)
    assert ctrl._rate_integral[1] < moving[1]
    ctrl._surfaces_saturated = True
    held = list(ctrl._rate_integral)
    with_integral, _ = ctrl.inner_loop(s0, aero, 0.0, 1.0, 0.0, trim.throttle * model.max_thrust_N)
    assert ctrl._rate_integral == held  # a surface clipped last step: the integral does not move
    ctrl._rate_integral = [0.0, 0.0, 0.0]
    without, _ = ctrl.inner_loop(s0, aero, 0.0, 1.0, 0.0, trim.throttle * model.max_thrust_N)
    assert with_integral[0] != without[0]  # but it still acts
