"""A perfect full-state sensor: the true state, exactly, every step (no noise, bias or delay)."""

from __future__ import annotations

from ..core.types import Measurements, State


class PerfectStateSensor:
    """Reports the true state the loop read from JSBSim; the baseline that real sensors replace."""

    def __init__(self) -> None:
        self._measurements = Measurements()

    def measure(self, fdm: object, truth: State) -> Measurements:  # noqa: D102 - see Sensors
        m = self._measurements
        m.t, m.full_state = truth.t, truth
        return m
