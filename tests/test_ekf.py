"""The EKF's models against finite differences, its discretisation against van Loan, its gate against scipy,
and the filter's consistency on a short seeded flight (NEES inside its chi-square band)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from filterpy.common import van_loan_discretization
from scipy.stats import chi2

from ae2ctl.core.paths import jsbsim_root
from ae2ctl.estimation import ekf as E
from ae2ctl.estimation import kinematics as K
from ae2ctl.sensors.config import load_sensor_config, sensor_file

pytestmark = [pytest.mark.jsbsim]


def _random_state(rng: np.random.Generator) -> np.ndarray:
    x = rng.normal(0.0, 1.0, K.N_STATES)
    x[K.U] = 18.0 + rng.normal()
    x[K.PHI], x[K.THETA], x[K.PSI] = rng.uniform(-0.6, 0.6), rng.uniform(-0.4, 0.4), rng.uniform(-3.0, 3.0)
    x[K.BG] *= 0.01
    x[K.BA] *= 0.1
    x[K.H] = 5.0 + abs(x[K.H])
    return x


def _numeric_jacobian(fun, x: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    cols = []
    for i in range(len(x)):
        dx = np.zeros_like(x)
        dx[i] = eps
        cols.append((fun(x + dx) - fun(x - dx)) / (2 * eps))
    return np.array(cols).T


@pytest.mark.parametrize("seed", range(5))
def test_process_jacobian_matches_finite_differences(seed):
    rng = np.random.default_rng(seed)
    x = _random_state(rng)
    gyro, accel = rng.normal(0, 0.3, 3), rng.normal(0, 3.0, 3) + [0, 0, -9.8]
    model = K.ProcessModel(9.80665, 2.0, 30.0)
    numeric = _numeric_jacobian(lambda xx: model.derivative(xx, gyro, accel), x)
    np.testing.assert_allclose(model.jacobian(x, gyro), numeric, atol=1e-6, rtol=1e-6)


@pytest.mark.parametrize("kind", sorted(K.MEASUREMENTS))
@pytest.mark.parametrize("seed", range(3))
def test_measurement_jacobians_match_finite_differences(kind, seed):
    h, H, _wrapped = K.MEASUREMENTS[kind]
    x = _random_state(np.random.default_rng(seed))
    np.testing.assert_allclose(H(x), _numeric_jacobian(h, x), atol=1e-6, rtol=1e-6)


def test_measurement_models_at_a_known_state():
    """Level flight at 20 m/s heading along the runway, 3 m/s of headwind, 10 m up."""
    x = np.zeros(K.N_STATES)
    x[K.U], x[K.H], x[K.WX] = 20.0, 10.0, -3.0
    assert K.air_data(x) == pytest.approx([23.0, 0.0])  # (airspeed, body-y air velocity)
    np.testing.assert_allclose(K.gnss_velocity(x), [20.0, 0.0, 0.0], atol=1e-12)
    x[K.PHI] = math.radians(60.0)
    assert K.slant_range(x)[0] == pytest.approx(20.0)  # h / cos(60 deg)


def test_first_order_discretisation_matches_van_loan():
    """Phi = I + F dt and Qd = G Qc G^T dt at 120 Hz against filterpy's van Loan discretisation."""
    config = load_sensor_config(sensor_file("ae2", jsbsim_root()), 120.0)
    tuning = E.EkfTuning()
    x = _random_state(np.random.default_rng(7))
    gyro = np.array([0.1, -0.05, 0.2])
    F = K.ProcessModel(9.80665, tuning.wind_vertical_tau_s, 30.0).jacobian(x, gyro)
    G = E.noise_input_matrix(x)
    Qc = E.spectral_densities(config, tuning)
    dt = 1.0 / 120.0
    Phi, Qd = van_loan_discretization(F, G @ np.sqrt(Qc), dt)
    np.testing.assert_allclose(np.eye(K.N_STATES) + F * dt, Phi, atol=2e-3)
    first_order = G @ Qc @ G.T * dt
    assert np.linalg.norm(first_order - Qd) < 2e-2 * np.linalg.norm(Qd)
    driven = np.diag(first_order) > 0  # the states the noise enters directly
    np.testing.assert_allclose(np.diag(first_order)[driven], np.diag(Qd)[driven], rtol=2e-2)


def test_the_second_order_discretisation_matches_van_loan_over_the_covariance_period():
    """The covariance moves every 0.05 s (EkfTuning.covariance_period_s): Phi and Qd of ``discretise`` against
    filterpy's van Loan discretisation over that period."""
    config = load_sensor_config(sensor_file("ae2", jsbsim_root()), 120.0)
    tuning = E.tuning_for_turbulence(7.7)
    dt = tuning.covariance_period_s
    assert dt == pytest.approx(0.05)
    for seed in range(3):
        x = _random_state(np.random.default_rng(seed))
        F = K.ProcessModel(9.80665, tuning.wind_vertical_tau_s, 30.0).jacobian(x, np.array([0.3, -0.2, 0.4]))
        G = E.noise_input_matrix(x)
        Qc = E.spectral_densities(config, tuning)
        Phi_vl, Qd_vl = van_loan_discretization(F, G @ np.sqrt(Qc), dt)
        Phi, Qd = E.discretise(F * dt, G @ Qc @ G.T * dt)
        assert np.abs(Phi - Phi_vl).max() < 2e-3
        assert np.linalg.norm(Qd - Qd_vl) < 1e-2 * np.linalg.norm(Qd_vl)
        first_order = G @ Qc @ G.T * dt  # what the second-order terms buy
        assert np.linalg.norm(Qd - Qd_vl) < 0.2 * np.linalg.norm(first_order - Qd_vl)


@pytest.mark.parametrize("rows", [1, 2, 6])
def test_the_update_is_filterpys_joseph_update_with_the_readings_stacked(rows):
    """filter_equations.update against filterpy's ExtendedKalmanFilter.update (Joseph form, S inverted) on a random
    covariance, Jacobian and diagonal R: the same state and covariance, and the covariance exactly symmetric."""
    from filterpy.kalman import ExtendedKalmanFilter
    rng = np.random.default_rng(rows)
    A = rng.normal(size=(K.N_STATES, K.N_STATES))
    P = A @ A.T / K.N_STATES + np.eye(K.N_STATES) * 0.01
    x = rng.normal(size=K.N_STATES)
    Hm = rng.normal(size=(rows, K.N_STATES))
    r = rng.uniform(0.05, 2.0, rows)
    y = rng.normal(size=rows)
    reference = ExtendedKalmanFilter(dim_x=K.N_STATES, dim_z=rows)
    reference.x, reference.P = x.copy(), P.copy()
    reference.update(y, lambda _x: Hm, lambda _x: np.zeros(rows), R=np.diag(r))
    from ae2ctl.estimation import filter_equations as FE
    x_new, P_new = FE.update(x, P, y, Hm, r)
    np.testing.assert_allclose(x_new, reference.x, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(P_new, reference.P, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(P_new, P_new.T)
    assert np.abs(x_new - x).max() > 1e-3 and np.abs(P_new - P).max() > 1e-3  # the update moved both


def test_gate_thresholds_are_the_chi_square_points():
    for dof, value in E.CHI2_GATE.items():
        assert value == pytest.approx(chi2.ppf(0.9999, dof), rel=1e-6)


def test_the_angle_residual_wraps():
    """The heading's residual across +-180 deg is the short way round; the other kinds' are plain differences."""
    z, hx = np.array([math.radians(179.0)]), np.array([math.radians(-179.0)])
    assert K.residual(K.KIND_CODES["magnetometer"], z, hx)[0] == pytest.approx(math.radians(-2.0))
    assert K.residual(K.KIND_CODES["baro"], z, hx)[0] == pytest.approx(math.radians(358.0))


@pytest.fixture(scope="module")
def shadow_flight():
    """The landing from 1.6 km flown on the true state, the sensors and the EKF beside it (seed 3), sampled every
    0.5 s after the first 10 s."""
    from ae2ctl.studies.consistency import record_landing
    from ae2ctl.scenarios.landing import Scenario
    return record_landing(replace(Scenario(), seed=3, x0_m=-1600.0), shadow=True)


@pytest.mark.slow
def test_nees_of_the_navigation_and_wind_states_stays_in_its_band(shadow_flight):
    """NEES over x, y, h, u, v, w, phi, theta, psi and the wind (12 states), every 0.5 s in flight after the first
    10 s: inside the two-sided 95 % chi-square band of 12 degrees of freedom at least 90 % of the time."""
    run = shadow_flight
    assert run.summary["success"], run.summary["failure_reasons"]
    idx = [K.X, K.Y, K.H, K.U, K.V, K.W, K.PHI, K.THETA, K.PSI, K.WX, K.WY, K.WD]
    nees = []
    for truth, x, P in zip(run.truth, run.estimate, run.covariance):
        e = (x - truth)[idx]
        e[8] = (e[8] + math.pi) % (2 * math.pi) - math.pi
        nees.append(float(e @ np.linalg.solve(P[np.ix_(idx, idx)], e)))
    lo, hi = chi2.ppf(0.025, 12), chi2.ppf(0.975, 12)
    inside = np.mean([(lo <= n <= hi) for n in nees])
    assert len(nees) > 100
    assert inside >= 0.9, f"NEES inside [{lo:.1f}, {hi:.1f}] {inside:.0%} of the time (median {np.median(nees):.1f})"


@pytest.mark.slow
def test_normalised_innovations_have_their_expected_mean(shadow_flight):
    """The mean NIS of each real sensor is its dimension, within 4 standard errors of a mean of n chi-square
    samples (4 sqrt(2 / (dim n)): 9-20 % here) or 15 %, whichever is wider, and nothing is rejected in clean data.

    (The airspeed is the pitot's alone: the EKF with the on-board model measures the sideslip by the side force.)"""
    run = shadow_flight
    for kind in ("gnss_position", "gnss_velocity", "baro", "airspeed", "magnetometer", "rangefinder"):
        values = [(nis, dim) for k, nis, dim in run.nis if k == kind]
        assert len(values) > 50, kind
        mean = np.mean([v for v, _ in values])
        dim = values[0][1]
        band = max(0.15, 4.0 * math.sqrt(2.0 / (dim * len(values))))
        low = (1.0 - band) * dim
        assert low <= mean <= (1.0 + band) * dim, f"{kind}: mean NIS {mean:.2f}"
    assert sum(run.rejected.values()) <= 2, run.rejected


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("kind", ["LiftMeasurement", "SideForceMeasurement"])
def test_lift_measurement_jacobian_matches_finite_differences(seed, kind):
    """The model-aided measurements (the lift's and the side force's) against finite differences."""
    from ae2ctl.airframe.model import load_model
    lift = getattr(K, kind)(load_model("ae2", jsbsim_root()))
    rng = np.random.default_rng(seed)
    x = _random_state(rng)
    x[K.WX:K.WD + 1] = rng.normal(0.0, 1.0, 3)
    lift.inputs = (0.05, -0.1, 0.02, -0.03, 0.01, 0.02, 1.2)
    np.testing.assert_allclose(lift.H(x), _numeric_jacobian(lift.h, x, eps=1e-5), atol=1e-4, rtol=1e-4)


def test_side_force_measurement_reads_the_sideslip_a_crosswind_decrab_flies():
    """Wings level, the nose and the track along the runway in a 2 m/s wind from the right (the decrab: the crab
    taken out, the airplane slips): the measurement is the model's Y / m plus the accelerometer's y bias, a
    force well above the accelerometer's noise."""
    from ae2ctl.airframe.model import load_model
    model = load_model("ae2", jsbsim_root())
    side = K.SideForceMeasurement(model)
    x = np.zeros(K.N_STATES)
    x[K.U], x[K.H] = 16.0, 5.0  # nose and ground track along x
    x[K.WY] = -2.0  # wind towards -y: from the right
    x[13] = 0.05  # an accelerometer-y bias
    side.inputs = (0.0, 0.0, 0.0, 0.0, 0.0, math.radians(-6.0), 1.225)
    Vt, alpha, beta = side._air(x)[:3]  # noqa: SLF001
    assert beta == pytest.approx(math.asin(2.0 / math.hypot(16.0, 2.0)))  # the relative wind from the right
    expected = model.aero(Vt, alpha, beta, 0.0, 0.0, 0.0, 0.0, 0.0, math.radians(-6.0), 1.225).Y / model.inertia.mass_kg
    assert side.h(x)[0] == pytest.approx(expected + 0.05, rel=1e-12)
    assert abs(expected) > 0.5  # a sideslip of this size is seen well above the accelerometer's noise


def test_lift_measurement_is_the_model_normal_force_over_the_mass():
    """In trimmed level flight at 20 m/s (no wind, no bias) the measurement is -g cos(theta) to 1 %."""
    from ae2ctl.airframe.model import load_model
    from ae2ctl.analysis.trim import trim_jsbsim
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm("ae2")
    trim = trim_jsbsim(fdm, 20.0, 100.0)
    model = load_model("ae2", fdm.root)
    lift = K.LiftMeasurement(model)
    x = np.zeros(K.N_STATES)
    x[K.U], x[K.W], x[K.THETA], x[K.H] = 20.0 * math.cos(trim.alpha), 20.0 * math.sin(trim.alpha), trim.theta, 100.0
    lift.inputs = (0.0, 0.0, 0.0, trim.elevator, 0.0, 0.0, trim.density_kgpm3)
    assert lift.h(x)[0] == pytest.approx(-trim.gravity_mps2 * math.cos(trim.theta), rel=0.01)


def test_the_nees_band_is_the_chi_square_band_of_12_degrees_of_freedom():
    from ae2ctl.studies.consistency import NEES_BAND_12, NEES_STATES
    assert len(NEES_STATES) == 12
    assert NEES_BAND_12 == pytest.approx((chi2.ppf(0.025, 12), chi2.ppf(0.975, 12)), rel=1e-6)


def test_turbulence_raises_the_wind_process_noise_and_calm_keeps_the_base():
    base = E.EkfTuning()
    assert E.tuning_for_turbulence(0.0) == base
    light = E.tuning_for_turbulence(7.7)
    assert light.wind_vertical_sd_mps == pytest.approx(1.5 * 0.77)
    assert light.accel_noise_scale > 1.0 and light.gyro_noise_scale > 1.0
    assert light.wind_horizontal_walk_mps_rts > base.wind_horizontal_walk_mps_rts


def test_the_rotation_is_a_proper_rotation_taking_the_nose_along_heading_and_pitch():
    """R is orthonormal with det +1; the body x axis points along (cos th cos psi, cos th sin psi, -sin th)
    in L (z down), the body y axis of a banked airplane dips by sin(phi)."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        phi, theta, psi = rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.uniform(-3, 3)
        R = K.rotation(phi, theta, psi)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R @ [1, 0, 0], [math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi),
                                                   -math.sin(theta)], atol=1e-12)
        np.testing.assert_allclose((K.rotation(phi, 0.0, 0.0) @ [0, 1, 0])[2], math.sin(phi), atol=1e-12)


@pytest.fixture(scope="module")
def turbulent_steps():
    """JSBSim's state and specific force at every step of 6 s of the default landing in light turbulence (seed 2,
    JSBSim's own model, whose rolling gust is the rougher), flown on the true state from 20 s in: (N x 13) rows of
    u, v, w, p, q, r, phi, theta, psi, fx, fy, fz, t."""
    from ae2ctl.environment.wind import WindConfig
    from ae2ctl.scenarios.landing import Scenario, run_landing
    from ae2ctl.sim.fdm import Fdm

    rows = []
    original = Fdm.state

    def recording_state(self, out=None):
        s = original(self, out)
        if 20.0 <= s.t < 26.0:
            fx, fy, fz = (self.exec[f"accelerations/a-pilot-{a}-ft_sec2"] * 0.3048 for a in "xyz")
            rows.append((s.u, s.v, s.w, s.p, s.q, s.r, s.phi, s.theta, s.psi, fx, fy, fz, s.t,
                         self.exec["accelerations/gravity-ft_sec2"] * 0.3048))
        return s

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Fdm, "state", recording_state)
        run_landing(replace(Scenario(wind=WindConfig(turbulence="light", turbulence_model="jsbsim")), seed=2), None,
                    figures=False)
    return np.array(rows)


def _one_step_errors(rows: np.ndarray, as_jsbsim: bool) -> tuple[float, float]:
    """RMS of (predicted - JSBSim's) roll rate of the attitude (deg/s), and the standard deviation of the
    body-z acceleration's (m/s^2), over one step each: the filter started on the true state, biases zero,
    noise-free samples. (The z error's mean, -0.03 m/s^2, is the centrifugal part of gravity that JSBSim's
    ``accelerations/gravity-ft_sec2`` leaves out: constant, the accelerometer's bias state takes it.)"""
    dt = rows[1, 12] - rows[0, 12]
    phi_err, w_err = [], []
    for k in range(1, len(rows) - 1):
        x = np.zeros(K.N_STATES)
        x[K.U:K.W + 1] = rows[k, 0:3]
        x[K.PHI:K.PSI + 1] = rows[k, 6:9]
        f = E.ContinuousDiscreteEKF(K.ProcessModel(rows[k, 13], 1.0, 30.0), x, np.eye(K.N_STATES),
                                    np.eye(E.N_NOISE))
        if as_jsbsim:
            f.predict_with_imu(rows[k, 3:6], rows[k, 9:12], dt)  # the sample at k: the previous interval's end
            f.x = x.copy()
        else:
            f._last_imu = None  # one Euler step with the end-of-step sample alone
        f.predict_with_imu(rows[k + 1, 3:6], rows[k + 1, 9:12], dt)
        phi_err.append((f.x[K.PHI] - rows[k + 1, 6]) / dt)
        w_err.append((f.x[K.W] - rows[k + 1, 2]) / dt)
    return math.degrees(float(np.sqrt(np.mean(np.square(phi_err))))), float(np.std(w_err))


@pytest.mark.slow
def test_the_prediction_integrates_the_imu_as_jsbsim_integrates_the_airplane(turbulent_steps):
    """In light turbulence the rates and the gust loads change within a step: the filter's prediction (the
    rates at the start of the step, a second-order Adams-Bashforth step on the specific force) lands on JSBSim's
    next state; one Euler step with the end-of-step sample misses it by ~1 deg/s of roll and ~0.15 m/s^2."""
    phi_jsbsim, w_jsbsim = _one_step_errors(turbulent_steps, as_jsbsim=True)
    phi_euler, w_euler = _one_step_errors(turbulent_steps, as_jsbsim=False)
    assert phi_euler > 0.5 and w_euler > 0.1, (phi_euler, w_euler)  # the turbulence is there
    assert phi_jsbsim < 0.05 and w_jsbsim < 0.01, (phi_jsbsim, w_jsbsim)
    assert phi_jsbsim < 0.05 * phi_euler and w_jsbsim < 0.1 * w_euler


def test_low_altitude_wind_densities_follow_mil_f_8785c():
    """2 sigma^2 V / L with MIL-F-8785C's low-altitude sigma and L: at 1,000 ft the horizontal and vertical
    scales are both 1,000 ft and sigma_u = sigma_w; at 10 ft sigma_u = sigma_w / 0.185^0.4, L_u = 10 ft /
    0.185^1.2, L_w = 10 ft; below 1 m the height is taken as 1 m."""
    V, w20 = 16.0, 7.7
    sw = 0.77
    h, v = E.low_altitude_wind_densities(w20, 304.8, V)
    assert h == pytest.approx(2 * sw ** 2 * V / 304.8, rel=1e-3) and v == pytest.approx(h, rel=1e-3)
    k = 0.177 + 0.000823 * 10.0
    h, v = E.low_altitude_wind_densities(w20, 3.048, V)
    assert h == pytest.approx(2 * (sw / k ** 0.4) ** 2 * V / (3.048 / k ** 1.2), rel=1e-6)
    assert v == pytest.approx(2 * sw ** 2 * V / 3.048, rel=1e-6)
    assert E.low_altitude_wind_densities(w20, 0.2, V) == E.low_altitude_wind_densities(w20, 1.0, V)
    assert E.low_altitude_wind_densities(0.0, 3.0, V) == (0.0, 0.0)


def test_the_wind_noise_grows_near_the_ground_in_turbulence_and_holds_once_the_airspeed_is_lost():
    config = load_sensor_config(sensor_file("ae2", jsbsim_root()), 120.0)
    tuning = E.tuning_for_turbulence(7.7)
    assert tuning.turbulence_w20_mps == 7.7 and E.tuning_for_turbulence(0.0).turbulence_w20_mps == 0.0
    Qc = E.spectral_densities(config, tuning)
    x = np.zeros(K.N_STATES)
    x[K.U] = 16.0

    def densities(height_m: float, held: bool = False) -> np.ndarray:
        f = E.ContinuousDiscreteEKF(K.ProcessModel(9.81, 1.0, 30.0), x, np.eye(K.N_STATES) * 1e-2, Qc, 7.7)
        if held:
            f.hold_horizontal_wind(tuning.wind_walk_without_airspeed_mps_rts)
        f.x[K.H] = height_m
        f.predict_with_imu(np.zeros(3), np.array([0.0, 0.0, -9.81]), 1 / 120)
        return f._qc[12:15].copy()

    floor = np.diag(Qc)[12:15]
    horizontal, vertical = E.low_altitude_wind_densities(7.7, 100.0, 16.0)
    np.testing.assert_allclose(densities(100.0), np.maximum(floor, [horizontal, horizontal, vertical]))
    near = densities(2.0)
    assert np.all(near > 2.0 * floor), (near, floor)
    held = densities(2.0, held=True)
    np.testing.assert_allclose(held[:2], tuning.wind_walk_without_airspeed_mps_rts ** 2)
    assert held[2] == pytest.approx(near[2])


@pytest.mark.slow
def test_every_update_sees_the_covariance_moved_up_to_now_and_it_moves_at_its_period(landing_loop_of):
    """The covariance moves every covariance_period_s (0.05 s: 6 samples at 120 Hz) and is brought up to the
    state before each gate and update: no update is made with time still pending. (The lift measurement counts
    its own 20 Hz on the IMU's samples, a step off the barometer's and the pitot's: the covariance moves twice
    per period. Put on their steps, the stacked updates left the NEES in light turbulence in band 55 % of the
    time, against 91 %; not understood, not kept.)"""
    from ae2ctl.scenarios.landing import Scenario

    fdm, model, loop = landing_loop_of(replace(Scenario(), estimator="ekf", x0_m=-900.0, h0_m=30.0))
    estimator = loop.estimator
    pending_at_updates, propagations = [], [0]
    update, propagate = estimator._fuse, estimator.filter.propagate_covariance

    def recording_update(entries):
        pending_at_updates.append(estimator.filter._pending_s)
        update(entries)

    def counting_propagate():
        if estimator.filter._pending_s > 0.0:
            propagations[0] += 1
        propagate()

    estimator._fuse, estimator.filter.propagate_covariance = recording_update, counting_propagate
    result = loop.fly(fdm, model, 0.0)
    assert len(pending_at_updates) > 100 and max(pending_at_updates) == 0.0
    seconds = result.log.column("t_s")[-1]
    assert seconds / 0.05 <= propagations[0] <= 2.05 * seconds / 0.05  # not at every sample (120 Hz)


@pytest.mark.slow
def test_the_real_sensors_innovations_are_white_zero_mean_and_of_unit_variance(shadow_flight):
    """The whiteness test of the innovations themselves (each whitened by its predicted covariance): the
    barometer's, the pitot's airspeed, the magnetometer's, the GNSS position's and velocity's and the
    rangefinder's have a lag-1 autocorrelation within +-0.1 (2/sqrt(n) for the ~500-2,000 updates of a
    landing), a mean within 4 standard errors of 0 (4/sqrt(n)) and a standard deviation within 4 of its standard
    errors of 1 (4/sqrt(2n): 6-13 %, so an R 20 % off fails the barometer's and the magnetometer's). (With a white part of 0.1 m
    assumed in each GNSS fix, which the receiver's model does not have, the position's were +0.16 and +0.21.)
    Not asserted, and reported by ``benchmarks/ekf_consistency.py``: the two pseudo-measurements, the
    synthetic sideslip (its error is the airplane's real sideslip, correlated by construction) and the lift
    (its R is generous: sd 0.33)."""
    from ae2ctl.studies.consistency import lag1_autocorrelation, whitened_innovations

    white = whitened_innovations(shadow_flight)
    for kind, component in (("baro", 0), ("airspeed", 0), ("magnetometer", 0), ("gnss_position", 0),
                            ("gnss_position", 1), ("gnss_position", 2), ("gnss_velocity", 0), ("gnss_velocity", 1),
                            ("gnss_velocity", 2), ("rangefinder", 0)):
        w = white[kind][:, component]
        assert len(w) > 300, kind
        assert abs(lag1_autocorrelation(w)) < 0.1, (kind, component, lag1_autocorrelation(w))
        n = len(w)  # a mean within 4 of its standard errors of 0, a standard deviation within 4 of its own of 1
        assert abs(w.mean()) < 4.0 / math.sqrt(n) and abs(w.std() - 1.0) < 4.0 / math.sqrt(2 * n), \
            (kind, component, w.mean(), w.std())


def test_lag1_autocorrelation_is_zero_for_white_noise_and_one_for_a_slow_walk():
    from ae2ctl.studies.consistency import lag1_autocorrelation

    rng = np.random.default_rng(5)
    assert abs(lag1_autocorrelation(rng.standard_normal(4000))) < 0.05
    assert lag1_autocorrelation(np.cumsum(rng.standard_normal(4000))) > 0.95


def test_after_a_gap_in_the_imu_samples_the_velocity_step_does_not_extrapolate():
    """Adams-Bashforth extrapolates the specific force by dt / (2 dt_prev) of its last change: after an interval
    over twice the previous one the step takes the sample as it is (a 1 s gap would otherwise extrapolate 60-fold)."""
    x = np.zeros(K.N_STATES)
    x[K.U] = 16.0
    f = E.ContinuousDiscreteEKF(K.ProcessModel(9.81, 1.0, 30.0), x, np.eye(K.N_STATES) * 1e-2, np.eye(E.N_NOISE))
    level = np.array([0.0, 0.0, -9.81])
    f.predict_with_imu(np.zeros(3), level, 1 / 120)
    before = f.x[K.U]
    f.predict_with_imu(np.zeros(3), level + np.array([1.0, 0.0, 0.0]), 1.0)  # 1 m/s^2 more along x, after 1 s
    assert f.x[K.U] - before == pytest.approx(1.0, rel=1e-6)  # 1 m/s^2 for 1 s, not 61 m/s


# --- Q and G against independent statements of what they must do ----------------------------------------------

@pytest.mark.parametrize("seed", range(3))
def test_the_noise_input_matrix_is_minus_the_process_models_derivative_in_its_imu_inputs(seed):
    """The gyro's and accelerometer's white noise enters x' as the readings do, with the opposite sign (omega =
    gyro - bg - n_g, f = accel - ba - n_a): G's first six columns are -df/dgyro and -df/daccel of the process model
    (itself tested against JSBSim's integration), at any attitude and speed; the rest drive their own states."""
    rng = np.random.default_rng(seed)
    x = _random_state(rng)
    gyro, accel = rng.normal(0, 0.3, 3), rng.normal(0, 3.0, 3) + [0, 0, -9.8]
    model = K.ProcessModel(9.80665, 2.0, 30.0)
    d_gyro = _numeric_jacobian(lambda g: model.derivative(x, g, accel), gyro)
    d_accel = _numeric_jacobian(lambda a: model.derivative(x, gyro, a), accel)
    G = E.noise_input_matrix(x)
    np.testing.assert_allclose(G[:, 0:3], -d_gyro, atol=1e-6)
    np.testing.assert_allclose(G[:, 3:6], -d_accel, atol=1e-6)
    for column, state in ((6, 9), (7, 10), (8, 11), (9, 12), (10, 13), (11, 14), (12, K.WX), (13, K.WY), (14, K.WD),
                          (15, K.BBARO), (16, K.EX), (17, K.EY), (18, K.EH)):
        expected = np.zeros(K.N_STATES)
        expected[state] = 1.0
        np.testing.assert_array_equal(G[:, column], expected)


def _propagate(config, tuning, seconds: float, period_s: float = 0.05) -> np.ndarray:
    """P from zero over ``seconds`` with the filter's own F, G, Qc and discretisation (level flight at 18 m/s)."""
    x = np.zeros(K.N_STATES)
    x[K.U], x[K.H] = 18.0, 50.0
    model = K.ProcessModel(9.80665, tuning.wind_vertical_tau_s, config.gnss.position_correlation_time_s)
    gyro = np.zeros(3)
    G, Qc = E.noise_input_matrix(x), E.spectral_densities(config, tuning)
    Phi, Qd = E.discretise(model.jacobian(x, gyro) * period_s, G @ Qc @ G.T * period_s)
    P = np.zeros((K.N_STATES, K.N_STATES))
    for _ in range(int(round(seconds / period_s))):
        P = Phi @ P @ Phi.T + Qd
    return P


def test_the_vertical_wind_starts_at_its_own_sd_and_settles_at_its_priors():
    """P0's vertical wind is the start's (0.1 m/s: the approach begins in still air), tighter than the Gauss-Markov
    process it then follows (0.5 m/s over 30 s, a downburst's): the filter learns the vertical wind's changes
    from the start's level rather than the level itself."""
    config = load_sensor_config(sensor_file("ae2", jsbsim_root()), 120.0)
    tuning = E.EkfTuning()
    P0 = E.initial_covariance(config, tuning)
    assert math.sqrt(P0[K.WD, K.WD]) == pytest.approx(tuning.p0_wind_vertical_sd_mps) == pytest.approx(0.1)
    assert tuning.wind_vertical_sd_mps == pytest.approx(0.5) and tuning.wind_vertical_tau_s == pytest.approx(30.0)
    assert math.sqrt(_propagate(config, tuning, 300.0)[K.WD, K.WD]) == pytest.approx(0.5, rel=0.01)


def test_the_process_noise_gives_each_error_model_the_variance_the_sensor_file_states():
    """Propagated long enough, the Gauss-Markov states settle at their stated variances (the GNSS error at the
    receiver's sd, the vertical wind at the tuning's), and the random walks grow as density^2 x time: what the
    spectral densities 2 sd^2 / tau and walk^2 must give, whatever the code writes for them."""
    config = load_sensor_config(sensor_file("ae2", jsbsim_root()), 120.0)
    tuning = E.EkfTuning()
    P = _propagate(config, tuning, 300.0)  # ten of the GNSS error's correlation times
    assert P[K.EX, K.EX] == pytest.approx(config.gnss.position_sd_horizontal_m ** 2, rel=0.01)
    assert P[K.EH, K.EH] == pytest.approx(config.gnss.position_sd_vertical_m ** 2, rel=0.01)
    assert P[K.WD, K.WD] == pytest.approx(tuning.wind_vertical_sd_mps ** 2, rel=0.01)
    assert P[9, 9] == pytest.approx(config.imu.gyro_bias_walk_rps_rts ** 2 * 300.0, rel=1e-6)
    assert P[12, 12] == pytest.approx(config.imu.accel_bias_walk_mps2_rts ** 2 * 300.0, rel=1e-6)
    assert P[K.BBARO, K.BBARO] == pytest.approx(config.baro.drift_walk_m_rts ** 2 * 300.0, rel=1e-6)
    assert P[K.WX, K.WX] == pytest.approx(tuning.wind_horizontal_walk_mps_rts ** 2 * 300.0, rel=1e-6)
    short = _propagate(config, tuning, 1.0)  # the roll angle over 1 s: the gyro's white noise integrated
    assert short[K.PHI, K.PHI] == pytest.approx((tuning.gyro_noise_scale * config.imu.gyro_noise_density_rps_rthz) ** 2,
                                                rel=0.01)


def test_the_filters_covariance_stays_symmetric_through_a_landing(shadow_flight):
    for P in shadow_flight.covariance:
        assert np.abs(P - P.T).max() <= 1e-12 * np.abs(P).max()
        assert np.linalg.eigvalsh(P).min() > 0.0


@pytest.mark.parametrize("kind, dim", [("gnss_position", 3), ("baro", 1)])
def test_the_gate_takes_a_reading_just_inside_its_chi_square_point_and_rejects_one_just_outside(kind, dim):
    """A reading offset along one axis so that its NIS is 0.9 and 1.1 times the 0.9999 chi-square point: the
    first is fused, the second rejected and counted (a gate a few times too wide or too narrow fails)."""
    from ae2ctl.core.types import InitialState, Inputs
    from ae2ctl.scenarios.landing import Scenario, ekf_roles
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm()
    start = fdm.initialize(InitialState(), Inputs(0.3))
    from ae2ctl.airframe.model import load_model
    _suite, ekf = ekf_roles(Scenario(estimator="ekf"), fdm, start, 9.80665, fdm.dt_s, load_model())
    h, H, _wrapped = K.MEASUREMENTS[kind]
    x, P = ekf.filter.x.copy(), ekf.filter.P.copy()
    R = ekf._R[kind]  # noqa: SLF001
    S_inv = np.linalg.inv(H(x) @ P @ H(x).T + R)
    for share, fused in ((0.9, True), (1.1, False)):
        offset = math.sqrt(share * E.CHI2_GATE[dim] / S_inv[0, 0])
        z = h(x).copy()
        z[0] += offset
        before, fusions = ekf.rejected[kind], len(ekf.nis_history)
        ekf.filter.x[:], ekf.filter.P[:] = x, P  # the prior (an accepted reading updates the filter in place)
        ekf._fuse([(kind, 0.0, tuple(z), None)])  # noqa: SLF001
        assert (len(ekf.nis_history) - fusions == 1) == fused and ekf.rejected[kind] - before == (0 if fused else 1)
        if fused:
            assert ekf.nis_history[-1][1] == pytest.approx(share * E.CHI2_GATE[dim], rel=1e-9)


def test_the_measurement_models_at_a_banked_pitched_turned_state_in_wind():
    """Heading 100 deg from the runway, pitch 10, bank -25, a sideslipping body velocity, a wind from the side and
    a downdraft: each model against the rotation written independently (scipy's 3-2-1 Euler rotation)."""
    from scipy.spatial.transform import Rotation
    x = np.zeros(K.N_STATES)
    x[[K.X, K.Y, K.H]] = -800.0, 35.0, 42.0
    x[[K.U, K.V, K.W]] = 18.0, 1.5, 2.0
    x[[K.PHI, K.THETA, K.PSI]] = np.radians([-25.0, 10.0, 100.0])
    x[[K.WX, K.WY, K.WD]] = -3.0, 2.5, 0.8
    x[[K.EX, K.EY, K.EH, K.BBARO]] = 0.4, -0.2, 1.1, -0.7
    R = Rotation.from_euler("ZYX", x[[K.PSI, K.THETA, K.PHI]]).as_matrix()  # body -> L (z down)
    ground_L = R @ x[[K.U, K.V, K.W]]
    air_body = x[[K.U, K.V, K.W]] - R.T @ x[[K.WX, K.WY, K.WD]]
    np.testing.assert_allclose(K.gnss_velocity(x), [ground_L[0], ground_L[1], -ground_L[2]], atol=1e-12)
    np.testing.assert_allclose(K.gnss_position(x), [-799.6, 34.8, 43.1], atol=1e-12)
    np.testing.assert_allclose(K.baro_height(x), [41.3], atol=1e-12)
    np.testing.assert_allclose(K.air_velocity(x), air_body, atol=1e-12)
    np.testing.assert_allclose(K.air_data(x), [np.linalg.norm(air_body), air_body[1]], atol=1e-12)
    np.testing.assert_allclose(K.heading(x), [math.radians(100.0)], atol=1e-12)
    beam = R @ np.array([0.0, 0.0, 1.0])  # the rangefinder looks along body z; it meets the ground h below
    np.testing.assert_allclose(K.slant_range(x), [42.0 / beam[2]], atol=1e-12)
    model = K.ProcessModel(9.80665, 2.0, 30.0)
    gyro, accel = np.array([0.1, -0.05, 0.2]), np.array([0.5, -0.3, -9.0])
    f = model.derivative(x, gyro, accel)
    np.testing.assert_allclose(f[[K.X, K.Y]], ground_L[:2], atol=1e-12)
    np.testing.assert_allclose(f[K.H], -ground_L[2], atol=1e-12)
    omega = gyro
    v_dot = accel + R.T @ np.array([0.0, 0.0, 9.80665]) - np.cross(omega, x[[K.U, K.V, K.W]])
    np.testing.assert_allclose(f[[K.U, K.V, K.W]], v_dot, atol=1e-12)


def test_a_late_reading_is_fused_against_the_estimate_moved_back_to_its_time():
    """The GNSS reports 0.15 s late: its innovation is formed against the estimate at its time of validity. Flown
    on IMU readings alone (no correction), the estimate moved back to each earlier sample is the one the filter
    had then; a position 0.15 s old differs from the current one by ~3 m at 20 m/s."""
    from ae2ctl.core.types import InitialState, Inputs, Measurements
    from ae2ctl.scenarios.landing import Scenario, ekf_roles
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm()
    start = fdm.initialize(InitialState(x=-1500.0, h=80.0, Vt=20.0), Inputs(0.4))
    suite, ekf = ekf_roles(Scenario(estimator="ekf"), fdm, start, 9.80665, fdm.dt_s, None)  # no lift, no side force
    seen = []
    for _ in range(60):
        m = suite.measure(fdm, fdm.state())
        imu_only = Measurements(t=m.t, readings=[r for r in m.readings if r.kind in ("imu", "servos", "air")])
        ekf.estimate(imu_only)
        seen.append((ekf._last_t, ekf.filter.x.copy()))  # noqa: SLF001
        fdm.step()
    now = ekf.filter.x
    for t_valid, then in seen[-19:-1]:  # the last 0.15 s
        np.testing.assert_allclose(ekf._state_at(t_valid), then, atol=1e-9)  # noqa: SLF001
    assert abs(seen[-19][1][K.X] - now[K.X]) > 2.5


def test_the_consistency_figures_take_the_low_height_error_and_the_settled_wind_error_from_their_own_samples():
    """consistency() on two made-up landings with known errors: the height error below 10 m (0.1 m there, 2 m above)
    and the horizontal wind error after 30 s (0.3 m/s north and 0.4 m/s east there, 3 m/s before) are those of
    their samples alone."""
    from ae2ctl.studies.consistency import RecordedLanding, consistency
    runs = []
    for _ in range(2):
        t = np.arange(10.0, 60.0, 0.5)
        truth = np.zeros((len(t), K.N_STATES))
        truth[:, K.H] = np.linspace(60.0, 0.5, len(t))
        estimate = truth.copy()
        estimate[:, K.H] += np.where(truth[:, K.H] < 10.0, 0.1, 2.0)
        estimate[:, K.WX] += np.where(t >= 30.0, 0.3, 3.0)
        estimate[:, K.WY] += np.where(t >= 30.0, 0.4, 3.0)
        runs.append(RecordedLanding({"success": True}, t, truth, estimate,
                                    np.tile(np.eye(K.N_STATES), (len(t), 1, 1)), [], {}))
    figures = consistency(runs)
    assert figures["height_error_rms_below_10_m_m"] == pytest.approx(0.1)
    assert figures["horizontal_wind_error_rms_after_30_s_mps"] == pytest.approx(0.5)
    # unit variances: each state's squared error over its variance is its squared error; the NEES (12 states) of
    # 0.1^2 + 0.3^2 + 0.4^2 = 0.26 below 10 m lies below the band, 2^2 + 3^2 + 3^2 = 22 above 40 m inside it
    low, high = figures["normalised_error_squared_by_height"]["5-15 m"], figures["normalised_error_squared_by_height"]["40-1000 m"]
    assert high["h"] == pytest.approx(4.0) and high["wx"] == pytest.approx(9.0) and high["x"] == 0.0
    assert figures["nees_below_band_fraction_by_height"]["1-5 m"] == 1.0
    assert figures["nees_above_band_fraction_by_height"]["40-1000 m"] == 0.0
    assert figures["nees_inside_band_fraction_by_height"]["40-1000 m"] == 1.0
    assert 0.01 < low["h"] < 4.0  # 5-15 m: the 0.1 m error below 10 m and the 2 m one above, mixed


def test_the_lift_and_side_force_share_the_models_evaluations_and_give_what_each_gives_alone():
    """A step's lift and side-force measurements need the model at the state and at finite differences in (Vt,
    alpha, beta, p, q, r): shared, the two call the model 7 times instead of 13 and give bit for bit what each gives
    alone; new inputs (the next step) forget what was evaluated."""
    from ae2ctl.airframe.model import load_model
    model = load_model("ae2", jsbsim_root())
    calls = []

    class Counting:
        inertia = model.inertia

        def aero(self, *args):
            calls.append(args)
            return model.aero(*args)

    x = _random_state(np.random.default_rng(4))
    inputs = (0.05, -0.1, 0.02, -0.03, 0.01, 0.02, 1.2)
    alone_lift, alone_side = K.LiftMeasurement(model), K.SideForceMeasurement(model)
    lift = K.LiftMeasurement(Counting())
    side = K.SideForceMeasurement(Counting(), lift.evaluations)
    for m in (alone_lift, alone_side, lift, side):
        m.inputs = inputs
    values = [lift.h(x), lift.H(x), side.h(x), side.H(x)]
    assert len(calls) == 7
    for got, expected in zip(values, [alone_lift.h(x), alone_lift.H(x), alone_side.h(x), alone_side.H(x)]):
        np.testing.assert_array_equal(got, expected)
    later = (0.05, -0.1, 0.02, 0.04, 0.0, 0.0, 1.1)  # the same rates, other surfaces and air: the same keys
    lift.inputs = side.inputs = alone_lift.inputs = later
    np.testing.assert_array_equal(lift.h(x), alone_lift.h(x))
    assert len(calls) == 8


@pytest.mark.subprocess
@pytest.mark.slow
def test_numba_is_imported_only_by_a_run_on_the_ekf():
    """Design note N25: a true-state landing does not import numba (its import costs a user's wait); the EKF does."""
    import subprocess
    import sys
    probe = ("import sys; from ae2ctl.scenarios.landing import Scenario, run_landing; "
             "r = run_landing(Scenario(estimator={!r}, max_duration_s=1.0), figures=False); "
             "print('numba' in sys.modules)")
    seen = {}
    for estimator in ("truth", "ekf"):
        done = subprocess.run([sys.executable, "-c", probe.format(estimator)], capture_output=True, text=True,
                              timeout=300)
        assert done.returncode == 0, done.stderr
        seen[estimator] = done.stdout.strip().splitlines()[-1]
    assert seen == {"truth": "False", "ekf": "True"}


def test_the_compiled_core_is_cached_beside_its_sources():
    """README: the first run compiles the filter's core and later runs load it (numba's on-disk cache)."""
    from numba.core.caching import FunctionCache
    from ae2ctl.estimation import filter_equations as FE
    for function in (K.imu_step, K.estimate_outputs, K.air_partials, FE.fuse, FE.propagate_covariance_in_place):
        assert isinstance(function._cache, FunctionCache), function.__name__


def test_a_step_with_more_readings_than_the_buffers_hold_is_fused_whole():
    """A burst of late reports (20 barometer readings in one step) is gated and fused, each counted."""
    from ae2ctl.core.types import InitialState, Inputs
    from ae2ctl.scenarios.landing import Scenario, ekf_roles
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm()
    start = fdm.initialize(InitialState(), Inputs(0.3))
    _suite, ekf = ekf_roles(Scenario(estimator="ekf"), fdm, start, 9.80665, fdm.dt_s, None)
    h = float(ekf.filter.x[K.H] + ekf.filter.x[K.BBARO])
    before = len(ekf.nis_history)
    ekf._fuse([("baro", 0.0, (h + 0.01 * i,), None) for i in range(20)])  # noqa: SLF001
    assert len(ekf.nis_history) - before == 20


@pytest.mark.slow
def test_compile_core_compiles_every_signature_a_landing_calls():
    """A batch's workers and the test suite's load what compile_core compiled: a landing on the EKF afterwards
    (with the lift and side force, GNSS, every sensor) needs no compiled function for new argument types."""
    from numba.core.registry import CPUDispatcher
    from ae2ctl.estimation import filter_equations as FE
    from ae2ctl.scenarios.landing import Scenario, run_landing
    E.compile_core()
    dispatchers = [f for module in (K, FE) for f in vars(module).values() if isinstance(f, CPUDispatcher)]
    before = {f: len(f.signatures) for f in dispatchers}
    run = run_landing(Scenario(estimator="ekf", max_duration_s=3.0), figures=False)
    assert run.summary["end_t_s"] >= 2.9 and len(run.result.log.column("t_s")) > 300  # three seconds on the filter
    grown = [f.__name__ for f in dispatchers if len(f.signatures) != before[f]]
    assert grown == []
