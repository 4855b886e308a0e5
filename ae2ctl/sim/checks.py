"""The failure checks of every step, on JSBSim's true state: NaN and the envelope, touchdown, structure contact.

Whatever the estimator says, a run is judged on the true state: a NaN anywhere, an attitude,
incidence or airspeed beyond the :class:`Envelope`, a wing tip, tail or nose on the ground,
or (unless the run is a landing) any ground contact ends it as a failure with its reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from ..core.types import State
from ..core.units import R2D
from .fdm import Fdm


@dataclass(frozen=True)
class Envelope:
    """Limits beyond which a run is called diverged (SI, rad)."""

    alpha_max: float = math.radians(30.0)
    beta_max: float = math.radians(30.0)
    phi_max: float = math.radians(75.0)
    theta_max: float = math.radians(45.0)
    Vt_min: float = 5.0
    Vt_max: float = 60.0


@dataclass
class Touchdown:
    """The state at the first step on which JSBSim's gear carries weight."""

    state: State
    struck: tuple[str, ...] = ()


def nan_or_diverged(s: State, env: Envelope) -> str | None:
    """Why ``s`` ends the run (a NaN, or the first envelope limit it is beyond), or None."""
    total = s.x + s.y + s.h + s.u + s.v + s.w + s.p + s.q + s.r + s.phi + s.theta + s.psi + s.Vt + s.alpha + s.beta
    if not math.isfinite(total):  # one NaN or inf anywhere makes the sum non-finite
        return f"NaN in the state at t = {s.t:.2f} s"
    if (abs(s.alpha) <= env.alpha_max and abs(s.beta) <= env.beta_max and abs(s.phi) <= env.phi_max
            and abs(s.theta) <= env.theta_max and env.Vt_min <= s.Vt <= env.Vt_max):
        return None
    if abs(s.alpha) > env.alpha_max:
        return f"diverged: alpha {s.alpha * R2D:.1f} deg beyond +/-{env.alpha_max * R2D:g} deg at t = {s.t:.2f} s"
    if abs(s.beta) > env.beta_max:
        return f"diverged: beta {s.beta * R2D:.1f} deg beyond +/-{env.beta_max * R2D:g} deg at t = {s.t:.2f} s"
    if abs(s.phi) > env.phi_max:
        return f"diverged: bank {s.phi * R2D:.1f} deg beyond +/-{env.phi_max * R2D:g} deg at t = {s.t:.2f} s"
    if abs(s.theta) > env.theta_max:
        return f"diverged: pitch {s.theta * R2D:.1f} deg beyond +/-{env.theta_max * R2D:g} deg at t = {s.t:.2f} s"
    return f"diverged: airspeed {s.Vt:.1f} m/s outside {env.Vt_min:g}..{env.Vt_max:g} m/s at t = {s.t:.2f} s"


class RunChecks:
    """The per-step checks of one run on ``fdm``.

    ``landing``: the first wheel contact is the touchdown (recorded in :attr:`touchdown`,
    ``on_touchdown`` called with the true state); otherwise any ground contact is a failure.
    NaN, the envelope and structure contact are checked every ``every`` steps (a NaN stays NaN;
    contact only within reach of the ground), the touchdown on every step.
    """

    def __init__(self, fdm: Fdm, envelope: Envelope = Envelope(), landing: bool = False,
                 on_touchdown: Callable[[State], None] | None = None, every: int = 4) -> None:
        self._fdm, self._envelope, self._landing, self._on_touchdown, self._every = (
            fdm, envelope, landing, on_touchdown, every)
        self._reach_m = fdm.contact_reach_m + 0.5  # above this height of the CG no contact point can touch the ground
        self.touchdown: Touchdown | None = None
        self.touchdown_step: int | None = None

    def check(self, step: int, truth: State) -> str | None:
        """Why the run ends at ``step`` (its true state ``truth``), or None to go on."""
        problem = nan_or_diverged(truth, self._envelope) if step % self._every == 0 else None
        near_ground = truth.h < self._reach_m or truth.h != truth.h
        if not near_ground or problem is not None:
            return problem
        fdm = self._fdm
        if self.touchdown_step is None and fdm.wheels_on_ground():
            self.touchdown_step = step
            self.touchdown = Touchdown(fdm.state(), fdm.contacts().struck)
            if self._on_touchdown is not None:
                self._on_touchdown(truth)
            if not self._landing:
                return f"hit the ground at t = {truth.t:.2f} s, x = {truth.x:.1f} m"
        if step % self._every == 0:
            struck = fdm.contacts().struck
            if struck:
                return f"structure contact ({', '.join(struck)}) at t = {truth.t:.2f} s"
        return None
