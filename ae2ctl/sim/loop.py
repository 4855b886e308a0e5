"""The simulation loop: one place that shows the order of the roles at every step.

    truth        = fdm.state()                                # JSBSim's true state (checks, log)
    environment.update(fdm, truth)                            # the wind where the airplane is
    measurements = sensors.measure(fdm, truth)                # sensors read JSBSim
    state        = estimator.estimate(measurements)           # the estimator sees measurements only
    aero         = model.aero(state)                          # the on-board model, once per step
    setpoint     = guidance.setpoint(state, aero)             # attitude and speed commands
    command      = controller.command(state, setpoint, aero)  # deflections (rad), throttle (0..1)
    fdm.set_inputs(command.inputs); fdm.step()                # JSBSim
    log.append(truth, setpoint, command)

A run that produces NaN, diverges or strikes the ground with its structure ends as a
recorded failure with its reason; the log is kept in every case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from ..airframe.model import AircraftModel
from ..core.roles import Controller, Environment, Estimator, Guidance, Sensors
from ..core.errors import EstimationFailed
from ..core.types import State
from ..core.units import R2D
from .fdm import Fdm
from .log import CONTROL_COLUMNS, GUIDANCE_COLUMNS, LOG_STATE_ORDER, STATE_COLUMNS, RunLog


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


@dataclass
class RunResult:
    """What a run produced: its log, whether it ended well, and why not."""

    log: RunLog
    success: bool
    failure_reasons: list[str] = field(default_factory=list)
    end_time_s: float = 0.0
    touchdown: Touchdown | None = None


def _nan_or_diverged(s: State, env: Envelope) -> str | None:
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


def simulate(fdm: Fdm, sensors: Sensors, estimator: Estimator, guidance: Guidance | None, controller: Controller,
             duration_s: float, model: AircraftModel | None = None, log_every: int = 1, landing: bool = False,
             rollout_s: float = 0.0, envelope: Envelope = Envelope(),
             on_touchdown: Callable[[State], None] | None = None,
             environment: Environment | None = None, control_every: int = 1) -> RunResult:
    """Fly ``fdm`` (already initialised) for ``duration_s`` with the given roles.

    ``environment`` (None: calm air) is started here and updated before every step.
    ``control_every``: sensors, estimator, guidance and controller run every this many FDM steps (the
    autopilot's rate is the FDM's divided by it; its filters must be built for that period); between
    them the last inputs are held. JSBSim, the wind, the checks and the log run every step.
    ``model`` is the on-board aircraft model that guidance and control share: its aerodynamics
    are evaluated once per step at the estimated state and handed to both (None: not evaluated).
    ``landing``: ground contact by the wheels is the touchdown (recorded, then ``rollout_s``
    more seconds are flown and the run ends); otherwise any ground contact is a failure.
    A structure contact (wing tip, tail, nose) is always a failure. Failure checks and the log
    use JSBSim's true state, whatever the estimator says.
    """
    if not (isinstance(control_every, int) and control_every >= 1):
        raise ValueError(f"control_every {control_every!r}: expected a whole number >= 1")
    closed_loop = guidance is not None
    columns = [c for c, _ in STATE_COLUMNS]
    if closed_loop:
        columns += [c for c, _ in CONTROL_COLUMNS]
        columns += [c for c, _ in GUIDANCE_COLUMNS if c != "phase"]
    estimator_columns = tuple(getattr(estimator, "log_columns", ()))  # (name, description) pairs
    columns += [c for c, _ in estimator_columns]
    estimator_row = estimator.log_row if estimator_columns else None  # type: ignore[attr-defined]
    text_columns = ("phase",) if closed_loop else ()
    n_steps = int(round(duration_s / fdm.dt_s))
    log = RunLog(columns, text_columns, stored_order=LOG_STATE_ORDER + tuple(columns[len(STATE_COLUMNS):]))
    result = RunResult(log, success=True)
    touchdown_step: int | None = None
    rollout_steps = int(round(rollout_s / fdm.dt_s))
    # bound once: this loop is the per-step path (see `ae2ctl bench`)
    truth_of, measure, estimate, command_of = fdm.state, sensors.measure, estimator.estimate, controller.command
    aero_of = model.aero if model is not None else None
    if environment is not None:
        environment.start(fdm)
    wind_of = environment.update if environment is not None else None
    truth = State()
    sp = command = None
    setpoint_of = guidance.setpoint if guidance is not None else None
    wheels_on_ground, set_inputs, run = fdm.wheels_on_ground, fdm.set_inputs, fdm.exec.run
    extend, append_text = log.writers()
    reach_m = fdm.contact_reach_m + 0.5  # above this height of the CG no contact point can touch the ground
    for step in range(n_steps + 1):
        truth = truth_of(truth)
        problem = _nan_or_diverged(truth, envelope) if step % 4 == 0 else None  # a NaN stays NaN
        near_ground = truth.h < reach_m or truth.h != truth.h
        if near_ground and problem is None and touchdown_step is None and wheels_on_ground():
            touchdown_step = step
            result.touchdown = Touchdown(fdm.state(), fdm.contacts().struck)
            if on_touchdown is not None:
                on_touchdown(truth)
            if not landing:
                problem = f"hit the ground at t = {truth.t:.2f} s, x = {truth.x:.1f} m"
        if near_ground and problem is None and step % 4 == 0:
            struck = fdm.contacts().struck
            if struck:
                problem = f"structure contact ({', '.join(struck)}) at t = {truth.t:.2f} s"
        if wind_of is not None:
            wind_of(fdm, truth)
        if step % control_every == 0:
            try:
                state = estimate(measure(fdm, truth))
            except (EstimationFailed, ArithmeticError, ValueError) as exc:  # logged with the last commands, then ended
                reason = (str(exc) if isinstance(exc, EstimationFailed) else
                          f"the sensors or the estimator failed at t = {truth.t:.2f} s "
                          f"({exc.__class__.__name__}: {exc})")
                problem, state = problem or reason, None
                if command is None:  # on the first step: nothing to log
                    result.success = False
                    result.failure_reasons.append(problem)
                    break
            if state is not None:
                try:
                    aero = aero_of(state.Vt, state.alpha, state.beta, state.p, state.q, state.r, state.elevator,
                                   state.aileron, state.rudder, state.rho, state.thrust_N) if aero_of is not None \
                        else None
                    sp = setpoint_of(state, aero) if setpoint_of is not None else None
                    command = command_of(state, sp, aero)
                except (ArithmeticError, ValueError) as exc:  # a state the model, guidance or controller cannot use
                    problem = problem or (f"the on-board model, the guidance or the controller failed at "
                                          f"t = {truth.t:.2f} s ({exc.__class__.__name__}: {exc})")
                    if command is None:
                        result.success = False
                        result.failure_reasons.append(problem)
                        break
        if step % log_every == 0 or problem is not None:
            extend(fdm.row)  # the state's row, built by Fdm.state from what it read (LOG_STATE_ORDER)
            if sp is not None:
                c = command
                extend((c.inputs.throttle, sp.phi, sp.theta, sp.psi, c.p_cmd, c.q_cmd, c.r_cmd, sp.u,
                        c.elevator_cmd, c.aileron_cmd, c.rudder_cmd, c.throttle_cmd, 1.0 if c.saturated else 0.0,
                        sp.h_cmd, sp.y_cmd))
                append_text((sp.phase,))
            else:
                extend((command.inputs.throttle,))
            if estimator_row is not None:
                extend(estimator_row())
        if problem is not None:
            result.success = False
            result.failure_reasons.append(problem)
            break
        if touchdown_step is not None and step - touchdown_step >= rollout_steps:
            break
        if step == n_steps:
            if touchdown_step is not None and landing and result.success:  # the limit cut the rollout short
                result.success = False
                result.failure_reasons.append(
                    f"the time limit of {duration_s:g} s ended the rollout {(step - touchdown_step) * fdm.dt_s:.2f} s "
                    f"after touchdown, before its {rollout_s:g} s: raise max_duration_s (0 sizes it from the path)")
            break
        set_inputs(command.inputs)
        if not run():
            result.success = False
            result.failure_reasons.append(f"JSBSim stopped the run at t = {truth.t:.2f} s")
            break
    result.end_time_s = fdm["simulation/sim-time-sec"]
    return result
