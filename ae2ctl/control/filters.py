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


class DirtyDerivative3:
    """Three :class:`DirtyDerivative` channels in one call (the per-step path: one call, not three).

    Each channel's arithmetic is that of :class:`DirtyDerivative`; the first call returns zeros.
    """

    __slots__ = ("_a", "_b", "_previous", "v0", "v1", "v2")

    def __init__(self, tau_s: float, dt_s: float) -> None:
        self._a = tau_s / (tau_s + dt_s)
        self._b = 1.0 / (tau_s + dt_s)
        self._previous: tuple[float, float, float] | None = None
        self.v0 = self.v1 = self.v2 = 0.0

    def reset(self) -> None:
        """Forget the history: the next call returns zeros."""
        self._previous = None
        self.v0 = self.v1 = self.v2 = 0.0

    def __call__(self, s0: float, s1: float, s2: float) -> tuple[float, float, float]:
        p = self._previous
        self._previous = (s0, s1, s2)
        if p is None:
            return 0.0, 0.0, 0.0
        a, b = self._a, self._b
        v0 = self.v0 = a * self.v0 + b * (s0 - p[0])
        v1 = self.v1 = a * self.v1 + b * (s1 - p[1])
        v2 = self.v2 = a * self.v2 + b * (s2 - p[2])
        return v0, v1, v2
