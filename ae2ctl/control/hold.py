"""Open loop: the same JSBSim inputs at every step."""

from __future__ import annotations

from ..core.types import Command, Inputs, Setpoint, State


class HoldInputs:
    """Holds ``inputs`` (e.g. a trim's) whatever the state."""

    def __init__(self, inputs: Inputs) -> None:
        self._command = Command(inputs)

    def command(self, state: State, setpoint: Setpoint | None, aero: object = None) -> Command:  # noqa: D102
        return self._command
