"""The nonlinear dynamic inversion autopilot of thesis chapter 3 (DATASHEET section 5).

Outer loop (3.10, 3.14, 3.18): phi*, theta*, psi* -> p*, q*, r* by first-order error dynamics.
Beyond the thesis: the throttle leads the first-order thrust lag (2.47) that eq. 3.30 ignores
(``NdiGains.compensate_thrust_lag``), so the speed error decays at k_u and not at
k_u/(1 - k_u tau); set it False for the law as printed.
Inner loop (3.19-3.25): p*, q*, r* -> elevator, aileron, rudder by inverting the moment
equations with the aircraft model. Beyond the thesis: the rate error's integral is added to its
error dynamics (``NdiGains.k_rate_integral``, 6 1/s^2 with k_p = k_q = k_r = 5 1/s: the rate error's
poles at -2 and -3 1/s, s^2 + k s + k_i = 0, real, fast enough for the flare's changing bias; the integral is
bounded by ``rate_integral_limit_dps``). An inversion is exact only
with the exact state and model: flown on the EKF, an angle-of-attack estimate 0.15 deg off leaves a
steady pitch-rate error that the error dynamics alone never remove (the airplane held the flare
1 deg nose-high and landed 10-23 m long); the integral takes it out. On the true state it changes
the touchdowns by millimetres. Velocity loop (3.26-3.30): u* -> throttle. Actuator
controller (3.31-3.32), for an aircraft with servos (the AE-2 family): surface demands -> the servo PWM that makes
each servo first order with k_delta, handed to JSBSim as the deflection whose steady PWM it is
(:class:`~ae2ctl.core.types.Inputs` are deflections for every aircraft; ``NdiGains.servo_inversion`` False commands
the demands themselves and leaves the servo's own lag).

The controller knows the airplane only through :class:`~ae2ctl.airframe.model.AircraftModel`.
The one integrator (the rate errors') is bounded and holds still while a demand is clipped, so it
does not wind up: a demand beyond a surface's or the throttle's
range is clipped, flagged (``Command.saturated``), and the next step starts again from the
measured state. Demands stay finite: a singular control matrix or a non-finite result keeps
the previous demand and is flagged too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..airframe.model import AircraftModel, aero_at
from ..core.angles import clamp, wrap_rad
from ..core.types import Aero, Command, Inputs, Setpoint, State
from ..core.units import R2D
from .filters import DirtyDerivative, DirtyDerivative3, FirstOrderLag


def surfaces_for_accelerations(aero: Aero, c, b1: float, b2: float, b3: float) -> list[float] | None:
    """The deflections (de, da, dr), rad, whose moments give the body angular accelerations (b1, b2, b3), rad/s^2:
    g_r^-1 b with g_r the moments' derivatives ``aero.dL, dM, dN`` through the inertia terms ``c`` (c1..c9 of
    section 2.1), by Cramer's rule. None when g_r is singular or the result is not finite."""
    _, _c1, _c2, c3, c4, _c5, _c6, c7, _c8, c9 = c
    (dL1, dL2, dL3), (dM1, dM2, dM3), (dN1, dN2, dN3) = aero.dL, aero.dM, aero.dN
    # g_r: rows are the roll, pitch, yaw accelerations per unit (de, da, dr)
    a11, a12, a13 = c3 * dL1 + c4 * dN1, c3 * dL2 + c4 * dN2, c3 * dL3 + c4 * dN3
    a21, a22, a23 = c7 * dM1, c7 * dM2, c7 * dM3
    a31, a32, a33 = c4 * dL1 + c9 * dN1, c4 * dL2 + c9 * dN2, c4 * dL3 + c9 * dN3
    det = a11 * (a22 * a33 - a23 * a32) - a12 * (a21 * a33 - a23 * a31) + a13 * (a21 * a32 - a22 * a31)
    if not abs(det) > 1e-12:
        return None
    de = (b1 * (a22 * a33 - a23 * a32) - a12 * (b2 * a33 - a23 * b3) + a13 * (b2 * a32 - a22 * b3)) / det
    da = (a11 * (b2 * a33 - a23 * b3) - b1 * (a21 * a33 - a23 * a31) + a13 * (a21 * b3 - b2 * a31)) / det
    dr = (a11 * (a22 * b3 - b2 * a32) - a12 * (a21 * b3 - b2 * a31) + b1 * (a21 * a32 - a22 * a31)) / det
    if math.isfinite(de) and math.isfinite(da) and math.isfinite(dr):
        return [de, da, dr]
    return None


@dataclass(frozen=True)
class NdiGains:
    """Gains of the error dynamics, 1/s (Table 3.1), and the derivative filters' time constants, s."""

    k_phi: float = 2.0
    k_theta: float = 2.0
    k_psi: float = 2.0
    k_p: float = 5.0
    k_q: float = 5.0
    k_r: float = 5.0
    k_u: float = 1.0
    k_delta: float = 20.0
    rate_cmd_derivative_tau_s: float = 0.05  # p*-dot, q*-dot, r*-dot from the outer loop's output
    surface_cmd_derivative_tau_s: float = 0.02  # delta*-dot for the actuator controller (3.32)
    # T*-dot for the thrust-lag compensation: in turbulence the demand (3.30) jumps every step with the gusts' drag
    # and rates, which a short filter passes to the throttle; 0.2 s, twice the AE-2's thrust lag, keeps the lead for
    # the speed ramps (the speed error decays at 0.98/s for k_u = 1)
    thrust_cmd_derivative_tau_s: float = 0.2
    compensate_thrust_lag: bool = True  # throttle leads the thrust lag (2.47); False: eq. 3.30 as printed
    max_heading_rate_dps: float = 15.0  # |psi_dot| asked of (3.18): ~ a 30 deg coordinated turn at 20 m/s
    k_rate_integral: float = 6.0  # 1/s^2: integral of the body-rate errors in (3.24); 0: the thesis's law (see above)
    rate_integral_limit_dps: float = 10.0  # bound on each integral of the rate error (rate error x time), deg
    # True: the integral holds only while a surface is clipped; False: while anything is, the throttle too. An
    # airplane descends near idle (the J3Cub glides at idle for minutes; the AE-2's glideslope throttle, 0.014,
    # touches idle with the EKF's noise most of the time): held whenever the throttle clips, the integral cannot
    # take out the rate error an estimate's bias leaves, and the airplane flies the glideslope nose-low
    integral_held_by_surfaces_only: bool = True
    # True: the actuator controller (3.31-3.32) inverts the servo (2.46) of the AE-2 family; False: the deflection
    # demands are commanded as they are (the servo's own first-order lag, -b_act = 1/tau). No effect on an aircraft
    # flown through its own FCS (JSBSim's standard commands)
    servo_inversion: bool = True

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if isinstance(value, bool) or (name == "k_rate_integral" and value == 0.0):
                continue
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"NDI gain {name} = {value}: expected a positive number")


def servo_pwm(b_act: float, a_act: float, k_delta: float, measured_deg: float, demand_deg: float,
              demand_rate_dps: float) -> float:
    """The actuator controller (3.31-3.32): the PWM command (servo units) that makes the servo
    ``delta_dot = b_act delta + a_act u`` first order with ``k_delta`` towards the demand (deg, deg/s)."""
    return (-b_act * measured_deg + demand_rate_dps - k_delta * (measured_deg - demand_deg)) / a_act


class NdiController:
    """The chapter-3 autopilot; one instance per run (it keeps the derivative filters' history)."""

    def __init__(self, model: AircraftModel, dt_s: float, gains: NdiGains = NdiGains(), gravity_mps2: float = 9.81):
        self.model, self.gains, self.dt_s, self.g = model, gains, dt_s, gravity_mps2
        inertia = model.inertia
        self._c = inertia.c
        self._mass = inertia.mass_kg
        self._lim = (model.limits.elevator_rad, model.limits.aileron_rad, model.limits.rudder_rad)
        self._throttle_lim = model.limits.throttle
        self._max_psi_rate = math.radians(gains.max_heading_rate_dps)
        tau = gains.rate_cmd_derivative_tau_s
        self._d_rate = DirtyDerivative3(tau, dt_s)
        tau = gains.surface_cmd_derivative_tau_s
        self._d_surface = DirtyDerivative3(tau, dt_s)
        self._d_single = [DirtyDerivative(tau, dt_s) for _ in range(3)]  # for actuator(), one surface at a time
        self._thrust = FirstOrderLag(model.thrust_lag_s, dt_s)
        # the model's constants the per-step path uses, read once
        self._max_thrust, self._thrust_lag_s = model.max_thrust_N, model.thrust_lag_s
        self._idle_thrust = model.idle_thrust_N
        self._thrust_range = model.max_thrust_N - model.idle_thrust_N
        # False: the deflection demands go to JSBSim as they are (an aircraft's own FCS moves its surfaces, or the
        # servo inversion is off); True: through the actuator controller (3.31-3.32)
        self._invert_servos = gains.servo_inversion and not model.standard_controls
        # steady deflection per PWM unit (eq. 2.46's DC gain) of a servo aircraft
        self._rad_per_pwm = 0.0 if model.standard_controls else -model.servo_a_per_s / model.servo_b_per_s / R2D
        self._thrust_arm = model.thrust_offset_above_cg_m
        self._d_thrust = DirtyDerivative(gains.thrust_cmd_derivative_tau_s, dt_s)
        self._a_act, self._b_act = model.servo_a_per_s, model.servo_b_per_s
        self._delta_cmd = [0.0, 0.0, 0.0]
        self._rate_integral = [0.0, 0.0, 0.0]  # integral of (rate - rate*), rad
        self._hold_on_surfaces_only = gains.integral_held_by_surfaces_only
        self._surfaces_saturated = False
        self._integral_limit = math.radians(gains.rate_integral_limit_dps)
        self._inputs = Inputs()
        self._command = Command(self._inputs)

    def reset(self, state: State, throttle: float) -> None:
        """Start from a (trimmed) state flying with ``throttle``: the thrust estimate and filters settle."""
        self._d_rate.reset()
        self._d_surface.reset()
        for f in self._d_single:
            f.reset()
        self._d_thrust.reset()
        self._thrust.value = self._idle_thrust + throttle * self._thrust_range
        self._delta_cmd = [state.elevator, state.aileron, state.rudder]
        self._rate_integral = [0.0, 0.0, 0.0]

    def outer_loop(self, s: State, sp: Setpoint) -> tuple[float, float, float]:
        """Body-rate commands p*, q*, r* (rad/s) from the attitude setpoint (3.10, 3.14, 3.18)."""
        g = self.gains
        sphi, cphi = math.sin(s.phi), math.cos(s.phi)
        ttheta, ctheta = math.tan(s.theta), math.cos(s.theta)
        q, r = s.q, s.r
        p_cmd = sp.phi_dot - g.k_phi * (s.phi - sp.phi) - (q * sphi + r * cphi) * ttheta
        q_cmd = (sp.theta_dot - g.k_theta * (s.theta - sp.theta) + r * sphi) / cphi
        psi_rate = sp.psi_dot - g.k_psi * wrap_rad(s.psi - sp.psi)  # (3.16)
        bound = sp.max_heading_rate if sp.max_heading_rate == sp.max_heading_rate else self._max_psi_rate
        if psi_rate > bound:
            psi_rate = bound
        elif psi_rate < -bound:
            psi_rate = -bound
        r_cmd = ctheta / cphi * psi_rate - q * sphi / cphi
        return p_cmd, q_cmd, r_cmd

    def inner_loop(self, s: State, aero: Aero, p_cmd: float, q_cmd: float, r_cmd: float,
                   thrust_N: float) -> tuple[list[float], bool]:
        """Surface demands (de, da, dr), rad, that give the body-rate error dynamics (3.19-3.25).

        Returns the demands and whether the inversion failed (the previous demands are kept).
        """
        g = self.gains
        _, c1, c2, c3, c4, c5, c6, c7, c8, c9 = self._c
        p, q, r = s.p, s.q, s.r
        Mt = -self._thrust_arm * thrust_N  # (2.45)
        L0, N0 = aero.L0, aero.N0
        # b_r - f_r of (3.24); the p^2 - r^2 term carries -c6 (Iyy q_dot = (Izz - Ixx) p r - Ixz (p^2 - r^2) + M,
        # the rigid body JSBSim integrates; the thesis's (3.22) prints +c6, a sign slip)
        dp_cmd, dq_cmd, dr_cmd = self._d_rate(p_cmd, q_cmd, r_cmd)
        b1 = dp_cmd - g.k_p * (p - p_cmd) - (c1 * r * q + c2 * p * q + c3 * L0 + c4 * N0)
        b2 = dq_cmd - g.k_q * (q - q_cmd) - (c5 * p * r - c6 * (p * p - r * r) + c7 * (aero.M0 + Mt))
        b3 = dr_cmd - g.k_r * (r - r_cmd) - (c8 * p * q - c2 * r * q + c4 * L0 + c9 * N0)
        ki = g.k_rate_integral
        if ki and not (self._surfaces_saturated if self._hold_on_surfaces_only else self._command.saturated):
            # the integral takes out what the model's moments miss
            I, lim, dt = self._rate_integral, self._integral_limit, self.dt_s
            i0, i1, i2 = I[0] + (p - p_cmd) * dt, I[1] + (q - q_cmd) * dt, I[2] + (r - r_cmd) * dt
            I[0] = lim if i0 > lim else -lim if i0 < -lim else i0
            I[1] = lim if i1 > lim else -lim if i1 < -lim else i1
            I[2] = lim if i2 > lim else -lim if i2 < -lim else i2
        if ki:
            I = self._rate_integral
            b1 -= ki * I[0]
            b2 -= ki * I[1]
            b3 -= ki * I[2]
        solved = surfaces_for_accelerations(aero, self._c, b1, b2, b3)  # U_a = g_r^-1 (b_r - f_r) (3.25)
        if solved is not None:
            return solved, False
        return list(self._delta_cmd), True

    def velocity_loop(self, s: State, aero: Aero, sp: Setpoint) -> float:
        """Throttle demand (unclipped) for the forward-speed error dynamics (3.26-3.30), relative to the air.

        In a steady wind the body velocity relative to the air obeys the same equation as the one over
        the ground (the wind's turn in body axes is the -omega x wind term), so (3.28) holds with
        u, v, w relative to the air: the loop holds the airspeed's body-x part, not the ground speed.
        """
        f_u = s.r * s.v_air - s.q * s.w_air - self.g * math.sin(s.theta) + aero.X / self._mass
        return ((sp.u_dot - self.gains.k_u * (s.u_air - sp.u) - f_u) * self._mass - self._idle_thrust) / \
            self._thrust_range

    def actuator(self, i: int, measured_rad: float, demand_rad: float) -> float:
        """The deflection to command (rad) for surface i (0 elevator, 1 aileron, 2 rudder): the steady deflection of
        :func:`servo_pwm`'s PWM, the demand's derivative taken here."""
        return self._rad_per_pwm * servo_pwm(self._b_act, self._a_act, self.gains.k_delta, measured_rad * R2D,
                                             demand_rad * R2D, self._d_single[i](demand_rad * R2D))

    def command(self, s: State, sp: Setpoint | None, aero: Aero | None = None) -> Command:
        """One step of the autopilot: the JSBSim inputs for state ``s`` and setpoint ``sp``.

        ``aero``: the model's aerodynamics at ``s`` when the loop has them already (else computed here).
        """
        assert sp is not None, "the NDI controller needs a setpoint"
        g = self.gains
        p_cmd, q_cmd, r_cmd = self.outer_loop(s, sp)
        if aero is None:
            aero = aero_at(self.model, s)
        demand, saturated = self.inner_loop(s, aero, p_cmd, q_cmd, r_cmd, self._thrust.value)

        throttle_demand = 0.0 if sp.throttle_idle else self.velocity_loop(s, aero, sp)
        if g.compensate_thrust_lag and not sp.throttle_idle:
            # (3.30) gives the thrust wanted now; lead it through the lag T_dot = (T* - T)/tau
            throttle_demand += self._thrust_lag_s * self._d_thrust(throttle_demand)
        lo, hi = self._throttle_lim
        throttle = clamp(throttle_demand, lo, hi) if math.isfinite(throttle_demand) else self._inputs.throttle
        if throttle != throttle_demand:
            saturated = True
        self._thrust(self._idle_thrust + throttle * self._thrust_range)

        # surface limits, then the actuator controller (3.31-3.32); the demands' derivatives in one call
        de, da, dr = demand
        (lo_e, hi_e), (lo_a, hi_a), (lo_r, hi_r) = self._lim
        ce = hi_e if de > hi_e else lo_e if de < lo_e else de
        ca = hi_a if da > hi_a else lo_a if da < lo_a else da
        cr = hi_r if dr > hi_r else lo_r if dr < lo_r else dr
        self._surfaces_saturated = ce != de or ca != da or cr != dr
        if self._surfaces_saturated:
            saturated = True
        delta_cmd = self._delta_cmd
        delta_cmd[0], delta_cmd[1], delta_cmd[2] = ce, ca, cr
        inputs = self._inputs
        inputs.throttle = throttle
        if not self._invert_servos:  # the wanted deflections themselves
            inputs.elevator, inputs.aileron, inputs.rudder = ce, ca, cr
            return self._finish(p_cmd, q_cmd, r_cmd, demand, throttle_demand, saturated)
        b, a, k, to_rad = self._b_act, self._a_act, g.k_delta, self._rad_per_pwm
        xe, xa, xr = ce * R2D, ca * R2D, cr * R2D
        de_dot, da_dot, dr_dot = self._d_surface(xe, xa, xr)
        inputs.elevator = to_rad * servo_pwm(b, a, k, s.elevator * R2D, xe, de_dot)
        inputs.aileron = to_rad * servo_pwm(b, a, k, s.aileron * R2D, xa, da_dot)
        inputs.rudder = to_rad * servo_pwm(b, a, k, s.rudder * R2D, xr, dr_dot)
        return self._finish(p_cmd, q_cmd, r_cmd, demand, throttle_demand, saturated)

    def _finish(self, p_cmd: float, q_cmd: float, r_cmd: float, demand: list[float], throttle_demand: float,
                saturated: bool) -> Command:
        cmd = self._command
        cmd.p_cmd, cmd.q_cmd, cmd.r_cmd = p_cmd, q_cmd, r_cmd
        cmd.elevator_cmd, cmd.aileron_cmd, cmd.rudder_cmd = demand
        cmd.throttle_cmd = throttle_demand
        cmd.saturated = saturated
        return cmd
