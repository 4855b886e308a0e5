"""What runs on board, at the autopilot's rate: sensors, estimator, on-board model, guidance, controller.

    measurements = sensors.measure(fdm, truth)                # sensors read JSBSim
    state        = estimator.estimate(measurements)           # the estimator sees measurements only
    aero         = model.aero(state)                          # the on-board model, once per autopilot step
    setpoint     = guidance.setpoint(state, aero)             # attitude and speed commands
    command      = controller.command(state, setpoint, aero)  # deflections (rad), throttle (0..1)

Between autopilot steps the last setpoint and command are held.
"""

from __future__ import annotations

from ..airframe.model import AircraftModel, aero_at
from ..core.errors import EstimationFailed
from ..core.roles import Controller, Estimator, Guidance, Sensors
from ..core.types import Command, Setpoint, State
from .fdm import Fdm


class OnBoard:
    """The roles the airplane carries, run every ``every`` JSBSim steps.

    ``guidance`` None: no setpoint (an open-loop controller); ``model`` None: no on-board
    aerodynamics (the guidance and the controller get None).
    """

    def __init__(self, sensors: Sensors, estimator: Estimator, guidance: Guidance | None, controller: Controller,
                 model: AircraftModel | None = None, every: int = 1) -> None:
        if not (isinstance(every, int) and every >= 1):
            raise ValueError(f"control_every {every!r}: expected a whole number >= 1")
        self.every = every
        # bound once: this runs at the autopilot's rate (see `ae2ctl bench`)
        self._measure, self._estimate, self._command = sensors.measure, estimator.estimate, controller.command
        self._model = model
        self._setpoint = guidance.setpoint if guidance is not None else None
        self.setpoint: Setpoint | None = None
        self.command: Command | None = None  # None until the first autopilot step succeeded

    def update(self, step: int, fdm: Fdm, truth: State) -> str | None:
        """Run the roles when ``step`` is an autopilot step; why they could not (the run ends), or None.

        A sensor, estimator, model, guidance or controller error (an arithmetic or value error, or
        :class:`~ae2ctl.core.errors.EstimationFailed`) is a reason, with its time; the last command stays.
        """
        if step % self.every:
            return None
        try:
            state = self._estimate(self._measure(fdm, truth))
        except EstimationFailed as exc:
            return str(exc)
        except (ArithmeticError, ValueError) as exc:
            return (f"the sensors or the estimator failed at t = {truth.t:.2f} s "
                    f"({exc.__class__.__name__}: {exc})")
        try:
            aero = aero_at(self._model, state) if self._model is not None else None
            setpoint = self._setpoint(state, aero) if self._setpoint is not None else None
            command = self._command(state, setpoint, aero)
        except (ArithmeticError, ValueError) as exc:  # a state the model, guidance or controller cannot use
            return (f"the on-board model, the guidance or the controller failed at t = {truth.t:.2f} s "
                    f"({exc.__class__.__name__}: {exc})")
        self.setpoint, self.command = setpoint, command
        return None
