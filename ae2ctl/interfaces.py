"""The plain structures and roles between the steps of a simulation (see :func:`ae2ctl.sim.simulate`).

FDM -> state source (truth now, the EKF later) -> guidance (setpoints) -> controller
(commands) -> FDM inputs -> log. Each role is a small protocol; all values are SI, angles rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from .fdm import Fdm, Inputs, State


@dataclass
class Setpoint:
    """Guidance -> control: attitude and speed commands with their time derivatives (rad, rad/s, m/s).

    ``h_cmd``/``y_cmd`` (m) and ``phase`` describe the planned path for the log (NaN/'' when none).
    ``throttle_idle`` asks the controller for idle throttle (rollout after touchdown).
    """

    phi: float = 0.0
    theta: float = 0.0
    psi: float = 0.0
    phi_dot: float = 0.0
    theta_dot: float = 0.0
    psi_dot: float = 0.0
    u: float = 20.0
    u_dot: float = 0.0
    h_cmd: float = math.nan
    y_cmd: float = math.nan
    phase: str = ""
    throttle_idle: bool = False


@dataclass
class Command:
    """Controller -> JSBSim: the inputs, and the loop internals the log shows (rad, rad/s)."""

    inputs: Inputs
    p_cmd: float = math.nan
    q_cmd: float = math.nan
    r_cmd: float = math.nan
    elevator_cmd: float = math.nan
    aileron_cmd: float = math.nan
    rudder_cmd: float = math.nan
    throttle_cmd: float = math.nan
    saturated: bool = False


class StateSource(Protocol):
    """Hands the controller the state it works from."""

    def estimate(self, fdm: Fdm) -> State:
        """The state at the current step."""
        ...


class Guidance(Protocol):
    """Produces setpoints from the state."""

    def setpoint(self, state: State) -> Setpoint:
        """The setpoint at this state."""
        ...


class Controller(Protocol):
    """Turns a setpoint into JSBSim inputs."""

    def command(self, state: State, setpoint: Setpoint | None) -> Command:
        """The command for this step."""
        ...


class TruthStateSource:
    """The true state read from JSBSim (the EKF will take its place)."""

    def __init__(self) -> None:
        self._state = State()

    def estimate(self, fdm: Fdm) -> State:  # noqa: D102 - see protocol
        return fdm.state(self._state)


class HoldInputs:
    """Open loop: the same inputs every step."""

    def __init__(self, inputs: Inputs) -> None:
        self._command = Command(inputs)

    def command(self, state: State, setpoint: Setpoint | None) -> Command:  # noqa: D102
        return self._command
