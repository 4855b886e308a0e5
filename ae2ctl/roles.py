"""The roles one step of the loop is made of, as typing Protocols (see :mod:`ae2ctl.core.roles`).

    environment.update(fdm, truth)                            # the wind where the airplane is
    measurements = sensors.measure(fdm, truth)                # sensors read JSBSim
    state        = estimator.estimate(measurements)           # the estimator sees measurements only
    setpoint     = guidance.setpoint(state, aero)             # attitude and speed commands
    command      = controller.command(state, setpoint, aero)  # deflections (rad), throttle (0..1)

A landing's guidance also has :class:`LandingGuidanceRole`'s members. Give :func:`ae2ctl.land` an object with a
role's members (or wrap one of :func:`ae2ctl.default_roles`) to fly it in place of the default.

The structures that pass between the roles are here too (:mod:`ae2ctl.core.types`; SI, angles rad):
:class:`Measurements` (a step's sensor :class:`Reading` s), :class:`State`, :class:`Setpoint`, :class:`Command`
(holding :class:`Inputs`: the throttle and the surface deflections a controller commands) and :class:`Aero` (the
on-board model's forces and moments at a state).
"""

from __future__ import annotations

from .core.roles import Controller, Environment, Estimator, Guidance, LandingGuidanceRole, Sensors
from .core.types import Aero, Command, Inputs, Measurements, Reading, Setpoint, State

__all__ = ["Controller", "Environment", "Estimator", "Guidance", "LandingGuidanceRole", "Sensors",
           "Aero", "Command", "Inputs", "Measurements", "Reading", "Setpoint", "State", "WrappedLandingGuidance"]


class WrappedLandingGuidance:
    """A landing guidance that hands every member of :class:`LandingGuidanceRole` to ``inner`` (for example
    ``ae2ctl.default_roles().guidance``): subclass it and override :meth:`setpoint` to change the setpoint the
    default guidance gives; the landing loop and its summary get the path, the flare and the touchdown from
    ``inner``."""

    def __init__(self, inner: LandingGuidanceRole) -> None:
        self.inner = inner

    def setpoint(self, state: State, aero: Aero | None) -> Setpoint:
        """``inner``'s setpoint at this state (override it)."""
        return self.inner.setpoint(state, aero)

    def touchdown(self, state: State) -> None:
        """Hand the touchdown to ``inner`` (it switches to the rollout)."""
        self.inner.touchdown(state)

    @property
    def path(self):
        """``inner``'s landing path (its flare as last solved)."""
        return self.inner.path

    @property
    def flare_ground_speed_mps(self) -> float | None:
        """The ground speed ``inner`` last solved the flare for, m/s."""
        return self.inner.flare_ground_speed_mps

    @property
    def flare_problem(self) -> str | None:
        """Why ``inner``'s last re-solve of the flare found none (None when it did)."""
        return self.inner.flare_problem
