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

from .core.roles import Controller, Environment, Estimator, Guidance, LandingGuidanceRole, Sensors
from .core.types import Aero, Command, Inputs, Measurements, Reading, Setpoint, State

__all__ = ["Controller", "Environment", "Estimator", "Guidance", "LandingGuidanceRole", "Sensors",
           "Aero", "Command", "Inputs", "Measurements", "Reading", "Setpoint", "State"]
