"""Guidance along an :class:`~ae2ctl.guidance.approach.ApproachPlan` to the final approach fix, then the landing's.

Along the planned turns, lines and orbits the laws are the landing guidance's (thesis section 4.2) in the
frame of the path at the airplane: the course of the path where the airplane is stands in for the runway's,
the cross-track error is measured from the path (right of it positive), and the height is scheduled
against the distance flown along the path (:meth:`ApproachPlan.height`). Past the path's end (the fix, on
the runway's axis and heading) the :class:`~ae2ctl.guidance.landing_laws.LandingGuidance` of the final
approach, glideslope and flare takes over with the same command filter, so the commands stay continuous.
"""

from __future__ import annotations

import math

from ..core.angles import wrap_rad
from ..core.types import Aero, Setpoint, State
from .approach import TWO_PI, ApproachPlan, RoutePlanner
from .landing_laws import LandingGuidance
from .path import LandingPath


class PathFollower:
    """Where the airplane is along an :class:`ApproachPlan`: the segment it flies, the distance flown along the
    path, the cross-track error and the path's course there. The segments are flown in turn: a segment is left
    when its end is passed (an orbit's lap ends where it starts)."""

    def __init__(self, plan: ApproachPlan) -> None:
        self.plan = plan
        self.index = 0
        self.base_m = 0.0  # distance along the path at the current segment's start
        self.local_m = 0.0  # distance along the current segment
        self.done = False

    def locate(self, x: float, y: float) -> tuple[float, float, float, bool]:
        """(distance along the path m, cross-track error m (right +), the path's course rad, on an orbit) at
        (x, y); ``done`` becomes True once the last segment's end is passed."""
        segments = self.plan.segments
        while True:
            seg = segments[self.index]
            if seg.kind == "line":
                c, sn = math.cos(seg.course), math.sin(seg.course)
                local = (x - seg.x) * c + (y - seg.y) * sn
                error = -(x - seg.x) * sn + (y - seg.y) * c
                course = seg.course
            else:
                dx, dy = x - seg.cx, y - seg.cy
                angle = math.atan2(dy, dx)
                turned = (seg.turn * (angle - seg.start_angle)) % TWO_PI
                # the lap count: the value nearest the last distance (an orbit's end and start share a point)
                turns = round((self.local_m / seg.radius - turned) / TWO_PI)
                local = (turned + TWO_PI * turns) * seg.radius
                error = seg.turn * (seg.radius - math.hypot(dx, dy))
                course = wrap_rad(angle + seg.turn * 0.5 * math.pi)
            if (local >= seg.length_m or seg.length_m < 1e-6) and self.index + 1 < len(segments):
                self.base_m += seg.length_m
                self.index += 1
                self.local_m = 0.0
                continue
            if local >= seg.length_m:
                self.done = True
            self.local_m = max(local, 0.0) if seg.kind == "line" else local
            return self.base_m + self.local_m, error, course, seg.orbit


class ApproachGuidance(LandingGuidance):
    """:class:`LandingGuidance` preceded by the planned approach ``plan`` (None: the direct approach, the landing
    path from the start) to its path's start (the fix), with the stabilised-approach gate and the go-around on
    the approach from anywhere (the direct approach, the thesis's, flies as it does without this class).

    The log's phase is "approach" on the turns and lines, "orbit" on the added laps, "final" from the fix to the
    glideslope, then the landing's phases; "go-around" while climbing away. The gate (``gains.gate_height_m``
    above the runway, on the glideslope) judges the approach: off the glideslope by more than
    ``gate_glideslope_deg`` (seen from the aim point), off the centre line by more than ``gate_cross_m``, or
    slower than its airspeed schedule by more than ``gate_speed_mps`` (faster by ``gate_fast_mps``), it goes
    around: wings level on the runway heading, climbing at the planner's climb to the height of ``final`` (the
    landing path from a fix flown after it), and then the approach from anywhere (``planner``) to that fix, at
    most ``gains.max_go_arounds`` times. A flare still airborne ``gains.long_landing_go_around_m`` past the
    touchdown point (wherever it touches from there, beyond the criteria's along-runway window) goes around the
    same way: a rule that never sends round a landing that would have met the criteria (a touchdown predicted from
    the sink rate higher up is, since the flare's law brings a floating airplane back down to its path).
    """

    def __init__(self, plan: ApproachPlan | None, planner: RoutePlanner, final: LandingPath, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.plan, self.planner, self.go_around_final = plan, planner, final
        self.follower = PathFollower(plan) if plan is not None else None
        self.on_final = plan is None
        self.go_arounds = 0
        self.go_around_reasons: list[str] = []
        self._gate_passed = False
        self._climb: tuple[float, float] | None = None  # (x, h) where the go-around began; None: not going around

    def _final_setpoint(self, s: State, aero: Aero | None) -> Setpoint:
        sp = super().setpoint(s, aero)
        if sp.phase == "approach" and self.plan is not None:  # the landing path's level segment from the fix
            sp.phase = "final"
        gains = self.gains
        if self.plan is None or self.go_arounds >= gains.max_go_arounds:
            return sp
        if (not self._gate_passed and sp.phase == "glideslope" and gains.gate_height_m > 0.0
                and s.h - self.wheel_height_m <= gains.gate_height_m):
            self._gate_passed = True
            unstable = self._unstable(s, sp)
            if unstable:
                return self._begin_go_around(s, aero, unstable)
        beyond = s.x - self.path.x_td
        if sp.phase in ("flare", "decrab") and 0.0 < gains.long_landing_go_around_m < beyond:
            # still airborne past the criteria's window: wherever it touches now, it lands beyond it
            return self._begin_go_around(
                s, aero, f"a long landing: still {s.h - self.wheel_height_m:.2f} m up {beyond:.1f} m past the "
                         f"touchdown point (the go-around's limit {gains.long_landing_go_around_m:g} m)")
        return sp

    def _begin_go_around(self, s: State, aero: Aero | None, why: str) -> Setpoint:
        """Count the go-around and its reason, and climb away."""
        self.go_arounds += 1
        self.go_around_reasons.append(f"t = {s.t:.1f} s: {why}")
        self._climb = (s.x, s.h)
        return self._go_around(s, aero)

    def _unstable(self, s: State, sp: Setpoint) -> str:
        """Why the approach at the gate is not stable ('' when it is)."""
        gains, path = self.gains, self.path
        seen = math.degrees(math.atan2(s.h - self.wheel_height_m, path.x_aim - s.x)) - math.degrees(path.gamma)
        problems = []
        if abs(seen) > gains.gate_glideslope_deg:
            problems.append(f"{abs(seen):.1f} deg {'above' if seen > 0 else 'below'} the glideslope")
        if abs(s.y) > gains.gate_cross_m:
            problems.append(f"{abs(s.y):.1f} m off the centre line")
        if not -gains.gate_speed_mps <= s.u_air - sp.u <= gains.gate_fast_mps:
            problems.append(f"airspeed {s.u_air - sp.u:+.1f} m/s off its schedule")
        return ", ".join(problems) and f"not stabilised at the {gains.gate_height_m:g} m gate: " + ", ".join(problems)

    def _go_around(self, s: State, aero: Aero | None) -> Setpoint:
        """Climb on the runway heading to the final's height; there, plan the approach from anywhere again."""
        x_start, h_start = self._climb  # type: ignore[misc]
        final = self.go_around_final
        h_target = final.h0 + self.wheel_height_m
        tan_c = self.planner.tan_climb
        h_cmd = min(h_target, h_start + tan_c * max(0.0, s.x - x_start))
        if s.h >= h_target - 1.0:
            self._climb = None
            plan = self.planner.plan(s.x, s.y, s.h, s.psi, final.x0, h_target)
            self.plan, self.follower, self.on_final, self._gate_passed = plan, PathFollower(plan), False, False
            self._set_path(final)
            return self.setpoint(s, aero)
        sphi, cphi, ctheta = math.sin(s.phi), math.cos(s.phi), math.cos(s.theta)
        rate = tan_c * s.x_dot if h_cmd < h_target else 0.0
        theta = self._pitch_for_height(s, h_cmd, rate, sphi, cphi)
        lo, hi = self._pitch
        theta = lo if theta < lo else hi if theta > hi else theta
        phi = self._coordinated_bank(s, aero, 0.0, ctheta)
        return self._fill(phi, theta, 0.0, self.u_approach, 0.0, h_cmd, s.y, "go-around")

    def setpoint(self, s: State, aero: Aero | None = None) -> Setpoint:
        """Along the plan until its end, then :meth:`LandingGuidance.setpoint` (its level approach from the fix is
        the phase "final"), the gate judged on the way; climbing away after a go-around."""
        if self.rolling_out:
            return super().setpoint(s, aero)
        if self._climb is not None:
            return self._go_around(s, aero)
        if self.on_final:
            return self._final_setpoint(s, aero)
        distance, error, course, orbit = self.follower.locate(s.x, s.y)  # type: ignore[union-attr]
        if self.follower.done:  # type: ignore[union-attr]
            self.on_final = True
            return self._final_setpoint(s, aero)
        sphi, cphi, stheta, ctheta = math.sin(s.phi), math.cos(s.phi), math.sin(s.theta), math.cos(s.theta)
        c, sn = math.cos(course), math.sin(course)
        along = s.x_dot * c + s.y_dot * sn  # ground speed along the path
        psi = self._heading(s, course, 0.0, error, sphi, cphi, stheta, ctheta)  # (4.12) in the route's frame
        h_cmd, slope = self.plan.height(distance)  # type: ignore[union-attr]
        theta = self._pitch_for_height(s, h_cmd, slope * along, sphi, cphi)
        lo, hi = self._pitch
        theta = lo if theta < lo else hi if theta > hi else theta
        phi = self._coordinated_bank(s, aero, psi, ctheta)
        y_route = s.y - error * c  # the route's point abeam the airplane
        return self._fill(phi, theta, psi, self.u_approach, 0.0, h_cmd, y_route, "orbit" if orbit else "approach")
