"""MIL-F-8785C Dryden turbulence at low altitude for any span: u, v, w and the p, q, r gusts, seeded.

The standard (3.7.2.3, below 1,000 ft; h the height above the ground in ft, clipped at 10 ft):

    sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4
    L_w = h,            L_u = L_v = h / (0.177 + 0.000823 h)^1.2

and its spectra in the spatial frequency Omega (rad/m), one-sided, each integrating to its variance:

    Phi_u = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2)
    Phi_v = sigma_v^2 (L_v / pi) (1 + 3 (L_v Omega)^2) / (1 + (L_v Omega)^2)^2       (Phi_w the same with w)
    Phi_p = (sigma_w^2 / L_w) 0.8 (pi L_w / (4 b))^(1/3) / (1 + (4 b Omega / pi)^2)
    Phi_q = Omega^2 / (1 + (4 b Omega / pi)^2) Phi_w,   Phi_r = Omega^2 / (1 + (3 b Omega / pi)^2) Phi_v

An airplane at airspeed V through the frozen field sees them in time at omega = V Omega (Phi(omega) = Phi(Omega)/V).
:class:`DrydenTurbulence` realises each with its shaping filter, discretised exactly for the step (see
:func:`first_order_step` and :func:`second_order_step`), its states normalised to unit variance so that the
intensities and scales may change with the height from one step to the next and the process stays stationary:

- u and p: first-order (a unit-variance AR(1) process, x <- a x + sqrt(1 - a^2) n, a = exp(-dt V / L));
- v and w: (1 + sqrt(3) T s) / (1 + T s)^2 with T = L / V, two states with a double pole, output
  (sqrt(3) x1 + (1 - sqrt(3)) x2) / sqrt(2), whose stationary covariance [[1, 1/2], [1/2, 1/2]] does not depend on T;
- q and r: the filtered derivative of w and v along the path, (s / V) / (1 + T_b s) with T_b = 4 b / (pi V) (q) or
  3 b / (pi V) (r): (w - z) pi / (4 b), z the first-order lag of w.

Axes and signs. At low altitude the standard aligns u with the mean wind; here u is along the airplane's heading, v to
its right, w down: Dryden's forms in time hold for an airplane translating through the field, its longitudinal
component (first-order) along the path and its lateral ones (second-order) across it, and q and r are the gradients of
w and v along the path, which needs these axes. Near the ground sigma_u = sigma_v and L_u = L_v, so only the spectra's
shapes follow the heading. The rotational gusts are body-axis rates that the air's motion adds to the airplane's, as
JSBSim's ``velocities/p-aero-rad_sec`` = p - p_gust: p_g = dw_g/dy (the spanwise gradient), q_g = -dw_g/dx and
r_g = +dv_g/dx (w down, v right, x forward).

Above 1,000 ft the 1,000 ft values are held (the standard blends into its medium/high-altitude model up to 2,000 ft;
approaches here start at most 500 m up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.units import FT_TO_M

MIN_HEIGHT_FT = 10.0
MAX_LOW_ALTITUDE_FT = 1000.0
TURBULENCE_MODELS = ("dryden", "jsbsim")  # the project's MIL-F-8785C filters; JSBSim's own (turb-type 3)
_SQRT3 = math.sqrt(3.0)


@dataclass(frozen=True)
class DrydenScales:
    """Intensities (m/s) and scale lengths (m) of MIL-F-8785C's low-altitude turbulence at one height."""

    sigma_u_mps: float
    sigma_v_mps: float
    sigma_w_mps: float
    L_u_m: float
    L_v_m: float
    L_w_m: float


def low_altitude_scales(w20_mps: float, h_m: float) -> DrydenScales:
    """MIL-F-8785C 3.7.2.3 at ``h_m`` above the ground for the wind ``w20_mps`` at 20 ft (light 15 kt, moderate 30,
    severe 45): the height clipped to 10..1,000 ft."""
    h_ft = min(max(h_m / FT_TO_M, MIN_HEIGHT_FT), MAX_LOW_ALTITUDE_FT)
    k = 0.177 + 0.000823 * h_ft
    sigma_w = 0.1 * w20_mps
    sigma_u = sigma_w / k ** 0.4
    L_u = h_ft / k ** 1.2 * FT_TO_M
    return DrydenScales(sigma_u, sigma_u, sigma_w, L_u, L_u, h_ft * FT_TO_M)


def spectrum(component: str, omega_rps: np.ndarray | float, scales: DrydenScales, V_mps: float,
             span_m: float) -> np.ndarray:
    """The one-sided temporal spectrum Phi(omega) of ``component`` (u, v, w in (m/s)^2 per rad/s; p, q, r in
    (rad/s)^2 per rad/s) seen at ``V_mps``, as the module docstring states it (the standard's, for the tests)."""
    Omega = np.asarray(omega_rps, dtype=float) / V_mps
    s, b = scales, span_m

    def lateral(sigma: float, L: float) -> np.ndarray:
        x = (L * Omega) ** 2
        return sigma ** 2 * (L / math.pi) * (1.0 + 3.0 * x) / (1.0 + x) ** 2

    if component == "u":
        spatial = s.sigma_u_mps ** 2 * (2.0 * s.L_u_m / math.pi) / (1.0 + (s.L_u_m * Omega) ** 2)
    elif component == "v":
        spatial = lateral(s.sigma_v_mps, s.L_v_m)
    elif component == "w":
        spatial = lateral(s.sigma_w_mps, s.L_w_m)
    elif component == "p":
        spatial = (s.sigma_w_mps ** 2 / s.L_w_m * 0.8 * (math.pi * s.L_w_m / (4.0 * b)) ** (1.0 / 3.0)
                   / (1.0 + (4.0 * b * Omega / math.pi) ** 2))
    elif component == "q":
        spatial = Omega ** 2 / (1.0 + (4.0 * b * Omega / math.pi) ** 2) * lateral(s.sigma_w_mps, s.L_w_m)
    elif component == "r":
        spatial = Omega ** 2 / (1.0 + (3.0 * b * Omega / math.pi) ** 2) * lateral(s.sigma_v_mps, s.L_v_m)
    else:
        raise ValueError(f"component {component!r}: expected one of u, v, w, p, q, r")
    return spatial / V_mps


def roll_gust_sd_rps(scales: DrydenScales, span_m: float) -> float:
    """The p gust's standard deviation (rad/s): Phi_p integrated, sigma_w sqrt(0.8 pi^2 / (8 b) (pi / (4 b))^(1/3)
    / L_w^(2/3)). JSBSim's FGWinds uses 1.9 sigma_w / sqrt(L_w b) instead (Yeager's fit, for L_w >> b)."""
    b, L = span_m, scales.L_w_m
    return scales.sigma_w_mps * math.sqrt(0.8 * math.pi ** 2 / (8.0 * b) * (math.pi / (4.0 * b)) ** (1.0 / 3.0)
                                          / L ** (2.0 / 3.0))


def first_order_step(dt_over_T: float) -> tuple[float, float]:
    """(a, c) of the exact step of a unit-variance first-order process over dt: x <- a x + c n, n ~ N(0, 1)."""
    a = math.exp(-dt_over_T)
    return a, math.sqrt(-math.expm1(-2.0 * dt_over_T))


def second_order_step(dt_over_T: float) -> tuple[float, float, float, float, float]:
    """The exact step over dt of x1' = a (-x1 + sqrt(2/a) n(t)), x2' = a (x1 - x2) (a = 1/T, n unit white noise):
    (e, g, l11, l21, l22) with x1 <- e x1 + l11 n1, x2 <- e (x2 + g x1) + l21 n1 + l22 n2, where e = exp(-dt/T),
    g = dt/T and [[l11, 0], [l21, l22]] is the Cholesky factor of the step's noise covariance

        Q11 = 1 - E,  Q12 = (1 - E (1 + B)) / 2,  Q22 = (2 - E (2 + 2 B + B^2)) / 4,   B = 2 dt/T, E = exp(-B)

    (written with expm1 so that a small step loses no digits). The stationary covariance is [[1, 1/2], [1/2, 1/2]]
    for every dt/T (tested)."""
    B = 2.0 * dt_over_T
    m = math.expm1(-B)  # E - 1
    q11 = -m
    q12 = -(m * (1.0 + B) + B) / 2.0
    q22 = -(m * (2.0 + 2.0 * B + B * B) + 2.0 * B + B * B) / 4.0
    l11 = math.sqrt(q11)
    l21 = q12 / l11
    l22 = math.sqrt(max(q22 - l21 * l21, 0.0))
    return math.exp(-dt_over_T), dt_over_T, l11, l21, l22


class DrydenTurbulence:
    """The six turbulence components along a flight, one :meth:`step` per simulation step of ``dt_s``.

    ``span_m``: the wing span b (the p, q, r gusts depend on it); ``seed``: the random stream (the same seed, the same
    turbulence, bit for bit). The filters' coefficients (the scales at the height, the steps at the airspeed) are
    recomputed every ``coefficients_every`` steps (4: 30 Hz at JSBSim's 120 Hz, while a landing's height changes by
    about 1 % of the smallest scale, 10 ft); the states stay at unit variance whatever the coefficients do.
    """

    def __init__(self, w20_mps: float, span_m: float, dt_s: float, seed: int, coefficients_every: int = 4) -> None:
        if not span_m > 0.0:
            raise ValueError(f"span {span_m!r} m: expected > 0")
        self.w20_mps, self.span_m, self.dt_s = w20_mps, span_m, dt_s
        self.coefficients_every = coefficients_every
        self._rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([int(seed), 8785])))
        self._normals: list[float] = []
        self._next = 0
        n = self._six_normals()
        # states at their stationary distribution (unit variance; v and w with their states' covariance)
        self._u, self._p, self._v1, self._w1 = n[0], n[1], n[2], n[3]
        self._v2 = 0.5 * self._v1 + 0.5 * n[4]
        self._w2 = 0.5 * self._w1 + 0.5 * n[5]
        self._zq: float | None = None  # the lags of w and v for q and r (start at the first w and v: no gust rate)
        self._zr = 0.0
        self._count = 0
        self._coefficients: tuple = ()
        self.last = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # the latest (u, v, w m/s, p, q, r rad/s)

    def _six_normals(self) -> list[float]:
        """The stream's next six N(0, 1) draws (each step takes six, drawn in blocks)."""
        i = self._next
        if i >= len(self._normals):
            self._normals = self._rng.standard_normal(6 * 1365).tolist()
            i = 0
        self._next = i + 6
        return self._normals[i:i + 6]

    def coefficients(self, h_m: float, V_mps: float) -> tuple:
        """The steps' coefficients at ``h_m`` and ``V_mps``: the intensities, :func:`first_order_step` of u and p,
        :func:`second_order_step` of v and w, the lags' gains of q and r."""
        s = low_altitude_scales(self.w20_mps, h_m)
        V = max(V_mps, 1.0)
        dt, b = self.dt_s, self.span_m
        return (s.sigma_u_mps, s.sigma_v_mps / math.sqrt(2.0), s.sigma_w_mps / math.sqrt(2.0), roll_gust_sd_rps(s, b),
                first_order_step(dt * V / s.L_u_m), first_order_step(dt * V * math.pi / (4.0 * b)),
                second_order_step(dt * V / s.L_v_m), second_order_step(dt * V / s.L_w_m),
                -math.expm1(-dt * V * math.pi / (4.0 * b)), -math.expm1(-dt * V * math.pi / (3.0 * b)))

    def step(self, h_m: float, V_mps: float) -> tuple[float, float, float, float, float, float]:
        """Advance one step at ``h_m`` above the ground and airspeed ``V_mps``: (u_g, v_g, w_g) in m/s along the
        heading, to its right and down, and (p_g, q_g, r_g) in rad/s, body axes."""
        if self._count % self.coefficients_every == 0:
            self._coefficients = self.coefficients(h_m, V_mps)
        self._count += 1
        (sigma_u, sigma_v, sigma_w, sigma_p, (au, cu), (ap, cp), (ev, gv, v11, v21, v22), (ew, gw, w11, w21, w22),
         kq, kr) = self._coefficients
        n1, n2, n3, n4, n5, n6 = self._six_normals()
        u = self._u = au * self._u + cu * n1
        p = self._p = ap * self._p + cp * n2
        v1 = self._v1
        self._v1 = ev * v1 + v11 * n3
        self._v2 = ev * (self._v2 + gv * v1) + v21 * n3 + v22 * n4
        w1 = self._w1
        self._w1 = ew * w1 + w11 * n5
        self._w2 = ew * (self._w2 + gw * w1) + w21 * n5 + w22 * n6
        u_g = sigma_u * u
        v_g = sigma_v * (_SQRT3 * self._v1 + (1.0 - _SQRT3) * self._v2)
        w_g = sigma_w * (_SQRT3 * self._w1 + (1.0 - _SQRT3) * self._w2)
        if self._zq is None:
            self._zq, self._zr = w_g, v_g
        zq, zr = self._zq, self._zr
        b = self.span_m
        self.last = out = (u_g, v_g, w_g, sigma_p * p, -(w_g - zq) * math.pi / (4.0 * b), (v_g - zr) * math.pi / (3.0 * b))
        self._zq = zq + kq * (w_g - zq)
        self._zr = zr + kr * (v_g - zr)
        return out

    def series(self, h_m: float, V_mps: float, n: int) -> np.ndarray:
        """``n`` steps at a fixed height and airspeed, n x 6 (the columns of :meth:`step`): for the tests and the
        benchmark that compare them with the standard."""
        step = self.step
        return np.array([step(h_m, V_mps) for _ in range(n)])
