"""Landing runs: scenario, path, guidance, NDI autopilot, JSBSim, touchdown, rollout, summary."""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

from ..airframe.model import AircraftModel, load_model
from ..analysis.trim import Trim, trim_airspeed_for_alpha, trim_jsbsim
from ..control.ndi import NdiController, NdiGains
from ..core.errors import UserError
from ..core.types import InitialState, State
from ..core.units import R2D
from ..estimation.truth import FullStatePassThrough
from ..guidance.landing_laws import LandingGains, LandingGuidance
from ..guidance.path import LandingPath, plan_landing
from ..sensors.truth import PerfectStateSensor
from ..sim.fdm import Fdm
from ..sim.loop import RunResult, simulate
from ..sim.rundir import RunDirectory
from .common import inputs_from_trim, state_json, write_run


@dataclass(frozen=True)
class Scenario:
    """A landing: where it starts and what touchdown it aims for. Keys carry their units."""

    x0_m: float = -2000.0
    y0_m: float = 0.0
    h0_m: float = 100.0
    psi0_deg: float = 0.0
    airspeed_mps: float = 20.0
    touchdown_x_m: float = 100.0
    touchdown_sink_mps: float = 0.3
    glideslope_deg: float = 4.0
    aim_point_x_m: float = 60.0
    touchdown_pitch_deg: float = 6.0
    rollout_s: float = 3.0
    max_duration_s: float = 400.0

    def validated(self) -> "Scenario":
        """This scenario, or a UserError naming the first value out of its range."""
        ranges = {"x0_m": (-20000.0, -100.0), "y0_m": (-5000.0, 5000.0), "h0_m": (1.0, 2000.0),
                  "psi0_deg": (-180.0, 180.0), "airspeed_mps": (12.0, 28.0), "touchdown_x_m": (0.0, 2000.0),
                  "touchdown_sink_mps": (0.0, 5.0), "glideslope_deg": (-90.0, 90.0),
                  "aim_point_x_m": (-2000.0, 2000.0), "touchdown_pitch_deg": (2.0, 8.0), "rollout_s": (0.0, 60.0),
                  "max_duration_s": (1.0, 7200.0)}
        for f in fields(self):
            value = getattr(self, f.name)
            lo, hi = ranges[f.name]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise UserError(f"{_flag(f.name)} {value!r}: expected a number in {lo:g}..{hi:g}")
            if not lo <= value <= hi:
                raise UserError(f"{_flag(f.name)} {value:g}: expected {lo:g}..{hi:g}")
        return self


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _read_toml(path: Path) -> dict:
    try:
        with Path(path).open("rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise UserError(f"--scenario {path}: no such file") from None
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"--scenario {path}: not valid TOML ({exc})") from None


def load_scenario(path: Path, overrides: dict[str, float] | None = None) -> Scenario:
    """Read a TOML scenario (top-level keys are Scenario's fields), then apply ``overrides``.

    An optional ``[criteria]`` table sets the success criteria (see :func:`load_criteria`).
    """
    raw = _read_toml(path)
    raw.pop("criteria", None)
    known = {f.name for f in fields(Scenario)}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise UserError(f"--scenario {path}: unknown keys {', '.join(unknown)}; expected some of {', '.join(sorted(known))}")
    for key, value in raw.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise UserError(f"--scenario {path}: {key} = {value!r}: expected a number")
    scenario = Scenario(**{k: float(v) for k, v in raw.items()})
    return replace(scenario, **(overrides or {}))


def scenario_toml(s: Scenario, criteria: "LandingCriteria | None" = None) -> str:
    """The scenario (and its success criteria) as a TOML file a user can edit and pass back with --scenario."""
    lines = ["# ae2ctl landing scenario (ae2ctl land --scenario FILE); units in the key names"]
    lines += [f"{k} = {v!r}" for k, v in asdict(s).items()]
    c = criteria or LandingCriteria()
    lines += ["", "[criteria]  # what counts as a successful touchdown"]
    lines += [f"{k} = {list(v) if isinstance(v, tuple) else v!r}" for k, v in asdict(c).items()]
    return "\n".join(lines) + "\n"


def load_criteria(path: Path) -> "LandingCriteria":
    """The ``[criteria]`` table of a scenario file over the defaults (no table: the defaults)."""
    table = _read_toml(path).get("criteria", {})
    if not isinstance(table, dict):
        raise UserError(f"--scenario {path}: criteria must be a table ([criteria])")
    known = {f.name for f in fields(LandingCriteria)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise UserError(f"--scenario {path}: unknown criteria {', '.join(unknown)}; expected some of "
                        f"{', '.join(sorted(known))}")
    values: dict = {}
    for key, value in table.items():
        if key == "pitch_range_deg":
            if (not isinstance(value, list) or len(value) != 2
                    or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
                    or value[0] >= value[1]):
                raise UserError(f"--scenario {path}: criteria.pitch_range_deg = {value!r}: expected [min, max] deg")
            values[key] = (float(value[0]), float(value[1]))
        elif isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise UserError(f"--scenario {path}: criteria.{key} = {value!r}: expected a positive number")
        else:
            values[key] = float(value)
    return LandingCriteria(**values)


@dataclass(frozen=True)
class LandingCriteria:
    """What a successful touchdown is (defaults of the issue; all configurable)."""

    max_along_error_m: float = 10.0
    max_cross_error_m: float = 1.0
    max_sink_mps: float = 0.5
    pitch_range_deg: tuple[float, float] = (0.0, 8.0)
    max_abs_bank_deg: float = 5.0

    def failures(self, td: State, target_x_m: float, struck: tuple[str, ...]) -> list[str]:
        """Why a touchdown misses the criteria (empty when it meets them)."""
        out = []
        if abs(td.x - target_x_m) > self.max_along_error_m:
            out.append(f"touchdown {td.x - target_x_m:+.1f} m from the target along the runway "
                       f"(limit {self.max_along_error_m:g} m)")
        if abs(td.y) > self.max_cross_error_m:
            out.append(f"touchdown {td.y:+.2f} m off the centre line (limit {self.max_cross_error_m:g} m)")
        if -td.h_dot > self.max_sink_mps:
            out.append(f"sink rate {-td.h_dot:.2f} m/s (limit {self.max_sink_mps:g} m/s)")
        lo, hi = self.pitch_range_deg
        if not lo <= td.theta * R2D <= hi:
            out.append(f"pitch {td.theta * R2D:.1f} deg outside {lo:g}..{hi:g} deg")
        if abs(td.phi * R2D) > self.max_abs_bank_deg:
            out.append(f"bank {td.phi * R2D:+.1f} deg (limit {self.max_abs_bank_deg:g} deg)")
        if struck:
            out.append(f"structure contact at touchdown: {', '.join(struck)}")
        return out


@dataclass
class LandingRun:
    """A landing's result, plan and summary."""

    result: RunResult
    path: LandingPath
    trim: Trim
    summary: dict


def prepare(scenario: Scenario, model: AircraftModel, rho: float, g: float) -> tuple[LandingPath, float]:
    """Validate the scenario and plan its path; returns the path and the touchdown airspeed."""
    scenario.validated()
    V_td = trim_airspeed_for_alpha(model, math.radians(scenario.touchdown_pitch_deg), rho, g)
    path = plan_landing(scenario.x0_m, scenario.y0_m, scenario.h0_m, scenario.glideslope_deg,
                        scenario.aim_point_x_m, scenario.touchdown_x_m, scenario.touchdown_sink_mps, V_td)
    return path, V_td


def run_landing(scenario: Scenario, out_dir: Path | None = None, aircraft: str = "ae2", fdm: Fdm | None = None,
                model: AircraftModel | None = None, criteria: LandingCriteria = LandingCriteria(),
                guidance_gains: LandingGains = LandingGains(), ndi_gains: NdiGains = NdiGains(),
                figures: bool = True) -> LandingRun:
    """Fly a landing from the scenario's start to touchdown and the rollout.

    With ``out_dir``: every input error is raised before the folder is touched; then the folder is
    locked and cleared, ``scenario.toml`` written (an interrupted run can be replayed), the landing
    flown, and ``log.csv``, the figures and ``summary.json`` (last) written.
    """
    scenario.validated()
    model = model or load_model(aircraft, fdm.root if fdm else None)
    prepare(scenario, model, 1.225, 9.81)  # the geometry's errors before anything runs
    run_dir = RunDirectory(out_dir) if out_dir is not None else None
    if run_dir is not None:
        run_dir.check()
    fdm = fdm or Fdm(aircraft)
    trim = trim_jsbsim(fdm, scenario.airspeed_mps, scenario.h0_m)
    path, V_td = prepare(scenario, model, trim.density_kgpm3, trim.gravity_mps2)
    if run_dir is None:
        return _fly_landing(scenario, None, fdm, model, criteria, guidance_gains, ndi_gains, figures, trim, path, V_td)
    with run_dir:
        run_dir.write_text("scenario.toml", scenario_toml(scenario, criteria))
        return _fly_landing(scenario, run_dir, fdm, model, criteria, guidance_gains, ndi_gains, figures, trim, path,
                            V_td)


def _fly_landing(scenario: Scenario, run_dir: RunDirectory | None, fdm: Fdm, model: AircraftModel,
                 criteria: LandingCriteria, guidance_gains: LandingGains, ndi_gains: NdiGains, figures: bool,
                 trim: Trim, path: LandingPath, V_td: float) -> LandingRun:
    # starts in trimmed level flight at (x0, y0, h0) on heading psi0
    initial = InitialState(x=scenario.x0_m, y=scenario.y0_m, h=scenario.h0_m, Vt=trim.airspeed_mps,
                           alpha=trim.alpha, theta=trim.theta, psi=math.radians(scenario.psi0_deg))
    start = fdm.initialize(initial, inputs_from_trim(trim, model))
    alpha_td = math.radians(scenario.touchdown_pitch_deg)
    guidance = LandingGuidance(path, model, start.u, V_td * math.cos(alpha_td), fdm.dt_s, guidance_gains,
                               trim.gravity_mps2, model.wheel_height_m(alpha_td))
    controller = NdiController(model, fdm.dt_s, ndi_gains, gravity_mps2=trim.gravity_mps2)
    controller.reset(start, trim.throttle)
    result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), guidance, controller, scenario.max_duration_s,
                      model=model, landing=True,
                      rollout_s=scenario.rollout_s, on_touchdown=guidance.touchdown)
    summary = landing_summary(scenario, path, V_td, result, criteria, trim)
    if run_dir is not None:
        if figures:
            from .figures import landing_figures
            write_run(run_dir, result.log, summary, lambda d: landing_figures(result.log, path, d))
        else:
            write_run(run_dir, result.log, summary)
    return LandingRun(result, path, trim, summary)


def landing_summary(scenario: Scenario, path: LandingPath, V_td: float, result: RunResult,
                    criteria: LandingCriteria, trim: Trim) -> dict:
    """summary.json of a landing: the touchdown state, the targets, success and its reasons."""
    reasons = list(result.failure_reasons)
    td = result.touchdown
    keys = ("touchdown_x_m", "touchdown_y_m", "touchdown_sink_mps", "touchdown_theta_deg", "touchdown_phi_deg",
            "touchdown_Vt_mps", "touchdown_psi_deg")
    touchdown = dict.fromkeys(keys, float("nan"))
    if td is None:
        if not reasons:
            reasons.append(f"no touchdown within {scenario.max_duration_s:g} s")
    else:
        s = td.state
        touchdown = {"touchdown_x_m": s.x, "touchdown_y_m": s.y, "touchdown_sink_mps": -s.h_dot,
                     "touchdown_theta_deg": s.theta * R2D, "touchdown_phi_deg": s.phi * R2D,
                     "touchdown_Vt_mps": s.Vt, "touchdown_psi_deg": s.psi * R2D}
        reasons = criteria.failures(s, scenario.touchdown_x_m, td.struck) + reasons
    return {"kind": "landing", **touchdown, "target_x_m": scenario.touchdown_x_m,
            "target_sink_mps": scenario.touchdown_sink_mps, "success": not reasons, "failure_reasons": reasons,
            "touchdown_t_s": td.state.t if td else float("nan"), "end_t_s": result.end_time_s,
            "scenario": asdict(scenario), "criteria": asdict(criteria),
            "path": {"glideslope_entry_x_m": path.xg, "glideslope_entry_h_m": path.hg, "flare_x_m": path.flare.xf,
                     "flare_h_m": path.flare.hf, "flare_hc_m": path.flare.hc, "flare_kx_per_m": path.flare.kx,
                     "aim_point_x_m": path.x_aim, "touchdown_speed_mps": V_td},
            "trim": trim.as_json(),
            "touchdown_state": state_json(td.state) if td else None}


def report(summary: dict) -> str:
    """The one-screen text report of a landing."""
    s = summary
    ok = "SUCCESS" if s["success"] else "FAILED"
    sc, p = s["scenario"], s["path"]
    lines = [
        f"AE-2 landing: {ok}",
        f"  start       x0 {sc['x0_m']:.0f} m, y0 {sc['y0_m']:.0f} m, h0 {sc['h0_m']:.0f} m, "
        f"psi0 {sc['psi0_deg']:.0f} deg, {sc['airspeed_mps']:.1f} m/s",
        f"  path        glideslope {sc['glideslope_deg']:g} deg from x = {p['glideslope_entry_x_m']:.0f} m; flare "
        f"from x = {p['flare_x_m']:.1f} m, h = {p['flare_h_m']:.2f} m; touchdown speed {p['touchdown_speed_mps']:.2f} m/s",
        f"  touchdown   t = {s['touchdown_t_s']:.1f} s",
        f"    x         {s['touchdown_x_m']:8.2f} m    (target {s['target_x_m']:g} m, error "
        f"{s['touchdown_x_m'] - s['target_x_m']:+.2f} m)",
        f"    y         {s['touchdown_y_m']:8.2f} m",
        f"    sink      {s['touchdown_sink_mps']:8.3f} m/s  (target {s['target_sink_mps']:g} m/s)",
        f"    pitch     {s['touchdown_theta_deg']:8.2f} deg",
        f"    bank      {s['touchdown_phi_deg']:8.2f} deg",
        f"    heading   {s['touchdown_psi_deg']:8.2f} deg",
        f"    airspeed  {s['touchdown_Vt_mps']:8.2f} m/s",
    ]
    if s["failure_reasons"]:
        lines.append("  why:")
        lines += [f"    - {r}" for r in s["failure_reasons"]]
    return "\n".join(lines)
