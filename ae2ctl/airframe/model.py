"""The aircraft-model interface that trim, control and guidance use, and its first implementation.

Everything here is SI: speeds m/s, angles and deflections rad, rates rad/s, forces N,
moments N m, body axes (x forward, y right, z down), moments about the CG.
Nothing outside ``ae2ctl.airframe`` names a particular airplane: it asks for an
:class:`AircraftModel` (see :func:`load_model`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from .data import AircraftData, data_file, load_aircraft_data
from .polynomials import REQUIRED_COEFFICIENTS, compile_coefficients
from ..core.types import Aero, ArrayLike, State
from ..core.units import R2D

_R2D = R2D
_new_aero = tuple.__new__


@dataclass(frozen=True)
class Inertia:
    """Mass properties about the CG, body axes: kg and kg m^2; Ixz = integral of x z dm."""

    mass_kg: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float

    @property
    def c(self) -> tuple[float, ...]:
        """The inertia combinations c1..c9 of section 2.1 (index 0 unused)."""
        Ixx, Iyy, Izz, Ixz = self.Ixx, self.Iyy, self.Izz, self.Ixz
        gamma = Ixx * Izz - Ixz * Ixz
        return (
            0.0,
            ((Iyy - Izz) * Izz - Ixz * Ixz) / gamma,
            (Ixx - Iyy + Izz) * Ixz / gamma,
            Izz / gamma,
            Ixz / gamma,
            (Izz - Ixx) / Iyy,
            Ixz / Iyy,
            1.0 / Iyy,
            (Ixx * (Ixx - Iyy) + Ixz * Ixz) / gamma,
            Ixx / gamma,
        )


@dataclass(frozen=True)
class Limits:
    """Control limits: deflections rad (min, max) for elevator, aileron, rudder; throttle 0..1."""

    elevator_rad: tuple[float, float]
    aileron_rad: tuple[float, float]
    rudder_rad: tuple[float, float]
    throttle: tuple[float, float] = (0.0, 1.0)


@runtime_checkable
class AircraftModel(Protocol):
    """What trim, control and guidance may know about an airplane.

    Servo: ``delta_dot = servo_b_per_s*delta + servo_a_per_s*u`` (eq. 2.46, delta in deg, u PWM), when
    ``standard_controls`` is False; when True the airplane takes JSBSim's standard commands -1..1 and
    ``command_of(i, deflection_rad)`` gives the command of a deflection (no servo model).
    Thrust: ``idle_thrust_N + (max_thrust_N - idle_thrust_N) * throttle`` in steady flight, reached through a
    first-order lag of ``thrust_lag_s`` from the throttle command (eq. 2.47).
    Ground effect (optional): a model may define ``ground_effect(h_m, alpha_rad) -> (delta_CL, delta_CD)``, the
    increments of its lift and drag coefficients with the CG ``h_m`` above the ground; :func:`aero_at` applies
    them (:func:`in_ground_effect`).
    """

    name: str
    standard_controls: bool
    idle_thrust_N: float
    inertia: Inertia
    span_m: float
    chord_m: float
    wing_area_m2: float
    max_thrust_N: float
    thrust_offset_above_cg_m: float
    limits: Limits
    alpha_range_rad: tuple[float, float]
    thrust_lag_s: float
    servo_a_per_s: float
    servo_b_per_s: float

    def aero(self, Vt: ArrayLike, alpha: ArrayLike, beta: ArrayLike, p: ArrayLike, q: ArrayLike,
             r: ArrayLike, de: ArrayLike, da: ArrayLike, dr: ArrayLike, rho: ArrayLike,
             thrust_N: ArrayLike = 0.0) -> Aero:
        """Aerodynamic forces and moments (see :class:`Aero`); floats or numpy arrays. ``thrust_N``: the
        propeller's thrust now, for a model whose surfaces sit in its slipstream (others ignore it)."""
        ...

    def thrust(self, throttle: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
        """Steady thrust force along body x (N) and its pitching moment about the CG (N m)."""
        ...

    def wheel_height_m(self, theta: float) -> float:
        """Height of the CG above the ground when the lowest wheel touches it, wings level at pitch theta."""
        ...


def aero_at(model: AircraftModel, s: State) -> Aero:
    """The model's aerodynamics at state ``s``: its airspeed, incidences, body rates, surface positions, air
    density and thrust (SI, rad), in ground effect at the CG's height ``s.h`` when the model has one
    (:func:`in_ground_effect`)."""
    aero = model.aero(s.Vt, s.alpha, s.beta, s.p, s.q, s.r, s.elevator, s.aileron, s.rudder, s.rho, s.thrust_N)
    ground_effect = getattr(model, "ground_effect", None)
    if ground_effect is None:
        return aero
    return in_ground_effect(aero, s.alpha, 0.5 * s.rho * s.Vt * s.Vt * model.wing_area_m2,
                            *ground_effect(s.h, s.alpha))


def in_ground_effect(aero: Aero, alpha_rad: float, qS_N: float, delta_CL: float, delta_CD: float) -> Aero:
    """``aero`` with ``qS_N`` (dynamic pressure times wing area, N) times ``delta_CL`` more lift and ``delta_CD``
    more drag (wind axes at ``alpha_rad``, turned back to the body's x and z), the increments an optional
    ``ground_effect(h_m, alpha_rad) -> (delta_CL, delta_CD)`` of the model gives at the CG's height above the
    ground (0, 0 out of it); the side force and the moments unchanged."""
    if delta_CL == 0.0 and delta_CD == 0.0:
        return aero
    ca, sa = math.cos(alpha_rad), math.sin(alpha_rad)
    dL, dD = qS_N * delta_CL, qS_N * delta_CD
    return _new_aero(Aero, (aero[0] + dL * sa - dD * ca, aero[1], aero[2] - dL * ca - dD * sa, *aero[3:]))


class PolynomialAircraft:
    """The polynomial aerodynamic model of an aircraft data file (thesis eqs. 2.13-2.45)."""

    standard_controls = False  # flown through its PWM servos (eq. 2.46), not JSBSim's fcs/*-cmd-norm
    idle_thrust_N = 0.0  # thrust is max_thrust_N x throttle (2.44)

    def __init__(self, data: AircraftData) -> None:
        self.data = data
        self.name = data.name
        self.inertia = Inertia(data.mass_kg, data.Ixx_kgm2, data.Iyy_kgm2, data.Izz_kgm2, data.Ixz_kgm2)
        self.span_m, self.chord_m, self.wing_area_m2 = data.span_m, data.chord_m, data.wing_area_m2
        self.max_thrust_N = data.max_thrust_N
        self.thrust_offset_above_cg_m = data.thrust_offset_above_cg_m
        self.thrust_lag_s = data.thrust_lag_s
        self.servo_a_per_s, self.servo_b_per_s = data.servo_a_per_s, data.servo_b_per_s
        s = data.surfaces
        self.limits = Limits(
            tuple(math.radians(v) for v in (s["elevator"].min_deg, s["elevator"].max_deg)),  # type: ignore[arg-type]
            tuple(math.radians(v) for v in (s["aileron"].min_deg, s["aileron"].max_deg)),  # type: ignore[arg-type]
            tuple(math.radians(v) for v in (s["rudder"].min_deg, s["rudder"].max_deg)),  # type: ignore[arg-type]
        )
        self.alpha_range_rad = (math.radians(data.alpha_min_deg), math.radians(data.alpha_max_deg))
        self._coefficients = compile_coefficients(dict(data.coefficients))
        self._coefficients_below_10 = compile_coefficients(dict(data.coefficients), below_10_deg=True)

    def aero(self, Vt, alpha, beta, p, q, r, de, da, dr, rho, thrust_N=0.0) -> Aero:  # noqa: D102 - see protocol
        a = alpha * _R2D
        coefficients = self._coefficients
        if type(a) is float or np.ndim(a) == 0:
            if a > 10.0:
                a10 = a - 10.0
            else:
                a10, coefficients = 0.0, self._coefficients_below_10  # the same numbers, fewer operations
        else:
            a10 = np.maximum(0.0, a - 10.0)
        half_b_v = self.span_m / (2.0 * Vt)
        (CX, CY, CZ, CY0, Cl0, Cl_de, Cl_da, Cl_dr, Cm0, Cm_de, Cm_da, Cm_dr, Cn0, Cn_de, Cn_da, Cn_dr) = \
            coefficients(a, a10, -beta * _R2D, de * _R2D, da * _R2D, dr * _R2D,
                         half_b_v * p, self.chord_m / (2.0 * Vt) * q, half_b_v * r)
        qS = 0.5 * rho * Vt * Vt * self.wing_area_m2
        qSb, qSc = qS * self.span_m, qS * self.chord_m
        dL = (qSb * _R2D * Cl_de, qSb * _R2D * Cl_da, qSb * _R2D * Cl_dr)
        dM = (qSc * _R2D * Cm_de, qSc * _R2D * Cm_da, qSc * _R2D * Cm_dr)
        dN = (qSb * _R2D * Cn_de, qSb * _R2D * Cn_da, qSb * _R2D * Cn_dr)
        L0, M0, N0 = qSb * Cl0, qSc * Cm0, qSb * Cn0
        # DATASHEET section 2: CX is positive aft and CZ positive up (wind-tunnel axial/normal).
        return _new_aero(Aero, (  # Aero(...) without NamedTuple's Python-level __new__ (the per-step path)
            -qS * CX, qS * CY, -qS * CZ,
            L0 + dL[0] * de + dL[1] * da + dL[2] * dr,
            M0 + dM[0] * de + dM[1] * da + dM[2] * dr,
            N0 + dN[0] * de + dN[1] * da + dN[2] * dr,
            qS * CY0, L0, M0, N0, dL, dM, dN,
        ))

    def wheel_height_m(self, theta: float) -> float:  # noqa: D102 - see protocol
        return _wheel_height(self.data, theta)

    def thrust(self, throttle):  # noqa: D102 - see protocol
        T = self.max_thrust_N * throttle  # (2.44)
        return T, -self.thrust_offset_above_cg_m * T  # (2.45)


def _wheel_height(data: AircraftData, theta: float) -> float:
    # structural frame: x aft, z up, from the CG; a point's height above the CG at pitch theta
    heights = [-x * math.sin(theta) + z * math.cos(theta) for x, _y, z in (w.location_m for w in data.wheels)]
    return -min(heights)


def load_model(name: str = "ae2", root: Path | None = None) -> PolynomialAircraft:
    """The aerodynamic model of aircraft ``name`` from its data file under the JSBSim root."""
    return PolynomialAircraft(load_aircraft_data(data_file(name, root), REQUIRED_COEFFICIENTS))
