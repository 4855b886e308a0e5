"""An :class:`~ae2ctl.airframe.model.AircraftModel` identified from JSBSim (:mod:`ae2ctl.analysis.identify`).

The aerodynamic coefficients are the least-squares fits of :data:`FEATURES`,
linear in the deflections (rad): ``L = L0 + dL . delta`` holds exactly, as the NDI's inversion needs (3.24).
The airplane is flown through JSBSim's standard commands (``standard_controls``): a wanted deflection becomes a
command by the identified command -> deflection map of its surface (:meth:`command_of`); there is no servo model
(the aircraft's own FCS moves the surfaces).
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from ..core.types import Aero
from .model import Inertia, Limits

SURFACES = ("elevator", "aileron", "rudder")

# features of each coefficient: a alpha (rad), b beta (rad), ph, qh, rh the rates times b/2V, c/2V, b/2V,
# de, da, dr the deflections (rad), T the thrust coefficient T/(qbar S) (the slipstream's dynamic pressure over
# the free stream's grows with it, momentum theory), deT = de T, drT = dr T, adh the rate of alpha times c/2V
# (JSBSim computes it at run_ic from the state's accelerations: an unsteady sample carries it, and the
# c172p's and J3Cub's pitching moments have a Cm_alpha-dot of -7.3 and -7.6). Longitudinal coefficients carry
# only de, lateral ones only da and dr, each linearly: (3.24) is inverted exactly.
# The normal force's alpha dependence is a linear spline (a table, as JSBSim's aircraft give their lift): hat
# functions ``a@K`` at every whole degree K from -5 deg to the highest below the top of the sampled range, the end
# segments extended linearly (:func:`alpha_hats`); a cubic cannot follow the bends of JSBSim's CL tables (design
# note N31). The other terms stay polynomial.
FEATURES: dict[str, tuple[str, ...]] = {
    "CX": ("1", "a", "a2", "b2", "qh", "de", "T"),
    "CZ": ("b2", "qh", "adh", "T", "de", "deT"),  # and the alpha spline's hats (features_of)
    "Cm": ("1", "a", "a2", "a3", "b2", "qh", "adh", "T", "de", "deT"),
    "CY": ("1", "b", "ab", "ph", "rh", "T", "da", "dr", "drT"),
    "Cl": ("1", "b", "ab", "ph", "rh", "T", "da", "dr", "drT"),
    "Cn": ("1", "b", "ab", "ph", "rh", "T", "da", "dr", "drT"),
}

ALPHA_KNOT_FIRST_DEG = -5  # the alpha spline's first knot (the samples' lowest alpha), deg
ALPHA_KNOT_STEP_DEG = 1  # and its spacing


def alpha_knots_deg(alpha_top_rad: float) -> list[int]:
    """The alpha spline's knots (whole degrees) for samples from -5 deg to ``alpha_top_rad``: every degree up to the
    highest below the top (the last segment extends to it)."""
    top = max(ALPHA_KNOT_FIRST_DEG + ALPHA_KNOT_STEP_DEG, math.floor(math.degrees(alpha_top_rad)))
    return list(range(ALPHA_KNOT_FIRST_DEG, top + 1, ALPHA_KNOT_STEP_DEG))


def features_of(coefficient: str, alpha_top_rad: float) -> tuple[str, ...]:
    """The features of ``coefficient`` for samples up to ``alpha_top_rad``: :data:`FEATURES`, the normal force's with
    its alpha spline's hats first (``a@K``, K in whole degrees)."""
    if coefficient != "CZ":
        return FEATURES[coefficient]
    return tuple(f"a@{k}" for k in alpha_knots_deg(alpha_top_rad)) + FEATURES["CZ"]


def alpha_segment(alpha_rad: float, n_knots: int) -> tuple[int, float]:
    """(i, f): ``alpha_rad`` lies a fraction f of the way from knot i to knot i + 1 of an alpha spline of ``n_knots``
    knots (:data:`ALPHA_KNOT_FIRST_DEG`, :data:`ALPHA_KNOT_STEP_DEG`); beyond the end knots the end segment's f
    runs below 0 or above 1 (a linear extension)."""
    u = (math.degrees(alpha_rad) - ALPHA_KNOT_FIRST_DEG) / ALPHA_KNOT_STEP_DEG
    i = min(max(math.floor(u), 0), n_knots - 2)
    return i, u - i


def alpha_hats(alpha_rad: np.ndarray, knots_deg: list[int]) -> np.ndarray:
    """The alpha spline's hat functions at an array of angles (samples x knots): the spline's value is their
    weighted sum, linear between knots (:func:`alpha_segment`)."""
    u = (np.degrees(np.asarray(alpha_rad, dtype=float)) - ALPHA_KNOT_FIRST_DEG) / ALPHA_KNOT_STEP_DEG
    i = np.clip(np.floor(u).astype(int), 0, len(knots_deg) - 2)
    f = u - i
    hats = np.zeros((len(u), len(knots_deg)))
    rows = np.arange(len(u))
    hats[rows, i] = 1.0 - f
    hats[rows, i + 1] = f
    return hats


_new_aero = tuple.__new__
_LONG = ("1", "a", "a2", "a3", "b2", "qh", "T", "de", "deT")  # the order aero() unpacks them in
_LAT = ("1", "b", "ab", "ph", "rh", "T", "da", "dr", "drT")


def _increasing(values: tuple[float, ...], points: tuple[float, ...]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(deflections, commands) with the deflections strictly increasing: the map read backwards where it falls,
    and a plateau (a surface at its stop before the command's end: the B17's rudder from +-0.5) kept once, at the
    smallest command that reaches it."""
    pairs = list(zip(values, points))
    if values[0] > values[-1]:
        pairs.reverse()
    kept: list[tuple[float, float]] = []
    for v, c in pairs:
        if kept and v <= kept[-1][0]:
            if abs(c) < abs(kept[-1][1]):
                kept[-1] = (v, c)
            continue
        kept.append((v, c))
    return tuple(v for v, _ in kept), tuple(c for _, c in kept)


def _bracket(points: tuple[float, ...], value: float) -> tuple[int, float]:
    """(i, f): ``value`` lies at points[i] + f (points[i+1] - points[i]), 0 <= f < 1, clamped to the ends (points
    increasing; at or beyond the last, (last index, 0))."""
    if value >= points[-1]:
        return len(points) - 1, 0.0
    if value <= points[0]:
        return 0, 0.0
    i = bisect.bisect_right(points, value) - 1
    return i, (value - points[i]) / (points[i + 1] - points[i])


def _bilinear(table: tuple[tuple[float, ...], ...], i: int, f: float, j: int, g: float) -> float:
    """``table[i][j]`` interpolated by the fractions ``f`` (along i) and ``g`` (along j) of :func:`_bracket`."""
    row0 = table[i]
    a = row0[j] + g * (row0[j + 1] - row0[j]) if g else row0[j]
    if not f:
        return a
    row1 = table[i + 1]
    b = row1[j] + g * (row1[j + 1] - row1[j]) if g else row1[j]
    return a + f * (b - a)


class IdentifiedAircraft:
    """The on-board model of an aircraft without a data file, from :func:`~ae2ctl.analysis.identify.identify`."""

    standard_controls = True
    servo_a_per_s = math.nan  # no servo model: the aircraft's FCS moves its surfaces
    servo_b_per_s = math.nan

    def __init__(self, data: dict) -> None:
        self.data = data
        self.name = data["aircraft"]
        self.inertia = Inertia(data["mass_kg"], data["Ixx_kgm2"], data["Iyy_kgm2"], data["Izz_kgm2"], data["Ixz_kgm2"])
        self.span_m, self.chord_m, self.wing_area_m2 = data["span_m"], data["chord_m"], data["wing_area_m2"]
        self.max_thrust_N, self.idle_thrust_N = data["max_thrust_N"], data["idle_thrust_N"]
        self.thrust_offset_above_cg_m = data["thrust_offset_above_cg_m"]
        self.thrust_lag_s = data["thrust_lag_s"]
        self.stall_speed_mps = data["stall_speed_mps"]
        self.alpha_stall_rad = data["alpha_stall_rad"]
        self.alpha_range_rad = tuple(data["alpha_range_rad"])
        self._points = tuple(data["command_points"])
        self._maps = tuple(tuple(data["surface_maps_rad"][s]) for s in SURFACES)
        self._inverse = tuple(_increasing(m, self._points) for m in self._maps)
        self.limits = Limits(*(tuple(sorted((m[0], m[-1]))) for m in self._maps))  # type: ignore[arg-type]
        self._wheels = [tuple(w) for w in data["wheels_from_cg_m"]]
        k = data["coefficients"]
        # the alpha-dot terms are fitted (so that they do not bias the others) but not flown: the on-board model has
        # no alpha-dot input, and folded into the pitch-rate terms (alpha-dot ~ q) they over-damped the model and
        # the J3Cub's pitch 3-2-1-1 overshot; the NDI's rate integral takes up the damping left out
        self._long = tuple(tuple(k[c].get(f, 0.0) for f in _LONG) for c in ("CX", "CZ", "Cm"))
        self._lat = tuple(tuple(k[c].get(f, 0.0) for f in _LAT) for c in ("CY", "Cl", "Cn"))
        # the normal force's alpha spline: its knots' values, in the knots' order
        knots = sorted((int(f[2:]), v) for f, v in k["CZ"].items() if f.startswith("a@"))
        assert [d for d, _v in knots] == list(range(ALPHA_KNOT_FIRST_DEG, knots[-1][0] + 1, ALPHA_KNOT_STEP_DEG)), \
            "the alpha spline's knots are not every degree from -5"
        self._cz_knots = tuple(v for _d, v in knots)
        unknown = ({f for names in FEATURES.values() for f in names} | {f for f in k["CZ"] if not f.startswith("a@")}) \
            - set(_LONG) - set(_LAT) - {"adh"}
        assert not unknown, f"features the model does not evaluate: {unknown}"
        effect = data["ground_effect"]
        self._ge_heights, self._ge_alphas = tuple(effect["height_m"]), tuple(effect["alpha_rad"])
        self._ge_lift = tuple(tuple(row) for row in effect["delta_CL"])
        self._ge_drag = tuple(tuple(row) for row in effect["delta_CD"])

    def command_of(self, i: int, deflection_rad: float) -> float:
        """The standard command (-1..1) of surface ``i`` (0 elevator, 1 aileron, 2 rudder) for a deflection."""
        values, points = self._inverse[i]
        if deflection_rad <= values[0]:
            return points[0]
        for j in range(1, len(values)):
            if deflection_rad <= values[j]:
                v0, v1 = values[j - 1], values[j]
                return points[j - 1] + (points[j] - points[j - 1]) * (deflection_rad - v0) / (v1 - v0)
        return points[-1]

    def aero(self, Vt, alpha, beta, p, q, r, de, da, dr, rho, thrust_N=0.0) -> Aero:  # noqa: D102 - see AircraftModel
        a, b = alpha, beta
        a2 = a * a
        a3, b2, ab = a2 * a, b * b, a * b
        half_b_v = self.span_m / (2.0 * Vt)
        ph, qh, rh = half_b_v * p, self.chord_m / (2.0 * Vt) * q, half_b_v * r
        qS = 0.5 * rho * Vt * Vt * self.wing_area_m2
        T = thrust_N / qS  # the thrust coefficient
        (x0, x1, x2, x3, x4, x5, x6, x7, _x8), (_z0, _z1, _z2, _z3, z4, z5, z6, z7, z8), \
            (m0, m1, m2, m3, m4, m5, m6, m7, m8) = self._long
        (y0, y1, y2, y3, y4, y5, y6, y7, y8), (l0, l1, l2, l3, l4, l5, l6, l7, l8), \
            (n0, n1, n2, n3, n4, n5, n6, n7, n8) = self._lat
        CX = x0 + x1 * a + x2 * a2 + x3 * a3 + x4 * b2 + x5 * qh + x6 * T + x7 * de
        knots = self._cz_knots
        i, f = alpha_segment(a, len(knots))
        cz_alpha = knots[i] + f * (knots[i + 1] - knots[i])
        CZ = cz_alpha + z4 * b2 + z5 * qh + z6 * T + (z7 + z8 * T) * de  # the spline in place of the alpha terms
        Cm0 = m0 + m1 * a + m2 * a2 + m3 * a3 + m4 * b2 + m5 * qh + m6 * T
        CY0 = y0 + y1 * b + y2 * ab + y3 * ph + y4 * rh + y5 * T
        Cl0 = l0 + l1 * b + l2 * ab + l3 * ph + l4 * rh + l5 * T
        Cn0 = n0 + n1 * b + n2 * ab + n3 * ph + n4 * rh + n5 * T
        qSb, qSc = qS * self.span_m, qS * self.chord_m
        zero = 0.0 * qS
        dL = (zero, qSb * l6, qSb * (l7 + l8 * T))
        dM = (qSc * (m7 + m8 * T), zero, zero)
        dN = (zero, qSb * n6, qSb * (n7 + n8 * T))
        L0, M0, N0 = qSb * Cl0, qSc * Cm0, qSb * Cn0
        return _new_aero(Aero, (
            qS * CX, qS * (CY0 + y6 * da + (y7 + y8 * T) * dr), qS * CZ,
            L0 + dL[1] * da + dL[2] * dr, M0 + dM[0] * de, N0 + dN[1] * da + dN[2] * dr,
            qS * CY0, L0, M0, N0, dL, dM, dN,
        ))

    def ground_effect(self, h_m: float, alpha_rad: float) -> tuple[float, float]:
        """(delta CL, delta CD): the lift's and the drag's coefficients with the CG ``h_m`` above the ground at the
        angle of attack ``alpha_rad`` less those out of ground effect: the identified table (:func:`~ae2ctl.analysis.identify.identify`'s ``ground_effect``), bilinear between its
        heights and angles, its edges held beyond them."""
        i, f = _bracket(self._ge_heights, h_m)
        j, g = _bracket(self._ge_alphas, alpha_rad)
        return _bilinear(self._ge_lift, i, f, j, g), _bilinear(self._ge_drag, i, f, j, g)

    def thrust(self, throttle):  # noqa: D102 - see AircraftModel
        T = self.idle_thrust_N + (self.max_thrust_N - self.idle_thrust_N) * throttle
        return T, -self.thrust_offset_above_cg_m * T

    def wheel_height_m(self, theta: float) -> float:  # noqa: D102 - see AircraftModel
        # structural frame from the CG: x aft, z up
        return -min(-x * math.sin(theta) + z * math.cos(theta) for x, _y, z in self._wheels)

    def level_alpha_rad(self, airspeed_mps: float, rho: float = 1.225, g: float = 9.80665) -> float:
        """The angle of attack whose lift holds the weight at ``airspeed_mps`` (thrust and elevator lift neglected)."""
        need = self.inertia.mass_kg * g / (0.5 * rho * airspeed_mps ** 2 * self.wing_area_m2)
        alphas = np.linspace(self.alpha_range_rad[0], self.alpha_stall_rad, 400)
        lift = np.array([-self.aero(airspeed_mps, a, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, rho).Z * math.cos(a)
                         for a in alphas]) / (0.5 * rho * airspeed_mps ** 2 * self.wing_area_m2)
        above = np.nonzero(lift >= need)[0]
        return float(alphas[above[0]]) if above.size else float(alphas[-1])
