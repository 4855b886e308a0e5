"""Fly the landing with your own controller: classic PID loops in place of the NDI autopilot.

    python examples/own_pid_controller.py

A controller gets the estimated state and the guidance's setpoint (attitude and airspeed commands, rad and m/s)
and returns surface deflections (rad) and a throttle (0..1): ae2ctl turns them into the airplane's own inputs
(the AE-2's servo PWM, a stock aircraft's standard commands). Here: elevator from the pitch error (PID with pitch
rate damping), aileron from the bank error (the guidance's bank plus a heading correction), rudder as a yaw damper,
throttle from the airspeed error (PI). No model of the airplane is used, only gains chosen for the AE-2. The
script lands on the true state and prints the touchdown beside the NDI autopilot's: the PID lands within the
criteria, a few metres short where the NDI lands within a metre of the target.
"""

from __future__ import annotations

import math

import ae2ctl
from ae2ctl.roles import Command, Inputs


class PidAutopilot:
    """Pitch, bank and airspeed PIDs (gains in rad per rad, rad per rad/s; throttle per m/s) at a fixed step."""

    def __init__(self, trim_throttle: float, dt_s: float = 1 / 120) -> None:
        self.dt = dt_s
        self.trim_elevator = self.pitch_integral = 0.0
        self.speed_integral = trim_throttle / 0.08  # the throttle's integral starts at the trim
        self.started = False

    def command(self, s, sp, aero):
        if not self.started:  # the elevator's trim: where the servo is at the start (a trimmed start)
            self.trim_elevator, self.started = s.elevator, True
        if sp.throttle_idle:  # on the ground: idle, wings level, nose wheel gently down
            return Command(Inputs(0.0, self.trim_elevator, -0.3 * s.phi, 0.0))
        pitch_error = sp.theta - s.theta
        self.pitch_integral = min(0.2, max(-0.2, self.pitch_integral + pitch_error * self.dt))
        # the AE-2's elevator is negative trailing edge up (nose up)
        elevator = self.trim_elevator - (3.0 * pitch_error + 4.0 * self.pitch_integral) + 0.25 * s.q
        heading_error = math.remainder(sp.psi - s.psi, math.tau)
        bank = max(-0.5, min(0.5, sp.phi + 1.0 * heading_error))
        aileron = 0.6 * (bank - s.phi) - 0.05 * s.p  # positive aileron rolls right
        rudder = -0.15 * s.r  # positive rudder yaws right: a yaw damper
        speed_error = sp.u - s.u_air
        self.speed_integral = min(1.0 / 0.08, max(0.0, self.speed_integral + speed_error * self.dt))
        throttle = min(1.0, max(0.0, 0.15 * speed_error + 0.08 * self.speed_integral))
        command = Command(Inputs(throttle, elevator, aileron, rudder))
        command.elevator_cmd, command.aileron_cmd, command.rudder_cmd = elevator, aileron, rudder
        return command


trim = ae2ctl.trim()  # JSBSim's level trim at the approach speed: the throttle the PI starts from
for name, controller in (("NDI (thesis)", None), ("own PID", PidAutopilot(trim["throttle"]))):
    run = ae2ctl.land(controller=controller, inner_loop="ndi")  # the thesis's NDI as the reference
    s, flare = run.summary, run.to_dataframe().query("phase == 'flare'")
    print(f"{name:14s}: {'within the criteria' if run.success else 'FAILED: ' + '; '.join(run.failure_reasons)}")
    print(f"{'':14s}  touchdown {s['touchdown_x_m'] - s['target_x_m']:+.2f} m from the target, "
          f"{s['touchdown_y_m']:+.2f} m off the centre line, sink {s['touchdown_sink_mps']:.2f} m/s; pitch error "
          f"in the flare up to {(flare.theta_cmd_deg - flare.theta_deg).abs().max():.2f} deg")
