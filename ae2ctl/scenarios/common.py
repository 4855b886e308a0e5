"""What every run shares: the start from a trim, the trim's inputs, states as unit-suffixed JSON."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..airframe.model import AircraftModel
from ..analysis.trim import Trim
from ..core.types import InitialState, Inputs, State
from ..core.units import R2D


def initial_from_trim(trim: Trim, x: float = -1200.0, y: float = 0.0, psi: float = 0.0) -> InitialState:
    """The trimmed flight as an initial state at runway position (x, y), heading psi."""
    return InitialState(x=x, y=y, h=trim.altitude_m, Vt=trim.airspeed_mps, alpha=trim.alpha, beta=trim.beta,
                        theta=trim.theta, psi=psi)


def inputs_from_trim(trim: Trim, model: AircraftModel) -> Inputs:
    """The JSBSim inputs that hold a trim: throttle and the steady PWM commands of its deflections (2.46)."""
    gain = -model.servo_a_per_s / model.servo_b_per_s  # steady deg per PWM unit
    return Inputs(trim.throttle, trim.elevator * R2D / gain, trim.aileron * R2D / gain, trim.rudder * R2D / gain)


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
