"""Landing guidance (thesis section 4.2): the planned path -> attitude and speed setpoints.

Heading (4.12) tracks the planned cross-track position, pitch (4.16) the planned height,
bank (4.19) keeps the side velocity at zero (a coordinated turn); the speed goes from the
approach speed to the touchdown speed, the trim speed at the touchdown pitch angle. The
guidance talks to the controller only through :class:`~ae2ctl.core.types.Setpoint`.

Gains (Table 4.1 is missing from the text; chosen here, see docs/modelling.md):
``ky = 0.1 1/s``: the cross-track error closes with a 10 s time constant, 20 times slower
than the heading loop (k_psi = 2), and the intercept angle asin(ky e / V) stays below 90 deg
up to e ~ 200 m at 20 m/s (beyond, the argument is clipped: a 90 deg intercept);
``kh = 0.5 1/s``: 4 times slower than the pitch loop (k_theta = 2), and 2 times faster than
the flare's own time constant 1/(kx V) ~ 4 s, so the flare is followed and not lagged;
``kv = 1 1/s``: half the bank loop's k_phi = 2, so the side velocity settles in ~1 s without
asking the bank loop to be faster than it is.

The commands' derivatives (phi*-dot, theta*-dot, psi*-dot, for the outer loop) are taken
through a 0.5 s dirty derivative: guidance commands move on the path's time scale (seconds).
With 0.1 s, the body rates inside (4.19) (the r u and p w terms) came back through phi*-dot
into p* and closed a ~1 Hz roll oscillation that grew by 40 % every half second.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..airframe.model import AircraftModel, aero_at
from ..core.types import Aero
from ..control.filters import DirtyDerivative3, FirstOrderLag
from ..core.angles import clamp, wrap_rad
from ..core.types import Setpoint, State
from ..core.errors import UserError
from ..environment.wind import shear_speed_mps
from .path import LandingPath, solve_flare

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class LandingGains:
    """Guidance gains (1/s), limits (deg) and the command-derivative filter (s)."""

    k_y: float = 0.1
    k_h: float = 0.5
    k_v: float = 1.0
    max_bank_deg: float = 30.0
    pitch_min_deg: float = -10.0
    pitch_max_deg: float = 15.0
    # thesis section 4.2.2: 2 <= theta* <= 8 deg near the ground. The floor here is the touchdown criterion's
    # own lower bound, 0 deg: an airplane that reaches the flare fast (a downburst's decreasing tailwind left
    # the AE-2 4 m/s fast at idle) needs less angle of attack, and at 2 deg nose-up it could not descend:
    # it floated 35 m long. In calm air the flare flies at ~5 deg and never meets either floor
    flare_pitch_min_deg: float = 0.0
    flare_pitch_max_deg: float = 8.0
    # an airplane that enters the flare nose-down (the J3Cub's glideslope in a tailwind, at -3.2 deg) would be
    # pitched up to the floor at once and float at it: the floor starts at the entry's pitch and reaches
    # flare_pitch_min_deg when the flare has taken this fraction of its height
    flare_floor_ramp_fraction: float = 0.7
    command_derivative_tau_s: float = 0.5  # see the module docstring
    speed_ramp_m: float = 300.0  # the speed falls from approach to touchdown speed over this distance before the glideslope
    wind_filter_tau_s: float = 2.0  # low-pass of the along-runway wind the flare is re-solved with (turbulence out)
    flare_replan_period_s: float = 0.25  # how often the flare is solved again before it begins
    decrab_time_s: float = 0.8  # the crab is taken out this long before the planned touchdown (0: land crabbed)
    decrab_max_bank_deg: float = 4.0  # bank allowed into the wind while decrabbed (touchdown criterion: 5 deg)
    # the heading rate the decrab may ask for (the controller's bound for turns, 15 deg/s, takes 0.9 s to yaw out
    # the 13 deg crab of a 6 m/s crosswind: longer than the decrab lasts)
    decrab_heading_rate_dps: float = 30.0
    # "thesis": the laws of section 4.2 (4.12, 4.16, 4.19). "heavy": laws for a heavier, slower-answering airplane
    # (the c172p, w ~ 3.6 m/s on the approach), on which the thesis's closed loops through the guidance: bank ->
    # heading (the w sin(phi) term) -> yaw rate -> bank (the r u term), the measured p back through phi* -> p* (a roll
    # oscillation that grew to the bank limit in 5 s), and theta* moving with alpha (the pitch loop closed on the
    # flight path through the ~0.5 s lift lag: a 0.3 Hz pitch oscillation). There: the bank law (4.19) coordinates
    # the turn rate the heading loop asks for (k_psi, low-passed over bank_rate_filter_tau_s) in place of the
    # measured yaw rate, without its p w term; the heading (4.12) is the one whose air velocity plus the wind flies
    # the track wanted (not a function of the heading flown); the pitch law (4.16) takes its nose-to-velocity angle
    # low-passed over the same time constant.
    laws: str = "thesis"
    bank_rate_filter_tau_s: float = 1.0  # s, the "heavy" laws' low-pass (unused by the thesis's)
    # True: while decrabbed, the speed wanted along the nose is the touchdown speed times cos(beta). A J3Cub slips
    # ~11 deg in a 5 m/s crosswind; u* unchanged, the speed loop read the slip as a loss of speed, went to full
    # throttle and floated 47 m long
    decrab_speed_along_nose: bool = False
    k_psi: float = 2.0  # 1/s: the "heavy" laws' heading error's turn rate the bank coordinates
    max_turn_rate_dps: float = 15.0  # its bound (the NDI's max_heading_rate_dps)
    # the approach from anywhere (ae2ctl.guidance.approach), for a start the direct approach cannot fly: its turns'
    # bank at the highest ground speed the mean wind gives, the final's length before the glideslope, and the
    # heights the final may be flown at
    approach_bank_deg: float = 20.0
    final_length_m: float = 400.0
    pattern_height_min_m: float = 30.0
    pattern_height_max_m: float = 150.0
    # the stabilised-approach gate on the glideslope, this high above the runway (the wheels; 0: no gate): an
    # approach off the glideslope by more than gate_glideslope_deg, off the centre line by more than gate_cross_m,
    # slower than its airspeed schedule by more than gate_speed_mps or faster by more than gate_fast_mps (the
    # airline criteria's -5/+10 kt: fast only floats) goes around (climbs on the runway heading to the final's
    # height and flies the approach from anywhere again), at most max_go_arounds times (a second go-around would
    # meet what the first did)
    gate_height_m: float = 15.0
    gate_glideslope_deg: float = 1.0
    gate_cross_m: float = 4.0
    gate_speed_mps: float = 2.0
    gate_fast_mps: float = 4.0
    max_go_arounds: int = 1
    # a balked landing: a flare still airborne this far past the touchdown point (m; 0: never) lands beyond the
    # along-runway window of the criteria (LandingCriteria.max_along_error_m, 10 m by default): it goes around as
    # at the gate (on the approach from anywhere, within max_go_arounds)
    long_landing_go_around_m: float = 10.0
    # True: a flare whose law wants the nose below its pitch floor while the airplane is above the flare's path (a
    # float: in ground effect a light airplane holds its weight at the floor's pitch) is flown at idle, as a pilot
    # takes the power off, instead of the speed loop holding the touchdown speed with it (the light airplanes'
    # profile; the AE-2's flare never meets its floor in calm air)
    idle_when_floating: bool = False
    # the pitch law's answer to a vertical gust (the thesis's laws; design note N32). 0: (4.16) as the thesis writes
    # it, theta* = asin(...) + the nose-to-velocity angle (ground-referenced), which holds the attitude through a gust
    # and leaves the airplane to heave with it. > 0: that angle low-passed over gust_aoa_tau_s, less this gain times
    # the gust's angle of attack (the air-relative nose-to-velocity angle less the ground-referenced one, with its
    # mean over gust_angle_tau_s taken out): the nose turns down into an updraft, so that the angle of attack and the
    # lift stay as they were
    gust_angle_gain: float = 0.0
    gust_aoa_tau_s: float = 1.0
    gust_angle_tau_s: float = 2.0


class LandingGuidance:
    """Setpoints along a :class:`LandingPath`; after :meth:`touchdown`, the rollout's."""

    def __init__(self, path: LandingPath, model: AircraftModel, u_approach_mps: float, u_touchdown_mps: float,
                 dt_s: float, gains: LandingGains = LandingGains(), gravity_mps2: float = 9.81,
                 wheel_height_m: float = 0.0, touchdown_airspeed_mps: float | None = None) -> None:
        self.path, self.model, self.gains, self.g = path, model, gains, gravity_mps2
        # the flare of the plan takes the touchdown ground speed equal to the airspeed (4.8); it is solved
        # again with the ground speed the wind the airplane sees gives, until the flare begins
        self.touchdown_airspeed_mps = touchdown_airspeed_mps
        self.flare_ground_speed_mps = touchdown_airspeed_mps
        self.flare_problem: str | None = None
        self._replan_every = max(1, int(round(gains.flare_replan_period_s / dt_s)))
        self._wind_x = FirstOrderLag(gains.wind_filter_tau_s, dt_s * self._replan_every)  # updated at each replan
        self._wind_x_started = False
        self._steps = 0
        self.u_approach, self.u_touchdown = u_approach_mps, u_touchdown_mps
        # the path is the wheels' (h* = 0 at the touchdown point); the CG flies this much higher
        self.wheel_height_m = wheel_height_m
        tau = gains.command_derivative_tau_s
        self._d_attitude = DirtyDerivative3(tau, dt_s)  # phi*, theta*, psi* derivatives
        self._sp = Setpoint()
        if gains.laws not in ("thesis", "heavy"):
            raise UserError(f"guidance laws {gains.laws!r}: expected 'thesis' or 'heavy' (LandingGains.laws)")
        if not 0.0 < gains.flare_floor_ramp_fraction <= 1.0:
            raise UserError(f"flare_floor_ramp_fraction {gains.flare_floor_ramp_fraction!r}: expected a fraction of "
                            "the flare's height in (0, 1] (LandingGains)")
        if not (math.isfinite(gains.bank_rate_filter_tau_s) and gains.bank_rate_filter_tau_s > 0):
            raise UserError(f"bank_rate_filter_tau_s {gains.bank_rate_filter_tau_s!r}: expected a time constant > 0 s")
        self._heavy = gains.laws == "heavy"  # the heavier airplane's laws (see LandingGains)
        for name in ("gust_aoa_tau_s", "gust_angle_tau_s"):
            value = getattr(gains, name)
            if not (math.isfinite(value) and value > 0):
                raise UserError(f"{name} {value!r}: expected a time constant > 0 s (LandingGains)")
        if not (math.isfinite(gains.gust_angle_gain) and gains.gust_angle_gain >= 0):
            raise UserError(f"gust_angle_gain {gains.gust_angle_gain!r}: expected a number >= 0 (LandingGains)")
        if gains.gust_angle_gain > 0.0 and self._heavy:
            raise UserError(f"gust_angle_gain {gains.gust_angle_gain:g}: the gust's answer is the thesis's pitch law's "
                            f"(the AE-2 family's); the 'heavy' laws of a stock aircraft low-pass that angle already: "
                            f"set it to 0")
        self._gust = gains.gust_angle_gain > 0.0
        self._gust_aoa, self._gust_angle = FirstOrderLag(gains.gust_aoa_tau_s, dt_s), FirstOrderLag(
            gains.gust_angle_tau_s, dt_s)
        self._gust_started = False
        tau = gains.bank_rate_filter_tau_s
        self._turn_filter, self._aoa_filter = FirstOrderLag(tau, dt_s), FirstOrderLag(tau, dt_s)
        self._aoa_started = False
        self._max_turn_rate = math.radians(gains.max_turn_rate_dps)
        self._sin_bank = math.sin(math.radians(gains.max_bank_deg))
        self._sin_decrab_bank = math.sin(math.radians(gains.decrab_max_bank_deg))
        self._decrab_heading_rate = math.radians(gains.decrab_heading_rate_dps)
        self._pitch = (math.radians(gains.pitch_min_deg), math.radians(gains.pitch_max_deg))
        self._flare_pitch = (math.radians(gains.flare_pitch_min_deg), math.radians(gains.flare_pitch_max_deg))
        self._set_path(path)
        self.rolling_out = False
        self._entry_theta = math.inf  # the last glideslope pitch command (rad): the flare floor's start
        self._heading_turns, self._last_heading = 0.0, None  # see _continuous_heading

    def _set_path(self, path: LandingPath) -> None:
        """Fly ``path`` from now on (at the start, and after a go-around)."""
        self.path = path
        # the speed falls to the touchdown speed on the approach, before the glideslope: on it the throttle is
        # near idle already (the glideslope's weight component nearly balances the drag) and cannot slow it
        self._ramp_end = path.xg
        self._ramp_start = max(path.x0 if math.isnan(path.xd) else path.xd, path.xg - self.gains.speed_ramp_m)

    def _replan_flare(self, s: State) -> None:
        """Solve the flare (4.5-4.8) again for the touchdown ground speed the seen wind gives.

        The along-runway wind (low-passed) is carried down to the wheels' height at touchdown with the
        logarithmic profile of MIL-F-8785C (the shear is what the wind does near the ground), and the
        touchdown ground speed is the touchdown airspeed plus it. Calm air leaves the plan as it is.
        """
        if not self._wind_x_started:
            self._wind_x.value, self._wind_x_started = s.wind_x, True
        wind_x = self._wind_x(s.wind_x)
        at_touchdown = wind_x * shear_speed_mps(1.0, self.wheel_height_m) / shear_speed_mps(1.0, s.h)
        ground_speed = self.touchdown_airspeed_mps + at_touchdown
        if ground_speed == self.flare_ground_speed_mps:
            return
        p = self.path
        try:
            flare = solve_flare(p.gamma, p.x_aim, p.x_td, p.sink_mps, ground_speed)
        except UserError as exc:
            self.flare_problem = f"no flare for a touchdown ground speed of {ground_speed:.1f} m/s ({exc})"
            return
        self.flare_problem = None
        self.flare_ground_speed_mps = ground_speed
        self.path = replace(p, flare=flare)

    def _decrab_x(self) -> float:
        """Where the decrab begins: ``decrab_time_s`` before the touchdown point at the flare's ground speed."""
        speed = self.flare_ground_speed_mps or self.u_touchdown
        return self.path.x_td - self.gains.decrab_time_s * speed if self.gains.decrab_time_s > 0 else math.inf

    def _decrab(self, s: State, aero: Aero | None, sp: Setpoint, psi_track: float, theta: float, h_cmd: float,
                y_cmd: float, x_dot: float, ctheta: float) -> Setpoint:
        """Take out the crab before touchdown: the nose along the ground track, a wing low into the wind.

        Heading: the desired track (the cross-track law's direction, without the crab). Bank: the one whose
        gravity component balances the sideslip's side force and brings the ground velocity across the desired
        track to zero at ``k_v``: g sin(phi) cos(theta) = -k_v v_across - Y0/m, within ``decrab_max_bank_deg``.
        The track, not the nose, is held: as the nose yaws to the track, the wheels' side velocity (body y)
        goes with the crab. (4.19) with the body's v in its place asks, through its r u term, for the bank of a
        coordinated turn at the decrab's yaw rate: away from the wind, turning the track downwind.
        """
        if aero is None:
            aero = aero_at(self.model, s)
        across = -s.x_dot * math.sin(psi_track) + s.y_dot * math.cos(psi_track)  # ground velocity across the track
        arg = (-self.gains.k_v * across - aero.Y0 / self.model.inertia.mass_kg) / (self.g * ctheta)
        phi = math.asin(clamp(arg, -self._sin_decrab_bank, self._sin_decrab_bank))
        u_cmd, du_dx = self._speed(s.x)
        if self.gains.decrab_speed_along_nose:  # the slip's share of the airspeed is not asked of the throttle
            u_cmd *= math.cos(s.beta)
        psi_track = self._continuous_heading(psi_track)
        sp.phi, sp.theta, sp.psi = phi, theta, psi_track
        sp.phi_dot, sp.theta_dot, sp.psi_dot = self._d_attitude(phi, theta, psi_track)
        sp.u, sp.u_dot = u_cmd, du_dx * x_dot
        sp.h_cmd, sp.y_cmd, sp.phase, sp.throttle_idle = h_cmd, y_cmd, "decrab", False
        sp.max_heading_rate = self._decrab_heading_rate
        return sp

    def touchdown(self, state: State) -> None:
        """Switch to the rollout: throttle idle, wings level, straight down the runway."""
        self.rolling_out = True

    def _speed(self, x: float) -> tuple[float, float]:
        """u*(x) and du*/dx."""
        if x <= self._ramp_start:
            return self.u_approach, 0.0
        if x >= self._ramp_end or self._ramp_end <= self._ramp_start:
            return self.u_touchdown, 0.0
        slope = (self.u_touchdown - self.u_approach) / (self._ramp_end - self._ramp_start)
        return self.u_approach + slope * (x - self._ramp_start), slope

    def setpoint(self, s: State, aero: Aero | None = None) -> Setpoint:
        """The setpoint at state ``s``; ``aero``: the model's aerodynamics at ``s`` (computed here when None)."""
        sp, gains, path = self._sp, self.gains, self.path
        if self.rolling_out:
            sp.phi = sp.phi_dot = sp.theta_dot = sp.psi_dot = sp.u_dot = 0.0
            sp.theta, sp.psi, sp.u = 0.0, 0.0, 0.0
            sp.throttle_idle, sp.phase = True, "rollout"
            sp.h_cmd, sp.y_cmd = self.wheel_height_m, 0.0
            sp.max_heading_rate = math.nan
            return sp
        x, x_dot = s.x, s.x_dot
        self._steps += 1
        if self._steps % self._replan_every == 0 and self.touchdown_airspeed_mps is not None and x < path.flare.xf:
            self._replan_flare(s)
            path = self.path
        sphi, cphi, stheta, ctheta = math.sin(s.phi), math.cos(s.phi), math.sin(s.theta), math.cos(s.theta)

        # heading from cross-track (4.10-4.12)
        y_cmd, dy_dx, h_cmd, dh_dx, phase = path.at(x)
        psi = self._heading(s, 0.0, dy_dx * x_dot, s.y - y_cmd, sphi, cphi, stheta, ctheta)

        # pitch from height (4.13-4.16)
        h_cmd += self.wheel_height_m
        theta = self._pitch_for_height(s, h_cmd, dh_dx * x_dot, sphi, cphi)
        if phase == "flare":
            lo, hi = self._flare_pitch
            if self._entry_theta < lo:
                lo = self._flare_floor(lo, h_cmd - self.wheel_height_m)
        else:
            lo, hi = self._pitch
        # floating: the flare's law wants the nose below its floor and the airplane is above the flare's path
        floating = phase == "flare" and theta < lo and s.h > h_cmd and gains.idle_when_floating
        theta = lo if theta < lo else hi if theta > hi else theta
        if phase != "flare":
            self._entry_theta = theta
        if phase == "flare" and x >= self._decrab_x():
            sp = self._decrab(s, aero, sp, psi_track=math.atan2(dy_dx * x_dot - gains.k_y * (s.y - y_cmd), x_dot),
                              theta=theta, h_cmd=h_cmd, y_cmd=y_cmd, x_dot=x_dot, ctheta=ctheta)
        else:
            phi = self._coordinated_bank(s, aero, psi, ctheta)
            u_cmd, du_dx = self._speed(x)
            sp = self._fill(phi, theta, psi, u_cmd, du_dx * x_dot, h_cmd, y_cmd, phase)
        if floating:
            sp.throttle_idle = True
        return sp

    def _flare_floor(self, floor: float, h_cmd_m: float) -> float:
        """The flare's pitch floor (rad) at the flare's commanded height ``h_cmd_m`` (m above the wheels' touchdown):
        from the glideslope's last pitch at the flare's entry height up to ``floor`` when the flare has taken
        ``flare_floor_ramp_fraction`` of its height."""
        done = (1.0 - h_cmd_m / self.path.flare.hf) / self.gains.flare_floor_ramp_fraction  # hf > 0 (solve_flare)
        done = 0.0 if done < 0.0 else 1.0 if done > 1.0 else done
        return self._entry_theta + (floor - self._entry_theta) * done

    def _heading(self, s: State, course: float, cross_rate_ff: float, cross_error: float, sphi: float, cphi: float,
                 stheta: float, ctheta: float) -> float:
        """psi* (rad) that flies along ``course`` (rad: the runway's 0, or a route's where the airplane is) with the
        cross-track rate ``cross_rate_ff`` (m/s, the path's) and closes the cross-track error ``cross_error`` (m,
        right of the path +) at ``k_y`` (4.10-4.12)."""
        gains = self.gains
        if not self._heavy:
            a_y = s.u * ctheta + s.v * sphi * stheta + s.w * cphi * stheta
            b_y = s.v * cphi - s.w * sphi
            arg = (cross_rate_ff - gains.k_y * cross_error) / math.hypot(a_y, b_y)
            return course + math.asin(1.0 if arg > 1.0 else -1.0 if arg < -1.0 else arg) - math.atan2(b_y, a_y)
        # the track wanted, then the heading whose air velocity (nose-aligned, no sideslip) plus the wind
        # flies it: a heading that does not depend on the heading flown now (no track-through-heading lag)
        arg = (cross_rate_ff - gains.k_y * cross_error) / max(1.0, math.hypot(s.x_dot, s.y_dot))
        track = course + math.asin(1.0 if arg > 1.0 else -1.0 if arg < -1.0 else arg)
        air_speed = max(1.0, s.u_air * ctheta + s.w_air * stheta)
        cross_wind = (-s.wind_x * math.sin(track) + s.wind_y * math.cos(track)) / air_speed
        return track - math.asin(1.0 if cross_wind > 1.0 else -1.0 if cross_wind < -1.0 else cross_wind)

    def _pitch_for_height(self, s: State, h_cmd: float, h_rate_ff: float, sphi: float, cphi: float) -> float:
        """theta* (rad, before its limits) that flies the height rate ``h_rate_ff`` (m/s, the path's) and closes the
        height error to the CG's ``h_cmd`` (m) at ``k_h`` (4.13-4.16)."""
        a_h, b_h = s.u, s.v * sphi + s.w * cphi
        arg = (h_rate_ff - self.gains.k_h * (s.h - h_cmd)) / math.hypot(a_h, b_h)
        aoa = math.atan2(b_h, a_h)
        if self._gust:  # the vertical gust's angle of attack turned out (LandingGains.gust_angle_gain)
            gust = math.atan2(s.v_air * sphi + s.w_air * cphi, s.u_air) - aoa
            if not self._gust_started:
                self._gust_aoa.value, self._gust_angle.value, self._gust_started = aoa, gust, True
            aoa = self._gust_aoa(aoa) - self.gains.gust_angle_gain * (gust - self._gust_angle(gust))
        if self._heavy:  # the angle between nose and velocity low-passed: see bank_rate_filter_tau_s
            if not self._aoa_started:
                self._aoa_filter.value, self._aoa_started = aoa, True
            aoa = self._aoa_filter(aoa)
        return math.asin(1.0 if arg > 1.0 else -1.0 if arg < -1.0 else arg) + aoa

    def _coordinated_bank(self, s: State, aero: Aero | None, psi: float, ctheta: float) -> float:
        """phi* (rad) for a coordinated turn (4.17-4.19), with the velocities relative to the air: zero sideslip,
        so that in a crosswind the airplane crabs while the heading law steers its ground track."""
        gains = self.gains
        if aero is None:
            aero = aero_at(self.model, s)
        # Y without the surfaces' side force: fed back through (4.19), the deflections would close a fast
        # loop aileron -> phi* -> p* -> aileron that the guidance has no business in
        if not self._heavy:
            arg = (-gains.k_v * s.v_air + s.r * s.u_air - s.p * s.w_air - aero.Y0 / self.model.inertia.mass_kg) / \
                (self.g * ctheta)
        else:  # the turn rate the heading loop asks for (3.16, with this guidance's k_psi), not the measured r
            rate = clamp(self._sp.psi_dot - gains.k_psi * wrap_rad(s.psi - psi), -self._max_turn_rate,
                         self._max_turn_rate)
            turn = self._turn_filter(rate * ctheta)
            arg = (-gains.k_v * s.v_air + turn * s.u_air - aero.Y0 / self.model.inertia.mass_kg) / (self.g * ctheta)
        limit = self._sin_bank
        return math.asin(limit if arg > limit else -limit if arg < -limit else arg)

    def _continuous_heading(self, psi: float) -> float:
        """``psi`` (rad) plus the whole turns that keep the commanded heading continuous from one step to the next
        (an orbit turns it past +-pi; the command filter's derivative must not see the jump)."""
        psi += self._heading_turns
        last = self._last_heading
        if last is not None:
            if psi - last > math.pi:
                self._heading_turns -= TWO_PI
                psi -= TWO_PI
            elif psi - last < -math.pi:
                self._heading_turns += TWO_PI
                psi += TWO_PI
        self._last_heading = psi
        return psi

    def _fill(self, phi: float, theta: float, psi: float, u_cmd: float, u_dot: float, h_cmd: float, y_cmd: float,
              phase: str) -> Setpoint:
        """The setpoint of these commands (rad, m/s, m), their derivatives through the command filter. ``psi`` may
        run past +-pi (an orbit): the filter sees it continuous, the controller wraps the heading error."""
        sp = self._sp
        psi = self._continuous_heading(psi)
        sp.phi, sp.theta, sp.psi = phi, theta, psi
        sp.phi_dot, sp.theta_dot, sp.psi_dot = self._d_attitude(phi, theta, psi)
        sp.u, sp.u_dot = u_cmd, u_dot
        sp.h_cmd, sp.y_cmd, sp.phase, sp.throttle_idle = h_cmd, y_cmd, phase, False
        sp.max_heading_rate = math.nan
        return sp
