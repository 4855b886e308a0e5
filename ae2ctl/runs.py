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


def inputs_from_trim(trim: Trim, servo_dc_gain_deg: float) -> Inputs:
    """The JSBSim inputs that hold a trim: throttle and the PWM commands of its deflections."""
    return Inputs(trim.throttle, trim.elevator * R2D / servo_dc_gain_deg, trim.aileron * R2D / servo_dc_gain_deg,
                  trim.rudder * R2D / servo_dc_gain_deg)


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
    gain = model.data.servo_dc_gain if hasattr(model, "data") else 1.0  # type: ignore[attr-defined]
    inputs = inputs_from_trim(trim, gain)
    start = fdm.initialize(perturbed(initial_from_trim(trim), perturbation), inputs)
    start = State(**vars(start))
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
