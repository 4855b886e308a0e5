"""A continuous-discrete extended Kalman filter for the landing (the ``Estimator`` role).

Between measurements the state propagates with the nonlinear kinematic model of
:mod:`ae2ctl.estimation.kinematics`, driven by the IMU (one step per IMU sample, integrated as JSBSim
integrates the airplane: see :func:`~ae2ctl.estimation.kinematics.imu_step`), and the
covariance with its Jacobian every ``EkfTuning.covariance_period_s`` and before every update: Phi and Qd
to second order in the period (:func:`discretise`; within 1 % of filterpy's ``van_loan_discretization``
over 0.05 s, see the tests). Each
other sensor updates the filter when its report arrives, against the state at the report's time of
validity (a ring of the last second's states: GNSS arrives 0.15 s late), with the Joseph-form update of
:mod:`~ae2ctl.estimation.filter_equations` (the equations, each tested against filterpy's statement of it).

Innovation gate: a report whose normalised innovation squared exceeds the chi-square 99.99 %
point of its dimension is rejected and counted (a rangefinder spike, a frozen airspeed once it
has drifted from the truth); GNSS dropouts are coasted through on the IMU.

Tuning (thesis section 5.2.4 is missing; chosen here, each a field of :class:`EkfTuning`):
R from the sensor data file (each sensor's noise at its rate; the GNSS position's correlated error
is a state, so its white part is small); Q from the IMU's noise densities and bias walks, the
barometer's drift and the GNSS error's Gauss-Markov process (the same data file), and for the
wind a random walk whose density covers the mean wind's shear on the glideslope and the slow part
of light turbulence; P0 from the start's uncertainty (an in-flight alignment) and the sensors'
turn-on biases. With the on-board model, the accelerometer's z and y readings measure the angle of attack
and the sideslip (:class:`~ae2ctl.estimation.kinematics.LiftMeasurement`, ``SideForceMeasurement``), which
makes the crosswind observable from the pitot; without it, a synthetic sideslip measurement (the body-y air
velocity is ~0 because the guidance's eq. 4.19 flies coordinated, as PX4's EKF2 assumes for fixed wings)
stands in, wrong where the airplane slips on purpose (the decrab).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..core.errors import EstimationFailed
from ..core.types import Measurements, Reading, State
from ..core.units import FT_TO_M
from ..sensors.config import SensorSuiteConfig
from . import filter_equations as FE
from . import kinematics as K
from .filter_equations import N_NOISE, discretise, noise_input_matrix  # noqa: F401 - part of this module's interface

# chi-square 99.99 % points for 1, 2, 3 degrees of freedom (scipy.stats.chi2.ppf(0.9999, k); tested)
CHI2_GATE = {1: 15.136705, 2: 18.420681, 3: 21.107513}


@dataclass(frozen=True)
class EkfTuning:
    """The filter's choices beyond the sensor data file (SI)."""

    wind_horizontal_walk_mps_rts: float = 0.3  # random-walk density of the horizontal wind states
    # Gauss-Markov vertical wind: steady-state sd and time constant, a downburst's (tens of seconds); it starts at
    # p0_wind_vertical_sd_mps, so that its level is the start's and only its changes are learnt on the way
    wind_vertical_sd_mps: float = 0.5
    wind_vertical_tau_s: float = 30.0
    sideslip_sd_mps: float = 0.5  # synthetic measurement (a filter without the model): body-y air velocity = 0 +- this
    gnss_white_sd_m: float = 0.03  # white part of a GNSS position fix (the correlated part is a state): see docs/estimation.md
    accel_noise_scale: float = 1.0  # Q's accelerometer density over the sensor's (covers what one step per sample misses)
    gyro_noise_scale: float = 1.0  # the same for the gyros
    lift_sd_mps2: float = 0.1  # the lift measurement (accelerometer z against the model's Z/m): IMU noise and model error
    side_force_sd_mps2: float = 0.1  # the side-force measurement (accelerometer y against the model's Y/m), the same
    # the on-board model's normal force is uncertain by this fraction: the lift measurement's variance gets
    # (fraction x the measured specific force)^2 more (0: the model taken as exact)
    lift_model_error_fraction: float = 0.3
    lift_rate_hz: float = 20.0  # how often the lift measurement is made (from that step's IMU sample)
    # the model's partials in the lift's and the side force's H are evaluated at every this many of their
    # measurements (5 Hz) and held in between: they follow the airspeed and the incidences, which move little in
    # 0.2 s, and they are 6 of the model's 7 evaluations (the measurement itself is evaluated every time)
    lift_partials_every: int = 4
    lift_min_height_m: float = 1.0  # below this estimated height the gear may carry weight: no lift measurement
    frozen_after_repeats: int = 5  # an airspeed reading repeated bit for bit this many times is a frozen sensor
    wind_walk_without_airspeed_mps_rts: float = 0.02  # the horizontal wind's walk once the airspeed is lost
    p0_position_sd_m: float = 3.0
    p0_height_sd_m: float = 3.0
    p0_velocity_sd_mps: float = 0.5
    p0_attitude_sd_deg: float = 2.0
    p0_heading_sd_deg: float = 5.0
    p0_wind_sd_mps: float = 2.0
    p0_wind_vertical_sd_mps: float = 0.1  # the vertical wind at the start (the approach begins in still air above)
    # > 0: the forecast turbulence's W20 (m/s). The wind states' process noise then follows MIL-F-8785C's
    # low-altitude intensities and scale lengths at the estimated height (see ContinuousDiscreteEKF), never
    # below the fields above
    turbulence_w20_mps: float = 0.0
    # the covariance propagates at this period (and before every update), the state at every IMU sample, as PX4's
    # EKF2 predicts its covariance at the filter's rate, not the IMU's
    covariance_period_s: float = 0.05


def tuning_for_turbulence(w20_mps: float, base: EkfTuning = EkfTuning()) -> EkfTuning:
    """The process noise for a forecast turbulence intensity (W20, m/s; 0: calm), as an operator sets it.

    MIL-F-8785C at low altitude: sigma_w = 0.1 W20, sigma_u = sigma_v ~ 1.7 sigma_w at 30 m, length scales
    of tens of metres (a few seconds at 16 m/s). The vertical wind's Gauss-Markov process gets 1.5 sigma_w
    and 1 s; the horizontal random walk sigma_u sqrt(2/tau) with tau ~ 4 s; the synthetic sideslip's noise
    the side gusts' 2.6 sigma_w (the airplane weathervanes into a side gust in about a second, so the body-y
    air velocity is not zero meanwhile). Below ~40 m the turbulence's scale lengths shrink with the height and
    its horizontal intensity grows: ``turbulence_w20_mps`` makes the filter follow that (the near-ground
    schedule of :class:`ContinuousDiscreteEKF`). The IMU's densities in Q grow by 1 + 0.45 W20 (4.5 in light
    turbulence): even integrated as JSBSim integrates, one step of the kinematics per sample leaves errors in
    turbulence (``python benchmarks/ekf_consistency.py`` prints the NEES this gives over 30 light-turbulence
    landings). Calm air keeps the base tuning.
    """
    if w20_mps <= 0.0:
        return base
    sigma_w = 0.1 * w20_mps
    return replace(base,
                   wind_vertical_sd_mps=max(base.wind_vertical_sd_mps, 1.5 * sigma_w),
                   wind_vertical_tau_s=min(base.wind_vertical_tau_s, 1.0),
                   wind_horizontal_walk_mps_rts=max(base.wind_horizontal_walk_mps_rts, 1.7 * sigma_w * math.sqrt(0.5)),
                   sideslip_sd_mps=max(base.sideslip_sd_mps, 2.6 * sigma_w),
                   accel_noise_scale=base.accel_noise_scale * (1.0 + 0.45 * w20_mps),
                   gyro_noise_scale=base.gyro_noise_scale * (1.0 + 0.45 * w20_mps),
                   turbulence_w20_mps=w20_mps)


def low_altitude_wind_densities(w20_mps: float, height_m: float, speed_mps: float) -> tuple[float, float]:
    """Spectral densities ((m/s)^2/s) of the horizontal and the vertical wind's noise inputs for Dryden
    turbulence of ``w20_mps`` at ``height_m`` flown at ``speed_mps``: 2 sigma^2 V / L, the white-noise density
    of the first-order (Gauss-Markov) process with Dryden's variance and correlation time L / V.

    MIL-F-8785C below 1,000 ft (h in ft): sigma_w = 0.1 W20, sigma_u = sigma_w / (0.177 + 0.000823 h)^0.4,
    L_u = h / (0.177 + 0.000823 h)^1.2, L_w = h; the height is taken at least 1 m (JSBSim's FGWinds clips
    it at 10 ft, 3.05 m: below that the filter's scales are shorter than the simulated turbulence's).
    """
    h_ft = max(height_m, 1.0) / FT_TO_M
    k = 0.177 + 0.000823 * min(h_ft, 1000.0)
    sigma_w = 0.1 * w20_mps
    sigma_u = sigma_w / k ** 0.4
    L_u_m, L_w_m = h_ft / k ** 1.2 * FT_TO_M, h_ft * FT_TO_M
    V = max(speed_mps, 1.0)
    return 2.0 * sigma_u ** 2 * V / L_u_m, 2.0 * sigma_w ** 2 * V / L_w_m


class ContinuousDiscreteEKF:
    """The continuous-discrete EKF: the state ``x`` and its covariance ``P`` (state order of
    :mod:`~ae2ctl.estimation.kinematics`; arrays changed in place), predicted with the nonlinear
    :class:`~ae2ctl.estimation.kinematics.ProcessModel` driven by the IMU and corrected with
    :func:`~ae2ctl.estimation.filter_equations.update`."""

    def __init__(self, process: K.ProcessModel, x0: np.ndarray, P0: np.ndarray, Qc: np.ndarray,
                 turbulence_w20_mps: float = 0.0, covariance_period_s: float = 0.0) -> None:
        """``Qc``: the continuous spectral densities of the noise inputs (diagonal; see
        :func:`~ae2ctl.estimation.filter_equations.noise_input_matrix`). ``turbulence_w20_mps`` > 0: the wind states'
        noise densities follow :func:`low_altitude_wind_densities` at the estimated height and airspeed, never below
        ``Qc``'s. ``covariance_period_s``: the covariance propagates once this much time has gathered (and whenever
        :meth:`propagate_covariance` is called, as before every update); 0: at every IMU sample."""
        self.covariance_period_s = covariance_period_s
        self._pending_s = 0.0  # time the state has moved on since the covariance last did
        self._F_start = np.zeros(len(process.cells))  # F's state-dependent entries where the covariance last moved
        self._has_F_start = False
        self.covariance_moves = 0  # how many times P has changed (propagated or updated; in place)
        self._rates = np.zeros(3)
        self.last_increment = np.zeros(len(x0))  # the last propagation step's change of x
        self.process = process
        self.x = np.array(x0, dtype=float)
        self.P = np.array(P0, dtype=float)
        self.Qc = Qc
        self._qc = np.diag(Qc).copy()  # Qc is diagonal
        self._w20 = turbulence_w20_mps
        self._last_sample = np.zeros(6)  # the previous IMU sample (gyro, accel)
        self._last_dt_s = -1.0  # and its interval (< 0: none yet)
        self.horizontal_wind_held = False  # True once the airspeed is lost (hold_horizontal_wind)
        self._qc_floor = self._qc[12:15].copy()  # the wind's densities the near-ground schedule never goes below

    def predict_with_imu(self, gyro: np.ndarray, accel: np.ndarray, dt_s: float) -> None:
        """Propagate x by one step of the nonlinear model (:func:`~ae2ctl.estimation.kinematics.imu_step`, in
        place), and P once ``covariance_period_s`` has gathered (:meth:`propagate_covariance`). ``gyro``, ``accel``:
        the sample at the end of the ``dt_s`` interval."""
        process = self.process
        K.imu_step(self.x, gyro, accel, dt_s, self._last_sample, self._last_dt_s, process.g, process.k_wd,
                   process.k_e, self.last_increment, self._rates)
        self._last_dt_s = dt_s
        self._pending_s += dt_s
        if self._pending_s >= self.covariance_period_s - 1e-9:
            self.propagate_covariance()

    def propagate_covariance(self) -> None:
        """Move P over the time the state has moved since P last did, Delta.

        A is the integral of F over Delta by the trapezoid rule (F where P last moved and F now: as consistent as F
        at every sample, at a fraction of the cost); Phi = I + A + A^2/2 and Qd = Q Delta + (A Q + Q A^T)
        Delta/2 + A Q A^T Delta/3 with Q = G Qc G^T at the current state
        (:func:`~ae2ctl.estimation.filter_equations.propagate_covariance`: van Loan's series to second order, tested
        against filterpy's ``van_loan_discretization``). Called before every update, so that each update sees the
        covariance of the state it corrects.
        """
        dt = self._pending_s
        if dt <= 0.0:
            return
        self._pending_s = 0.0
        if self._w20 > 0.0:
            self._schedule_wind_noise()
        process = self.process
        FE.propagate_covariance_in_place(self.P, self.x, self._rates, process.g, self._F_start, self._has_F_start,
                                         process.F0, process.cells, self._qc, dt)
        self._has_F_start = True
        self.covariance_moves += 1

    def hold_horizontal_wind(self, walk_mps_rts: float) -> None:
        """From now on the horizontal wind walks at ``walk_mps_rts`` only (the airspeed is lost: the wind is no
        longer observable along the track); the near-ground schedule leaves it there."""
        self._qc[12] = self._qc[13] = walk_mps_rts ** 2
        self.horizontal_wind_held = True

    def _schedule_wind_noise(self) -> None:
        """The wind states' noise densities at the estimated height (turbulence's scales shrink near the
        ground); the horizontal wind's random walk gets the Gauss-Markov density of Dryden's u component."""
        horizontal, vertical = low_altitude_wind_densities(self._w20, float(self.x[K.H]), abs(float(self.x[K.U])))
        floor = self._qc_floor
        if not self.horizontal_wind_held:
            self._qc[12] = max(floor[0], horizontal)
            self._qc[13] = max(floor[1], horizontal)
        self._qc[14] = max(floor[2], vertical)


def spectral_densities(config: SensorSuiteConfig, tuning: EkfTuning) -> np.ndarray:
    """Qc: the noise inputs' spectral densities (diagonal), from the sensor data file and the tuning."""
    imu, gnss = config.imu, config.gnss
    tau_g = gnss.position_correlation_time_s
    q = ([(tuning.gyro_noise_scale * imu.gyro_noise_density_rps_rthz) ** 2] * 3
         + [(tuning.accel_noise_scale * imu.accel_noise_density_mps2_rthz) ** 2] * 3
         + [imu.gyro_bias_walk_rps_rts ** 2] * 3 + [imu.accel_bias_walk_mps2_rts ** 2] * 3
         + [tuning.wind_horizontal_walk_mps_rts ** 2] * 2
         + [2.0 * tuning.wind_vertical_sd_mps ** 2 / tuning.wind_vertical_tau_s]
         + [config.baro.drift_walk_m_rts ** 2]
         + [2.0 * gnss.position_sd_horizontal_m ** 2 / tau_g] * 2 + [2.0 * gnss.position_sd_vertical_m ** 2 / tau_g])
    return np.diag(q)


def initial_covariance(config: SensorSuiteConfig, tuning: EkfTuning) -> np.ndarray:
    """P0 (diagonal): the start's uncertainty and the sensors' turn-on biases (uniform: sd = max/sqrt 3) and offsets
    (the barometer's offset_sd_m), as the sensor data file gives them."""
    t, imu, gnss = tuning, config.imu, config.gnss
    sd = np.zeros(K.N_STATES)
    sd[K.X] = sd[K.Y] = t.p0_position_sd_m
    sd[K.H] = t.p0_height_sd_m
    sd[K.U:K.W + 1] = t.p0_velocity_sd_mps
    sd[K.PHI] = sd[K.THETA] = math.radians(t.p0_attitude_sd_deg)
    sd[K.PSI] = math.radians(t.p0_heading_sd_deg)
    sd[K.BG] = math.radians(imu.gyro_turn_on_bias_max_dps) / math.sqrt(3.0)
    sd[K.BA] = imu.accel_turn_on_bias_max_mps2 / math.sqrt(3.0)
    sd[K.WX] = sd[K.WY] = t.p0_wind_sd_mps
    sd[K.WD] = t.p0_wind_vertical_sd_mps
    sd[K.BBARO] = max(config.baro.offset_sd_m, 1e-3)  # the sensor's offset at the start (a variance of 0 is refused)
    sd[K.EX] = sd[K.EY] = gnss.position_sd_horizontal_m
    sd[K.EH] = gnss.position_sd_vertical_m
    return np.diag(sd ** 2)


LOG_COLUMNS: tuple[tuple[str, str], ...] = (
    ("x_est_m", "EKF estimate of x_m"), ("y_est_m", "EKF estimate of y_m"), ("h_est_m", "EKF estimate of h_m"),
    ("u_est_mps", "EKF estimate of u_mps"), ("v_est_mps", "EKF estimate of v_mps"),
    ("w_est_mps", "EKF estimate of w_mps"), ("phi_est_deg", "EKF estimate of phi_deg"),
    ("theta_est_deg", "EKF estimate of theta_deg"), ("psi_est_deg", "EKF estimate of psi_deg"),
    ("p_est_dps", "gyro minus the EKF's bias estimate, deg/s"), ("q_est_dps", "the same, pitch"),
    ("r_est_dps", "the same, yaw"), ("Vt_est_mps", "airspeed from the EKF's velocity and wind"),
    ("alpha_est_deg", "angle of attack from the EKF"), ("beta_est_deg", "sideslip from the EKF"),
    ("wind_north_est_mps", "EKF wind estimate, towards north"), ("wind_east_est_mps", "towards east"),
    ("wind_up_est_mps", "upwards"),
    ("x_sd_m", "EKF standard deviation of x"), ("y_sd_m", "of y"), ("h_sd_m", "of h"), ("u_sd_mps", "of u"),
    ("v_sd_mps", "of v"), ("w_sd_mps", "of w"), ("phi_sd_deg", "of phi"), ("theta_sd_deg", "of theta"),
    ("psi_sd_deg", "of psi"), ("wind_x_sd_mps", "of the wind along the runway"),
    ("wind_y_sd_mps", "of the wind right of the runway"), ("wind_down_sd_mps", "of the vertical wind"),
    ("gyro_bias_x_est_dps", "EKF gyro bias estimate, body x"), ("gyro_bias_y_est_dps", "body y"),
    ("gyro_bias_z_est_dps", "body z"), ("accel_bias_x_est_mps2", "EKF accelerometer bias estimate, body x"),
    ("accel_bias_y_est_mps2", "body y"), ("accel_bias_z_est_mps2", "body z"),
    ("baro_bias_est_m", "EKF barometer bias estimate"),
)


_LOGGED_SD = np.array([K.X, K.Y, K.H, K.U, K.V, K.W, K.PHI, K.THETA, K.PSI, K.WX, K.WY, K.WD])
_LOG_BIASES = np.array([*range(K.BG.start, K.BA.stop), K.BBARO])  # gyro, accelerometer, barometer


class EkfEstimator:
    """The ``Estimator`` role on the sensor suite's readings (:mod:`ae2ctl.sensors.suite`).

    ``x0``: the filter's initial state (an in-flight alignment: the caller draws it around the truth
    from P0, see :func:`initial_state`); ``runway_heading_deg`` turns the wind estimate to north/east.
    """

    def __init__(self, config: SensorSuiteConfig, x0: np.ndarray, gravity_mps2: float, dt_s: float,
                 runway_heading_deg: float = 0.0, tuning: EkfTuning = EkfTuning(), model=None) -> None:
        """``model``: the on-board :class:`~ae2ctl.airframe.model.AircraftModel`; with it the accelerometer's z
        reading also measures the angle of attack (:class:`~ae2ctl.estimation.kinematics.LiftMeasurement`)."""
        self.config, self.tuning, self.dt_s = config, tuning, dt_s
        process = K.ProcessModel(gravity_mps2, tuning.wind_vertical_tau_s, config.gnss.position_correlation_time_s)
        self.filter = ContinuousDiscreteEKF(process, x0, initial_covariance(config, tuning),
                                            spectral_densities(config, tuning), tuning.turbulence_w20_mps,
                                            tuning.covariance_period_s)
        c = config
        self._R = {
            "gnss_position": np.diag([tuning.gnss_white_sd_m ** 2] * 3),
            "gnss_velocity": np.diag([c.gnss.velocity_sd_mps ** 2] * 3),
            "baro": np.array([[c.baro.noise_sd_m ** 2]]),
            "air_data": np.diag([c.pitot.noise_sd_mps ** 2, tuning.sideslip_sd_mps ** 2]),
            "sideslip": np.array([[tuning.sideslip_sd_mps ** 2]]),
            "magnetometer": np.array([[math.radians(c.magnetometer.noise_sd_deg) ** 2]]),
        }
        self._pitot_repeats = _RepeatedReading(tuning.frozen_after_repeats)  # a frozen airspeed
        self._range_repeats = _RepeatedReading(tuning.frozen_after_repeats)  # a stuck rangefinder
        every = tuning.lift_partials_every
        self._lift = K.LiftMeasurement(model, partials_every=every) if model is not None else None
        # with the model, the sideslip is measured by the side force (and the pitot gives the airspeed alone);
        # without it, the synthetic "no sideslip" reading stands in
        self._side = K.SideForceMeasurement(model, self._lift.evaluations, every) if model is not None else None
        self._lift_every = max(1, int(round(1.0 / (tuning.lift_rate_hz * dt_s))))
        self._imu_count = 0
        if self._lift is not None:
            self._R["lift"] = np.array([[tuning.lift_sd_mps2 ** 2]])
            self._R["side_force"] = np.array([[tuning.side_force_sd_mps2 ** 2]])
            self._R["airspeed"] = np.array([[c.pitot.noise_sd_mps ** 2]])
        # per kind: its code in compiled code, its dimension and its noise variances (R's diagonal)
        self._fusion = {kind: (K.KIND_CODES.get(kind, K.MODEL_AIDED), len(R), np.diag(R).tolist())
                        for kind, R in self._R.items()}
        self._fusion["rangefinder"] = (K.KIND_CODES["rangefinder"], 1, [math.nan])  # its R is the reading's own
        self._chi2 = np.array([math.inf, CHI2_GATE[1], CHI2_GATE[2], CHI2_GATE[3]])
        self._fusion_buffers(16)  # readings in one step (one per sensor at most, the GNSS's two, lift, side force)
        # a ring of the last second's propagation steps: their end times (s) and their changes of x
        ring = int(math.ceil(1.0 / dt_s)) + 2
        self._ring_t, self._ring_dx = np.full(ring, -math.inf), np.zeros((ring, K.N_STATES))
        self._ring_newest, self._ring_count = -1, 0
        self._gyro = (0.0, 0.0, 0.0)  # the last gyro sample (rad/s)
        self._last_t: float | None = None
        self._state = State()
        self._servos = (0.0, 0.0, 0.0)
        self._rho = 1.225
        heading = math.radians(runway_heading_deg)
        self._ch, self._sh = math.cos(heading), math.sin(heading)
        # per kind of report (a frozen airspeed's readings count as "pitot")
        aided = ("lift", "side_force") if self._lift is not None else ()
        self.rejected: dict[str, int] = {kind: 0 for kind in (*K.KINDS, *aided, "pitot")}
        self.nis_history: list[tuple[str, float, int]] = []  # (kind, NIS, dimension) of every update made
        # (kind, innovation, its predicted covariance S) of every update made, when record_innovations is set (the
        # whiteness test's data: studies.consistency.record_landing sets it)
        self.record_innovations = False
        self.innovation_history: list[tuple[str, np.ndarray, np.ndarray]] = []
        self._checked_moves = -1  # the filter's covariance_moves when _check_and_fill last looked at P
        self._logged_moves = -1  # and when log_row last took its standard deviations
        self._logged_sd: list[float] = []

    # -- the role -------------------------------------------------------------------------------------
    def estimate(self, measurements: Measurements) -> State:  # noqa: D102 - see Estimator
        t = measurements.t
        f = self.filter
        imu = None
        to_gate: list[Reading] = []
        for reading in measurements.readings:  # the IMU's samples propagate the state as they come
            kind = reading.kind
            if kind == "imu":
                values = reading.values
                gyro = np.array(values[0:3])
                if self._last_t is not None:
                    f.predict_with_imu(gyro, np.array(values[3:6]), reading.t_valid_s - self._last_t)
                    self._remember_step(reading.t_valid_s, f.last_increment)
                self._last_t = reading.t_valid_s
                self._gyro = values[0:3]
                self._imu_count += 1
                imu = reading
            elif kind == "servos":
                self._servos = reading.values
            elif kind == "air":
                self._rho = reading.values[0]
            else:
                to_gate.append(reading)
        lift_due = (imu is not None and self._lift is not None and self._imu_count % self._lift_every == 0
                    and f.x[K.H] > self.tuning.lift_min_height_m)
        if to_gate or lift_due:
            f.propagate_covariance()  # the gate and the update need the covariance of the state now
            entries: list[tuple] = []  # (kind, t_valid, values, noise variances or None for the kind's own)
            for reading in to_gate:
                kind = reading.kind
                if kind == "rangefinder":
                    if self._rangefinder_stuck(reading.values[0]):
                        continue
                    sd = self.config.rangefinder.noise_sd_m + self.config.rangefinder.noise_fraction_of_range * \
                        reading.values[0]
                    entries.append((kind, reading.t_valid_s, reading.values, [sd * sd]))
                elif kind == "pitot":  # without the model, with the synthetic sideslip (body-y air velocity = 0)
                    if self._pitot_frozen(reading.values[0]):
                        if self._side is None:
                            entries.append(("sideslip", reading.t_valid_s, (0.0,), None))
                    elif self._side is not None:
                        entries.append(("airspeed", reading.t_valid_s, reading.values, None))
                    else:
                        entries.append(("air_data", reading.t_valid_s, (reading.values[0], 0.0), None))
                elif kind in self._R:
                    entries.append((kind, reading.t_valid_s, reading.values, None))
            if lift_due:
                self._lift.inputs = self._side.inputs = (*imu.values[0:3], *self._servos, self._rho)
                r_lift = self._fusion["lift"][2][0]
                if self.tuning.lift_model_error_fraction:
                    model_sd = self.tuning.lift_model_error_fraction * imu.values[5]
                    r_lift += model_sd * model_sd
                entries.append(("lift", imu.t_valid_s, (imu.values[5],), [r_lift]))
                entries.append(("side_force", imu.t_valid_s, (imu.values[4],), None))
            if entries:
                self._fuse(entries)
        return self._check_and_fill(t)

    # -- internals -----------------------------------------------------------------------------------

    def _pitot_frozen(self, value: float) -> bool:
        """True once the airspeed is found frozen (:class:`_RepeatedReading`): from then on it is not used, and the
        wind, no longer observable along the track, is held nearly still."""
        frozen, found_now = self._pitot_repeats.check(value, self._last_t)
        if found_now:
            self.filter.hold_horizontal_wind(self.tuning.wind_walk_without_airspeed_mps_rts)
        if frozen:
            self.rejected["pitot"] += 1
        return frozen

    @property
    def airspeed_failed_at_s(self) -> float | None:
        """When the airspeed reading was found frozen (s), None while it is not."""
        return self._pitot_repeats.failed_at_s

    def _rangefinder_stuck(self, value: float) -> bool:
        """True once the range is found stuck (:class:`_RepeatedReading`): not used from then on (the barometer and
        the GNSS carry the height)."""
        stuck, _found_now = self._range_repeats.check(value, self._last_t)
        if stuck:
            self.rejected["rangefinder"] += 1
        return stuck

    @property
    def rangefinder_failed_at_s(self) -> float | None:
        """When the range reading was found stuck (s), None while it is not."""
        return self._range_repeats.failed_at_s

    def _fusion_buffers(self, most: int) -> None:
        """The arrays one fusion of up to ``most`` readings fills and reads."""
        self._fusion_in = (np.empty(most, dtype=np.int64), np.empty(most), np.zeros((most, 3)),
                           np.empty(most, dtype=np.int64), np.zeros((most, 3)), np.zeros(most),
                           np.zeros((most, K.N_STATES)))  # codes, times of validity, z, dims, r, aided y and H
        self._fusion_out = (np.empty(most), np.zeros(most, dtype=np.bool_), np.zeros((most, 3)),
                            np.zeros((most, 3, 3)))  # NIS, accepted, innovations, S

    def _remember_step(self, t_s: float, increment: np.ndarray) -> None:
        """Keep a propagation step (its end time, s, and its change of x) in the ring of the last second's."""
        i = (self._ring_newest + 1) % len(self._ring_t)
        self._ring_t[i] = t_s
        self._ring_dx[i] = increment
        self._ring_newest, self._ring_count = i, min(self._ring_count + 1, len(self._ring_t))

    def _state_at(self, t_valid: float) -> np.ndarray:
        """The current estimate moved back to a past time along the prediction (the propagation steps since
        then undone; every correction made since kept), for a late report
        (:func:`~ae2ctl.estimation.filter_equations.past_state`)."""
        return FE.past_state(self.filter.x, self._ring_t, self._ring_dx, self._ring_newest, self._ring_count,
                             t_valid)

    def _fuse(self, entries: list[tuple]) -> None:
        """Gate the step's readings, each against the estimate at its time of validity, and update with those
        accepted, stacked (:func:`~ae2ctl.estimation.filter_equations.fuse`: one Joseph-form update; the readings'
        noises are independent, so one stacked update equals updating with each in turn).

        ``entries``: (kind, time of validity (s), values, noise variances or None for the kind's own R). A reading
        whose normalised innovation squared exceeds the chi-square 99.99 % point of its dimension is rejected and
        counted in :attr:`rejected`; each accepted one's NIS goes to :attr:`nis_history` (and, with
        ``record_innovations``, its innovation and S to :attr:`innovation_history`). The lift and the side force
        (model-aided) have their innovation and H row formed here, at the estimate now (they are valid now).
        """
        f = self.filter
        m = len(entries)
        if m > len(self._fusion_in[0]):
            self._fusion_buffers(2 * m)
        codes, t_valid, z, dims, r, aided_y, aided_H = self._fusion_in
        air = None  # the air data's partials at the estimate, for the model-aided readings (valid now)
        for i, (kind, t_s, values, variances) in enumerate(entries):
            code, dim, own = self._fusion[kind]
            codes[i], dims[i], t_valid[i] = code, dim, t_s
            z[i, :dim] = values
            r[i, :dim] = own if variances is None else variances
            if code == K.MODEL_AIDED:
                model = self._lift if kind == "lift" else self._side
                air = K.air_partials(f.x) if air is None else air
                aided_y[i], aided_H[i] = model.innovation_and_row(f.x, values[0], air)
        nis, accepted, ys, Ss = self._fusion_out
        status = FE.fuse(f.x, f.P, self._ring_t, self._ring_dx, self._ring_newest, self._ring_count, m, codes,
                         t_valid, z, dims, r, aided_y, aided_H, self._chi2, nis, accepted, ys, Ss)
        if status:
            kind, t_s = entries[status - 1][0], entries[status - 1][1]
            raise EstimationFailed(f"EKF: singular innovation covariance for {kind} at t = {t_s:.2f} s")
        f.covariance_moves += 1
        for i, (ok, value) in enumerate(zip(accepted[:m].tolist(), nis[:m].tolist())):
            kind = entries[i][0]
            if not ok:
                self.rejected[kind] += 1
                continue
            dim = int(dims[i])
            self.nis_history.append((kind, value, dim))
            if self.record_innovations:
                self.innovation_history.append((kind, ys[i, :dim].copy(), Ss[i, :dim, :dim].copy()))

    def _check_and_fill(self, t: float) -> State:
        """The estimate handed on (:func:`~ae2ctl.estimation.kinematics.estimate_outputs`), once the state is found
        finite (every step) and the covariance finite with a positive diagonal (whenever it has moved)."""
        f = self.filter
        moved = f.covariance_moves != self._checked_moves
        status, outputs = K.estimate_outputs(f.x, f.P, moved)
        if status == 1:
            raise EstimationFailed(f"EKF diverged: NaN in the state or covariance at t = {t:.2f} s")
        if status == 2:
            raise EstimationFailed(f"EKF diverged: covariance not positive definite at t = {t:.2f} s")
        self._checked_moves = f.covariance_moves
        (x_m, y_m, h, u, v, w, phi, theta, psi, bgx, bgy, bgz, wx, wy, wd, x_dot, y_dot, h_dot, ua, va, wa, Vt, alpha,
         beta) = outputs
        s = self._state
        s.t = t
        s.x, s.y, s.h, s.u, s.v, s.w, s.phi, s.theta, s.psi = x_m, y_m, h, u, v, w, phi, theta, psi
        gyro = self._gyro
        s.p, s.q, s.r = gyro[0] - bgx, gyro[1] - bgy, gyro[2] - bgz
        s.elevator, s.aileron, s.rudder = self._servos
        s.rho = self._rho
        s.x_dot, s.y_dot, s.h_dot = x_dot, y_dot, h_dot
        s.u_air, s.v_air, s.w_air = ua, va, wa
        s.Vt, s.alpha, s.beta = Vt, alpha, beta
        s.wind_x, s.wind_y, s.wind_down = wx, wy, wd
        s.wind_north = wx * self._ch - wy * self._sh
        s.wind_east = wx * self._sh + wy * self._ch
        return s

    log_columns = LOG_COLUMNS

    def log_row(self) -> tuple[float, ...]:
        """This step's estimate and standard deviations in :data:`LOG_COLUMNS`' order (SI, rad)."""
        s = self._state
        P = self.filter.P
        if self.filter.covariance_moves != self._logged_moves:  # P moves every few steps: its roots are kept till then
            self._logged_moves, self._logged_sd = self.filter.covariance_moves, np.sqrt(np.diagonal(P)[_LOGGED_SD]).tolist()
        sd = self._logged_sd
        return (s.x, s.y, s.h, s.u, s.v, s.w, s.phi, s.theta, s.psi, s.p, s.q, s.r, s.Vt, s.alpha, s.beta,
                s.wind_north, s.wind_east, -s.wind_down, *sd, *self.filter.x[_LOG_BIASES].tolist())

    def standard_deviations(self) -> np.ndarray:
        """sqrt of the covariance's diagonal, in the state's order (:data:`~ae2ctl.estimation.kinematics.STATE_NAMES`)."""
        return np.sqrt(np.diag(self.filter.P))


class _RepeatedReading:
    """A sensor whose reading repeats bit for bit ``limit`` times is failed (noise never repeats): the time it was
    found, once and for all."""

    def __init__(self, limit: int) -> None:
        self.limit, self.last, self.repeats = limit, math.nan, 0
        self.failed_at_s: float | None = None

    def check(self, value: float, t: float | None) -> tuple[bool, bool]:
        """(failed, found at this reading) for the next reading ``value`` at time ``t`` (s)."""
        if self.failed_at_s is not None:
            return True, False
        self.repeats = self.repeats + 1 if value == self.last else 0
        self.last = value
        if self.repeats < self.limit:
            return False, False
        self.failed_at_s = t
        return True, True


def true_state_vector(truth: State, sensors) -> np.ndarray:
    """The filter's state vector of the truth (the sensor suite's biases and errors included)."""
    x = np.zeros(K.N_STATES)
    x[K.X], x[K.Y], x[K.H] = truth.x, truth.y, truth.h
    x[K.U], x[K.V], x[K.W] = truth.u, truth.v, truth.w
    x[K.PHI], x[K.THETA], x[K.PSI] = truth.phi, truth.theta, truth.psi
    x[K.BG] = sensors.gyro_bias
    x[K.BA] = sensors.accel_bias
    x[K.WX], x[K.WY], x[K.WD] = truth.wind_x, truth.wind_y, truth.wind_down
    x[K.BBARO] = sensors.baro_drift
    x[K.EX:K.EH + 1] = sensors.gnss_error
    return x


def initial_state(truth: State, config: SensorSuiteConfig, tuning: EkfTuning, rng: np.random.Generator) -> np.ndarray:
    """An in-flight alignment: the rigid-body and wind states drawn around the truth from P0; biases,
    barometer and GNSS errors start at 0 (their P0 is their prior spread)."""
    P0 = initial_covariance(config, tuning)
    x = np.zeros(K.N_STATES)
    x[K.X], x[K.Y], x[K.H] = truth.x, truth.y, truth.h
    x[K.U], x[K.V], x[K.W] = truth.u, truth.v, truth.w
    x[K.PHI], x[K.THETA], x[K.PSI] = truth.phi, truth.theta, truth.psi
    x[K.WX], x[K.WY], x[K.WD] = truth.wind_x, truth.wind_y, truth.wind_down
    drawn = slice(0, K.PSI + 1)
    x[drawn] += rng.standard_normal(K.PSI + 1) * np.sqrt(np.diag(P0)[drawn])
    x[K.WX:K.WD + 1] += rng.standard_normal(3) * np.sqrt(np.diag(P0)[K.WX:K.WD + 1])
    return x


def compile_core() -> None:
    """Compile the filter's numerical core into numba's on-disk cache, or load it from there: the AE-2's filter run
    on a second of made-up readings of level flight, so that every compiled function is called with the types a
    landing calls it with. A batch calls this before its local workers start, so that they load the core rather than
    each compile it (tens of seconds); the test suite calls it once before its workers start."""
    from ..airframe.model import load_model
    from ..sensors.config import load_sensor_config, sensor_file

    rate_hz = 120.0
    config = load_sensor_config(sensor_file("ae2"), rate_hz)
    truth = State(x=-1000.0, h=50.0, u=16.0, Vt=16.0, u_air=16.0, theta=0.05, rho=1.225)
    tuning = EkfTuning()
    x0 = initial_state(truth, config, tuning, np.random.default_rng(0))
    ekf = EkfEstimator(config, x0, 9.80665, 1.0 / rate_hz, 0.0, tuning, load_model("ae2"))
    g = 9.80665
    for k in range(int(rate_hz)):
        t = k / rate_hz
        x = -1000.0 + 16.0 * t
        readings = [Reading("servos", t, (-0.02, 0.0, 0.0)), Reading("air", t, (1.225,)),
                    Reading("imu", t, (0.0, 0.0, 0.0, -g * math.sin(0.05), 0.0, -g * math.cos(0.05)))]
        if k % 6 == 0:
            readings += [Reading("baro", t, (50.0,)), Reading("pitot", t, (16.0,)), Reading("magnetometer", t, (0.0,)),
                         Reading("rangefinder", t, (50.0,)), Reading("gnss_position", t - 0.15, (x - 2.4, 0.0, 50.0)),
                         Reading("gnss_velocity", t - 0.15, (16.0, 0.0, 0.0))]
        ekf.estimate(Measurements(t=t, readings=readings))
