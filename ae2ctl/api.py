"""Fly landings from Python: :func:`land`, its :class:`LandingResult`, and the roles it flies with.

    import ae2ctl
    r = ae2ctl.land(x0_m=-1500, wind={"speed_mps": 4, "from_deg": 90})
    print(r.success, r.failure_reasons, r.summary["touchdown_x_m"])
    df = r.to_dataframe()                      # log.csv's columns: t_s, x_m, h_m, theta_deg, ...
    again = ae2ctl.land(r.scenario)            # the same run, bit for bit
    r.save("runs/mine")                        # the run directory `ae2ctl land --out` writes

    roles = ae2ctl.default_roles()             # the objects land() would fly with
    r = ae2ctl.land(controller=MyController(roles.controller))

Units are SI and angles as the names say (``_m``, ``_mps``, ``_deg``); the runway frame is x along the runway from
the threshold, y to its right, h up (docs/outputs.md: the runway frame).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .core.errors import UserError
from .core.roles import Controller, Estimator, LandingGuidanceRole, Sensors
from .scenarios.landing_scenario import LandingCriteria, Scenario

# what the landing loop and its summary use of each role (the protocols of ae2ctl.roles)
_MEMBERS = {"guidance": ("setpoint", "touchdown", "path", "flare_ground_speed_mps", "flare_problem"),
            "controller": ("command",), "estimator": ("estimate",), "sensors": ("measure",)}
_PROTOCOLS = {"guidance": "LandingGuidanceRole", "controller": "Controller", "estimator": "Estimator",
              "sensors": "Sensors"}
_FLYING: dict[str, tuple] = {}  # aircraft name -> (Fdm, AircraftModel), built once per process


def _flying(aircraft: str):
    """The FDM and on-board model of ``aircraft`` (the CLI's names: ae2, c172p, ...), built on first use."""
    if aircraft not in _FLYING:
        from .analysis.identify import model_for
        from .sim.fdm import Fdm
        fdm = Fdm(aircraft)
        _FLYING[aircraft] = (fdm, model_for(fdm))
    return _FLYING[aircraft]


def _scenario(scenario: Scenario | str | Path | None, aircraft: str, keys: dict[str, Any]) -> Scenario:
    """``scenario`` (a Scenario, a TOML path, or None: the aircraft's defaults) with ``keys`` over it (each key
    parsed as a scenario file's; the ranges are checked once, when the landing is set up)."""
    from .scenarios.landing_scenario import load_scenario
    from .scenarios.profile import profile_for
    _fdm, model = _flying(aircraft)
    profile = profile_for(model)
    if scenario is None:
        base = profile.scenario
    elif isinstance(scenario, Scenario):
        base = scenario
    elif isinstance(scenario, (str, Path)):
        base = load_scenario(Path(scenario), base=profile.scenario)
    else:
        raise UserError(f"scenario {scenario!r}: expected an ae2ctl.Scenario, a TOML file's path or None")
    return base.replace(**keys)


@dataclass
class Roles:
    """The objects one landing flies with (:mod:`ae2ctl.roles`); wrap or subclass one and give it to :func:`land`."""

    sensors: Sensors
    estimator: Estimator
    guidance: LandingGuidanceRole
    controller: Controller


def default_roles(scenario: Scenario | str | Path | None = None, *, aircraft: str = "ae2", **keys) -> Roles:
    """The roles :func:`land` would fly ``scenario`` (with ``keys`` over it) with, built for its start: the
    sensors and the estimator of its ``estimator`` key, the landing guidance on its planned path, the NDI or
    INDI autopilot of its ``inner_loop`` key. Each is new: fly it once."""
    from .scenarios.landing import build_landing_loop
    scenario = _scenario(scenario, aircraft, keys)
    fdm, model = _flying(aircraft)
    from .scenarios.airframe_differences import flying
    with flying(fdm, scenario.airframe):  # the scenario's airplane
        loop = build_landing_loop(scenario, fdm, model)
    return Roles(loop.sensors, loop.estimator, loop.guidance, loop.controller)


class LandingResult:
    """One landing flown by :func:`land`: its summary (``summary.json``'s dict), its log, its scenario."""

    def __init__(self, run, scenario: Scenario, criteria: LandingCriteria, aircraft: str) -> None:
        self._run, self.scenario, self.criteria, self.aircraft = run, scenario, criteria, aircraft

    @property
    def summary(self) -> dict:
        """``summary.json``'s content: the touchdown (``touchdown_x_m``, ``touchdown_sink_mps``, ...), the targets,
        ``success``, ``failure_reasons``, the scenario, the criteria, the path and the trim."""
        return self._run.summary

    @property
    def success(self) -> bool:
        """True when the touchdown met every criterion (and nothing failed on the way)."""
        return bool(self._run.summary["success"])

    @property
    def failure_reasons(self) -> list[str]:
        """Why not, one sentence each (empty on a success)."""
        return list(self._run.summary["failure_reasons"])

    def to_dataframe(self):
        """The log as a pandas DataFrame: log.csv's columns, names and units (one row per JSBSim step)."""
        return self._run.result.log.to_dataframe()

    def save(self, out_dir: str | Path, figures: bool | str = True) -> Path:
        """Write the run directory as ``ae2ctl land --out`` does (scenario.toml, log.csv, the figures, summary.json
        last) into ``out_dir`` (created; a folder holding other files is refused). ``figures``: True (PNG), "png",
        "pdf" or "svg", or False for none. Returns its path."""
        from .scenarios.common import figure_format, write_run
        from .scenarios.landing_scenario import scenario_toml
        from .sim.rundir import RunDirectory
        out = Path(out_dir)
        run_dir = RunDirectory(out)
        run_dir.check()
        with run_dir:
            run_dir.write_text("scenario.toml", scenario_toml(self.scenario, self.criteria))
            write_run(run_dir, self._run.result.log, dict(self._run.summary), "landing" if figures else None,
                      figure_format(figures) if figures else "png")
        return out

    def __repr__(self) -> str:
        s = self._run.summary
        return (f"LandingResult(success={self.success}, touchdown_x_m={s['touchdown_x_m']:.2f}, "
                f"touchdown_sink_mps={s['touchdown_sink_mps']:.3f}, failure_reasons={self.failure_reasons!r})")


def land(scenario: Scenario | str | Path | None = None, *, guidance: LandingGuidanceRole | None = None,
         controller: Controller | None = None, estimator: Estimator | None = None, sensors: Sensors | None = None,
         aircraft: str = "ae2", criteria: LandingCriteria | None = None, **keys) -> LandingResult:
    """Fly one landing and return its :class:`LandingResult`.

    ``scenario``: an :class:`ae2ctl.Scenario`, a scenario TOML file's path, or None (the aircraft's defaults);
    ``keys``: scenario keys over it, as a scenario file names them (``x0_m=-1500``, ``h0_m=80``,
    ``wind={"speed_mps": 4, "from_deg": 90}``, ``estimator="ekf"``, ``inner_loop="ndi"``, ``seed=3``).
    ``guidance``, ``controller``, ``estimator``, ``sensors``: a role given replaces the default one
    (:func:`default_roles`; the protocols are in :mod:`ae2ctl.roles`); ``estimator="truth"`` or ``"ekf"`` (a
    string) is the scenario key. ``aircraft``: ae2 (default) or a JSBSim
    aircraft's name. ``criteria``: the success criteria (None: the aircraft's). Bad keys raise
    :class:`ae2ctl.UserError` with the command line's one-line message.
    """
    from .scenarios.landing import run_landing
    from .scenarios.profile import profile_for
    if isinstance(estimator, str):  # the scenario key (estimator="ekf"), not a role
        keys["estimator"], estimator = estimator, None
    scenario = _scenario(scenario, aircraft, keys)
    fdm, model = _flying(aircraft)
    criteria = criteria or profile_for(model).criteria
    roles = {name: role for name, role in (("guidance", guidance), ("controller", controller),
                                            ("estimator", estimator), ("sensors", sensors)) if role is not None}
    for name, role in roles.items():
        missing = [m for m in _MEMBERS[name] if not hasattr(role, m)]
        if missing:
            raise UserError(f"{name} {type(role).__name__}: lacks {', '.join(missing)} (what the landing loop uses: "
                            f"ae2ctl.roles.{_PROTOCOLS[name]}); subclass or wrap ae2ctl.default_roles().{name}")
    run = run_landing(scenario, None, aircraft, fdm, model, criteria=criteria, figures=False, roles=roles)
    return LandingResult(run, scenario, criteria, aircraft)


class ManeuverResult:
    """A 3-2-1-1 flown by :func:`fly_maneuver`: success, the tracking figures, the summary and the log."""

    def __init__(self, run) -> None:
        self._run = run

    @property
    def success(self) -> bool:
        """True when the run flew to its end without a failure."""
        return bool(self._run.result.success)

    @property
    def failure_reasons(self) -> list[str]:
        """Why not (empty on a success)."""
        return list(self._run.result.failure_reasons)

    @property
    def tracking(self) -> dict:
        """Per step: settling time into +-0.5 deg (s), the worst error after 3 s (deg); the held axes' excursions."""
        return self._run.tracking

    @property
    def summary(self) -> dict:
        """``summary.json``'s content (the CLI's ``ae2ctl run maneuver``)."""
        return self._run.summary

    def to_dataframe(self):
        """The log as a pandas DataFrame (log.csv's columns)."""
        return self._run.result.log.to_dataframe()


def fly_maneuver(axis: str, *, amplitude_deg: float = 5.0, unit_s: float = 5.0, airspeed_mps: float | None = None,
                 altitude_m: float = 100.0, aircraft: str = "ae2", inner_loop: str | None = None) -> ManeuverResult:
    """The 3-2-1-1 of thesis section 3.6 on ``axis`` ("pitch", "heading" or "bank"): steps of ``amplitude_deg``
    about trim, ``unit_s`` per unit, from the trim at ``airspeed_mps`` (None: the aircraft's approach speed) and
    ``altitude_m``; ``inner_loop``: "ndi" or "indi" (None: the aircraft's)."""
    from .scenarios.maneuver import run_maneuver
    fdm, model = _flying(aircraft)
    return ManeuverResult(run_maneuver(axis, None, airspeed_mps, altitude_m, amplitude_deg, unit_s, aircraft=aircraft,
                                       fdm=fdm, model=model, figures=False, inner_loop=inner_loop))


def trim(airspeed_mps: float | None = None, altitude_m: float = 100.0, *, aircraft: str = "ae2") -> dict:
    """JSBSim's level trim at ``airspeed_mps`` (None: the aircraft's approach speed) and ``altitude_m``: alpha,
    theta, throttle and the surfaces, with their units in the keys (``ae2ctl trim --json``'s)."""
    from .analysis.trim import trim_jsbsim
    from .scenarios.profile import profile_for
    fdm, model = _flying(aircraft)
    speed = profile_for(model).scenario.airspeed_mps if airspeed_mps is None else airspeed_mps
    return trim_jsbsim(fdm, speed, altitude_m).as_json()
