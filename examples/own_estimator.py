"""Fly the landing on your own estimator, a complementary filter in place of the EKF: python examples/own_estimator.py

It sees only the sensors' readings (ae2ctl.roles.Measurements): the gyros pulled towards gravity and the magnetometer
(integrals take out their biases), the accelerometers integrated into velocity and position pulled to each GNSS fix,
the height from the rangefinder near the ground. It lands (RTK) beside the EKF and prints both touchdowns."""

import math

import numpy as np
from scipy.spatial.transform import Rotation

import ae2ctl
from ae2ctl.roles import State

G = 9.81  # m/s^2


class ComplementaryFilter:
    """Gains 1/s (attitude, gyro biases, GNSS velocity and position); runway frame, z down, the runway north."""

    def __init__(self, start, k_att=0.3, k_bias=0.01, k_vel=1.0, k_pos=1.0, pitot_tau_s=0.5, wind_tau_s=5.0):
        self.k_att, self.k_bias, self.k_vel, self.k_pos = k_att, k_bias, k_vel, k_pos
        self.pitot_tau, self.wind_tau, self.s, self.t, self.history = pitot_tau_s, wind_tau_s, State(), None, []
        self.att = np.array([0.0, 0.0, math.radians(start.psi0_deg)])  # where the flight starts: level, at its speed
        self.pos, self.Vt, self.range = np.array([start.x0_m, start.y0_m, -start.h0_m]), start.airspeed_mps, math.inf
        self.bias, self.heading_error, self.roll_error, self.wind = np.zeros(3), 0.0, 0.0, np.zeros(3)
        self.vel = self.R() @ np.array([self.Vt, 0.0, 0.0])

    def R(self):  # body -> runway frame (z down)
        return Rotation.from_euler("ZYX", self.att[::-1]).as_matrix()

    def estimate(self, m):
        r = {reading.kind: reading.values for reading in m.readings}
        s, (p, q, rr, fx, fy, fz), (phi, theta, _psi) = self.s, r["imu"], self.att
        dt, self.t = (0.0 if self.t is None else m.t - self.t), m.t
        self.Vt += min(1.0, 0.05 / self.pitot_tau) * (r["pitot"][0] - self.Vt) if "pitot" in r else 0.0  # 20 Hz
        if "magnetometer" in r:
            self.heading_error = math.remainder(r["magnetometer"][0] - self.att[2], math.tau)
        self.range = r.get("rangefinder", (self.range,))[0]
        sf, cf = math.sin(phi), math.cos(phi)
        turn = q * sf + rr * cf
        rates = np.array([p + turn * math.tan(theta), q * cf - rr * sf, turn / math.cos(theta)])
        error = np.array([math.atan2(rr * self.Vt - fy, -fz - q * self.Vt) - phi + self.roll_error,
                          math.asin(max(-1.0, min(1.0, fx / G))) - theta, self.heading_error])
        self.bias -= dt * self.k_bias * error
        self.att = self.att + dt * (rates - self.bias + self.k_att * error)
        self.heading_error, self.roll_error = np.array([self.heading_error, self.roll_error]) * (1 - self.k_att * dt)
        R = self.R()
        self.vel = self.vel + dt * (R @ np.array([fx, fy, fz]) + np.array([0.0, 0.0, G]))
        self.pos = self.pos + dt * self.vel
        if "gnss_position" in r:  # 5 Hz: each fix pulls by its gain over the 0.2 s to the next
            innovation = np.array(r["gnss_velocity"]) * (1, 1, -1) - self.vel
            self.roll_error = (R.T @ innovation)[1] / (0.2 * G)  # a roll error drifts the velocity sideways
            self.vel += min(1.0, 0.2 * self.k_vel) * innovation
            self.pos += min(1.0, 0.2 * self.k_pos) * (np.array(r["gnss_position"]) * (1, 1, -1) - self.pos)
        air = R[:, 0] * self.Vt  # along the nose
        self.wind[:2] += min(1.0, dt / self.wind_tau) * ((self.vel - air)[:2] - self.wind[:2])
        (s.u, s.v, s.w), (s.u_air, s.v_air, s.w_air) = R.T @ self.vel, R.T @ (self.vel - self.wind)
        s.t, s.x, s.y, (s.phi, s.theta, s.psi), (s.p, s.q, s.r) = m.t, *self.pos[:2], self.att, (p, q, rr) - self.bias
        s.h = self.range * math.cos(s.phi) * math.cos(s.theta) if self.range < 8.0 else -self.pos[2]
        (s.x_dot, s.y_dot, s.h_dot), s.Vt, s.alpha = self.vel * (1, 1, -1), self.Vt, math.atan2(s.w_air, s.u_air)
        s.beta = math.asin(max(-1.0, min(1.0, s.v_air / self.Vt)))
        s.wind_x, s.wind_y, s.wind_north, s.wind_east = self.wind[0], self.wind[1], self.wind[0], self.wind[1]
        (s.elevator, s.aileron, s.rudder), s.rho = r["servos"], r["air"][0]
        self.history.append((m.t, math.degrees(s.phi), math.degrees(s.theta)))
        return s


on_sensors = ae2ctl.Scenario(estimator="ekf", sensor_file="aircraft/ae2/sensors_rtk.toml")  # the sensor suite's
for name, estimator in (("EKF", None), ("complementary filter", ComplementaryFilter(on_sensors))):
    run = ae2ctl.land(on_sensors, estimator=estimator)
    s, log = run.summary, run.to_dataframe()
    print(f"{name:21s}: {'within the criteria' if run.success else 'FAILED: ' + '; '.join(run.failure_reasons)}")
    print(f"{'':21s}  touchdown {s['touchdown_x_m'] - s['target_x_m']:+.2f} m from the target, sink "
          f"{s['touchdown_sink_mps']:.2f} m/s, {s['touchdown_y_m']:+.2f} m off the centre line")
t, phi, theta = np.array(estimator.history).T
truth = log.set_index("t_s").reindex(t, method="nearest")  # the log's columns are the truth
errors = np.abs(phi - truth.phi_deg).max(), np.abs(theta - truth.theta_deg).max()
print(f"{'':21s}  largest errors: roll {errors[0]:.2f}, pitch {errors[1]:.2f} deg")
