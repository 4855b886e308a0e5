"""A landing's defaults per aircraft: speeds from the stall, distances scaled to them, criteria per class.

The AE-2 family (an aircraft data file) keeps the defaults of :class:`~ae2ctl.scenarios.landing_scenario.Scenario`,
:class:`~ae2ctl.scenarios.landing_scenario.LandingCriteria` and
:class:`~ae2ctl.guidance.landing_laws.LandingGains` unchanged. Any other aircraft (a light airplane, its on-board
model identified from JSBSim, :mod:`ae2ctl.airframe.identify`) gets, from its stall speed V_s found in JSBSim:

- approach speed 1.3 V_s and touchdown speed 1.1 V_s (the stall-margin rule of light-airplane practice); the
  touchdown pitch is the angle of attack that holds the weight at 1.1 V_s (the guidance plans the touchdown
  speed as the trim speed of that pitch, thesis section 4.2.2);
- distances (start, aim point, touchdown point, the speed ramp) and heights scaled by ``k = (V_app / 20 m/s)^2``
  (turn radii and flare lengths grow with the square of the speed; the AE-2's approach is 20 m/s);
- touchdown sink 0.6 m/s (a light airplane touches at 0.5-1 m/s) with a 1.0 m/s limit; an along-runway
  window of 10 m x k; a cross-track limit of a quarter span (at least 1 m): the wheels stay on the runway;
  pitch 0-12 deg at touchdown; the flare's pitch ceiling 4 deg above the touchdown pitch (at least 8);
- the bank law (4.19) with the yaw rate low-passed over 1 s and without its p w term
  (:class:`~ae2ctl.guidance.landing_laws.LandingGains` ``bank_rate_filter_tau_s``);
- the speed loop's k_u 0.5 1/s without the thrust-lag lead (a piston engine answers in ~1.5 s);
- airspeeds 1.15-2.5 V_s accepted; the divergence envelope's airspeed ceiling 3 V_s (at least 60 m/s).

Every one of them can be set (a scenario file, its ``[criteria]`` table, the flags).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..airframe.model import AircraftModel
from ..control.ndi import NdiGains
from ..guidance.landing_laws import LandingGains
from ..sim.loop import Envelope
from .landing_scenario import SCENARIO_RANGES, LandingCriteria, Scenario

APPROACH_STALL_MARGIN = 1.3
TOUCHDOWN_STALL_MARGIN = 1.1
AE2_APPROACH_MPS = 20.0


@dataclass(frozen=True)
class AircraftProfile:
    """The landing defaults of one aircraft (see the module docstring)."""

    scenario: Scenario = Scenario()
    ranges: dict = field(default_factory=lambda: dict(SCENARIO_RANGES))
    criteria: LandingCriteria = LandingCriteria()
    guidance: LandingGains = LandingGains()
    envelope: Envelope = Envelope()
    ndi: NdiGains = NdiGains()
    distance_scale: float = 1.0  # k: the landing table's starts are scaled by it
    speed_scale: float = 1.0  # the landing table's airspeeds are scaled by it
    stall_speed_mps: float = math.nan


def profile_for(model: AircraftModel) -> AircraftProfile:
    """The landing defaults of ``model``'s aircraft (cached on the model)."""
    cached = getattr(model, "_landing_profile", None)
    if cached is not None:
        return cached
    profile = AircraftProfile() if not model.standard_controls else _light_airplane(model)
    try:
        model._landing_profile = profile  # type: ignore[attr-defined]
    except AttributeError:
        pass
    return profile


def _light_airplane(model) -> AircraftProfile:
    Vs = model.stall_speed_mps
    V_app = round(APPROACH_STALL_MARGIN * Vs, 1)
    k = (V_app / AE2_APPROACH_MPS) ** 2
    td_pitch = round(math.degrees(model.level_alpha_rad(TOUCHDOWN_STALL_MARGIN * Vs)), 1)
    base = Scenario()
    scenario = replace(base, x0_m=round(base.x0_m * k), h0_m=round(min(1000.0, base.h0_m * k)),
                       airspeed_mps=V_app, touchdown_x_m=round(base.touchdown_x_m * k),
                       aim_point_x_m=round(base.aim_point_x_m * k), touchdown_sink_mps=0.6,
                       touchdown_pitch_deg=td_pitch)
    ranges = dict(SCENARIO_RANGES, airspeed_mps=(round(1.15 * Vs, 1), round(2.5 * Vs, 1)),
                  touchdown_pitch_deg=(0.0, round(math.degrees(model.alpha_range_rad[1]), 1)))
    criteria = LandingCriteria(max_along_error_m=round(10.0 * k, 1), max_cross_error_m=max(1.0, round(model.span_m / 4, 1)),
                               max_sink_mps=1.0, pitch_range_deg=(0.0, 12.0))
    gains = LandingGains(flare_pitch_max_deg=max(8.0, td_pitch + 4.0), speed_ramp_m=300.0 * k,
                         bank_rate_filter_tau_s=1.0)
    envelope = Envelope(Vt_max=max(60.0, 3.0 * Vs))
    # a piston engine's thrust answers in ~1.5 s (identified), not the AE-2's 0.1 s: leading it would differentiate
    # the speed error's noise into full-range throttle swings; k_u 0.5 with the lag gives a damping of ~0.6
    ndi = NdiGains(k_u=0.5, compensate_thrust_lag=False)
    return AircraftProfile(scenario, ranges, criteria, gains, envelope, ndi, k, V_app / AE2_APPROACH_MPS, Vs)
