"""Replace the thesis's exponential flare with your own flare law, keeping the rest of the guidance.

    python examples/own_flare.py

The default landing guidance flies the approach, the glideslope and the thesis's exponential flare (eqs. 4.4-4.8:
a height profile in x). This flare law is a sink-rate schedule instead: from the flare height down, the sink rate
commanded falls in proportion to the wheels' height, from the glideslope's to the touchdown sink rate, and the
pitch command is the angle of attack plus the flight-path angle of that sink rate, with a feedback on the sink
error. It wraps the default guidance: above the flare and for heading, bank and speed, the default's setpoint
is kept. The script lands with both flares and prints their touchdowns.
"""

from __future__ import annotations

import math

import ae2ctl
from ae2ctl.roles import WrappedLandingGuidance


class SinkRateFlare(WrappedLandingGuidance):
    """The default guidance with a linear sink-rate flare (``k_sink`` rad per m/s of sink error)."""

    def __init__(self, inner, touchdown_sink_mps: float = 0.3, k_sink: float = 0.1) -> None:
        super().__init__(inner)  # every other member of a landing guidance handed to the default one
        self.sink_td, self.k_sink = touchdown_sink_mps, k_sink
        self.glide_sink = None  # the sink rate when the flare began (m/s)

    def setpoint(self, state, aero):
        sp = self.inner.setpoint(state, aero)
        if sp.phase not in ("flare", "decrab"):
            return sp
        h_wheels = max(0.0, state.h - self.inner.wheel_height_m)
        if self.glide_sink is None:
            self.glide_sink, self.flare_height = max(self.sink_td, -state.h_dot), max(h_wheels, 0.1)
        fraction = min(1.0, h_wheels / self.flare_height)
        sink_cmd = self.sink_td + (self.glide_sink - self.sink_td) * fraction
        speed = max(1.0, math.hypot(state.x_dot, state.y_dot))
        gamma = -math.atan2(sink_cmd, speed) - self.k_sink * (state.h_dot + sink_cmd)  # sinking too fast: nose up
        sp.theta = min(math.radians(8.0), max(0.0, state.alpha + gamma))  # the thesis's 0..8 deg near the ground
        sp.theta_dot = 0.0
        return sp


for name, guidance in (("exponential flare (thesis)", None),
                       ("sink-rate flare", SinkRateFlare(ae2ctl.default_roles().guidance))):
    run = ae2ctl.land(guidance=guidance)
    s = run.summary
    print(f"{name:27s}: {'within the criteria' if run.success else 'FAILED: ' + '; '.join(run.failure_reasons)}")
    print(f"{'':27s}  touchdown {s['touchdown_x_m'] - s['target_x_m']:+.2f} m from the target, sink "
          f"{s['touchdown_sink_mps']:.2f} m/s (target {s['target_sink_mps']:.2f}), "
          f"pitch {s['touchdown_theta_deg']:.1f} deg")
