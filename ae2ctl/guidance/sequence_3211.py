"""Test manoeuvres of thesis section 3.6: a 3-2-1-1 sequence about trim on one attitude axis."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.errors import UserError
from ..core.types import Setpoint, State

AXES = ("pitch", "heading", "bank")


@dataclass(frozen=True)
class Sequence3211:
    """+A for 3 units, -A for 2, +A for 1, -A for 1, starting at ``start_s``, then back to trim."""

    amplitude_rad: float = math.radians(5.0)
    unit_s: float = 5.0
    start_s: float = 5.0

    @property
    def switch_times_s(self) -> tuple[float, ...]:
        """Times at which the command steps (the last one returns to trim)."""
        t, out = self.start_s, [self.start_s]
        for units in (3, 2, 1, 1):
            t += units * self.unit_s
            out.append(t)
        return tuple(out)

    def offset(self, t: float) -> float:
        """Command offset from trim at time t, rad."""
        u = (t - self.start_s) / self.unit_s  # in units since the start: + for 3, - for 2, + for 1, - for 1
        if u < 0.0 or u >= 7.0:
            return 0.0
        return self.amplitude_rad if (u < 3.0 or 5.0 <= u < 6.0) else -self.amplitude_rad


class ManeuverGuidance:
    """Setpoints for a 3-2-1-1 on ``axis`` about the trim (theta_trim, u_trim), the other axes held.

    pitch: theta* = theta_trim + offset, phi* = 0, psi* = psi0; heading: psi* = psi0 + offset
    with phi* = 0; bank: phi* = offset with psi* = psi0. The steps' derivatives are zero
    between the switches (a step has no finite derivative; the loops' error dynamics take it).
    """

    def __init__(self, axis: str, theta_trim: float, u_trim: float, psi0: float = 0.0,
                 sequence: Sequence3211 = Sequence3211()) -> None:
        if axis not in AXES:
            raise UserError(f"--axis {axis!r}: expected one of {', '.join(AXES)}")
        self.axis, self.theta_trim, self.u_trim, self.psi0, self.sequence = axis, theta_trim, u_trim, psi0, sequence
        self._sp = Setpoint(phi=0.0, theta=theta_trim, psi=psi0, u=u_trim, phase=f"3211-{axis}")

    def setpoint(self, state: State, aero: object = None) -> Setpoint:  # noqa: D102 - see Guidance
        offset = self.sequence.offset(state.t)
        sp = self._sp
        if self.axis == "pitch":
            sp.theta = self.theta_trim + offset
        elif self.axis == "heading":
            sp.psi = self.psi0 + offset
        else:
            sp.phi = offset
        return sp
