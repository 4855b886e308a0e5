"""A landing's defaults per aircraft: speeds from the stall, distances scaled to them, criteria per class.

The AE-2 family (an aircraft data file) keeps the defaults of :class:`~ae2ctl.scenarios.landing_scenario.Scenario`,
:class:`~ae2ctl.scenarios.landing_scenario.LandingCriteria` and
:class:`~ae2ctl.guidance.landing_laws.LandingGains` unchanged. Any other aircraft (a light airplane, its on-board
model identified from JSBSim, :mod:`ae2ctl.analysis.identify`) gets, from its stall speed V_s found in JSBSim:

- approach speed 1.3 V_s and touchdown speed 1.1 V_s (the stall-margin rule of light-airplane practice); the
  touchdown pitch is the angle of attack that holds the weight at 1.1 V_s (at least the lowest pitch from
  which the flare still descends: the pa28's wing lifts at 1.1 V_s with ~2 deg) (the guidance plans the touchdown
  speed as the trim speed of that pitch, thesis section 4.2.2);
- distances (start, aim point, touchdown point, the speed ramp) and heights scaled by ``k = (V_app / 20 m/s)^2``
  (turn radii and flare lengths grow with the square of the speed; the AE-2's approach is 20 m/s);
- a 3 deg glideslope (the AE-2's 4 deg is near a J3Cub's idle glide: at idle it gained 6 m/s on it);
- touchdown sink 0.6 m/s (a light airplane touches at 0.5-1 m/s) with a 1.0 m/s limit; an along-runway
  window of 10 m x k, at least +-30 m (the FAA's short-field standard is 0..+61 m); a cross-track limit of a
  quarter span (at least 1 m): the wheels stay on the runway;
  pitch 0-12 deg at touchdown; the flare's pitch between 0 deg (the AE-2's floor too, where its thesis has 2 deg;
  the J3Cub's touchdown pitch is 3.3 deg) and 4 deg above the touchdown pitch (at least 8);
- the guidance laws for a heavier airplane (:class:`~ae2ctl.guidance.landing_laws.LandingGains`
  ``laws = "heavy"``, ``bank_rate_filter_tau_s`` = 1 s: the bank coordinating the commanded turn rate, the heading
  from the wind triangle, the pitch law's nose-to-velocity angle low-passed), the decrab 2 s before touchdown with
  the speed asked along the nose, and a flare that floats at its pitch floor above its path flown at idle
  (``idle_when_floating``: in ground effect the pa28 holds its weight at 0 deg of pitch);
- the speed loop's k_u 0.5 1/s without the thrust-lag lead (a piston engine answers in ~1.5 s); the NDI's rate
  integral (10 1/s^2, the AE-2's 2) held only while a surface is clipped, not while the throttle sits at idle;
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
TOUCHDOWN_SINK_MPS = 0.6
# the FAA's private-pilot standard (ACS) asks a short-field landing to touch within 200 ft (61 m) beyond the
# point chosen; +-30 m is stricter and stays the window for a light airplane slower than the c172p's 10 k m
LIGHT_AIRPLANE_ALONG_M = 30.0
FLARE_PITCH_MARGIN_DEG = 1.5  # ae2ctl.scenarios.landing's (not imported: that module imports this one)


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
    V_td = TOUCHDOWN_STALL_MARGIN * Vs
    # at least 0.2 deg above the pitch at which the flare cannot descend (landing.prepare's check, floor 0 deg)
    lowest = FLARE_PITCH_MARGIN_DEG + math.degrees(math.atan2(TOUCHDOWN_SINK_MPS, V_td)) + 0.2
    td_pitch = round(max(math.degrees(model.level_alpha_rad(V_td)), lowest), 1)
    base = Scenario()
    scenario = replace(base, x0_m=float(round(base.x0_m * k)), h0_m=float(round(min(1000.0, base.h0_m * k))),
                       airspeed_mps=V_app, touchdown_x_m=float(round(base.touchdown_x_m * k)),
                       aim_point_x_m=float(round(base.aim_point_x_m * k)), touchdown_sink_mps=TOUCHDOWN_SINK_MPS,
                       touchdown_pitch_deg=td_pitch, glideslope_deg=3.0, inner_loop="ndi",
                       final_length_m=float(round(base.final_length_m * k)),
                       pattern_height_max_m=float(round(base.pattern_height_max_m * k)),
                       gate_height_m=float(round(base.gate_height_m * k)))
    (x_lo, x_hi), (y_lo, y_hi) = SCENARIO_RANGES["x0_m"], SCENARIO_RANGES["y0_m"]
    ranges = dict(SCENARIO_RANGES, airspeed_mps=(round(1.15 * Vs, 1), round(2.5 * Vs, 1)),
                  x0_m=(round(x_lo * k), round(x_hi * k)), y0_m=(round(y_lo * k), round(y_hi * k)),
                  h0_m=(SCENARIO_RANGES["h0_m"][0], round(SCENARIO_RANGES["h0_m"][1] * max(1.0, k))),
                  touchdown_pitch_deg=(0.0, round(math.degrees(model.alpha_range_rad[1]), 1)))
    criteria = LandingCriteria(max_along_error_m=max(LIGHT_AIRPLANE_ALONG_M, round(10.0 * k, 1)), max_cross_error_m=max(1.0, round(model.span_m / 4, 1)),
                               max_sink_mps=1.0, pitch_range_deg=(0.0, 12.0))
    gains = LandingGains(flare_pitch_min_deg=0.0, flare_pitch_max_deg=max(8.0, td_pitch + 4.0), speed_ramp_m=300.0 * k,
                         pattern_height_min_m=30.0 * k, gate_cross_m=4.0 * k,
                         gate_speed_mps=2.0 * V_app / AE2_APPROACH_MPS, gate_fast_mps=4.0 * V_app / AE2_APPROACH_MPS,
                         laws="heavy", bank_rate_filter_tau_s=1.0, decrab_time_s=2.0,
                         decrab_speed_along_nose=True, idle_when_floating=True)
    envelope = Envelope(Vt_max=max(60.0, 3.0 * Vs))
    # a piston engine's thrust answers in ~1.5 s (identified), not the AE-2's 0.1 s: leading it would differentiate
    # the speed error's noise into full-range throttle swings; k_u 0.5 with the lag gives a damping of ~0.6
    # the identified model's moments miss more than the AE-2's exact polynomials (its alpha-dot damping, the
    # slipstream beyond the fit): the rate integral 10 1/s^2 (rate error poles at -2.5 +- 1.9j 1/s with k = 5 1/s,
    # s^2 + 5 s + 10, damping 0.79) takes out in ~1 s what 2 1/s^2 took ~5 s for. With 2 the J3Cub's flare,
    # 1.5 deg/s of pitch rate missing, landed 15 m short; with 6 its 5 deg bank step, the sideslip ramping under
    # it, settled in 4.97 s; with 10 in 1.45 s
    ndi = NdiGains(k_u=0.5, compensate_thrust_lag=False, integral_held_by_surfaces_only=True, k_rate_integral=10.0)
    return AircraftProfile(scenario, ranges, criteria, gains, envelope, ndi, k, V_app / AE2_APPROACH_MPS, Vs)
