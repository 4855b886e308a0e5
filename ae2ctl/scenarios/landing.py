"""Landing runs: scenario, path, guidance, NDI autopilot, JSBSim, touchdown, rollout, summary."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from ..airframe.model import AircraftModel
from ..analysis.identify import model_for
from ..analysis.trim import Trim, level_throttle, trim_airspeed_for_alpha, trim_jsbsim
from ..control.choice import controller_for
from ..control.ndi import NdiController, NdiGains
from ..core.angles import wrap_deg
from ..core.errors import NoTrimError, UserError
from ..core.roles import Estimator, Sensors
from ..core.types import InitialState, State
from ..core.units import R2D
from ..environment.wind import WindField
from ..estimation.truth import FullStatePassThrough
from ..guidance.approach import ApproachPlan, RoutePlanner
from ..guidance.approach_laws import ApproachGuidance
from ..guidance.landing_laws import LandingGains, LandingGuidance
from ..guidance.path import (APPROACH_DESCENT_DEG, TAILWIND_FLATTENING_MIN_FRACTION, LandingPath, UnflyableStart,
                             plan_landing)
from ..sensors.truth import PerfectStateSensor
from ..sim.fdm import Fdm
from ..sim.loop import Envelope, RunResult, simulate
from ..sim.rundir import RunDirectory
from . import figure_worker
from .common import figure_format, inputs_from_trim, state_json, write_run
from .landing_scenario import (SCENARIO_RANGES, LandingCriteria, Scenario, load_criteria, load_scenario,  # noqa: F401
                               scenario_toml)


# The planned pitch at touchdown must leave this much room above the flare's pitch floor
# (LandingGains.flare_pitch_min_deg, thesis 4.2.2) for the height loop to push the nose down (less, and the flare
# floats long: docs/modelling.md).
FLARE_PITCH_MARGIN_DEG = 1.5
DESCENT_IDLE_MARGIN = 0.05  # a planned descent keeps the throttle this far above idle, for the speed loop


@dataclass
class LandingRun:
    """A landing's result, plan and summary."""

    result: RunResult
    path: LandingPath
    trim: Trim
    summary: dict


@dataclass(frozen=True)
class LandingSetup:
    """One landing built before anything flies: its scenario checked, its settings, the trim at the start, its path.

    Built once by :func:`setup_landing`, then flown by :func:`landing_loop` and judged by :func:`landing_summary`.
    """

    scenario: Scenario
    criteria: LandingCriteria
    guidance_gains: LandingGains
    ndi_gains: NdiGains
    trim: Trim  # JSBSim's trim at the start's airspeed and height
    path: LandingPath  # planned for the trim's air density and gravity (from the fix when ``approach`` is set)
    V_td: float  # the touchdown airspeed, m/s
    approach: ApproachPlan | None = None  # the approach from anywhere to the path's start; None: the direct one
    planner: RoutePlanner | None = None  # the approach from anywhere's planner (a go-around plans with it)
    go_around_final: LandingPath | None = None  # the landing path from a fix, flown after a go-around


def setup_landing(scenario: Scenario, fdm: Fdm, model: AircraftModel, criteria: LandingCriteria | None = None,
                  guidance_gains: LandingGains | None = None, ndi_gains: NdiGains | None = None) -> LandingSetup:
    """Check ``scenario`` against the aircraft's ranges, read its sensor file (EKF), trim JSBSim at the start and
    plan the path: every input error is a UserError raised here, before anything flies. ``criteria``,
    ``guidance_gains``, ``ndi_gains``: None for the aircraft's (:func:`~ae2ctl.scenarios.profile.profile_for`)."""
    from .profile import profile_for

    profile = profile_for(model)
    scenario.validated(profile.ranges)
    guidance_gains = with_scenario_limits(guidance_gains or profile.guidance, scenario)
    if scenario.estimator == "ekf":  # the sensor data file's errors
        from ..sensors.config import load_sensor_config
        load_sensor_config(scenario_sensor_file(scenario, fdm.aircraft, fdm.root), scenario.control_rate_hz)
    trim = start_trim(fdm, scenario.airspeed_mps, scenario.h0_m)
    rho, g = trim.density_kgpm3, trim.gravity_mps2
    V_td = trim_airspeed_for_alpha(model, math.radians(scenario.touchdown_pitch_deg), rho, g)
    tailwind = tailwind_mps(scenario.wind.speed_mps, scenario.wind.from_deg, fdm.runway.heading_deg)
    glideslope = glideslope_in_tailwind_deg(scenario.glideslope_deg, V_td, tailwind)
    planning = replace(scenario, glideslope_deg=glideslope) if glideslope != scenario.glideslope_deg else scenario
    planner = route_planner(planning, model, rho, g, guidance_gains)
    path, V_td, approach = plan_route(planning, model, rho, g, guidance_gains, planner)
    final = path if approach is not None else _final_for(planning, path, V_td, guidance_gains)
    return LandingSetup(scenario, criteria or profile.criteria, guidance_gains, ndi_gains or profile.ndi, trim,
                        path, V_td, approach, planner, final)


TAILWIND_MIN_MPS = 0.01  # less than this along the runway is no tailwind (a crosswind's rounding)
# a start the airplane cannot hold level (above its ceiling at that airspeed) begins in the shallowest steady descent
# it holds, tried in these steps down to this flight-path angle (deg); with none it is refused
START_DESCENT_STEP_DEG = 0.5
START_DESCENT_MAX_DEG = 4.0


def start_trim(fdm: Fdm, airspeed_mps: float, h_m: float) -> Trim:
    """JSBSim's trim at the start: level, or where the airplane cannot hold level flight at ``h_m`` and
    ``airspeed_mps`` (full throttle short of the drag, high up), the shallowest steady descent it holds
    (``START_DESCENT_STEP_DEG`` steps to ``START_DESCENT_MAX_DEG``): the approach from anywhere brings it down
    anyway. A NoTrimError (the start refused) when neither exists: below the stall speed, or beyond the throttle
    even descending."""
    try:
        return trim_jsbsim(fdm, airspeed_mps, h_m)
    except NoTrimError as level:
        steps = int(round(START_DESCENT_MAX_DEG / START_DESCENT_STEP_DEG))
        for k in range(1, steps + 1):
            try:
                return trim_jsbsim(fdm, airspeed_mps, h_m, gamma_rad=-math.radians(k * START_DESCENT_STEP_DEG))
            except NoTrimError:
                continue
        raise NoTrimError(f"{level}; nor in a steady descent of up to {START_DESCENT_MAX_DEG:g} deg") from None


def tailwind_mps(w20_mps: float, from_deg: float, runway_heading_deg: float) -> float:
    """The mean wind's component along the runway at 6.1 m (W20), positive from behind (a tailwind), m/s."""
    return -w20_mps * math.cos(math.radians(from_deg - runway_heading_deg))


def glideslope_in_tailwind_deg(glideslope_deg: float, airspeed_mps: float, tailwind_mps: float) -> float:
    """The glideslope flown over the ground (deg) in a tailwind of ``tailwind_mps`` (W20, along the runway): the one
    whose descent relative to the air at ``airspeed_mps`` is ``glideslope_deg``, atan(tan(glideslope) V / (V +
    tailwind)); the scenario's own in calm air and in a headwind.

    Over the ground a tailwind steepens the air-relative descent a glideslope asks for: 4 deg at 16 m/s with 6 m/s
    from behind is 5.5 deg through the air, steeper than the AE-2's idle glide, and the airplane floats into the flare
    fast and long. The flattened glideslope keeps the descent the airplane flies through the air the planned one; it
    is never flatter than 3/4 of the scenario's (``TAILWIND_FLATTENING_MIN_FRACTION``: the AE-2's 4 deg to the
    thesis's shallowest, 3 deg), nor steeper than the scenario's."""
    if tailwind_mps < TAILWIND_MIN_MPS:
        return glideslope_deg
    flattened = math.degrees(math.atan(math.tan(math.radians(glideslope_deg)) * airspeed_mps
                                       / (airspeed_mps + tailwind_mps)))
    return max(TAILWIND_FLATTENING_MIN_FRACTION * glideslope_deg, min(glideslope_deg, flattened))


def with_scenario_limits(gains: LandingGains, scenario: Scenario) -> LandingGains:
    """``gains`` with the scenario's approach keys: ``approach_bank_deg``, ``final_length_m``,
    ``pattern_height_max_m`` (the lowest final no higher), ``gate_height_m``; and its ``gust_angle_gain``."""
    return replace(gains, approach_bank_deg=scenario.approach_bank_deg, final_length_m=scenario.final_length_m,
                   pattern_height_max_m=scenario.pattern_height_max_m, gate_height_m=scenario.gate_height_m,
                   gust_angle_gain=scenario.gust_angle_gain,
                   pattern_height_min_m=min(gains.pattern_height_min_m, scenario.pattern_height_max_m))


def _final_for(scenario: Scenario, path: LandingPath, V_td: float, gains: LandingGains) -> LandingPath:
    """The landing path from a fix that a go-around from the direct approach ``path`` flies: its final at the
    direct path's glideslope entry height (within the gains' pattern heights)."""
    from ..guidance.path import plan_final
    h = min(gains.pattern_height_max_m, max(gains.pattern_height_min_m, path.hg))
    return plan_final(h, scenario.glideslope_deg, scenario.aim_point_x_m, scenario.touchdown_x_m,
                      scenario.touchdown_sink_mps, V_td, gains.final_length_m)


def route_planner(scenario: Scenario, model: AircraftModel, rho: float, g: float, gains: LandingGains) -> RoutePlanner:
    """The approach from anywhere's planner for this scenario: turns at ``gains.approach_bank_deg`` at the ground
    speed of the airspeed plus the mean wind at the highest height flown, climbs and descents within what the
    throttle holds (:func:`approach_climb_deg`, :func:`approach_descent_deg`)."""
    from ..environment.wind import shear_speed_mps
    top = max(scenario.h0_m, gains.pattern_height_max_m)
    wind = shear_speed_mps(scenario.wind.speed_mps, top) if scenario.wind.speed_mps else 0.0
    radius = (scenario.airspeed_mps + wind) ** 2 / (g * math.tan(math.radians(gains.approach_bank_deg)))
    return RoutePlanner(radius, math.tan(math.radians(approach_descent_deg(model, scenario.airspeed_mps, rho, g))),
                        math.tan(math.radians(approach_climb_deg(model, scenario.airspeed_mps, rho, g))))


def plan_route(scenario: Scenario, model: AircraftModel, rho: float, g: float,
               guidance_gains: LandingGains = LandingGains(),
               planner: RoutePlanner | None = None) -> tuple[LandingPath, float, ApproachPlan | None]:
    """The (checked) scenario's route at air density ``rho`` and gravity ``g``: (path, touchdown airspeed m/s,
    approach plan or None).

    The direct approach of :func:`prepare` (a line to the glideslope, thesis 4.1) where it exists and the start
    heads within :data:`DIRECT_HEADING_LIMIT_DEG` of that line; else the approach from anywhere
    (:func:`plan_approach_from_anywhere`): the landing path from a final approach fix and the turns, lines and
    orbits to it, by ``planner`` (None: :func:`route_planner`'s). Refused (UserError) only what neither can fly."""
    try:
        path, V_td = prepare(scenario, model, rho, g, guidance_gains)
    except UnflyableStart:
        pass
    else:
        course = math.atan2(-path.y0, path.xg - path.x0)
        if abs(wrap_deg(scenario.psi0_deg - math.degrees(course))) <= DIRECT_HEADING_LIMIT_DEG:
            return path, V_td, None
    return plan_approach_from_anywhere(scenario, model, rho, g, guidance_gains, planner)


# the direct approach is flown from a start heading within this of its line (the landing table's starts head up to
# 105 deg off it and land); beyond, the turn onto it is not planned and the approach from anywhere is
DIRECT_HEADING_LIMIT_DEG = 120.0
SAFE_START_HEIGHT_M = 15.0  # the approach from anywhere starts no lower (times the aircraft's distance scale)
CLIMB_THRUST_MARGIN = 0.1  # a planned climb leaves the throttle this far below full, for the speed loop
PATTERN_HEIGHT_CANDIDATES = 25  # heights tried for the final between the gains' pattern heights


def plan_approach_from_anywhere(scenario: Scenario, model: AircraftModel, rho: float, g: float,
                                gains: LandingGains,
                                planner: RoutePlanner | None = None) -> tuple[LandingPath, float, ApproachPlan]:
    """The landing path from a final approach fix ``gains.final_length_m`` before the glideslope, and the approach
    to it (:func:`route_planner`), the final's height the one between the gains' pattern heights with the shortest
    route."""
    from ..guidance.path import plan_final
    from .profile import profile_for

    k = profile_for(model).distance_scale
    safe = SAFE_START_HEIGHT_M * k
    if scenario.h0_m < safe:
        raise UserError(f"--h0-m {scenario.h0_m:g}: below the safe height of {safe:g} m the approach from anywhere "
                        f"starts from: start higher")
    V_td = trim_airspeed_for_alpha(model, math.radians(scenario.touchdown_pitch_deg), rho, g)
    _check_touchdown_pitch(scenario, model, rho, g, gains)
    wheel = model.wheel_height_m(math.radians(scenario.touchdown_pitch_deg))
    lo, hi = gains.pattern_height_min_m, gains.pattern_height_max_m
    heights = sorted({min(hi, max(lo, scenario.h0_m - wheel)),
                      *(lo + (hi - lo) * i / (PATTERN_HEIGHT_CANDIDATES - 1) for i in range(PATTERN_HEIGHT_CANDIDATES))})
    planner = planner or route_planner(scenario, model, rho, g, gains)
    best = None
    for h in heights:
        final = plan_final(h, scenario.glideslope_deg, scenario.aim_point_x_m, scenario.touchdown_x_m,
                           scenario.touchdown_sink_mps, V_td, gains.final_length_m)
        plan = planner.plan(scenario.x0_m, scenario.y0_m, scenario.h0_m, math.radians(scenario.psi0_deg), final.x0,
                            h + wheel)
        if best is None or plan.length_m < best[1].length_m - 1e-6:
            best = (final, plan)
    assert best is not None
    return best[0], V_td, best[1]


def approach_climb_deg(model: AircraftModel, airspeed_mps: float, rho: float, g: float) -> float:
    """The steepest climb planned: 5 deg, or less where the throttle would rise above ``CLIMB_THRUST_MARGIN``
    below full at the approach speed (at least 0.5 deg: a climb is planned slow where the throttle cannot hold more)."""
    level = level_throttle(model, airspeed_mps, rho, g)
    sin_c = (1.0 - CLIMB_THRUST_MARGIN - level) * (model.max_thrust_N - model.idle_thrust_N) / (model.inertia.mass_kg * g)
    return max(0.5, min(APPROACH_DESCENT_DEG, math.degrees(math.asin(max(-1.0, min(1.0, sin_c))))))


def prepare(scenario: Scenario, model: AircraftModel, rho: float, g: float,
            guidance_gains: LandingGains = LandingGains()) -> tuple[LandingPath, float]:
    """Plan the (checked) scenario's path at air density ``rho`` (kg/m^3) and gravity ``g`` (m/s^2); returns the
    path and the touchdown airspeed (m/s).

    Refused here (a UserError), before anything flies: a path that does not exist (:func:`plan_landing`), and a
    touchdown whose planned pitch sits so close to the flare's pitch floor that the airplane
    cannot descend and floats (at --touchdown-pitch-deg 2 it floated 6.8 km).
    """
    V_td = trim_airspeed_for_alpha(model, math.radians(scenario.touchdown_pitch_deg), rho, g)
    path = plan_landing(scenario.x0_m, scenario.y0_m, scenario.h0_m, scenario.glideslope_deg,
                        scenario.aim_point_x_m, scenario.touchdown_x_m, scenario.touchdown_sink_mps, V_td,
                        x0_min_m=SCENARIO_RANGES["x0_m"][0],
                        descent_deg=approach_descent_deg(model, scenario.airspeed_mps, rho, g))
    _check_touchdown_pitch(scenario, model, rho, g, guidance_gains)
    return path, V_td


def _check_touchdown_pitch(scenario: Scenario, model: AircraftModel, rho: float, g: float,
                           guidance_gains: LandingGains) -> None:
    """A UserError when the planned pitch at touchdown sits too close to the flare's floor (see :func:`prepare`)."""
    floor = guidance_gains.flare_pitch_min_deg + FLARE_PITCH_MARGIN_DEG

    def touchdown_theta_deg(pitch_deg: float) -> float:  # the planned pitch at touchdown: alpha_td + gamma_td
        speed = trim_airspeed_for_alpha(model, math.radians(pitch_deg), rho, g)
        return pitch_deg - math.degrees(math.atan2(scenario.touchdown_sink_mps, speed))

    theta_td_deg = touchdown_theta_deg(scenario.touchdown_pitch_deg)
    if theta_td_deg < floor:
        lowest = math.floor(scenario.touchdown_pitch_deg * 10.0) / 10.0
        while touchdown_theta_deg(lowest) < floor and lowest < SCENARIO_RANGES["touchdown_pitch_deg"][1]:
            lowest = round(lowest + 0.1, 1)
        raise UserError(f"--touchdown-pitch-deg {scenario.touchdown_pitch_deg:g} with --touchdown-sink-mps "
                        f"{scenario.touchdown_sink_mps:g}: the pitch at touchdown would be {theta_td_deg:.2f} deg, too "
                        f"close to the flare's floor of {guidance_gains.flare_pitch_min_deg:g} deg to descend (the "
                        f"airplane floats): expected --touchdown-pitch-deg at least {lowest:g} deg "
                        f"or a lower sink rate")


def approach_descent_deg(model: AircraftModel, airspeed_mps: float, rho: float, g: float) -> float:
    """The steepest descent planned from above: 5 deg, or less where the throttle would fall below
    ``DESCENT_IDLE_MARGIN`` above idle at the approach speed (the AE-2 has no spoilers: idle is its brake)."""
    level = level_throttle(model, airspeed_mps, rho, g)
    sin_d = (level - DESCENT_IDLE_MARGIN) * (model.max_thrust_N - model.idle_thrust_N) / (model.inertia.mass_kg * g)
    return min(APPROACH_DESCENT_DEG, math.degrees(math.asin(max(-1.0, min(1.0, sin_d)))))


def duration_limit_s(scenario: Scenario, path: LandingPath, V_td: float,
                     guidance_gains: LandingGains = LandingGains(), g: float = 9.81,
                     approach: ApproachPlan | None = None, planner: RoutePlanner | None = None,
                     final: LandingPath | None = None) -> float:
    """How long a landing may fly before it is called a failure: ``max_duration_s``, or (0) sized from the path.

    Sized: twice the time to fly the path (the approach from anywhere, the approach line, a half turn at the bank
    limit, glideslope and flare) at the slower of the approach and touchdown speeds less the mean wind (its
    speed at the start's height: all of it a headwind; at least half the airspeed), plus 60 s and the rollout;
    on an approach from anywhere with its gate (``planner`` and the go-around's ``final`` given), room for its
    go-arounds.
    """
    if scenario.max_duration_s > 0:
        return scenario.max_duration_s
    slow = min(scenario.airspeed_mps, V_td)
    if scenario.wind.speed_mps:
        from ..environment.wind import shear_speed_mps
        slow = max(0.5 * slow, slow - shear_speed_mps(scenario.wind.speed_mps, scenario.h0_m))
    turn_radius = scenario.airspeed_mps ** 2 / (g * math.tan(math.radians(guidance_gains.max_bank_deg)))
    length = math.hypot(path.xg - path.x0, path.y0) + math.pi * turn_radius + (path.x_td - path.xg)
    if approach is not None:
        length += approach.length_m
    if approach is not None and planner is not None and final is not None and guidance_gains.gate_height_m > 0.0:
        # each go-around: the climb to the final's height, a turn, back past the fix, the final and the runway
        climb = max(0.0, final.h0 - guidance_gains.gate_height_m) / planner.tan_climb
        length += guidance_gains.max_go_arounds * (climb + 2.0 * math.pi * planner.radius_m
                                                   + 2.0 * (final.x_td - final.x0))
    return 2.0 * length / slow + 60.0 + scenario.rollout_s


def run_landing(scenario: Scenario, out_dir: Path | None = None, aircraft: str = "ae2", fdm: Fdm | None = None,
                model: AircraftModel | None = None, criteria: LandingCriteria | None = None,
                guidance_gains: LandingGains | None = None, ndi_gains: NdiGains | None = None,
                figures: bool | str = True, roles: dict | None = None) -> LandingRun:
    """Fly a landing from the scenario's start to touchdown and the rollout.

    Built once, in one direction: the scenario checked, JSBSim trimmed at the start and the path planned
    (:func:`setup_landing`: every input error is raised here, before the run directory is touched), the roles
    built at the start (:func:`landing_loop`), the loop flown, the summary made (:func:`landing_summary`).
    With ``out_dir``: the folder is then locked and cleared, ``scenario.toml`` written (an interrupted run can
    be replayed), the landing flown, and ``log.csv``, the figures and ``summary.json`` (last) written.
    ``figures``: True (PNG), a format of :data:`~ae2ctl.sim.rundir.FIGURE_FORMATS` ("png", "pdf", "svg"), or
    False for none. ``criteria``, ``guidance_gains``, ``ndi_gains``: None for the aircraft's
    (:func:`~ae2ctl.scenarios.profile.profile_for`). The scenario's ``airframe`` is set on JSBSim's airplane for
    this run (the on-board model stays nominal). ``roles``: {"guidance" | "controller" | "estimator" |
    "sensors": object} flown in place of the default ones.
    """
    fdm = fdm or Fdm(aircraft)
    model = model or model_for(fdm)
    for name in roles or {}:
        if name not in ("guidance", "controller", "estimator", "sensors"):
            raise ValueError(f"role {name!r}: expected guidance, controller, estimator or sensors")
    if scenario.airframe.any and model.standard_controls:
        raise UserError("[airframe]: the term-group scales and the payload are properties of the aircraft ae2ctl "
                        "generates (the AE-2); a stock aircraft has neither: remove the [airframe] table")
    from .airframe_differences import flying
    with flying(fdm, scenario.airframe):  # the scenario's airplane (nothing to change without [airframe])
        setup = setup_landing(scenario, fdm, model, criteria, guidance_gains, ndi_gains)
        if out_dir is None:
            return _fly_landing(setup, fdm, model, roles)
        run_dir = RunDirectory(out_dir)
        run_dir.check()
        fmt = figure_format(figures) if figures else None
        worker = figure_worker.start() if figures else None  # forked before the lock exists: it never holds it
        try:
            with run_dir:
                run_dir.write_text("scenario.toml", scenario_toml(setup.scenario, setup.criteria))
                run = _fly_landing(setup, fdm, model, roles)
                if fmt is not None:
                    write_run(run_dir, run.result.log, run.summary, "landing", fmt, worker=worker)
                else:
                    write_run(run_dir, run.result.log, run.summary)
                return run
        finally:
            if worker is not None:
                worker.close()


@dataclass
class LandingLoop:
    """Everything :func:`~ae2ctl.sim.loop.simulate` needs to fly one landing from its start (the FDM initialised)."""

    guidance: LandingGuidance  # an ApproachGuidance (the approach, then the landing guidance)
    controller: NdiController
    limit_s: float
    environment: WindField | None = None  # None: calm air
    control_every: int = 1  # JSBSim steps per autopilot step
    log_every: int = 1  # JSBSim steps per row of the log
    sensors: Sensors = field(default_factory=PerfectStateSensor)
    estimator: Estimator = field(default_factory=FullStatePassThrough)
    envelope: Envelope = Envelope()

    def fly(self, fdm: Fdm, model: AircraftModel, rollout_s: float) -> RunResult:
        """The landing's simulation loop: sensors, estimator, landing guidance, NDI."""
        return simulate(fdm, self.sensors, self.estimator, self.guidance, self.controller,
                        self.limit_s, model=model, landing=True, rollout_s=rollout_s,
                        on_touchdown=self.guidance.touchdown, environment=self.environment,
                        control_every=self.control_every, envelope=self.envelope, log_every=self.log_every)


def landing_loop(setup: LandingSetup, fdm: Fdm, model: AircraftModel) -> LandingLoop:
    """Put the airplane at the start in trimmed level flight at (x0, y0, h0), heading psi0; build the roles."""
    from .profile import profile_for

    scenario, trim, path, V_td = setup.scenario, setup.trim, setup.path, setup.V_td
    initial = InitialState(x=scenario.x0_m, y=scenario.y0_m, h=scenario.h0_m, Vt=trim.airspeed_mps,
                           alpha=trim.alpha, theta=trim.theta, psi=math.radians(scenario.psi0_deg))
    wind = WindField(scenario.wind, scenario.seed, fdm.runway.heading_deg)
    start = fdm.initialize(initial, inputs_from_trim(trim), wind.mean_wind_ned(initial.x, initial.y, initial.h))
    alpha_td = math.radians(scenario.touchdown_pitch_deg)
    every = int(round(1.0 / (fdm.dt_s * scenario.control_rate_hz)))  # JSBSim steps per autopilot step
    period = fdm.dt_s * every
    guidance = ApproachGuidance(setup.approach, setup.planner, setup.go_around_final, path, model, start.u_air,
                                V_td * math.cos(alpha_td), period, setup.guidance_gains, trim.gravity_mps2,
                                model.wheel_height_m(alpha_td), touchdown_airspeed_mps=V_td)
    controller = controller_for(scenario.inner_loop, model, period, setup.ndi_gains, trim.gravity_mps2)
    controller.reset(start, trim.throttle)
    limit_s = duration_limit_s(scenario, path, V_td, setup.guidance_gains, trim.gravity_mps2, setup.approach,
                               setup.planner, setup.go_around_final)
    loop = LandingLoop(guidance, controller, limit_s, None if scenario.wind.calm else wind, every,
                       log_every=int(round(1.0 / (fdm.dt_s * scenario.log_rate_hz))),
                       envelope=profile_for(model).envelope)
    if scenario.estimator == "ekf":
        loop.sensors, loop.estimator = ekf_roles(scenario, fdm, start, trim.gravity_mps2, period, model)
    return loop


def build_landing_loop(scenario: Scenario, fdm: Fdm, model: AircraftModel,
                       guidance_gains: LandingGains | None = None, ndi_gains: NdiGains | None = None) -> LandingLoop:
    """The loop of one landing of ``scenario``, ready to fly: checked, trimmed, its path planned, its roles built
    (the FDM initialised at the start)."""
    return landing_loop(setup_landing(scenario, fdm, model, None, guidance_gains, ndi_gains), fdm, model)


def scenario_sensor_file(scenario: Scenario, aircraft: str, root: Path | None) -> Path:
    """The scenario's sensor data file: its ``sensor_file`` (a relative path from the working directory, else from
    the JSBSim root, where ``aircraft/ae2/sensors_rtk.toml`` is), else ``aircraft/<name>/sensors.toml``."""
    from ..core.paths import jsbsim_root
    from ..sensors.config import sensor_file
    if not scenario.sensor_file:
        return sensor_file(aircraft, root)
    path = Path(scenario.sensor_file).expanduser()
    if not path.is_absolute() and not path.exists() and ((root or jsbsim_root()) / path).exists():
        return (root or jsbsim_root()) / path
    return path


def ekf_roles(scenario: Scenario, fdm: Fdm, start: State, gravity_mps2: float, period_s: float,
              model: AircraftModel | None = None):
    """The sensor suite of the airplane's sensors.toml and the EKF on it, seeded from the scenario's seed."""
    import numpy as np

    from ..estimation.ekf import EkfEstimator, initial_state, tuning_for_turbulence
    from ..sensors.config import load_sensor_config
    from ..sensors.suite import SensorSuite

    config = load_sensor_config(scenario_sensor_file(scenario, fdm.aircraft, fdm.root), 1.0 / period_s)
    sensors = SensorSuite(config, scenario.seed, gravity_mps2, scenario.sensor_faults)
    w20 = scenario.wind.turbulence_setting()[0] if scenario.wind.turbulence != "none" else 0.0
    tuning = tuning_for_turbulence(w20)  # the operator's setting for the forecast turbulence
    x0 = initial_state(start, config, tuning, np.random.default_rng([scenario.seed, 0xE4F]))
    return sensors, EkfEstimator(config, x0, gravity_mps2, period_s, fdm.runway.heading_deg, tuning, model)


def _fly_landing(setup: LandingSetup, fdm: Fdm, model: AircraftModel, roles: dict | None = None) -> LandingRun:
    """Build the roles at the start, the ones in ``roles`` in place of the defaults, fly, and make the summary."""
    loop = landing_loop(setup, fdm, model)
    for name, role in (roles or {}).items():
        setattr(loop, name, role)
    result = loop.fly(fdm, model, setup.scenario.rollout_s)
    summary = landing_summary(setup.scenario, loop.guidance.path, setup.V_td, result, setup.criteria, setup.trim,
                              loop.limit_s, loop.guidance.flare_ground_speed_mps)
    # the path flown: its flare solved again for the ground speed the wind gave
    problem = loop.guidance.flare_problem  # the last replan found no flare: the run flew the one before
    summary["path"]["flare_replan_problem"] = problem
    summary["aircraft"] = fdm.aircraft
    summary["runway_heading_deg"] = fdm.runway.heading_deg
    summary["approach"] = approach_summary(setup, loop.guidance)
    summary["go_arounds"] = getattr(loop.guidance, "go_arounds", 0)
    summary["go_around_reasons"] = list(getattr(loop.guidance, "go_around_reasons", []))
    if problem and not summary["success"]:
        summary["failure_reasons"].append(problem)
    estimator = loop.estimator
    if hasattr(estimator, "rejected"):  # what the filter found wrong with its sensors (the EKF)
        summary["estimator"] = {"airspeed_failed_at_s": getattr(estimator, "airspeed_failed_at_s", None),
                                "rangefinder_failed_at_s": getattr(estimator, "rangefinder_failed_at_s", None),
                                "rejected_readings": dict(estimator.rejected)}
    if setup.scenario.sensor_faults.any and not summary["success"]:
        summary["failure_reasons"].append(f"flown with injected sensor faults: "
                                          f"{setup.scenario.sensor_faults.description()}")
    return LandingRun(result, loop.guidance.path, setup.trim, summary)


def approach_summary(setup: LandingSetup, guidance=None) -> dict:
    """summary.json's ``approach``: how the start was brought to the landing path (docs/outputs.md): the plan
    from the start (after a go-around, the route flown since)."""
    went_around = guidance is not None and getattr(guidance, "go_arounds", 0) > 0
    plan = guidance.plan if went_around else setup.approach
    path = guidance.path if went_around else setup.path
    out = {"planned": "direct" if plan is None else "from anywhere", "fix_x_m": path.x0,
           "fix_h_m": path.h0, "length_m": 0.0 if plan is None else plan.length_m,
           "orbits": 0 if plan is None else plan.orbits,
           "turn_radius_m": None if plan is None else plan.radius_m}
    route = plan.sampled() if plan is not None else {"distance_m": [], "x_m": [], "y_m": [], "h_m": []}
    out.update({f"route_{key}": values for key, values in route.items()})
    return out


def landing_summary(scenario: Scenario, path: LandingPath, V_td: float, result: RunResult,
                    criteria: LandingCriteria, trim: Trim, limit_s: float,
                    flare_ground_speed_mps: float | None = None) -> dict:
    """summary.json of a landing: the touchdown state, the targets, success and its reasons."""
    reasons = list(result.failure_reasons)
    td = result.touchdown
    keys = ("touchdown_x_m", "touchdown_y_m", "touchdown_sink_mps", "touchdown_theta_deg", "touchdown_phi_deg",
            "touchdown_Vt_mps", "touchdown_psi_deg", "touchdown_drift_mps", "touchdown_crab_deg")
    touchdown = dict.fromkeys(keys, float("nan"))
    if td is None:
        if not reasons:
            reasons.append(f"no touchdown within the {limit_s:.0f} s limit")
    else:
        s = td.state
        touchdown = {"touchdown_x_m": s.x, "touchdown_y_m": s.y, "touchdown_sink_mps": -s.h_dot,
                     "touchdown_theta_deg": s.theta * R2D, "touchdown_phi_deg": s.phi * R2D,
                     "touchdown_Vt_mps": s.Vt, "touchdown_psi_deg": s.psi * R2D,
                     "touchdown_drift_mps": s.v, "touchdown_crab_deg": crab_deg(s)}
        reasons = criteria.failures(s, scenario.touchdown_x_m, td.struck) + reasons
    return {"kind": "landing", **touchdown, "target_x_m": scenario.touchdown_x_m,
            "target_sink_mps": scenario.touchdown_sink_mps, "success": not reasons, "failure_reasons": reasons,
            "touchdown_t_s": td.state.t if td else float("nan"), "end_t_s": result.end_time_s,
            "duration_limit_s": limit_s,
            "scenario": asdict(scenario), "criteria": asdict(criteria),
            "path": {"glideslope_deg": math.degrees(path.gamma), "glideslope_entry_x_m": path.xg, "glideslope_entry_h_m": path.hg, "flare_x_m": path.flare.xf,
                     "flare_h_m": path.flare.hf, "flare_hc_m": path.flare.hc, "flare_kx_per_m": path.flare.kx,
                     "aim_point_x_m": path.x_aim, "touchdown_speed_mps": V_td,
                     "flare_ground_speed_mps": V_td if flare_ground_speed_mps is None else flare_ground_speed_mps},
            "trim": trim.as_json(),
            "touchdown_state": state_json(td.state) if td else None}


def crab_deg(s: State) -> float:
    """Heading minus ground track, deg, wrapped to +-180 (positive: the nose right of the track)."""
    return wrap_deg(math.degrees(s.psi - math.atan2(s.y_dot, s.x_dot)))


def _windy(wind: dict) -> bool:
    return bool(wind["speed_mps"] or wind["turbulence"] != "none" or wind["gusts"] or wind["downburst"])


def _flown_on(scenario: dict) -> str:
    """The estimator and the inner loop a landing flew with, for its report."""
    loop = {"indi": "incremental NDI", "ndi": "the thesis's NDI"}.get(scenario.get("inner_loop", ""), "")
    if scenario.get("estimator") == "ekf":
        where = scenario.get("sensor_file") or "the aircraft's sensors.toml"
        estimator = f"the EKF on {where}"
    else:
        estimator = "the true state"
    return f"{estimator}, {loop} inner loop" if loop else estimator


def report(summary: dict) -> str:
    """The one-screen text report of a landing."""
    s = summary
    ok = "SUCCESS" if s["success"] else "FAILED"
    sc, p = s["scenario"], s["path"]
    lines = [
        f"{s.get('aircraft', 'ae2')} landing: {ok}" + (f"  (wind {sc['wind']['speed_mps']:g} m/s from {sc['wind']['from_deg']:g} deg, "
                                  f"turbulence {sc['wind']['turbulence']})" if _windy(sc['wind']) else ""),
        f"  flown on    {_flown_on(sc)}",
        f"  start       x0 {sc['x0_m']:.0f} m, y0 {sc['y0_m']:.0f} m, h0 {sc['h0_m']:.0f} m, "
        f"psi0 {sc['psi0_deg']:.0f} deg, {sc['airspeed_mps']:.1f} m/s",
        f"  path        glideslope {p['glideslope_deg']:.2f} deg from x = {p['glideslope_entry_x_m']:.0f} m; flare "
        f"from x = {p['flare_x_m']:.1f} m, h = {p['flare_h_m']:.2f} m; touchdown speed {p['touchdown_speed_mps']:.2f} m/s",
        f"  touchdown   t = {s['touchdown_t_s']:.1f} s",
        f"    x         {s['touchdown_x_m']:8.2f} m    (target {s['target_x_m']:g} m, error "
        f"{s['touchdown_x_m'] - s['target_x_m']:+.2f} m)",
        f"    y         {s['touchdown_y_m']:8.2f} m",
        f"    sink      {s['touchdown_sink_mps']:8.3f} m/s  (target {s['target_sink_mps']:g} m/s)",
        f"    pitch     {s['touchdown_theta_deg']:8.2f} deg",
        f"    bank      {s['touchdown_phi_deg']:8.2f} deg",
        f"    heading   {s['touchdown_psi_deg']:8.2f} deg  (crab {s['touchdown_crab_deg']:+.2f} deg from the track)",
        f"    drift     {s['touchdown_drift_mps']:8.2f} m/s  (sideways, body y)",
        f"    airspeed  {s['touchdown_Vt_mps']:8.2f} m/s",
    ]
    if s["failure_reasons"]:
        lines.append("  why:")
        lines += [f"    - {r}" for r in s["failure_reasons"]]
    return "\n".join(lines)
