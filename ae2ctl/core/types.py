"""The plain structures that pass between the roles of a simulation step (all SI, angles rad).

FDM -> sensors (:class:`Measurements`) -> estimator (:class:`State`) -> guidance
(:class:`Setpoint`) -> controller (:class:`Command`, holding :class:`Inputs`) -> FDM.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

ArrayLike = float | np.ndarray


@dataclass(slots=True)
class State:
    """The airplane's true state, SI, runway frame (x along, y right, h up), body axes.

    Angles rad, rates rad/s, speeds m/s; ``psi`` is relative to the runway heading.
    ``u, v, w`` are body velocities over the ground; ``u_air, v_air, w_air`` the body velocities
    relative to the air, as ``Vt, alpha, beta`` are; ``x_dot, y_dot, h_dot`` the velocity over the
    ground in the runway frame; ``wind_north, wind_east, wind_down`` the total wind at the airplane
    (mean, gusts, turbulence), NED, true north, and ``wind_x, wind_y`` that wind in the runway frame.
    """

    t: float = 0.0
    x: float = 0.0
    y: float = 0.0
    h: float = 0.0
    u: float = 0.0
    v: float = 0.0
    w: float = 0.0
    p: float = 0.0
    q: float = 0.0
    r: float = 0.0
    phi: float = 0.0
    theta: float = 0.0
    psi: float = 0.0
    Vt: float = 0.0
    alpha: float = 0.0
    beta: float = 0.0
    elevator: float = 0.0
    aileron: float = 0.0
    rudder: float = 0.0
    thrust_N: float = 0.0
    rho: float = 1.225
    h_dot: float = 0.0
    x_dot: float = 0.0
    y_dot: float = 0.0
    u_air: float = 0.0
    v_air: float = 0.0
    w_air: float = 0.0
    wind_north: float = 0.0
    wind_east: float = 0.0
    wind_down: float = 0.0
    wind_x: float = 0.0  # the same wind in the runway frame: along the runway (a tailwind is positive)
    wind_y: float = 0.0  # and to its right


@dataclass(frozen=True)
class InitialState:
    """Where and how a run starts, SI, runway frame: airspeed, alpha, beta give u, v, w (calm air)."""

    x: float = -1200.0
    y: float = 0.0
    h: float = 100.0
    Vt: float = 20.0
    alpha: float = 0.0
    beta: float = 0.0
    phi: float = 0.0
    theta: float = 0.0
    psi: float = 0.0
    p: float = 0.0
    q: float = 0.0
    r: float = 0.0


@dataclass(slots=True)
class Inputs:
    """What a controller commands, for every aircraft: throttle 0..1 and the surface deflections (rad, the aircraft
    model's signs, as :class:`State`'s ``elevator, aileron, rudder``).

    :meth:`~ae2ctl.sim.fdm.Fdm.set_inputs` turns them into the aircraft's own inputs: the AE-2 family's servo PWM
    (eq. 2.46: the PWM whose steady deflection is the one commanded), or JSBSim's standard commands -1..1 of any
    other aircraft (the deflection's command on the aircraft's own FCS map, :attr:`~ae2ctl.sim.fdm.Fdm.command_of`).
    """

    throttle: float = 0.0
    elevator: float = 0.0
    aileron: float = 0.0
    rudder: float = 0.0


@dataclass(slots=True)
class Contacts:
    """Ground contact at this step: wheels carrying weight, structure points touching."""

    wheels_on_ground: bool = False
    struck: tuple[str, ...] = field(default_factory=tuple)


@dataclass(slots=True)
class Setpoint:
    """Guidance -> control: attitude and speed commands with their time derivatives (rad, rad/s, m/s).

    ``h_cmd``/``y_cmd`` (m) and ``phase`` describe the planned path for the log (NaN/'' when none).
    ``throttle_idle`` asks the controller for idle throttle (rollout after touchdown).
    ``max_heading_rate`` (rad/s) bounds the heading rate the controller asks for in place of its own bound (NaN:
    the controller's; the decrab's quick yaw asks for more than a turn's).
    """

    phi: float = 0.0
    theta: float = 0.0
    psi: float = 0.0
    phi_dot: float = 0.0
    theta_dot: float = 0.0
    psi_dot: float = 0.0
    u: float = 20.0  # body-x velocity relative to the air
    u_dot: float = 0.0
    h_cmd: float = math.nan
    y_cmd: float = math.nan
    phase: str = ""
    throttle_idle: bool = False
    max_heading_rate: float = math.nan


@dataclass(slots=True)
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


@dataclass(slots=True)
class Reading:
    """One sensor's report: ``kind`` (``imu``, ``gnss_position``, ``baro``, ...), the time it is valid for
    (s; earlier than the step's time when the sensor is late) and its values (SI, the sensor's frame)."""

    kind: str
    t_valid_s: float
    values: tuple[float, ...]


@dataclass(slots=True)
class Measurements:
    """Sensors -> estimator: what the sensors report at one step.

    ``t`` (s) is the simulation time. ``full_state`` is the report of a perfect full-state
    sensor (:class:`~ae2ctl.sensors.truth.PerfectStateSensor`), None from real sensors;
    ``readings`` holds the reports of individual sensors that arrived at this step
    (each with its own time of validity), for estimators that fuse them.
    """

    t: float = 0.0
    full_state: State | None = None
    readings: list = field(default_factory=list)


class Aero(NamedTuple):
    """Aerodynamic forces and moments at one state (or arrays of states), SI body axes.

    ``Y0`` is the side force and ``L0, M0, N0`` the moments with every deflection's term removed, and
    ``dL[i], dM[i], dN[i]`` the moments per radian of deflection i (elevator, aileron,
    rudder), so that ``L = L0 + dL . delta`` exactly (eq. 3.24's f_r and g_r).
    """

    X: ArrayLike
    Y: ArrayLike
    Z: ArrayLike
    L: ArrayLike
    M: ArrayLike
    N: ArrayLike
    Y0: ArrayLike
    L0: ArrayLike
    M0: ArrayLike
    N0: ArrayLike
    dL: tuple[ArrayLike, ArrayLike, ArrayLike]
    dM: tuple[ArrayLike, ArrayLike, ArrayLike]
    dN: tuple[ArrayLike, ArrayLike, ArrayLike]
