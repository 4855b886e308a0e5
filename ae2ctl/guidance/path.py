"""Landing path planning (thesis section 4.1): approach, glideslope and exponential flare.

Heights and cross-track positions are scheduled against the forward distance x (runway
frame, x along the runway from the threshold, h up), never against time.

- Approach (4.1): a straight line in x-y from the start (x0, y0) to the glideslope entry
  (xg, 0). Below the glideslope it is flown level at h0 and meets the glideslope from below.
  From above ("the UAV may also require to lose height during approach to reach the
  glideslope height"), it descends at ``descent_deg`` to the entry height hg and flies level
  for ``level_before_glideslope_m`` (where the speed falls to the touchdown speed) before the
  entry; the entry is the nearest one that leaves the 400 m alignment margin.
- Glideslope (4.2-4.3): ``h = (x_aim - x) tan(gamma)``, gamma > 0 descending towards the
  runway; ``x_aim`` is its ground intercept (the thesis's fictitious point x_g0).
- Flare (4.4): ``h = hc + (hf - hc) exp(-kx (x - xf))`` for x >= xf, with hf, xf, hc, kx
  solved from (4.5)-(4.8): height and slope continuous with the glideslope at xf, h = 0 at
  the touchdown point x_td, and sink rate s at touchdown for the ground speed V_td.

Closed form: with E = s/(V_td tan gamma) and L = -ln E,
``kx = (L - 1 + E)/(x_td - x_aim)``, ``xf = x_td - L/kx``, ``hf = (1 - E) tan(gamma)/kx``,
``hc = -E tan(gamma)/kx``. It exists only for 0 < E < 1 (the touchdown sink rate below the
glideslope's) and x_td > x_aim (touchdown beyond the glideslope's ground intercept), since
L > 1 - E for every E in (0, 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.errors import UserError

MIN_APPROACH_LENGTH_M = 400.0  # thesis section 4.1.1: x_g - x_0 > 400 m to turn and align
APPROACH_DESCENT_DEG = 5.0  # steepest planned approach descent: idle thrust holds ~5.4 deg at 20 m/s (drag/weight)
LEVEL_BEFORE_GLIDESLOPE_M = 300.0  # level flight before a glideslope entered from above: room to slow down
MIN_GLIDESLOPE_M = 50.0  # at least this much glideslope before the flare
FILLET_HALF_LENGTH_M = 75.0  # the approach's corners are rounded over +- this distance (parabolas)
GLIDESLOPE_RANGE_DEG = (3.0, 5.0)  # thesis section 4.1.2
# a tailwind flattens the glideslope flown over the ground, never below this fraction of the scenario's (design note
# N27): the AE-2's 4 deg to 3 deg, a stock aircraft's 3 deg to 2.25 deg
TAILWIND_FLATTENING_MIN_FRACTION = 0.75


class UnflyableStart(UserError):
    """The direct approach (:func:`plan_landing`) cannot be flown from this start: too high, too near, too low for
    the flare. The approach from anywhere (:mod:`ae2ctl.guidance.approach`) may fly it."""


@dataclass(frozen=True)
class Flare:
    """The flare's four parameters (4.4): hf, xf, hc (m) and kx (1/m)."""

    hf: float
    xf: float
    hc: float
    kx: float


def solve_flare(gamma_rad: float, x_aim_m: float, x_td_m: float, sink_mps: float, speed_td_mps: float) -> Flare:
    """Solve eqs. 4.5-4.8 for the flare; a UserError names the parameter when no flare exists."""
    tan_g = math.tan(gamma_rad)
    glideslope_sink = speed_td_mps * tan_g
    if not 0.0 < sink_mps < glideslope_sink:
        raise UserError(f"--touchdown-sink-mps {sink_mps:g}: expected 0 < sink < {glideslope_sink:.3f} m/s, the "
                        f"glideslope's sink rate at the touchdown speed {speed_td_mps:.2f} m/s")
    if not x_td_m > x_aim_m:
        raise UserError(f"--touchdown-x-m {x_td_m:g}: expected beyond the glideslope's ground intercept "
                        f"x = {x_aim_m:g} m (--aim-point-x-m)")
    E = sink_mps / glideslope_sink
    L = -math.log(E)
    kx = (L - 1.0 + E) / (x_td_m - x_aim_m)
    return Flare(hf=(1.0 - E) * tan_g / kx, xf=x_td_m - L / kx, hc=-E * tan_g / kx, kx=kx)


def _highest_sink_for_flare_below(h0: float, gamma_rad: float, x_aim: float, x_td: float, sink_mps: float,
                                  speed_td_mps: float) -> float:
    """The largest touchdown sink rate whose flare starts below h0 (hf grows with the sink rate), by bisection."""
    lo, hi = 0.0, sink_mps
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if mid > 0.0 and solve_flare(gamma_rad, x_aim, x_td, mid, speed_td_mps).hf < h0:
            lo = mid
        else:
            hi = mid
    return lo


@dataclass(frozen=True)
class LandingPath:
    """The planned path: approach, glideslope, flare. All SI; angles rad."""

    x0: float
    y0: float
    h0: float
    gamma: float
    x_aim: float
    x_td: float
    flare: Flare
    xg: float
    hg: float
    sink_mps: float = math.nan  # the touchdown sink rate the flare was solved for
    xd: float = math.nan  # end of the approach's descent (from above); x0 when the approach is level

    def phase(self, x: float) -> str:
        """'approach', 'glideslope' or 'flare' at forward position x."""
        if x < self.xg:
            return "approach"
        return "glideslope" if x < self.flare.xf else "flare"

    def _polyline(self, x: float) -> tuple[float, float]:
        """The approach and glideslope as straight segments (the corners' fillets not yet applied)."""
        if x < self.xg:
            if x < self.xd and self.xd > self.x0:  # descending to the entry height
                slope = (self.hg - self.h0) / (self.xd - self.x0)
                return self.h0 + slope * (x - self.x0), slope
            return self.hg, 0.0
        tan_g = math.tan(self.gamma)
        return (self.x_aim - x) * tan_g, -tan_g  # (4.3)

    def corners(self) -> tuple[tuple[float, float, float], ...]:
        """(x, slope change, half-length a) of each corner of the approach, rounded by a parabola over x +- a.

        The glideslope entry (level to -tan gamma) and, from above, the start of the descent and its
        end: a pitch command that steps at a corner overshoots the speed and pins the throttle at idle.
        """
        if "_corners" in self.__dict__:
            return self.__dict__["_corners"]
        tan_g = math.tan(self.gamma)
        out = []
        room = self.flare.xf - self.xg
        if self.xd > self.x0:  # from above
            tan_d = (self.h0 - self.hg) / (self.xd - self.x0)
            a_d = min(FILLET_HALF_LENGTH_M, (self.xd - self.x0) / 2.0, (self.xg - self.xd) / 2.0)
            out += [(self.x0, -tan_d, a_d), (self.xd, tan_d, a_d)]
            room = min(room, self.xg - self.xd - a_d)  # the entry's corner may not reach the descent's end
        out.append((self.xg, -tan_g, max(0.0, min(FILLET_HALF_LENGTH_M, room / 2.0))))
        object.__setattr__(self, "_corners", tuple(out))
        return self.__dict__["_corners"]

    def height(self, x: float) -> tuple[float, float]:
        """Planned height h*(x) (m) and its slope dh*/dx: approach, glideslope (4.3) with rounded corners, flare (4.4)."""
        f = self.flare
        if x < f.xf:
            h, slope = self._polyline(x)
            corners = self.__dict__.get("_corners") or self.corners()
            for xc, delta, a in corners:  # h += delta (|x - xc| - a)^2 / (4a) within a of the corner
                d = x - xc
                if -a < d < a:
                    e = (d + a) if d < 0.0 else (d - a)
                    h += delta * e * e / (4.0 * a)
                    slope += delta * e / (2.0 * a)
            return h, slope
        decay = math.exp(-f.kx * (x - f.xf))
        return f.hc + (f.hf - f.hc) * decay, -f.kx * (f.hf - f.hc) * decay  # (4.4)

    def at(self, x: float) -> tuple[float, float, float, float, str]:
        """(y*, dy*/dx, h*, dh*/dx, phase) at x: the three queries of guidance in one call (the per-step path)."""
        if x < self.xg:
            y, dy = self.cross_track(x)
            h, dh = self.height(x)
            return y, dy, h, dh, "approach"
        h, dh = self.height(x)
        return 0.0, 0.0, h, dh, "glideslope" if x < self.flare.xf else "flare"

    def cross_track(self, x: float) -> tuple[float, float]:
        """Planned cross-track position y*(x) (m) and its slope dy*/dx (4.1; 0 after the entry)."""
        if x < self.xg:
            slope = (0.0 - self.y0) / (self.xg - self.x0)
            return self.y0 + slope * (x - self.x0), slope
        return 0.0, 0.0


def plan_landing(x0: float, y0: float, h0: float, gamma_deg: float, x_aim: float, x_td: float, sink_mps: float,
                 speed_td_mps: float, x0_min_m: float = -math.inf, descent_deg: float = APPROACH_DESCENT_DEG,
                 level_before_glideslope_m: float = LEVEL_BEFORE_GLIDESLOPE_M) -> LandingPath:
    """Plan the path from a start point; every geometry error is a UserError naming its parameter.

    ``x0_min_m``: the farthest start the caller accepts, so that a suggested fix stays within it.
    A start too high to meet the glideslope from below 400 m ahead descends to it (module docstring).
    """
    lo, hi = GLIDESLOPE_RANGE_DEG
    lowest = TAILWIND_FLATTENING_MIN_FRACTION * lo  # a scenario's 3..5 deg (section 4.1.2), flattened in a tailwind
    if not lowest <= gamma_deg <= hi:
        raise UserError(f"--glideslope-deg {gamma_deg:g}: expected {lowest:g}..{hi:g} deg (a scenario's {lo:g}..{hi:g} "
                        f"deg, thesis section 4.1.2, flattened in a tailwind to no less than "
                        f"{TAILWIND_FLATTENING_MIN_FRACTION:g} of it)")
    gamma = math.radians(gamma_deg)
    if not h0 > 0:
        raise UserError(f"--h0-m {h0:g}: expected a height above the runway, > 0 m")
    flare = solve_flare(gamma, x_aim, x_td, sink_mps, speed_td_mps)
    tan_g = math.tan(gamma)
    if h0 <= flare.hf:
        highest_sink = _highest_sink_for_flare_below(h0, gamma, x_aim, x_td, sink_mps, speed_td_mps)
        raise UnflyableStart(f"--touchdown-sink-mps {sink_mps:g}: the flare for this sink rate starts at h = "
                        f"{flare.hf:.1f} m, not below the start --h0-m {h0:g}: expected a sink rate below "
                        f"{highest_sink:.2f} m/s (or a higher start)")
    xg = x_aim - h0 / tan_g  # the level approach at h0 meets the glideslope here
    if xg - x0 > MIN_APPROACH_LENGTH_M:
        return LandingPath(x0, y0, h0, gamma, x_aim, x_td, flare, xg, h0, sink_mps, x0)
    # from above: descend at descent_deg, fly level_before_glideslope_m, enter the glideslope at (xg, hg)
    tan_d = math.tan(math.radians(descent_deg))
    if not descent_deg > gamma_deg + 0.1:
        raise UnflyableStart(f"--x0-m {x0:g} with --h0-m {h0:g}: the start is above the glideslope and the steepest "
                        f"descent the throttle allows at this --airspeed-mps is {descent_deg:.2f} deg, not steeper "
                        f"than the {gamma_deg:g} deg glideslope: start below h0 = "
                        f"{(x_aim - (x0 + MIN_APPROACH_LENGTH_M)) * tan_g:.0f} m, or faster")
    # the entry where descent + level + glideslope join: xg - x0 = (h0 - hg)/tan_d + level, hg = (x_aim - xg) tan_g
    xg = (x0 + level_before_glideslope_m + (h0 - x_aim * tan_g) / tan_d) / (1.0 - tan_g / tan_d)
    xg = max(xg, x0 + MIN_APPROACH_LENGTH_M + 1.0)
    hg = (x_aim - xg) * tan_g
    xd = x0 + (h0 - hg) / tan_d
    latest_entry = flare.xf - MIN_GLIDESLOPE_M
    if not xg < latest_entry:
        r = tan_g / tan_d
        # the suggestion rounded down, with a margin, so that the start it names plans
        farthest_x0 = math.floor(latest_entry * (1.0 - r) - level_before_glideslope_m
                                 - (h0 - x_aim * tan_g) / tan_d) - 20.0
        highest_h0 = math.floor((latest_entry * (1.0 - r) - level_before_glideslope_m - x0) * tan_d
                                + x_aim * tan_g) - 2.0
        if farthest_x0 > x0_min_m:
            fix = f"start at x0 < {farthest_x0:.0f} m or below h0 = {highest_h0:.0f} m"
        else:
            fix = (f"start below h0 = {highest_h0:.0f} m (from this height x0 would have to be below "
                   f"{farthest_x0:.0f} m, beyond the farthest start {x0_min_m:g} m)")
        raise UnflyableStart(f"--x0-m {x0:g} with --h0-m {h0:g}: too high to descend at {descent_deg:.2f} deg, fly "
                        f"{level_before_glideslope_m:g} m level and meet the glideslope {MIN_GLIDESLOPE_M:g} m "
                        f"before the flare (x = {flare.xf:.0f} m): {fix}")
    return LandingPath(x0, y0, h0, gamma, x_aim, x_td, flare, xg, hg, sink_mps, xd)


def plan_final(h_m: float, gamma_deg: float, x_aim: float, x_td: float, sink_mps: float, speed_td_mps: float,
               final_length_m: float) -> LandingPath:
    """The path from a final approach fix ``final_length_m`` before the glideslope, on the runway's axis at the
    height ``h_m`` (the wheels'), level to the glideslope, then the glideslope and the flare: what
    :func:`plan_landing` plans from that fix (its errors, UserErrors naming their parameter, are the same)."""
    gamma = math.radians(gamma_deg)
    xg = x_aim - h_m / math.tan(gamma)
    path = plan_landing(xg - final_length_m, 0.0, h_m, gamma_deg, x_aim, x_td, sink_mps, speed_td_mps)
    if path.xd != path.x0:  # (a final of exactly 400 m is planned as from above: the level final it is)
        path = LandingPath(path.x0, 0.0, h_m, gamma, x_aim, x_td, path.flare, xg, h_m, sink_mps, path.x0)
    return path

