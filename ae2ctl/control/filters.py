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


class SecondOrderLowPass:
    """Channels of the low-pass omega^2 / (s^2 + 2 zeta omega s + omega^2), each giving the filtered signal and
    its derivative; exact discretisation for an input held over each step (zero-order hold).

    The derivative output is the signal's derivative through the same filter, so that two signals passed
    through two of these (a rate and a surface deflection, say) are delayed alike. ``omega_rad_s``: natural
    frequency (rad/s); ``zeta``: damping ratio; ``dt_s``: the step (s).
    """

    __slots__ = ("_p11", "_p12", "_p21", "_p22", "_g1", "_g2", "values", "rates")

    def __init__(self, channels: int, omega_rad_s: float, zeta: float, dt_s: float) -> None:
        import numpy as np
        from scipy.linalg import expm
        w = omega_rad_s
        augmented = np.zeros((3, 3))
        augmented[0, 1] = 1.0
        augmented[1, 0], augmented[1, 1], augmented[1, 2] = -w * w, -2.0 * zeta * w, w * w
        M = expm(augmented * dt_s)
        (self._p11, self._p12, self._g1), (self._p21, self._p22, self._g2) = M[0].tolist(), M[1].tolist()
        self.values = [0.0] * channels  # the filtered signals
        self.rates = [0.0] * channels  # their derivatives, per second

    def reset(self, signals: list[float] | tuple[float, ...]) -> None:
        """At rest on ``signals``: the filtered values equal them and their derivatives are 0."""
        self.values = [float(v) for v in signals]
        self.rates = [0.0] * len(self.values)

    def __call__(self, signals: list[float] | tuple[float, ...]) -> None:
        """One step with the inputs ``signals`` (one per channel), held over the step; read ``values``, ``rates``."""
        p11, p12, p21, p22, g1, g2 = self._p11, self._p12, self._p21, self._p22, self._g1, self._g2
        values, rates = self.values, self.rates
        for i, u in enumerate(signals):
            y, yd = values[i], rates[i]
            values[i] = p11 * y + p12 * yd + g1 * u
            rates[i] = p21 * y + p22 * yd + g2 * u
