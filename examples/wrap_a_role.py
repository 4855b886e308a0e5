"""Plug your own law into the loop: wrap the default guidance and push the airplane off its path.

    python examples/wrap_a_role.py

ae2ctl.default_roles() gives the objects ae2ctl.land() would fly with; any object with a role's members
(ae2ctl.roles) can replace one. Here a guidance wraps the default one and asks for 5 deg more pitch over 20 m
of the glideslope (about a second): the autopilot follows it, the guidance brings the airplane back to its
path, and the landing still meets its criteria. The same pattern replaces the controller (command), the
estimator (estimate) or the sensors (measure).
"""

from __future__ import annotations

import math

import ae2ctl
from ae2ctl.roles import WrappedLandingGuidance


class PitchUpForAMoment(WrappedLandingGuidance):
    """The default landing guidance, its pitch command raised by ``extra_deg`` over 20 m from ``x_from_m``."""

    def __init__(self, inner, extra_deg: float = 5.0, x_from_m: float = -800.0) -> None:
        super().__init__(inner)  # every other member of a landing guidance handed to the default one
        self.extra_rad, self.x_from_m = math.radians(extra_deg), x_from_m

    def setpoint(self, state, aero):
        sp = self.inner.setpoint(state, aero)
        if self.x_from_m <= state.x <= self.x_from_m + 20.0:
            sp.theta += self.extra_rad
        return sp


run = ae2ctl.land(guidance=PitchUpForAMoment(ae2ctl.default_roles().guidance))
df = run.to_dataframe()
after = df[(df.x_m > -800) & (df.x_m < -500)]
print(f"pushed: pitch up to {after.theta_deg.max():.1f} deg, up to {(after.h_m - after.h_cmd_m).max():.2f} m above "
      f"the path; back within 0.1 m of it by x = "
      f"{after[(after.x_m > -770) & ((after.h_m - after.h_cmd_m).abs() < 0.1)].x_m.min():.0f} m")
s = run.summary
print(f"{'within the criteria' if run.success else 'FAILED: ' + '; '.join(run.failure_reasons)}: touchdown "
      f"{s['touchdown_x_m'] - s['target_x_m']:+.2f} m from the target, sink {s['touchdown_sink_mps']:.2f} m/s")
