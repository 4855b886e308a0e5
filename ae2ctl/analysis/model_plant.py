"""The aircraft model itself as a plant: flat-earth rigid-body equations 2.1-2.12, RK4.

For checking control laws against the model they invert, without JSBSim (the tests use it
to show each NDI loop's designed error dynamics). Servos (2.46) and thrust lag (2.47) are
integrated with the rigid body; ``ideal_servos`` bypasses the servos (surfaces jump to the
demanded deflection), to look at the inner loops without the actuator loop. The thrust lag
is always integrated: it is part of the airplane the controller models.
"""

from __future__ import annotations

import math

import numpy as np

from ..airframe.model import AircraftModel
from ..core.types import Inputs, State
from ..core.angles import clamp


class ModelPlant:
    """State vector [u v w p q r phi theta psi x y h  de da dr  T] (SI, rad; x fwd, y right, h up)."""

    def __init__(self, model: AircraftModel, dt_s: float, rho: float = 1.225, g: float = 9.81,
                 ideal_servos: bool = False) -> None:
        self.model, self.dt_s, self.rho, self.g, self.ideal = model, dt_s, rho, g, ideal_servos
        self.x = np.zeros(16)
        self.t = 0.0
        self._gain = model.servo_a_per_s / -model.servo_b_per_s
        # a moment the model does not know, body axes (roll, pitch, yaw), N m: what a wrong model or a gust adds
        self.disturbance_moment_Nm = (0.0, 0.0, 0.0)

    def set_state(self, s: State, thrust_N: float) -> None:
        """Start from a state (its surfaces and the thrust included)."""
        self.x[:] = [s.u, s.v, s.w, s.p, s.q, s.r, s.phi, s.theta, s.psi, s.x, s.y, s.h,
                     s.elevator, s.aileron, s.rudder, thrust_N]
        self.t = s.t

    def state(self) -> State:
        """The plant state in the controller's terms."""
        u, v, w, p, q, r, phi, theta, psi, x, y, h, de, da, dr, T = self.x
        Vt = math.sqrt(u * u + v * v + w * w)
        return State(t=self.t, x=x, y=y, h=h, u=u, v=v, w=w, p=p, q=q, r=r, phi=phi, theta=theta, psi=psi, Vt=Vt,
                     alpha=math.atan2(w, u), beta=math.asin(v / Vt), elevator=de, aileron=da, rudder=dr,
                     thrust_N=T, rho=self.rho, u_air=u, v_air=v, w_air=w)  # calm air

    def derivative(self, x: np.ndarray, inputs: Inputs) -> np.ndarray:
        """d/dt of the state vector ``x`` (the class's order, SI, rad) under ``inputs``; with ideal servos the
        surfaces do not move (:meth:`step` sets them)."""
        u, v, w, p, q, r, phi, theta, psi, _, _, _, de, da, dr, T = x
        m = self.model
        c = m.inertia.c
        mass = m.inertia.mass_kg
        Vt = math.sqrt(u * u + v * v + w * w)
        a = m.aero(Vt, math.atan2(w, u), math.asin(v / Vt), p, q, r, de, da, dr, self.rho)
        Mt = -m.thrust_offset_above_cg_m * T
        sphi, cphi, sth, cth, spsi, cpsi = (math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta),
                                            math.sin(psi), math.cos(psi))
        g = self.g
        du = r * v - q * w - g * sth + (a.X + T) / mass                     # (2.1)
        dv = p * w - r * u + g * sphi * cth + a.Y / mass                     # (2.2)
        dw = q * u - p * v + g * cphi * cth + a.Z / mass                     # (2.3)
        dL, dM, dN = self.disturbance_moment_Nm
        L, M, N = a.L + dL, a.M + dM, a.N + dN
        dp = (c[1] * r + c[2] * p) * q + c[3] * L + c[4] * N                # (2.4)
        dq = c[5] * p * r - c[6] * (p * p - r * r) + c[7] * (M + Mt)        # (2.5)
        dr_ = (c[8] * p - c[2] * r) * q + c[4] * L + c[9] * N               # (2.6)
        dphi = p + (q * sphi + r * cphi) * sth / cth                         # (2.7)
        dtheta = q * cphi - r * sphi                                         # (2.8)
        dpsi = (q * sphi + r * cphi) / cth                                   # (2.9)
        # navigation (2.10-2.12), h up
        dx = u * cth * cpsi + v * (sphi * sth * cpsi - cphi * spsi) + w * (cphi * sth * cpsi + sphi * spsi)
        dy = u * cth * spsi + v * (sphi * sth * spsi + cphi * cpsi) + w * (cphi * sth * spsi - sphi * cpsi)
        dh = u * sth - v * sphi * cth - w * cphi * cth
        if self.ideal:
            dsurf: tuple[float, ...] = (0.0, 0.0, 0.0)
        else:
            # (2.46) with the PWM whose steady deflection is the command: delta_dot = b_act (delta - command)
            b = m.servo_b_per_s
            dsurf = (b * (de - inputs.elevator), b * (da - inputs.aileron), b * (dr - inputs.rudder))
        dT = (m.max_thrust_N * min(1.0, max(0.0, inputs.throttle)) - T) / m.thrust_lag_s  # (2.47)
        return np.array([du, dv, dw, dp, dq, dr_, dphi, dtheta, dpsi, dx, dy, dh, *dsurf, dT])

    def step(self, inputs: Inputs, demand: tuple[float, float, float] | None = None) -> None:
        """Advance one step. With ideal servos, surfaces jump to ``demand`` (rad) first."""
        if self.ideal:
            lim = self.model.limits
            self.x[12:15] = [clamp(d, lo, hi) for d, (lo, hi) in
                             zip(demand or self.x[12:15], (lim.elevator_rad, lim.aileron_rad, lim.rudder_rad))]
        h = self.dt_s
        k1 = self.derivative(self.x, inputs)
        k2 = self.derivative(self.x + 0.5 * h * k1, inputs)
        k3 = self.derivative(self.x + 0.5 * h * k2, inputs)
        k4 = self.derivative(self.x + h * k3, inputs)
        self.x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        self.t += h
