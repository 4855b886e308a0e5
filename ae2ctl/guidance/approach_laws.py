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
from .approach import TWO_PI, ApproachPlan
from .landing_laws import LandingGuidance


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
    """:class:`LandingGuidance` preceded by the planned approach ``plan`` to its path's start (the fix): the log's
    phase is "approach" on the turns and lines, "orbit" on the added laps, "final" from the fix to the glideslope,
    then the landing's phases."""

    def __init__(self, plan: ApproachPlan, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.plan = plan
        self.follower = PathFollower(plan)
        self.on_final = False

    def _final_setpoint(self, s: State, aero: Aero | None) -> Setpoint:
        sp = super().setpoint(s, aero)
        if sp.phase == "approach":  # the landing path's level segment from the fix: the final
            sp.phase = "final"
        return sp

    def setpoint(self, s: State, aero: Aero | None = None) -> Setpoint:
        """Along the plan until its end, then :meth:`LandingGuidance.setpoint` (its level approach from the fix is
        the phase "final")."""
        if self.on_final or self.rolling_out:
            return self._final_setpoint(s, aero)
        distance, error, course, orbit = self.follower.locate(s.x, s.y)
        if self.follower.done:
            self.on_final = True
            return self._final_setpoint(s, aero)
        gains = self.gains
        sphi, cphi, stheta, ctheta = math.sin(s.phi), math.cos(s.phi), math.sin(s.theta), math.cos(s.theta)
        c, sn = math.cos(course), math.sin(course)
        along = s.x_dot * c + s.y_dot * sn  # ground speed along the path
        if not self._heavy:  # (4.12) in the path's frame: the heading whose ground velocity closes the error
            u, v, w = s.u, s.v, s.w
            a_y = u * ctheta + v * sphi * stheta + w * cphi * stheta
            b_y = v * cphi - w * sphi
            arg = -gains.k_y * error / math.hypot(a_y, b_y)
            psi = course + math.asin(1.0 if arg > 1.0 else -1.0 if arg < -1.0 else arg) - math.atan2(b_y, a_y)
        else:
            arg = -gains.k_y * error / max(1.0, math.hypot(s.x_dot, s.y_dot))
            track = course + math.asin(1.0 if arg > 1.0 else -1.0 if arg < -1.0 else arg)
            air_speed = max(1.0, s.u_air * ctheta + s.w_air * stheta)
            cross_wind = (-s.wind_x * math.sin(track) + s.wind_y * math.cos(track)) / air_speed
            psi = track - math.asin(1.0 if cross_wind > 1.0 else -1.0 if cross_wind < -1.0 else cross_wind)
        h_cmd, slope = self.plan.height(distance)
        theta = self._pitch_for_height(s, h_cmd, slope * along, sphi, cphi)
        lo, hi = self._pitch
        theta = lo if theta < lo else hi if theta > hi else theta
        phi = self._coordinated_bank(s, aero, psi, ctheta)
        y_route = s.y - error * c  # the route's point abeam the airplane
        return self._fill(phi, theta, psi, self.u_approach, 0.0, h_cmd, y_route, "orbit" if orbit else "approach")
