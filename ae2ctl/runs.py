"""Runs that start from trim: what `ae2ctl run ...` executes, writing log.csv and summary.json."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

from .airframe.model import AircraftModel, load_model
from .errors import UserError
from .fdm import Fdm, InitialState, Inputs, State
from .interfaces import HoldInputs, TruthStateSource
from .sim import RunResult, simulate
from .trim import Trim, trim_jsbsim

R2D = 180.0 / math.pi

# --perturb NAME=VALUE: name -> (InitialState field, factor from the flag's unit to SI)
PERTURBATIONS: dict[str, tuple[str, float]] = {
    "Vt_mps": ("Vt", 1.0), "alpha_deg": ("alpha", math.pi / 180), "beta_deg": ("beta", math.pi / 180),
    "theta_deg": ("theta", math.pi / 180), "phi_deg": ("phi", math.pi / 180), "psi_deg": ("psi", math.pi / 180),
    "p_dps": ("p", math.pi / 180), "q_dps": ("q", math.pi / 180), "r_dps": ("r", math.pi / 180),
    "h_m": ("h", 1.0),
}


def parse_perturbations(items: list[str]) -> dict[str, float]:
    """``["alpha_deg=2", ...]`` -> ``{"alpha_deg": 2.0}``; a bad item is a UserError naming it."""
    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or name not in PERTURBATIONS:
            raise UserError(f"--perturb {item!r}: expected NAME=VALUE with NAME one of {', '.join(PERTURBATIONS)}")
        try:
            number = float(value)
        except ValueError:
            raise UserError(f"--perturb {item!r}: {value!r} is not a number") from None
        if not math.isfinite(number):
            raise UserError(f"--perturb {item!r}: expected a finite number")
        out[name] = number
    return out


def initial_from_trim(trim: Trim, x: float = -1200.0, y: float = 0.0, psi: float = 0.0) -> InitialState:
    """The trimmed flight as an initial state at runway position (x, y), heading psi."""
    return InitialState(x=x, y=y, h=trim.altitude_m, Vt=trim.airspeed_mps, alpha=trim.alpha, beta=trim.beta,
                        theta=trim.theta, psi=psi)


def inputs_from_trim(trim: Trim, model: AircraftModel) -> Inputs:
    """The JSBSim inputs that hold a trim: throttle and the steady PWM commands of its deflections (2.46)."""
    gain = -model.servo_a_per_s / model.servo_b_per_s  # steady deg per PWM unit
    return Inputs(trim.throttle, trim.elevator * R2D / gain, trim.aileron * R2D / gain, trim.rudder * R2D / gain)


def perturbed(initial: InitialState, perturbation: dict[str, float]) -> InitialState:
    """The initial state plus the perturbations (in their flag units)."""
    changes = {}
    for name, value in perturbation.items():
        field_name, factor = PERTURBATIONS[name]
        changes[field_name] = getattr(initial, field_name) + value * factor
    return replace(initial, **changes)


def state_json(s: State) -> dict[str, float]:
    """A state with unit-suffixed keys."""
    return {"t_s": s.t, "x_m": s.x, "y_m": s.y, "h_m": s.h, "Vt_mps": s.Vt, "alpha_deg": s.alpha * R2D,
            "beta_deg": s.beta * R2D, "p_dps": s.p * R2D, "q_dps": s.q * R2D, "r_dps": s.r * R2D,
            "phi_deg": s.phi * R2D, "theta_deg": s.theta * R2D, "psi_deg": s.psi * R2D,
            "u_mps": s.u, "v_mps": s.v, "w_mps": s.w}


def write_json(path: Path, payload: dict) -> None:
    """Write a JSON file (NaN written as null)."""
    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(clean(payload), indent=2) + "\n")


@dataclass
class OpenLoopRun:
    """An open-loop run's result and where its files are."""

    result: RunResult
    trim: Trim
    start: State
    summary: dict


def run_open_loop(airspeed_mps: float = 20.0, altitude_m: float = 100.0, duration_s: float = 60.0,
                  perturbation: dict[str, float] | None = None, out_dir: Path | None = None,
                  aircraft: str = "ae2", fdm: Fdm | None = None, model: AircraftModel | None = None,
                  log_every: int = 1) -> OpenLoopRun:
    """Trim with JSBSim's trim, apply the perturbation at t = 0, fly with the trim inputs held."""
    if not (math.isfinite(duration_s) and 0 < duration_s <= 3600):
        raise UserError(f"--duration-s {duration_s}: expected 0 < duration <= 3600 s")
    perturbation = perturbation or {}
    fdm = fdm or Fdm(aircraft)
    model = model or load_model(aircraft, fdm.root)
    trim = trim_jsbsim(fdm, airspeed_mps, altitude_m)
    inputs = inputs_from_trim(trim, model)
    start = fdm.initialize(perturbed(initial_from_trim(trim), perturbation), inputs)
    result = simulate(fdm, TruthStateSource(), None, HoldInputs(inputs), duration_s, log_every=log_every)
    log = result.log
    deviation = {}
    for column, key in (("Vt_mps", "Vt"), ("h_m", "h"), ("theta_deg", "theta"), ("alpha_deg", "alpha"),
                        ("beta_deg", "beta"), ("phi_deg", "phi")):
        ref = getattr(start, key) * (R2D if column.endswith("_deg") else 1.0)
        deviation[column] = float(abs(log.column(column) - ref).max())
    summary = {"kind": "open-loop", "aircraft": aircraft, "success": result.success,
               "failure_reasons": result.failure_reasons, "airspeed_mps": airspeed_mps, "altitude_m": altitude_m,
               "duration_s": duration_s, "dt_s": fdm.dt_s, "perturbation": perturbation, "trim": trim.as_json(),
               "start": state_json(start), "end": {c: log.last(c) for c in log.columns},
               "max_abs_deviation_from_start": deviation}
    if out_dir is not None:
        log.write_csv(Path(out_dir) / "log.csv")
        write_json(Path(out_dir) / "summary.json", summary)
    return OpenLoopRun(result, trim, start, summary)


@dataclass
class ManeuverRun:
    """A 3-2-1-1 manoeuvre run: the result, its trim, and the tracking figures."""

    result: RunResult
    trim: Trim
    tracking: dict
    summary: dict


def tracking_report(log, axis: str, switch_times_s: tuple[float, ...], trim: Trim,
                    settle_band_deg: float = 0.5) -> dict:
    """Per step of the sequence: time for |error| to fall below the band and stay there until the next step.

    Also the largest airspeed deviation from trim and the largest excursion of the held axes.
    """
    t = log.column("t_s")
    column = {"pitch": "theta", "heading": "psi", "bank": "phi"}[axis]
    actual, cmd = log.column(f"{column}_deg"), log.column(f"{column}_cmd_deg")
    error = (actual - cmd + 180.0) % 360.0 - 180.0
    steps = []
    ends = list(switch_times_s[1:]) + [float(t[-1])]
    for start, end in zip(switch_times_s, ends):
        window = (t >= start) & (t < end)
        tw, ew = t[window], abs(error[window])
        outside = tw[ew >= settle_band_deg]
        settle = float(outside[-1] - start + (t[1] - t[0])) if outside.size else 0.0
        steady = float(ew[tw >= min(start + 3.0, end)].max()) if (tw >= min(start + 3.0, end)).any() else float("nan")
        steps.append({"start_s": start, "end_s": end, "settling_time_s": settle,
                      "max_abs_error_after_3s_deg": steady, "final_abs_error_deg": float(ew[-1])})
    held = {"pitch": ("phi", "psi"), "heading": ("phi", "theta"), "bank": ("theta", "psi")}[axis]
    held_dev = {}
    for name in held:
        a, c = log.column(f"{name}_deg"), log.column(f"{name}_cmd_deg")
        held_dev[f"{name}_max_abs_error_deg"] = float(abs((a - c + 180.0) % 360.0 - 180.0).max())
    return {"axis": axis, "band_deg": settle_band_deg, "steps": steps,
            "worst_settling_time_s": max(s["settling_time_s"] for s in steps),
            "worst_error_after_3s_deg": max(s["max_abs_error_after_3s_deg"] for s in steps),
            "airspeed_max_abs_deviation_mps": float(abs(log.column("Vt_mps") - trim.airspeed_mps).max()),
            "held_axes": held_dev,
            "saturated_steps": int(log.column("saturated").sum())}


def run_maneuver(axis: str, out_dir: Path | None = None, airspeed_mps: float = 20.0, altitude_m: float = 100.0,
                 amplitude_deg: float = 5.0, unit_s: float = 5.0, duration_s: float | None = None,
                 aircraft: str = "ae2", fdm: Fdm | None = None, model: AircraftModel | None = None,
                 figures: bool = True, gains=None) -> ManeuverRun:
    """Section 3.6: the 20 m/s, 100 m trim at x = -1200 m; a 3-2-1-1 on ``axis`` after 5 s."""
    from .control.ndi import NdiController, NdiGains
    from .guidance.maneuver import AXES, ManeuverGuidance, Sequence3211

    if not (math.isfinite(amplitude_deg) and 0 < abs(amplitude_deg) <= 45):
        raise UserError(f"--amplitude-deg {amplitude_deg}: expected 0 < |amplitude| <= 45 deg")
    if not (math.isfinite(unit_s) and 0.5 <= unit_s <= 60):
        raise UserError(f"--unit-s {unit_s}: expected 0.5..60 s")
    if axis not in AXES:
        raise UserError(f"--axis {axis!r}: expected one of {', '.join(AXES)}")
    sequence = Sequence3211(math.radians(amplitude_deg), unit_s, 5.0)
    fdm = fdm or Fdm(aircraft)
    model = model or load_model(aircraft, fdm.root)
    trim = trim_jsbsim(fdm, airspeed_mps, altitude_m)
    if axis == "pitch":
        _check_pitch_reach(model, trim, amplitude_deg)
    inputs = inputs_from_trim(trim, model)
    start = fdm.initialize(initial_from_trim(trim), inputs)
    controller = NdiController(model, fdm.dt_s, gains or NdiGains(), gravity_mps2=trim.gravity_mps2)
    controller.reset(start, trim.throttle)
    guidance = ManeuverGuidance(axis, trim.theta, start.u, start.psi, sequence)
    duration = duration_s if duration_s is not None else sequence.switch_times_s[-1] + 20.0
    result = simulate(fdm, TruthStateSource(), guidance, controller, duration)
    tracking = tracking_report(result.log, axis, sequence.switch_times_s, trim)
    summary = {"kind": "maneuver", "aircraft": aircraft, "axis": axis, "success": result.success,
               "failure_reasons": result.failure_reasons, "amplitude_deg": amplitude_deg, "unit_s": unit_s,
               "switch_times_s": list(sequence.switch_times_s), "trim": trim.as_json(), "tracking": tracking}
    if out_dir is not None:
        out_dir = Path(out_dir)
        result.log.write_csv(out_dir / "log.csv")
        write_json(out_dir / "summary.json", summary)
        if figures:
            from .plots import maneuver_figures
            summary["figures"] = [str(p) for p in maneuver_figures(result.log, axis, out_dir)]
            write_json(out_dir / "summary.json", summary)
    return ManeuverRun(result, trim, tracking, summary)


def _check_pitch_reach(model: AircraftModel, trim: Trim, amplitude_deg: float) -> None:
    """A pitch step the airplane cannot hold in a steady climb or descent at the trim speed is refused.

    Holding theta = theta_trim + A at constant speed is a steady climb with gamma ~ A; it needs
    the elevator and throttle of that trim.
    """
    from .trim import trim_model
    for sign in (1.0, -1.0):
        try:
            trim_model(model, trim.airspeed_mps, trim.altitude_m, trim.density_kgpm3, trim.gravity_mps2,
                       gamma_rad=math.radians(sign * amplitude_deg))
        except UserError as exc:
            raise UserError(f"--amplitude-deg {amplitude_deg}: a pitch of {sign * amplitude_deg:+g} deg about "
                            f"trim cannot be held at {trim.airspeed_mps:g} m/s ({exc})") from None
