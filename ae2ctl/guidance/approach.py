"""The approach from anywhere: turns, lines and orbits from any start to a final approach fix.

Runway frame (x along the runway, y right of it, h up); a course chi is measured from +x towards +y (so
(cos chi, sin chi) is the direction of flight), a right turn increases it. SI, angles rad.

The horizontal path is the shortest Dubins path of the kind circle-straight-circle (RSR, LSL, RSL, LSR) of
radius ``R`` from the start (x0, y0, psi0) to the final approach fix (x_fix, 0) on the runway's heading
(Dubins 1957). For a turning direction sigma (+1 right, -1 left) a circle's centre is
``p + sigma R (-sin chi, cos chi)``; the straight between two circles leaves them on the course
``chi_s = theta_D + asin((sigma1 - sigma2) R / |D|)`` with ``D`` the vector between the centres and
``theta_D`` its direction, and is ``D . (cos chi_s, sin chi_s)`` long. The same-direction kinds always exist,
the opposite-direction ones where ``|D| >= 2R``. Every joint is continuous in position and course.

Height: the path starts at the start's height and ends at the fix's. It climbs or descends at the planned
flight-path angle (never steeper than ``tan_descent`` down or ``tan_climb`` up) from one corner of the
profile to the other, level before and after, each corner rounded by a parabola so that the commanded slope
never steps. Where the horizontal path is too short for the height to change, whole orbits (full circles of
the last turn, beside the final: the exit stays tangent to it) are added until it is long enough.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.angles import wrap_rad

TWO_PI = 2.0 * math.pi
CORNER_HALF_LENGTH_M = 75.0  # the height profile's corners are rounded over +- this distance (at most)


@dataclass(frozen=True)
class Segment:
    """One piece of the horizontal path: a straight ("line") or a turn ("arc"), ``length_m`` long.

    Line: from (x, y) on the course ``course``. Arc: about the centre (cx, cy) of radius ``radius``, turning
    ``turn`` (+1 right, -1 left), from the point at the angle ``start_angle`` about the centre (measured from +x
    towards +y). ``orbit``: a whole lap added to lose or gain height (the log's phase "orbit").
    """

    kind: str
    length_m: float
    x: float = 0.0
    y: float = 0.0
    course: float = 0.0
    cx: float = 0.0
    cy: float = 0.0
    radius: float = 0.0
    turn: int = 1
    start_angle: float = 0.0
    orbit: bool = False

    def pose(self, d: float) -> tuple[float, float, float]:
        """(x, y, course) at ``d`` (m) from the segment's start."""
        if self.kind == "line":
            return self.x + d * math.cos(self.course), self.y + d * math.sin(self.course), self.course
        angle = self.start_angle + self.turn * d / self.radius
        return (self.cx + self.radius * math.cos(angle), self.cy + self.radius * math.sin(angle),
                wrap_rad(angle + self.turn * 0.5 * math.pi))


def _centre(x: float, y: float, course: float, turn: int, R: float) -> tuple[float, float]:
    return x - turn * R * math.sin(course), y + turn * R * math.cos(course)


def _arc(x: float, y: float, course: float, turn: int, R: float, sweep: float, orbit: bool = False) -> Segment:
    cx, cy = _centre(x, y, course, turn, R)
    return Segment("arc", R * sweep, cx=cx, cy=cy, radius=R, turn=turn,
                   start_angle=math.atan2(y - cy, x - cx), orbit=orbit)


def _sweep(turn: int, from_course: float, to_course: float) -> float:
    """The angle (0..2 pi) turned from one course to another in the direction ``turn``."""
    return (turn * (to_course - from_course)) % TWO_PI


def dubins_csc(start: tuple[float, float, float], end: tuple[float, float, float],
               R: float) -> list[Segment]:
    """The shortest circle-straight-circle path of radius ``R`` (m) from the pose ``start`` to ``end`` (x, y,
    course): [first turn, straight, last turn] (pieces of zero length kept, so the last is always the turn onto
    ``end``)."""
    (x0, y0, c0), (x1, y1, c1) = start, end
    best: tuple[float, list[Segment]] | None = None
    for turn1 in (1, -1):
        for turn2 in (1, -1):
            a = _centre(x0, y0, c0, turn1, R)
            b = _centre(x1, y1, c1, turn2, R)
            dx, dy = b[0] - a[0], b[1] - a[1]
            distance = math.hypot(dx, dy)
            offset = (turn1 - turn2) * R
            if distance < abs(offset) - 1e-9 or (distance == 0.0 and offset != 0.0):
                continue
            ratio = max(-1.0, min(1.0, offset / distance)) if distance > 0.0 else 0.0
            course = math.atan2(dy, dx) + math.asin(ratio)
            straight = dx * math.cos(course) + dy * math.sin(course)
            sweep1, sweep2 = _sweep(turn1, c0, course), _sweep(turn2, course, c1)
            total = R * (sweep1 + sweep2) + straight
            if best is None or total < best[0] - 1e-9:
                first = _arc(x0, y0, c0, turn1, R, sweep1)
                xs, ys, _ = first.pose(first.length_m)
                line = Segment("line", straight, x=xs, y=ys, course=course)
                xe, ye, _ = line.pose(straight)
                best = (total, [first, line, _arc(xe, ye, course, turn2, R, sweep2)])
    assert best is not None  # RSR and LSL always exist
    return best[1]


@dataclass(frozen=True)
class ApproachPlan:
    """The planned path from the start to the final approach fix: its segments and its height along them.

    ``h_start_m``, ``h_end_m``: heights (m) at the start and at the fix; the height changes between the
    distances ``change_from_m`` and ``change_to_m`` along the path at the constant slope between them, the two
    corners rounded over +- ``corner_m``.
    """

    segments: tuple[Segment, ...]
    h_start_m: float
    h_end_m: float
    change_from_m: float
    change_to_m: float
    corner_m: float
    radius_m: float
    orbits: int

    @property
    def length_m(self) -> float:
        return sum(s.length_m for s in self.segments)

    def height(self, d: float) -> tuple[float, float]:
        """Planned height h*(d) (m) and its slope dh*/dd at the distance ``d`` (m) along the path."""
        d0, d1, a = self.change_from_m, self.change_to_m, self.corner_m
        if d1 <= d0:
            return self.h_end_m, 0.0
        slope = (self.h_end_m - self.h_start_m) / (d1 - d0)
        if d <= d0:
            h, k = self.h_start_m, 0.0
        elif d >= d1:
            h, k = self.h_end_m, 0.0
        else:
            h, k = self.h_start_m + slope * (d - d0), slope
        for corner, delta in ((d0, slope), (d1, -slope)):  # h += delta (|d - c| - a)^2 / (4a) within a
            e = d - corner
            if a > 0.0 and -a < e < a:
                f = (e + a) if e < 0.0 else (e - a)
                h += delta * f * f / (4.0 * a)
                k += delta * f / (2.0 * a)
        return h, k

    def pose(self, d: float) -> tuple[float, float, float]:
        """(x, y, course) at the distance ``d`` along the path (clamped to its ends)."""
        for segment in self.segments:
            if d <= segment.length_m:
                return segment.pose(max(0.0, d))
            d -= segment.length_m
        last = self.segments[-1]
        return last.pose(last.length_m)

    def sampled(self, spacing_m: float = 20.0) -> dict:
        """The route every ``spacing_m`` (and at its end): distance along it, x, y, planned height (m), lists."""
        n = max(2, int(math.ceil(self.length_m / spacing_m)) + 1)
        out: dict = {"distance_m": [], "x_m": [], "y_m": [], "h_m": []}
        for i in range(n):
            d = self.length_m * i / (n - 1)
            x, y, _course = self.pose(d)
            out["distance_m"].append(round(d, 2))
            out["x_m"].append(round(x, 2))
            out["y_m"].append(round(y, 2))
            out["h_m"].append(round(self.height(d)[0], 2))
        return out


def plan_approach(x0: float, y0: float, h0: float, psi0: float, x_fix: float, h_fix: float, radius_m: float,
                  tan_descent: float, tan_climb: float) -> ApproachPlan:
    """The path from the start (x0, y0, h0 m; heading psi0 rad) to the fix (x_fix, 0, h_fix) on the runway's
    heading: :func:`dubins_csc` at ``radius_m``, and as many whole orbits of its last turn as the height change
    needs at the slopes ``tan_descent`` (down) and ``tan_climb`` (up)."""
    segments = dubins_csc((x0, y0, psi0), (x_fix, 0.0, 0.0), radius_m)
    dh = h_fix - h0
    tan_g = tan_descent if dh < 0.0 else tan_climb
    run = abs(dh) / tan_g if dh != 0.0 else 0.0
    a = min(CORNER_HALF_LENGTH_M, 0.5 * run)
    needed = run + 2.0 * a  # level over a, the slope over run, level over a: the corners fit
    length = sum(s.length_m for s in segments)
    orbits = max(0, math.ceil((needed - length) / (TWO_PI * radius_m) - 1e-9))
    if orbits:
        last = segments[-1]
        start = segments[1].pose(segments[1].length_m)
        laps = [_arc(*start, last.turn, radius_m, TWO_PI, orbit=True) for _ in range(orbits)]
        segments = segments[:2] + laps + [last]
    return ApproachPlan(tuple(segments), h0, h_fix, a, a + run, a, radius_m, orbits)


@dataclass(frozen=True)
class RoutePlanner:
    """What :func:`plan_approach` needs beyond the start and the fix, fixed for one landing: the turns' radius (m)
    and the steepest planned descent and climb (tangents)."""

    radius_m: float
    tan_descent: float
    tan_climb: float

    def plan(self, x0: float, y0: float, h0: float, psi0: float, x_fix: float, h_fix: float) -> ApproachPlan:
        """:func:`plan_approach` from (x0, y0, h0 m, psi0 rad) to the fix (x_fix, 0, h_fix)."""
        return plan_approach(x0, y0, h0, psi0, x_fix, h_fix, self.radius_m, self.tan_descent, self.tan_climb)

