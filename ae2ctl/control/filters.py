"""Small discrete filters for the control and guidance loops."""

from __future__ import annotations


class DirtyDerivative:
    """Derivative of a signal through a first-order low-pass: s/(tau s + 1), backward Euler.

    ``tau`` (s) sets how much a step in the signal is spread out; the first call returns 0.
    """

    __slots__ = ("_a", "_b", "_previous", "value")

    def __init__(self, tau_s: float, dt_s: float) -> None:
        self._a = tau_s / (tau_s + dt_s)
        self._b = 1.0 / (tau_s + dt_s)
        self._previous: float | None = None
        self.value = 0.0

    def reset(self, signal: float | None = None) -> None:
        """Forget the history (the next call returns 0), or start from ``signal``."""
        self._previous = signal
        self.value = 0.0

    def __call__(self, signal: float) -> float:
        if self._previous is None:
            self._previous = signal
            return 0.0
        self.value = self._a * self.value + self._b * (signal - self._previous)
        self._previous = signal
        return self.value


class FirstOrderLag:
    """x_dot = (input - x)/tau, exact discretisation for a held input."""

    __slots__ = ("_k", "value")

    def __init__(self, tau_s: float, dt_s: float, value: float = 0.0) -> None:
        import math
        self._k = 1.0 - math.exp(-dt_s / tau_s)
        self.value = value

    def __call__(self, target: float) -> float:
        self.value += self._k * (target - self.value)
        return self.value
