"""Open-loop runs from JSBSim's trim (`ae2ctl run open-loop`): perturbed at t = 0, trim inputs held."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from ..airframe.model import AircraftModel, load_model
from ..analysis.trim import Trim, trim_jsbsim
from ..control.hold import HoldInputs
from ..core.errors import UserError
from ..core.types import InitialState, State
from ..core.units import R2D
from ..estimation.truth import FullStatePassThrough
from ..sensors.truth import PerfectStateSensor
from ..sim.fdm import Fdm
from ..sim.loop import RunResult, simulate
from .common import initial_from_trim, inputs_from_trim, state_json, write_json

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
    model = model or load_model(aircraft, fdm.root)
    trim = trim_jsbsim(fdm, airspeed_mps, altitude_m)
    inputs = inputs_from_trim(trim, model)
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
    if out_dir is not None:
        log.write_csv(Path(out_dir) / "log.csv")
        write_json(Path(out_dir) / "summary.json", summary)
    return OpenLoopRun(result, trim, start, summary)


