"""The roles of a simulation step, each a small protocol (see :func:`ae2ctl.sim.loop.simulate`).

    environment.update(fdm, truth)                         # the wind where the airplane is
    measurements = sensors.measure(fdm, truth)             # sensors read JSBSim
    state        = estimator.estimate(measurements)        # the estimator sees measurements only
    aero         = model.aero(state)                       # the on-board model, once per step
    setpoint     = guidance.setpoint(state, aero)          # attitude and speed commands
    command      = controller.command(state, setpoint, aero)  # deflections (rad), throttle (0..1)

An estimator never receives the FDM: what it knows comes through :class:`Measurements`.
All values are SI, angles rad.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from .types import Aero, Command, Measurements, Setpoint, State

if TYPE_CHECKING:
    from ..guidance.path import LandingPath
    from ..sim.fdm import Fdm


class Environment(Protocol):
    """Set the air the airplane flies through (wind, gusts, turbulence) before each JSBSim step."""

    def start(self, fdm: "Fdm") -> None:
        """Configure the FDM after its initialisation (seeds, turbulence)."""
        ...

    def update(self, fdm: "Fdm", truth: State) -> None:
        """Set the wind for the next step from the airplane's true position."""
        ...


class Sensors(Protocol):
    """Read the FDM (and the true state the loop has read from it) and report measurements."""

    def measure(self, fdm: "Fdm", truth: State) -> Measurements:
        """What the sensors report at this step."""
        ...


class Estimator(Protocol):
    """Turn measurements into the state that guidance and control work from.

    An estimator may also log: ``log_columns`` ((name, description) pairs, names with their units) and
    ``log_row()`` (this step's values in that order, SI, angles rad); the loop adds them to log.csv when present.
    """

    def estimate(self, measurements: Measurements) -> State:
        """The estimated state at this step."""
        ...


class Guidance(Protocol):
    """Produce setpoints from the estimated state."""

    def setpoint(self, state: State, aero: "Aero | None") -> Setpoint:
        """The setpoint at this state; ``aero`` is the on-board model at this state (None without one)."""
        ...


class LandingGuidanceRole(Guidance, Protocol):
    """A landing's guidance: what the landing loop and its summary use beyond :class:`Guidance`.

    ``path``: the landing path flown (its flare as last solved), for the summary and the figures;
    ``flare_ground_speed_mps``: the ground speed the flare was last solved for (None: the planned touchdown
    speed); ``flare_problem``: why the last re-solve of the flare found none (None when it did).
    """

    path: "LandingPath"
    flare_ground_speed_mps: float | None
    flare_problem: str | None

    def touchdown(self, state: State) -> None:
        """Called once, at the step the wheels touch: switch to the rollout."""
        ...


class Controller(Protocol):
    """Turn a setpoint into a :class:`Command`: its ``inputs`` are the throttle (0..1) and the surface deflections
    (rad) for every aircraft (:class:`~ae2ctl.core.types.Inputs`); its other fields are logged when set."""

    def command(self, state: State, setpoint: Setpoint | None, aero: "Aero | None") -> Command:
        """The command for this step."""
        ...
