"""Incremental nonlinear dynamic inversion (INDI) for the inner loop: the NDI autopilot of
:mod:`~ae2ctl.control.ndi` with its rate loop replaced (Sieberling, Chu and Mulder 2010; Smeur, Chu and de Croon
2016).

The NDI's rate loop inverts the whole moment equation, so every error of the model's moments becomes a rate
error. INDI inverts only the increment: with omega_dot_f the measured angular acceleration and delta_f the
measured surface deflections (both through the same second-order low-pass, so they are delayed alike),

    delta* = delta_f + G^-1 (nu - omega_dot_f - c7 (M_thrust - M_thrust,f) e_q),
    nu = omega_dot* - K (omega - omega*)   (the NDI's error dynamics, K = diag(k_p, k_q, k_r)),

where G is the model's control effectiveness (the body angular acceleration per radian of elevator, aileron
and rudder, the same matrix the NDI inverts) and M_thrust the thrust's pitching moment, from the controller's
thrust estimate. The aerodynamic moments, the inertia coupling and any disturbance are not modelled: they
are in omega_dot_f. Only G, the thrust arm and Iyy come from the model. The rate integral of the NDI is not
used (the increment on the measured deflection integrates already). The outer loops, the speed loop and the
actuator controller are the NDI's.

Rates: ``State.p, q, r``. On the true state they are JSBSim's body rates; flown on the EKF they are the gyro's
reading less the filter's bias estimate (:class:`~ae2ctl.estimation.ekf.EkfEstimator` passes the gyro through,
not a filtered rate), and the deflections are the servo feedback (the ``servos`` reading), so the filter here is
the only one between the sensor and the law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..airframe.model import AircraftModel
from ..core.types import Aero
from ..core.types import State
from .filters import SecondOrderLowPass
from .ndi import NdiController, NdiGains, surfaces_for_accelerations


@dataclass(frozen=True)
class IndiGains:
    """The measurement filter of the incremental inversion (applied to the gyro, the surfaces and the thrust)."""

    filter_frequency_rad_s: float = 80.0  # natural frequency of the second-order low-pass
    filter_damping: float = 0.7071  # its damping ratio (Butterworth)

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"INDI gain {name} = {value!r}: expected a positive number")


class IndiController(NdiController):
    """The NDI autopilot with the incremental rate loop (module docstring). Same role, same commands."""

    def __init__(self, model: AircraftModel, dt_s: float, gains: NdiGains = NdiGains(),
                 indi: IndiGains = IndiGains(), gravity_mps2: float = 9.81) -> None:
        super().__init__(model, dt_s, gains, gravity_mps2=gravity_mps2)
        self.indi = indi
        # one filter for the rates (p, q, r), the deflections (de, da, dr) and the thrust: the same delay for all
        self._filter = SecondOrderLowPass(7, indi.filter_frequency_rad_s, indi.filter_damping, dt_s)
        self._filter_started = False

    def reset(self, state: State, throttle: float) -> None:  # noqa: D102 - see NdiController
        super().reset(state, throttle)
        self._filter.reset((state.p, state.q, state.r, state.elevator, state.aileron, state.rudder, self._thrust.value))
        self._filter_started = True

    def inner_loop(self, s: State, aero: Aero, p_cmd: float, q_cmd: float, r_cmd: float,
                   thrust_N: float) -> tuple[list[float], bool]:
        """Surface demands (de, da, dr), rad: the measured deflections plus the increment that gives the rate
        error dynamics of the NDI (module docstring). Returns the demands and whether the inversion failed (the
        previous demands are kept)."""
        g = self.gains
        p, q, r = s.p, s.q, s.r
        measured = (p, q, r, s.elevator, s.aileron, s.rudder, thrust_N)
        f = self._filter
        if not self._filter_started:
            f.reset(measured)
            self._filter_started = True
        f(measured)
        dp_f, dq_f, dr_f = f.rates[0], f.rates[1], f.rates[2]
        de_f, da_f, dr_surface_f, thrust_f = f.values[3], f.values[4], f.values[5], f.values[6]
        c7 = self._c[7]
        dp_cmd, dq_cmd, dr_cmd = self._d_rate(p_cmd, q_cmd, r_cmd)
        b1 = dp_cmd - g.k_p * (p - p_cmd) - dp_f
        b2 = dq_cmd - g.k_q * (q - q_cmd) - dq_f + c7 * self._thrust_arm * (thrust_N - thrust_f)
        b3 = dr_cmd - g.k_r * (r - r_cmd) - dr_f
        increment = surfaces_for_accelerations(aero, self._c, b1, b2, b3)
        if increment is not None:
            de, da, dr = de_f + increment[0], da_f + increment[1], dr_surface_f + increment[2]
            if math.isfinite(de) and math.isfinite(da) and math.isfinite(dr):
                return [de, da, dr], False
        return list(self._delta_cmd), True
