"""The simulation loop: one place that shows the order of the roles at every step.

    truth        = fdm.state()                                # JSBSim's true state (checks, log)
    checks.check(step, truth)                                 # NaN, envelope, touchdown, structure
    environment.update(fdm, truth)                            # the wind where the airplane is
    measurements = sensors.measure(fdm, truth)                # sensors read JSBSim
    state        = estimator.estimate(measurements)           # the estimator sees measurements only
    aero         = model.aero(state)                          # the on-board model, once per autopilot step
    setpoint     = guidance.setpoint(state, aero)             # attitude and speed commands
    command      = controller.command(state, setpoint, aero)  # deflections (rad), throttle (0..1)
    fdm.set_inputs(command.inputs); fdm.step()                # JSBSim
    log.record(fdm.row, setpoint, command)                    # by column name (sim/log.py)

The failure checks (sim/checks.py), the roles on board at the autopilot's rate (sim/onboard.py)
and the log (sim/log.py) each live in their own module; this one puts them in order. A run that
produces NaN, diverges or strikes the ground with its structure ends as a recorded failure with
its reason; the log is kept in every case.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from ..airframe.model import AircraftModel
from ..core.roles import Controller, Environment, Estimator, Guidance, Sensors
from ..core.types import State
from .checks import Envelope, RunChecks, Touchdown
from .fdm import STATE_ROW_COLUMNS, Fdm
from .log import LoopLog, RunLog
from .onboard import OnBoard

__all__ = ["Envelope", "RunResult", "Touchdown", "simulate"]


@dataclass
class RunResult:
    """What a run produced: its log, whether it ended well, and why not."""

    log: RunLog
    success: bool
    failure_reasons: list[str] = field(default_factory=list)
    end_time_s: float = 0.0
    touchdown: Touchdown | None = None


def simulate(fdm: Fdm, sensors: Sensors, estimator: Estimator, guidance: Guidance | None, controller: Controller,
             duration_s: float, model: AircraftModel | None = None, log_every: int = 1, landing: bool = False,
             rollout_s: float = 0.0, envelope: Envelope = Envelope(),
             on_touchdown: Callable[[State], None] | None = None,
             environment: Environment | None = None, control_every: int = 1) -> RunResult:
    """Fly ``fdm`` (already initialised) for ``duration_s`` with the given roles.

    ``environment`` (None: calm air) is started here and updated before every step.
    ``control_every``: sensors, estimator, guidance and controller run every this many FDM steps
    (:class:`~ae2ctl.sim.onboard.OnBoard`: the autopilot's rate is the FDM's divided by it; its
    filters must be built for that period); between them the last inputs are held. JSBSim, the
    wind, the checks (:class:`~ae2ctl.sim.checks.RunChecks`) and the log run every step, the log
    keeping every ``log_every``-th row and the last.
    ``model`` is the on-board aircraft model that guidance and control share: its aerodynamics
    are evaluated once per autopilot step at the estimated state and handed to both (None: not evaluated).
    ``landing``: ground contact by the wheels is the touchdown (recorded, ``on_touchdown`` called, then
    ``rollout_s`` more seconds are flown and the run ends); otherwise any ground contact is a failure.
    A structure contact (wing tip, tail, nose) is always a failure. Failure checks and the log
    use JSBSim's true state, whatever the estimator says.
    """
    onboard = OnBoard(sensors, estimator, guidance, controller, model, control_every)
    checks = RunChecks(fdm, envelope, landing, on_touchdown)
    loop_log = LoopLog(STATE_ROW_COLUMNS, guidance is not None, estimator, environment)
    result = RunResult(loop_log.log, success=True)
    n_steps = int(round(duration_s / fdm.dt_s))
    rollout_steps = int(round(rollout_s / fdm.dt_s))
    if environment is not None:
        environment.start(fdm)
    # bound once: this loop is the per-step path (see `ae2ctl bench`)
    truth_of, check, update, record = fdm.state, checks.check, onboard.update, loop_log.record
    wind_of = environment.update if environment is not None else None
    set_inputs, run = fdm.set_inputs, fdm.exec.run
    truth = State()
    for step in range(n_steps + 1):
        truth = truth_of(truth)
        problem = check(step, truth)
        if wind_of is not None:
            wind_of(fdm, truth)
        trouble = update(step, fdm, truth)
        problem = problem or trouble
        if problem is not None and onboard.command is None:  # on the first step: nothing to log
            result.success = False
            result.failure_reasons.append(problem)
            break
        if step % log_every == 0 or problem is not None:
            record(fdm.row, onboard.setpoint, onboard.command)
        if problem is not None:
            result.success = False
            result.failure_reasons.append(problem)
            break
        touchdown_step = checks.touchdown_step
        if touchdown_step is not None and step - touchdown_step >= rollout_steps:
            break
        if step == n_steps:
            if touchdown_step is not None and landing:  # the limit cut the rollout short
                result.success = False
                result.failure_reasons.append(
                    f"the time limit of {duration_s:g} s ended the rollout {(step - touchdown_step) * fdm.dt_s:.2f} s "
                    f"after touchdown, before its {rollout_s:g} s: raise max_duration_s (0 sizes it from the path)")
            break
        set_inputs(onboard.command.inputs)
        if not run():
            result.success = False
            result.failure_reasons.append(f"JSBSim stopped the run at t = {truth.t:.2f} s")
            break
    result.touchdown = checks.touchdown
    result.end_time_s = fdm["simulation/sim-time-sec"]
    return result
