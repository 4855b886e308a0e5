"""Open-loop runs from JSBSim's trim (`ae2ctl run open-loop`): perturbed at t = 0, trim inputs held."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from ..airframe.model import AircraftModel
from ..analysis.identify import model_for
from ..analysis.trim import Trim, trim_jsbsim
from ..control.hold import HoldInputs
from ..core.errors import UserError
from ..core.types import InitialState, State
from ..core.units import R2D
from ..estimation.truth import FullStatePassThrough
from ..sensors.truth import PerfectStateSensor
from ..sim.fdm import Fdm
from ..sim.loop import Envelope, RunResult, simulate
from .common import initial_from_trim, inputs_from_trim, open_run_directory, state_json, write_run

# --perturb NAME=VALUE: name -> (InitialState field, factor from the flag's unit to SI)
PERTURBATIONS: dict[str, tuple[str, float]] = {
    "Vt_mps": ("Vt", 1.0), "alpha_deg": ("alpha", math.pi / 180), "beta_deg": ("beta", math.pi / 180),
    "theta_deg": ("theta", math.pi / 180), "phi_deg": ("phi", math.pi / 180), "psi_deg": ("psi", math.pi / 180),
    "p_dps": ("p", math.pi / 180), "q_dps": ("q", math.pi / 180), "r_dps": ("r", math.pi / 180),
    "h_m": ("h", 1.0),
}


def parse_perturbations(items: list[str]) -> dict[str, float]:
    """``["alpha_deg=2", ...]`` -> ``{"alpha_deg": 2.0}``; a bad or repeated item is a UserError naming it."""
    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or name not in PERTURBATIONS:
            raise UserError(f"--perturb {item!r}: expected NAME=VALUE with NAME one of {', '.join(PERTURBATIONS)}")
        if name in out:
            raise UserError(f"--perturb {item!r}: {name} is given twice ({name}={out[name]:g} before): give each "
                            f"name once")
        try:
            number = float(value)
        except ValueError:
            raise UserError(f"--perturb {item!r}: {value!r} is not a number") from None
        if not math.isfinite(number):
            raise UserError(f"--perturb {item!r}: expected a finite number")
        out[name] = number
    return out


def _perturbed_limits(contact_reach_m: float) -> dict[str, tuple[float, float]]:
    """Where each perturbed start value must lie, in the flag's unit: inside the loop's envelope
    (:class:`~ae2ctl.sim.loop.Envelope`), rates below one turn a second, and airborne."""
    env = Envelope()
    return {"Vt_mps": (env.Vt_min, env.Vt_max), "alpha_deg": (-env.alpha_max * R2D, env.alpha_max * R2D),
            "beta_deg": (-env.beta_max * R2D, env.beta_max * R2D), "theta_deg": (-env.theta_max * R2D, env.theta_max * R2D),
            "phi_deg": (-env.phi_max * R2D, env.phi_max * R2D), "psi_deg": (-180.0, 180.0),
            "p_dps": (-360.0, 360.0), "q_dps": (-360.0, 360.0), "r_dps": (-360.0, 360.0),
            "h_m": (contact_reach_m, 5000.0)}


def check_perturbations(perturbation: dict[str, float], start: InitialState, contact_reach_m: float) -> None:
    """Refuse a perturbation whose start cannot be flown (outside the envelope, underground); names the range."""
    limits = _perturbed_limits(contact_reach_m)
    for name, value in perturbation.items():
        field_name, factor = PERTURBATIONS[name]
        base = getattr(start, field_name) / factor
        lo, hi = limits[name]
        if not lo <= base + value <= hi:
            raise UserError(f"--perturb {name}={value:g}: the start would be {name.split('_')[0]} = {base + value:.4g}, "
                            f"outside {lo:.4g}..{hi:.4g} {name.split('_', 1)[1].replace('dps', 'deg/s').replace('mps', 'm/s')}: "
                            f"expected {name} in {lo - base:.4g}..{hi - base:.4g}")


def perturbed(initial: InitialState, perturbation: dict[str, float]) -> InitialState:
    """The initial state plus the perturbations (in their flag units)."""
    changes = {}
    for name, value in perturbation.items():
        field_name, factor = PERTURBATIONS[name]
        changes[field_name] = getattr(initial, field_name) + value * factor
    return replace(initial, **changes)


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
    model = model or model_for(fdm)
    trim = trim_jsbsim(fdm, airspeed_mps, altitude_m)
    check_perturbations(perturbation, initial_from_trim(trim), fdm.contact_reach_m)
    run_dir = open_run_directory(out_dir)
    try:
        return _fly_open_loop(fdm, model, trim, airspeed_mps, altitude_m, duration_s, perturbation, run_dir,
                              aircraft, log_every)
    finally:
        if run_dir is not None:
            run_dir.close()


def _fly_open_loop(fdm: Fdm, model: AircraftModel, trim: Trim, airspeed_mps: float, altitude_m: float,
                   duration_s: float, perturbation: dict[str, float], run_dir, aircraft: str,
                   log_every: int) -> OpenLoopRun:
    inputs = inputs_from_trim(trim)
    start = fdm.initialize(perturbed(initial_from_trim(trim), perturbation), inputs)
    result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), None, HoldInputs(inputs), duration_s,
                      log_every=log_every)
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
    if run_dir is not None:
        write_run(run_dir, log, summary)
    return OpenLoopRun(result, trim, start, summary)


