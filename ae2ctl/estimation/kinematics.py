"""The EKF's process and measurement models: an IMU-driven rigid-body kinematic model with wind.

Frames: the local frame L is the runway frame with z down (x along the runway, y right of it,
z down; h = -z); the body frame b is x forward, y right, z down; Euler angles 3-2-1 with the
heading psi relative to the runway axis. All SI, angles rad.

Why a kinematic model driven by the IMU (as PX4 EKF2 and most small-UAV filters) and not the
aerodynamic model the controller inverts: the IMU measures the forces directly, so the filter's
prediction does not inherit the model's errors (an unmodelled airframe, another aircraft, a
thrust that is not what the throttle asked), and its Jacobians are those of kinematics only;
the aerodynamic model stays where it is needed, in the inversion.

State (``N_STATES`` = 22, indices below):
    x, y, h            position in L, h up (m)
    u, v, w            body velocity over the ground (m/s)
    phi, theta, psi    Euler angles (rad)
    bgx, bgy, bgz      gyro biases (rad/s), random walks
    bax, bay, baz      accelerometer biases (m/s^2), random walks
    wx, wy, wd         wind in L (towards +x, +y, down; m/s): horizontal random walks (the mean
                       wind, its shear as the height changes, slow gusts), vertical a first-order
                       Gauss-Markov process towards 0 (downdrafts, turbulence)
    bbaro              barometric height bias (m), random walk
    ex, ey, eh         GNSS position error (m), first-order Gauss-Markov (the receiver's error is
                       correlated over tens of seconds: white noise in the filter would make it
                       believe the position to a few centimetres after a minute)
Inputs: gyro rates and accelerometer specific force, body axes (rad/s, m/s^2).
Process (continuous time):
    p_L' = R v                      R = R(phi, theta, psi): body -> L
    v'   = (f - ba) + R^T g_L - (omega x v),   omega = gyro - bg,  g_L = (0, 0, g)
    Theta' = E(phi, theta) omega    (the Euler kinematics, thesis eq. 2.4-2.6)
    wd'  = -wd / tau_wd;  ex' = -ex / tau_gnss (and ey, eh); the rest constant
"""

from __future__ import annotations

import math

import numpy as np

from ..airframe.model import in_ground_effect
from .compiled import jit

X, Y, H, U, V, W, PHI, THETA, PSI = range(9)
BG = slice(9, 12)
BA = slice(12, 15)
WX, WY, WD = 15, 16, 17
BBARO = 18
EX, EY, EH = 19, 20, 21
N_STATES = 22
STATE_NAMES = ("x", "y", "h", "u", "v", "w", "phi", "theta", "psi", "bgx", "bgy", "bgz", "bax", "bay", "baz",
               "wx", "wy", "wd", "bbaro", "ex", "ey", "eh")


@jit
def rotation_terms(phi: float, theta: float, psi: float) -> tuple[float, ...]:
    """R (body -> L, 3-2-1 Euler angles) as 9 floats row by row: the one statement of the rotation, which
    :func:`rotation`, the process model and the EKF's state output read (in scalars: the per-step path)."""
    sf, cf, st, ct, sp, cp = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), math.sin(psi), math.cos(psi)
    return (ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp,
            ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp,
            -st, sf * ct, cf * ct)


@jit
def rotation_derivative_terms(phi: float, theta: float, psi: float) -> tuple[tuple[float, ...], ...]:
    """dR/dphi, dR/dtheta, dR/dpsi, each as 9 floats row by row (see :func:`rotation_terms`)."""
    sf, cf, st, ct, sp, cp = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), math.sin(psi), math.cos(psi)
    d_phi = (0.0, cf * st * cp + sf * sp, -sf * st * cp + cf * sp,
             0.0, cf * st * sp - sf * cp, -sf * st * sp - cf * cp,
             0.0, cf * ct, -sf * ct)
    d_theta = (-st * cp, sf * ct * cp, cf * ct * cp,
               -st * sp, sf * ct * sp, cf * ct * sp,
               -ct, -sf * st, -cf * st)
    d_psi = (-ct * sp, -sf * st * sp - cf * cp, -cf * st * sp + sf * cp,
             ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp,
             0.0, 0.0, 0.0)
    return d_phi, d_theta, d_psi


@jit
def mat_vec(m: tuple[float, ...], u: float, v: float, w: float) -> tuple[float, float, float]:
    """A 3 x 3 matrix given as 9 floats (row by row) times the vector (u, v, w)."""
    return (m[0] * u + m[1] * v + m[2] * w, m[3] * u + m[4] * v + m[5] * w, m[6] * u + m[7] * v + m[8] * w)


@jit
def rotation(phi: float, theta: float, psi: float) -> np.ndarray:
    """R: body -> L (3-2-1 Euler angles)."""
    return np.array(rotation_terms(phi, theta, psi)).reshape(3, 3)


def _jacobian_template(tau_wd: float, tau_gnss: float) -> tuple[np.ndarray, np.ndarray]:
    """F's constant entries, and the flat indices of the entries :meth:`ProcessModel.jacobian` fills."""
    F = np.zeros((N_STATES, N_STATES))
    F[U:W + 1, BA] = -np.eye(3)
    F[WD, WD] = -1.0 / tau_wd
    for i in (EX, EY, EH):
        F[i, i] = -1.0 / tau_gnss
    cells = ([(i, j) for i in (X, Y, H) for j in (U, V, W, PHI, THETA, PSI)]
             + [(i, j) for i in (U, V, W) for j in (U, V, W, PHI, THETA, 9, 10, 11)]
             + [(i, j) for i in (PHI, THETA, PSI) for j in (PHI, THETA, 9, 10, 11)])
    return F, np.array([i * N_STATES + j for i, j in cells])


@jit
def process_derivative(x: np.ndarray, gyro: np.ndarray, accel: np.ndarray, g: float, k_wd: float,
                       k_e: float) -> np.ndarray:
    """x' = f(x, u) (module docstring) for the IMU's ``gyro`` (rad/s) and ``accel`` (m/s^2), gravity ``g`` (m/s^2),
    the vertical wind's and the GNSS error's inverse time constants ``k_wd``, ``k_e`` (1/s)."""
    u, v, w, phi, theta, psi = x[U], x[V], x[W], x[PHI], x[THETA], x[PSI]
    p, q, r = gyro[0] - x[9], gyro[1] - x[10], gyro[2] - x[11]
    sf, cf, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    xd, yd, zd = mat_vec(rotation_terms(phi, theta, psi), u, v, w)
    a = q * sf + r * cf
    out = np.zeros(N_STATES)
    out[X], out[Y], out[H] = xd, yd, -zd
    out[U] = accel[0] - x[12] - g * st + r * v - q * w
    out[V] = accel[1] - x[13] + g * sf * ct + p * w - r * u
    out[W] = accel[2] - x[14] + g * cf * ct + q * u - p * v
    out[PHI], out[THETA], out[PSI] = p + a * st / ct, q * cf - r * sf, a / ct
    out[WD] = -x[WD] * k_wd
    out[EX], out[EY], out[EH] = -x[EX] * k_e, -x[EY] * k_e, -x[EH] * k_e
    return out


@jit
def imu_step(x: np.ndarray, gyro: np.ndarray, accel: np.ndarray, dt_s: float, last: np.ndarray, last_dt_s: float,
             g: float, k_wd: float, k_e: float, increment: np.ndarray, rates: np.ndarray) -> None:
    """One step of the kinematics over ``dt_s``, in place, integrated as JSBSim integrates the airplane the IMU
    samples: the attitude (and the velocity's rotation terms) with the body rates at the start of the step, JSBSim's
    rectangular Euler step (``simulation/integrator/rate/rotational`` 1); the velocity with a second-order
    Adams-Bashforth step on the specific force (``.../translational`` 3), a_k + dt/(2 dt_prev) (a_k - a_k-1), where
    the specific force sampled after a step is the one that drove it; after a gap (an interval over twice the last)
    no extrapolation. Measured in light turbulence on JSBSim's own states (``tests/test_ekf.py``, 6 s of a landing):
    one Euler step with the end-of-step sample misses the next state by 0.8 deg/s of roll rate and 0.15 m/s^2 of
    body-z acceleration (rms, the acceleration's spread); this, by 0.001 deg/s and 0.002 m/s^2. With instantaneous
    samples, that is what a real IMU's delta angles and delta velocities give a filter.

    ``gyro``, ``accel``: the sample at the end of the interval; ``last``: the previous sample (gyro, accel; 6
    values) and ``last_dt_s`` its interval (< 0: no previous sample, the one sample for both ends). Writes x, the
    step's change of x (``increment``, the heading's before its wrap), the rates it used (``rates``) and the
    sample into ``last``."""
    if last_dt_s < 0.0:
        for i in range(3):
            rates[i] = gyro[i]
        specific_force = accel.copy()
    else:
        for i in range(3):
            rates[i] = last[i]
        ratio = dt_s / last_dt_s if last_dt_s > 0.0 else math.inf
        specific_force = accel.copy()
        if ratio <= 2.0:
            for i in range(3):
                specific_force[i] = accel[i] + (0.5 * ratio) * (accel[i] - last[3 + i])
    dx = process_derivative(x, rates, specific_force, g, k_wd, k_e) * dt_s
    for i in range(len(x)):
        increment[i] = dx[i]
        x[i] += dx[i]
    x[PSI] = (x[PSI] + math.pi) % (2.0 * math.pi) - math.pi
    for i in range(3):
        last[i] = gyro[i]
        last[3 + i] = accel[i]


@jit
def process_jacobian_values(x: np.ndarray, gyro: np.ndarray, g: float) -> np.ndarray:
    """The entries of F = df/dx that depend on (x, u), in the order of :func:`_jacobian_template`'s cells."""
    u, v, w, phi, theta, psi = x[U], x[V], x[W], x[PHI], x[THETA], x[PSI]
    p, q, r = gyro[0] - x[9], gyro[1] - x[10], gyro[2] - x[11]
    sf, cf, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    tt = st / ct
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_terms(phi, theta, psi)
    d_phi, d_theta, d_psi = rotation_derivative_terms(phi, theta, psi)
    dphi, dtheta, dpsi = mat_vec(d_phi, u, v, w), mat_vec(d_theta, u, v, w), mat_vec(d_psi, u, v, w)
    a = q * sf + r * cf
    b = q * cf - r * sf
    out = np.empty(57)
    # x, y: d/d(u, v, w, phi, theta, psi); h = -z
    out[0], out[1], out[2], out[3], out[4], out[5] = r00, r01, r02, dphi[0], dtheta[0], dpsi[0]
    out[6], out[7], out[8], out[9], out[10], out[11] = r10, r11, r12, dphi[1], dtheta[1], dpsi[1]
    out[12], out[13], out[14], out[15], out[16], out[17] = -r20, -r21, -r22, -dphi[2], -dtheta[2], -dpsi[2]
    # u, v, w: d/d(u, v, w, phi, theta, bg); -omega x v with omega = gyro - bg
    out[18], out[19], out[20], out[21], out[22], out[23], out[24], out[25] = 0.0, r, -q, 0.0, -g * ct, 0.0, w, -v
    out[26], out[27], out[28], out[29], out[30], out[31], out[32], out[33] = (-r, 0.0, p, g * cf * ct, -g * sf * st,
                                                                              -w, 0.0, u)
    out[34], out[35], out[36], out[37], out[38], out[39], out[40], out[41] = (q, -p, 0.0, -g * sf * ct, -g * cf * st,
                                                                              v, -u, 0.0)
    # phi, theta, psi: d/d(phi, theta, bg); Theta' = E omega
    out[42], out[43], out[44], out[45], out[46] = b * tt, a / (ct * ct), -1.0, -sf * tt, -cf * tt
    out[47], out[48], out[49], out[50], out[51] = -a, 0.0, 0.0, -cf, sf
    out[52], out[53], out[54], out[55], out[56] = b / ct, a * st / (ct * ct), 0.0, -sf / ct, -cf / ct
    return out


class ProcessModel:
    """f(x, u) and its Jacobian; ``gravity_mps2``, ``tau_wd_s`` (vertical wind), ``tau_gnss_s``
    (:func:`process_derivative`, :func:`process_jacobian_values`, compiled)."""

    def __init__(self, gravity_mps2: float, tau_wd_s: float, tau_gnss_s: float) -> None:
        self.g, self.tau_wd, self.tau_gnss = gravity_mps2, tau_wd_s, tau_gnss_s
        self.k_wd, self.k_e = 1.0 / tau_wd_s, 1.0 / tau_gnss_s
        self.F0, self.cells = _jacobian_template(tau_wd_s, tau_gnss_s)  # F's constant entries; the others' flat indices

    def derivative(self, x: np.ndarray, gyro, accel) -> np.ndarray:
        """x' = f(x, u)."""
        return process_derivative(np.asarray(x, dtype=float), np.asarray(gyro, dtype=float),
                                  np.asarray(accel, dtype=float), self.g, self.k_wd, self.k_e)

    def jacobian(self, x: np.ndarray, gyro) -> np.ndarray:
        """F = df/dx at (x, u) (analytic; tests compare it with finite differences)."""
        F = self.F0.copy()
        F.flat[self.cells] = self.jacobian_values(x, gyro)
        return F

    def jacobian_values(self, x: np.ndarray, gyro) -> np.ndarray:
        """The entries of F that depend on (x, u), in the order of the template's cells."""
        return process_jacobian_values(np.asarray(x, dtype=float), np.asarray(gyro, dtype=float), self.g)


# --- measurement models: h(x) and H = dh/dx -------------------------------------------------------

@jit
def gnss_position(x: np.ndarray) -> np.ndarray:
    """GNSS position in L with h up (m): the true position plus the receiver's correlated error."""
    return np.array([x[X] + x[EX], x[Y] + x[EY], x[H] + x[EH]])


@jit
def gnss_position_jacobian(x: np.ndarray) -> np.ndarray:
    Hm = np.zeros((3, N_STATES))
    Hm[0, X] = Hm[1, Y] = Hm[2, H] = 1.0
    Hm[0, EX] = Hm[1, EY] = Hm[2, EH] = 1.0
    return Hm


@jit
def gnss_velocity(x: np.ndarray) -> np.ndarray:
    """GNSS velocity over the ground in L, (x_dot, y_dot, h_dot) (m/s)."""
    xd, yd, zd = mat_vec(rotation_terms(x[PHI], x[THETA], x[PSI]), x[U], x[V], x[W])
    return np.array([xd, yd, -zd])


@jit
def gnss_velocity_jacobian(x: np.ndarray) -> np.ndarray:
    Hm = np.zeros((3, N_STATES))
    R = rotation_terms(x[PHI], x[THETA], x[PSI])
    d_phi, d_theta, d_psi = rotation_derivative_terms(x[PHI], x[THETA], x[PSI])
    u, v, w = x[U], x[V], x[W]
    for i in range(3):
        sign = -1.0 if i == 2 else 1.0  # h_dot = -z_dot
        Hm[i, U], Hm[i, V], Hm[i, W] = sign * R[3 * i], sign * R[3 * i + 1], sign * R[3 * i + 2]
        Hm[i, PHI] = sign * (d_phi[3 * i] * u + d_phi[3 * i + 1] * v + d_phi[3 * i + 2] * w)
        Hm[i, THETA] = sign * (d_theta[3 * i] * u + d_theta[3 * i + 1] * v + d_theta[3 * i + 2] * w)
        Hm[i, PSI] = sign * (d_psi[3 * i] * u + d_psi[3 * i + 1] * v + d_psi[3 * i + 2] * w)
    return Hm


@jit
def baro_height(x: np.ndarray) -> np.ndarray:
    """Barometric height above the runway (m): the height plus the barometer's bias."""
    return np.array([x[H] + x[BBARO]])


@jit
def baro_height_jacobian(x: np.ndarray) -> np.ndarray:
    Hm = np.zeros((1, N_STATES))
    Hm[0, H] = Hm[0, BBARO] = 1.0
    return Hm


@jit
def _air_velocity_terms(x: np.ndarray) -> tuple[float, float, float]:
    u, v, w, phi, theta, psi = x[U], x[V], x[W], x[PHI], x[THETA], x[PSI]
    wx, wy, wd = x[WX], x[WY], x[WD]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_terms(phi, theta, psi)
    return (u - (r00 * wx + r10 * wy + r20 * wd), v - (r01 * wx + r11 * wy + r21 * wd),
            w - (r02 * wx + r12 * wy + r22 * wd))


@jit
def air_velocity(x: np.ndarray) -> np.ndarray:
    """Body velocity relative to the air: v - R^T wind_L (m/s)."""
    ua, va, wa = _air_velocity_terms(x)
    return np.array([ua, va, wa])


@jit
def air_velocity_jacobian(x: np.ndarray) -> np.ndarray:
    """d(air velocity)/dx (3 x N): identity on u, v, w; -R^T on the wind; -(dR/d angle)^T wind on the angles."""
    Hm = np.zeros((3, N_STATES))
    Hm[0, U] = Hm[1, V] = Hm[2, W] = 1.0
    phi, theta, psi = x[PHI], x[THETA], x[PSI]
    wx, wy, wd = x[WX], x[WY], x[WD]
    R = rotation_terms(phi, theta, psi)
    d_phi, d_theta, d_psi = rotation_derivative_terms(phi, theta, psi)
    for i in range(3):  # row i of R^T is column i of R
        Hm[i, WX], Hm[i, WY], Hm[i, WD] = -R[i], -R[3 + i], -R[6 + i]
        Hm[i, PHI] = -(d_phi[i] * wx + d_phi[3 + i] * wy + d_phi[6 + i] * wd)
        Hm[i, THETA] = -(d_theta[i] * wx + d_theta[3 + i] * wy + d_theta[6 + i] * wd)
        Hm[i, PSI] = -(d_psi[i] * wx + d_psi[3 + i] * wy + d_psi[6 + i] * wd)
    return Hm


@jit
def side_air_velocity(x: np.ndarray) -> np.ndarray:
    """Body-y velocity relative to the air (m/s): zero in coordinated flight (the synthetic sideslip)."""
    return air_velocity(x)[1:2]


@jit
def side_air_velocity_jacobian(x: np.ndarray) -> np.ndarray:
    return air_velocity_jacobian(x)[1:2, :]


@jit
def air_data(x: np.ndarray) -> np.ndarray:
    """(true airspeed, body-y air velocity): the pitot's reading and the synthetic sideslip's, fused together."""
    ua, va, wa = _air_velocity_terms(x)
    return np.array([math.sqrt(ua * ua + va * va + wa * wa), va])


@jit
def air_data_jacobian(x: np.ndarray) -> np.ndarray:
    ua, va, wa = _air_velocity_terms(x)
    J = air_velocity_jacobian(x)
    Vt = math.sqrt(ua * ua + va * va + wa * wa)
    out = np.empty((2, N_STATES))
    out[0] = (ua * J[0] + va * J[1] + wa * J[2]) / Vt
    out[1] = J[1]
    return out


@jit
def air_partials(x: np.ndarray) -> tuple[float, float, float, np.ndarray, np.ndarray, np.ndarray]:
    """(Vt (m/s), alpha, beta (rad)) of the air velocity and their gradients over the state."""
    ua, va, wa = _air_velocity_terms(x)
    Vt = math.sqrt(ua * ua + va * va + wa * wa)
    J = air_velocity_jacobian(x)
    dVt = (ua * J[0] + va * J[1] + wa * J[2]) / Vt
    dalpha = (ua * J[2] - wa * J[0]) / (ua * ua + wa * wa)
    dbeta = (J[1] - va / Vt * dVt) / (Vt * math.sqrt(1.0 - (va / Vt) ** 2))
    return Vt, math.atan2(wa, ua), math.asin(va / Vt), dVt, dalpha, dbeta


@jit
def estimate_outputs(x: np.ndarray, P: np.ndarray, check_covariance: bool) -> tuple:
    """(status, outputs): status 0 when the state is finite and (``check_covariance``) the covariance ``P`` finite
    with a positive diagonal, 1 for a NaN or an infinity, 2 for a variance <= 0; outputs, what the estimator hands
    on, from the state: (x, y, h, u, v, w, phi, theta, psi, bgx, bgy, bgz, wx, wy, wd, x_dot, y_dot, h_dot (ground
    velocity in L, h up), u_air, v_air, w_air (body air velocity), Vt, alpha, beta); m, m/s, rad, rad/s."""
    status = 0
    if not np.isfinite(x.sum()):
        status = 1
    elif check_covariance:
        if not np.isfinite(P.sum()):
            status = 1
        elif not np.diag(P).min() > 0.0:
            status = 2
    if status:
        return status, (0.0,) * 24
    u, v, w = x[U], x[V], x[W]
    xd, yd, zd = mat_vec(rotation_terms(x[PHI], x[THETA], x[PSI]), u, v, w)
    ua, va, wa = _air_velocity_terms(x)
    Vt = math.sqrt(ua * ua + va * va + wa * wa)
    beta = math.asin(max(-1.0, min(1.0, va / Vt))) if Vt > 0 else 0.0
    return status, (x[X], x[Y], x[H], u, v, w, x[PHI], x[THETA], x[PSI], x[9], x[10], x[11], x[WX], x[WY], x[WD],
                    xd, yd, -zd, ua, va, wa, Vt, math.atan2(wa, ua), beta)


@jit
def heading(x: np.ndarray) -> np.ndarray:
    """Magnetic heading, relative to the runway (rad; declination known)."""
    return np.array([x[PSI]])


@jit
def heading_jacobian(x: np.ndarray) -> np.ndarray:
    Hm = np.zeros((1, N_STATES))
    Hm[0, PSI] = 1.0
    return Hm


@jit
def slant_range(x: np.ndarray) -> np.ndarray:
    """A downward rangefinder at the CG over a flat runway: h / (cos phi cos theta) (m)."""
    return np.array([x[H] / (math.cos(x[PHI]) * math.cos(x[THETA]))])


@jit
def slant_range_jacobian(x: np.ndarray) -> np.ndarray:
    cf, ct = math.cos(x[PHI]), math.cos(x[THETA])
    rng = x[H] / (cf * ct)
    Hm = np.zeros((1, N_STATES))
    Hm[0, H] = 1.0 / (cf * ct)
    Hm[0, PHI] = rng * math.tan(x[PHI])
    Hm[0, THETA] = rng * math.tan(x[THETA])
    return Hm


class LiftMeasurement:
    """The accelerometer's z reading as a measurement of the angle of attack (model-aided).

    In flight the body-z specific force is the aerodynamic normal force over the mass:
    f_z = Z(Vt, alpha, beta, p, q, r, surfaces, rho) / m + baz, with Z from the on-board
    :class:`~ae2ctl.airframe.model.AircraftModel` (the one the controller inverts). A kinematic filter
    alone cannot tell a pitch error from an accelerometer bias or a vertical wind (they give the same
    accelerations in steady flight); the lift curve can: ~1.3 m/s^2 of f_z per degree of alpha at 16 m/s.
    H: analytic through the air velocity; the model's partials dZ/d(Vt, alpha, beta, q) by forward
    differences (the model interface gives forces, not their derivatives). A model with a ground effect has its
    lift at the estimated height; the effect's slope over the height is left out of H.
    """

    def __init__(self, model, evaluations: dict | None = None, partials_every: int = 1) -> None:
        """``evaluations``: the model's forces already evaluated this step, shared with another measurement of the
        same model (:class:`SideForceMeasurement`): the two need the same evaluation at the state and at four of
        their finite differences, and the model is the costly part. ``partials_every``: H's model partials are
        evaluated at every this many calls of :meth:`H` and held in between (the air data's gradients over the state
        are new at every call); 1: at every call."""
        self.model, self.mass = model, model.inertia.mass_kg
        self.partials_every = partials_every
        self._partials: tuple[float, ...] | None = None  # the model's partials H last evaluated
        self._partials_age = 0  # calls of H since
        self._ground_effect = getattr(model, "ground_effect", None)
        self.evaluations = {} if evaluations is None else evaluations
        self.inputs = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.225)  # gyro p, q, r (bias not removed), surfaces, rho

    @property
    def inputs(self) -> tuple[float, ...]:
        """(gyro p, q, r (rad/s, bias not removed), elevator, aileron, rudder (rad), density (kg/m^3)): set each step
        before the measurement is used; setting them forgets the evaluations made with the last ones."""
        return self._inputs

    @inputs.setter
    def inputs(self, values: tuple[float, ...]) -> None:
        self._inputs = tuple(values)
        self.evaluations.clear()

    def _aero(self, Vt: float, alpha: float, beta: float, p: float, q: float, r: float, h: float):
        """The model's aerodynamics at the air data, body rates and CG height ``h`` (m, for a model with a ground
        effect: :func:`~ae2ctl.airframe.model.in_ground_effect`) given and this step's inputs (memoised)."""
        key = (Vt, alpha, beta, p, q, r, h)
        found = self.evaluations.get(key)
        if found is None:
            if len(self.evaluations) > 64:  # many states without new inputs (a finite-difference test): stay small
                self.evaluations.clear()
            _gp, _gq, _gr, de, da, dr, rho = self._inputs
            found = self.model.aero(Vt, alpha, beta, p, q, r, de, da, dr, rho)
            if self._ground_effect is not None:
                found = in_ground_effect(found, alpha, 0.5 * rho * Vt * Vt * self.model.wing_area_m2,
                                         *self._ground_effect(h, alpha))
            self.evaluations[key] = found
        return found

    def _z(self, Vt: float, alpha: float, beta: float, x: np.ndarray, dq: float = 0.0) -> float:
        gp, gq, gr, _de, _da, _dr, _rho = self._inputs
        p, q, r = gp - float(x[9]), gq - float(x[10]) + dq, gr - float(x[11])
        return float(self._aero(Vt, alpha, beta, p, q, r, float(x[H])).Z) / self.mass

    @staticmethod
    def _air(x: np.ndarray) -> tuple[float, float, float]:
        ua, va, wa = _air_velocity_terms(x)
        Vt = math.sqrt(ua * ua + va * va + wa * wa)
        return Vt, math.atan2(wa, ua), math.asin(va / Vt)

    def h(self, x: np.ndarray) -> np.ndarray:
        Vt, alpha, beta = self._air(x)
        return np.array([self._value(Vt, alpha, beta, x)])

    def H(self, x: np.ndarray) -> np.ndarray:
        return self._row(*air_partials(x), x)[None, :]

    def innovation_and_row(self, x: np.ndarray, z: float, air: tuple | None = None) -> tuple[float, np.ndarray]:
        """(z - h(x), H's one row) for the reading ``z`` (m/s^2); ``air``: :func:`air_partials` at x, when known."""
        Vt, alpha, beta, dVt, dalpha, dbeta = air_partials(x) if air is None else air
        return z - self._value(Vt, alpha, beta, x), self._row(Vt, alpha, beta, dVt, dalpha, dbeta, x)

    def _value(self, Vt: float, alpha: float, beta: float, x: np.ndarray) -> float:
        return self._z(Vt, alpha, beta, x) + float(x[14])  # + baz

    def _held_partials(self, Vt: float, alpha: float, beta: float, x: np.ndarray) -> tuple[float, ...]:
        """The model's partials at (``Vt``, ``alpha``, ``beta``, ``x``), or those last evaluated when fewer than
        ``partials_every`` calls have passed since."""
        if self._partials is None or self._partials_age >= self.partials_every - 1:
            self._partials, self._partials_age = self._model_partials(Vt, alpha, beta, x), 0
        else:
            self._partials_age += 1
        return self._partials

    def _model_partials(self, Vt: float, alpha: float, beta: float, x: np.ndarray) -> tuple[float, ...]:
        """dZ/m over (Vt, alpha, beta, q) by forward differences from the one base value (the model is a smooth
        polynomial)."""
        e = 1e-6
        z0 = self._z(Vt, alpha, beta, x)
        return ((self._z(Vt + e, alpha, beta, x) - z0) / e, (self._z(Vt, alpha + e, beta, x) - z0) / e,
                (self._z(Vt, alpha, beta + e, x) - z0) / e, (self._z(Vt, alpha, beta, x, e) - z0) / e)

    def _row(self, Vt: float, alpha: float, beta: float, dVt: np.ndarray, dalpha: np.ndarray, dbeta: np.ndarray,
             x: np.ndarray) -> np.ndarray:
        z_V, z_a, z_b, z_q = self._held_partials(Vt, alpha, beta, x)
        row = z_V * dVt + z_a * dalpha + z_b * dbeta
        row[10] -= z_q  # q = gyro q - bgy
        row[14] += 1.0  # baz
        return row


class SideForceMeasurement(LiftMeasurement):
    """The accelerometer's y reading as a measurement of the sideslip (model-aided), as
    :class:`LiftMeasurement` is of the angle of attack: f_y = Y(Vt, alpha, beta, p, q, r, surfaces, rho) / m
    + bay. It measures the sideslip the airplane flies, commanded or not (the decrab's, a crosswind's), where a
    synthetic "no sideslip" reading would be wrong: ~0.17 m/s^2 of f_y per degree of beta at 16 m/s for the AE-2.
    H: analytic through the air velocity; the model's partials dY/d(Vt, alpha, beta, p, r) by forward differences.
    """

    def _y(self, Vt: float, alpha: float, beta: float, x: np.ndarray, dp: float = 0.0, dr_rate: float = 0.0) -> float:
        gp, gq, gr, _de, _da, _dr, _rho = self._inputs
        p, q, r = gp - float(x[9]) + dp, gq - float(x[10]), gr - float(x[11]) + dr_rate
        return float(self._aero(Vt, alpha, beta, p, q, r, float(x[H])).Y) / self.mass

    def _value(self, Vt: float, alpha: float, beta: float, x: np.ndarray) -> float:
        return self._y(Vt, alpha, beta, x) + float(x[13])  # + bay

    def _model_partials(self, Vt: float, alpha: float, beta: float, x: np.ndarray) -> tuple[float, ...]:
        """dY/m over (Vt, alpha, beta, p, r) by forward differences."""
        e = 1e-6
        y0 = self._y(Vt, alpha, beta, x)
        return ((self._y(Vt + e, alpha, beta, x) - y0) / e, (self._y(Vt, alpha + e, beta, x) - y0) / e,
                (self._y(Vt, alpha, beta + e, x) - y0) / e, (self._y(Vt, alpha, beta, x, dp=e) - y0) / e,
                (self._y(Vt, alpha, beta, x, dr_rate=e) - y0) / e)

    def _row(self, Vt: float, alpha: float, beta: float, dVt: np.ndarray, dalpha: np.ndarray, dbeta: np.ndarray,
             x: np.ndarray) -> np.ndarray:
        y_V, y_a, y_b, y_p, y_r = self._held_partials(Vt, alpha, beta, x)
        row = y_V * dVt + y_a * dalpha + y_b * dbeta
        row[9] -= y_p  # p = gyro p - bgx
        row[11] -= y_r  # r = gyro r - bgz
        row[13] += 1.0  # bay
        return row


@jit
def airspeed(x: np.ndarray) -> np.ndarray:
    """The pitot's true airspeed |v_air| (m/s), alone (the sideslip measured by :class:`SideForceMeasurement`)."""
    ua, va, wa = _air_velocity_terms(x)
    return np.array([math.sqrt(ua * ua + va * va + wa * wa)])


@jit
def airspeed_jacobian(x: np.ndarray) -> np.ndarray:
    return air_data_jacobian(x)[0:1, :]


MEASUREMENTS = {  # sensor kind -> (h, H, indices of angle components in z that wrap)
    "gnss_position": (gnss_position, gnss_position_jacobian, ()),
    "gnss_velocity": (gnss_velocity, gnss_velocity_jacobian, ()),
    "baro": (baro_height, baro_height_jacobian, ()),
    "sideslip": (side_air_velocity, side_air_velocity_jacobian, ()),
    "air_data": (air_data, air_data_jacobian, ()),
    "airspeed": (airspeed, airspeed_jacobian, ()),
    "magnetometer": (heading, heading_jacobian, (0,)),
    "rangefinder": (slant_range, slant_range_jacobian, ()),
}
KINDS = tuple(MEASUREMENTS)  # a kind's code in compiled code is its index here
KIND_CODES = {kind: code for code, kind in enumerate(KINDS)}
MODEL_AIDED = -1  # the code of a reading whose innovation and H are formed outside (the lift, the side force)
# the codes as constants of the compiled code (which reads no dict)
_GNSS_POSITION, _GNSS_VELOCITY, _BARO, _SIDESLIP, _AIR_DATA, _AIRSPEED, _HEADING, _RANGE = (
    KIND_CODES[kind] for kind in ("gnss_position", "gnss_velocity", "baro", "sideslip", "air_data", "airspeed",
                                  "magnetometer", "rangefinder"))
assert [kind for kind, (_h, _H, wrapped) in MEASUREMENTS.items() if wrapped] == ["magnetometer"]  # residual's wrap


@jit
def measurement_model(code: int, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(h(x), H(x)) of the kind whose code is ``code`` (:data:`KINDS`); the heading's component wraps (see
    :func:`residual`)."""
    if code == _GNSS_POSITION:
        return gnss_position(x), gnss_position_jacobian(x)
    if code == _GNSS_VELOCITY:
        return gnss_velocity(x), gnss_velocity_jacobian(x)
    if code == _BARO:
        return baro_height(x), baro_height_jacobian(x)
    if code == _SIDESLIP:
        return side_air_velocity(x).copy(), side_air_velocity_jacobian(x).copy()
    if code == _AIR_DATA:
        return air_data(x), air_data_jacobian(x)
    if code == _AIRSPEED:
        return airspeed(x), airspeed_jacobian(x).copy()
    if code == _HEADING:
        return heading(x), heading_jacobian(x)
    return slant_range(x), slant_range_jacobian(x)


@jit
def residual(code: int, z: np.ndarray, hx: np.ndarray) -> np.ndarray:
    """z - h(x), the heading's difference wrapped to [-pi, pi) (as :func:`~ae2ctl.core.angles.wrap_rad`)."""
    y = z - hx
    if code == _HEADING:
        y[0] = (y[0] + math.pi) % (2.0 * math.pi) - math.pi
    return y
