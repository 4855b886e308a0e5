"""The roles one step of the loop is made of, as typing Protocols (see :mod:`ae2ctl.core.roles`).

    environment.update(fdm, truth)                            # the wind where the airplane is
    measurements = sensors.measure(fdm, truth)                # sensors read JSBSim
    state        = estimator.estimate(measurements)           # the estimator sees measurements only
    setpoint     = guidance.setpoint(state, aero)             # attitude and speed commands
    command      = controller.command(state, setpoint, aero)  # surfaces, throttle

A landing's guidance also has :class:`LandingGuidanceRole`'s members. Give :func:`ae2ctl.land` an object with a
role's members (or wrap one of :func:`ae2ctl.default_roles`) to fly it in place of the default.
"""

from .core.roles import Controller, Environment, Estimator, Guidance, LandingGuidanceRole, Sensors

__all__ = ["Controller", "Environment", "Estimator", "Guidance", "LandingGuidanceRole", "Sensors"]
