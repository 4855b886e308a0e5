"""Landing path planning (thesis section 4.1): approach, glideslope and exponential flare.

Heights and cross-track positions are scheduled against the forward distance x (runway
frame, x along the runway from the threshold, h up), never against time.

- Approach (4.1): a straight line in x-y from the start (x0, y0) to the glideslope entry
  (xg, 0); height flown level at h0 (the glideslope is intercepted from below).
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
GLIDESLOPE_RANGE_DEG = (3.0, 5.0)  # thesis section 4.1.2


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

    def phase(self, x: float) -> str:
        """'approach', 'glideslope' or 'flare' at forward position x."""
        if x < self.xg:
            return "approach"
        return "glideslope" if x < self.flare.xf else "flare"

    def height(self, x: float) -> tuple[float, float]:
        """Planned height h*(x) (m) and its slope dh*/dx."""
        if x < self.xg:
            return self.h0 + (self.hg - self.h0) * (x - self.x0) / (self.xg - self.x0), \
                (self.hg - self.h0) / (self.xg - self.x0)
        f = self.flare
        tan_g = math.tan(self.gamma)
        if x < f.xf:
            return (self.x_aim - x) * tan_g, -tan_g  # (4.3)
        decay = math.exp(-f.kx * (x - f.xf))
        return f.hc + (f.hf - f.hc) * decay, -f.kx * (f.hf - f.hc) * decay  # (4.4)

    def cross_track(self, x: float) -> tuple[float, float]:
        """Planned cross-track position y*(x) (m) and its slope dy*/dx (4.1; 0 after the entry)."""
        if x < self.xg:
            slope = (0.0 - self.y0) / (self.xg - self.x0)
            return self.y0 + slope * (x - self.x0), slope
        return 0.0, 0.0


def plan_landing(x0: float, y0: float, h0: float, gamma_deg: float, x_aim: float, x_td: float, sink_mps: float,
                 speed_td_mps: float, x0_min_m: float = -math.inf) -> LandingPath:
    """Plan the path from a start point; every geometry error is a UserError naming its parameter.

    ``x0_min_m``: the farthest start the caller accepts, so that a suggested fix stays within it.
    """
    lo, hi = GLIDESLOPE_RANGE_DEG
    if not lo <= gamma_deg <= hi:
        raise UserError(f"--glideslope-deg {gamma_deg:g}: expected {lo:g}..{hi:g} deg (thesis section 4.1.2)")
    gamma = math.radians(gamma_deg)
    if not h0 > 0:
        raise UserError(f"--h0-m {h0:g}: expected a height above the runway, > 0 m")
    flare = solve_flare(gamma, x_aim, x_td, sink_mps, speed_td_mps)
    tan_g = math.tan(gamma)
    if h0 <= flare.hf:
        highest_sink = _highest_sink_for_flare_below(h0, gamma, x_aim, x_td, sink_mps, speed_td_mps)
        raise UserError(f"--touchdown-sink-mps {sink_mps:g}: the flare for this sink rate starts at h = "
                        f"{flare.hf:.1f} m, not below the start --h0-m {h0:g}: expected a sink rate below "
                        f"{highest_sink:.2f} m/s (or a higher start)")
    xg = x_aim - h0 / tan_g  # the level approach at h0 meets the glideslope here
    if not xg - x0 > MIN_APPROACH_LENGTH_M:
        latest = xg - MIN_APPROACH_LENGTH_M
        highest = (x_aim - (x0 + MIN_APPROACH_LENGTH_M)) * tan_g
        if latest > x0_min_m:
            fix = f"start at x0 < {latest:.0f} m or below h0 = {highest:.0f} m"
        else:
            fix = (f"start below h0 = {highest:.0f} m (from this height x0 would have to be below {latest:.0f} m, "
                   f"beyond the farthest start {x0_min_m:g} m)")
        raise UserError(f"--x0-m {x0:g} with --h0-m {h0:g}: the glideslope entry x = {xg:.0f} m leaves "
                        f"{xg - x0:.0f} m of approach, expected more than {MIN_APPROACH_LENGTH_M:g} m: {fix}")
    return LandingPath(x0, y0, h0, gamma, x_aim, x_td, flare, xg, h0, sink_mps)
