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

X, Y, H, U, V, W, PHI, THETA, PSI = range(9)
BG = slice(9, 12)
BA = slice(12, 15)
WX, WY, WD = 15, 16, 17
BBARO = 18
EX, EY, EH = 19, 20, 21
N_STATES = 22
STATE_NAMES = ("x", "y", "h", "u", "v", "w", "phi", "theta", "psi", "bgx", "bgy", "bgz", "bax", "bay", "baz",
               "wx", "wy", "wd", "bbaro", "ex", "ey", "eh")
ANGLES = (PHI, THETA, PSI)


def rotation(phi: float, theta: float, psi: float) -> np.ndarray:
    """R: body -> L (3-2-1 Euler angles)."""
    sf, cf, st, ct, sp, cp = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), math.sin(psi), math.cos(psi)
    return np.array([[ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
                     [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
                     [-st, sf * ct, cf * ct]])


def rotation_derivatives(phi: float, theta: float, psi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """dR/dphi, dR/dtheta, dR/dpsi."""
    sf, cf, st, ct, sp, cp = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), math.sin(psi), math.cos(psi)
    d_phi = np.array([[0.0, cf * st * cp + sf * sp, -sf * st * cp + cf * sp],
                      [0.0, cf * st * sp - sf * cp, -sf * st * sp - cf * cp],
                      [0.0, cf * ct, -sf * ct]])
    d_theta = np.array([[-st * cp, sf * ct * cp, cf * ct * cp],
                        [-st * sp, sf * ct * sp, cf * ct * sp],
                        [-ct, -sf * st, -cf * st]])
    d_psi = np.array([[-ct * sp, -sf * st * sp - cf * cp, -cf * st * sp + sf * cp],
                      [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
                      [0.0, 0.0, 0.0]])
    return d_phi, d_theta, d_psi


def euler_rates_matrix(phi: float, theta: float) -> np.ndarray:
    """E: body rates -> Euler angle rates."""
    sf, cf, tt, ct = math.sin(phi), math.cos(phi), math.tan(theta), math.cos(theta)
    return np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])


class ProcessModel:
    """f(x, u) and its Jacobians; ``gravity_mps2``, ``tau_wd_s`` (vertical wind), ``tau_gnss_s``."""

    def __init__(self, gravity_mps2: float, tau_wd_s: float, tau_gnss_s: float) -> None:
        self.g, self.tau_wd, self.tau_gnss = gravity_mps2, tau_wd_s, tau_gnss_s

    def derivative(self, x: np.ndarray, gyro: np.ndarray, accel: np.ndarray) -> np.ndarray:
        """x' = f(x, u)."""
        phi, theta, psi = x[PHI], x[THETA], x[PSI]
        vel = x[U:W + 1]
        omega = gyro - x[BG]
        R = rotation(phi, theta, psi)
        E = euler_rates_matrix(phi, theta)
        g = self.g
        gravity_b = np.array([-g * math.sin(theta), g * math.sin(phi) * math.cos(theta),
                              g * math.cos(phi) * math.cos(theta)])
        dx = np.zeros(N_STATES)
        pos_rate = R @ vel
        dx[X], dx[Y], dx[H] = pos_rate[0], pos_rate[1], -pos_rate[2]
        dx[U:W + 1] = accel - x[BA] + gravity_b - np.cross(omega, vel)
        dx[PHI:PSI + 1] = E @ omega
        dx[WD] = -x[WD] / self.tau_wd
        dx[EX:EH + 1] = -x[EX:EH + 1] / self.tau_gnss
        return dx

    def jacobian(self, x: np.ndarray, gyro: np.ndarray) -> np.ndarray:
        """F = df/dx at (x, u) (analytic; tests compare it with finite differences)."""
        phi, theta, psi = x[PHI], x[THETA], x[PSI]
        u, v, w = x[U], x[V], x[W]
        p, q, r = gyro - x[BG]
        sf, cf, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
        tt = st / ct
        g = self.g
        F = np.zeros((N_STATES, N_STATES))
        R = rotation(phi, theta, psi)
        dR = rotation_derivatives(phi, theta, psi)
        vel = x[U:W + 1]
        F[X:H + 1, U:W + 1] = R
        for j, d in zip(ANGLES, dR):
            F[X:H + 1, j] = d @ vel
        F[H, :] *= -1.0  # h = -z
        # v' = f - ba + g_b - omega x v
        F[U:W + 1, U:W + 1] = [[0.0, r, -q], [-r, 0.0, p], [q, -p, 0.0]]
        F[U:W + 1, PHI] = [0.0, g * cf * ct, -g * sf * ct]
        F[U:W + 1, THETA] = [-g * ct, -g * sf * st, -g * cf * st]
        F[U:W + 1, BA] = -np.eye(3)
        F[U:W + 1, BG] = [[0.0, w, -v], [-w, 0.0, u], [v, -u, 0.0]]  # d(-omega x v)/d(bg) = [v]x
        # Theta' = E(phi, theta) omega
        a = q * sf + r * cf
        F[PHI, PHI] = (q * cf - r * sf) * tt
        F[PHI, THETA] = a / (ct * ct)
        F[THETA, PHI] = -q * sf - r * cf
        F[PSI, PHI] = (q * cf - r * sf) / ct
        F[PSI, THETA] = a * st / (ct * ct)
        F[PHI:PSI + 1, BG] = -euler_rates_matrix(phi, theta)
        F[WD, WD] = -1.0 / self.tau_wd
        for i in (EX, EY, EH):
            F[i, i] = -1.0 / self.tau_gnss
        return F


# --- measurement models: h(x) and H = dh/dx -------------------------------------------------------

def gnss_position(x: np.ndarray) -> np.ndarray:
    """GNSS position in L with h up (m): the true position plus the receiver's correlated error."""
    return np.array([x[X] + x[EX], x[Y] + x[EY], x[H] + x[EH]])


def gnss_position_jacobian(x: np.ndarray) -> np.ndarray:
    Hm = np.zeros((3, N_STATES))
    Hm[0, X] = Hm[1, Y] = Hm[2, H] = 1.0
    Hm[0, EX] = Hm[1, EY] = Hm[2, EH] = 1.0
    return Hm


def gnss_velocity(x: np.ndarray) -> np.ndarray:
    """GNSS velocity over the ground in L, (x_dot, y_dot, h_dot) (m/s)."""
    vl = rotation(x[PHI], x[THETA], x[PSI]) @ x[U:W + 1]
    return np.array([vl[0], vl[1], -vl[2]])


def gnss_velocity_jacobian(x: np.ndarray) -> np.ndarray:
    Hm = np.zeros((3, N_STATES))
    Hm[:, U:W + 1] = rotation(x[PHI], x[THETA], x[PSI])
    vel = x[U:W + 1]
    for j, d in zip(ANGLES, rotation_derivatives(x[PHI], x[THETA], x[PSI])):
        Hm[:, j] = d @ vel
    Hm[2, :] *= -1.0
    return Hm


def baro_height(x: np.ndarray) -> np.ndarray:
    """Barometric height above the runway (m): the height plus the barometer's bias."""
    return np.array([x[H] + x[BBARO]])


def baro_height_jacobian(x: np.ndarray) -> np.ndarray:
    Hm = np.zeros((1, N_STATES))
    Hm[0, H] = Hm[0, BBARO] = 1.0
    return Hm


def air_velocity(x: np.ndarray) -> np.ndarray:
    """Body velocity relative to the air: v - R^T wind_L (m/s)."""
    R = rotation(x[PHI], x[THETA], x[PSI])
    return x[U:W + 1] - R.T @ x[WX:WD + 1]


def air_velocity_jacobian(x: np.ndarray) -> np.ndarray:
    """d(air velocity)/dx (3 x N)."""
    Hm = np.zeros((3, N_STATES))
    Hm[:, U:W + 1] = np.eye(3)
    R = rotation(x[PHI], x[THETA], x[PSI])
    wind = x[WX:WD + 1]
    Hm[:, WX:WD + 1] = -R.T
    for j, d in zip(ANGLES, rotation_derivatives(x[PHI], x[THETA], x[PSI])):
        Hm[:, j] = -d.T @ wind
    return Hm


def airspeed(x: np.ndarray) -> np.ndarray:
    """True airspeed (m/s), what the pitot-static system measures."""
    return np.array([float(np.linalg.norm(air_velocity(x)))])


def airspeed_jacobian(x: np.ndarray) -> np.ndarray:
    a = air_velocity(x)
    return ((a / np.linalg.norm(a)) @ air_velocity_jacobian(x))[None, :]


def side_air_velocity(x: np.ndarray) -> np.ndarray:
    """Body-y velocity relative to the air (m/s): zero in coordinated flight (the synthetic sideslip)."""
    return air_velocity(x)[1:2]


def side_air_velocity_jacobian(x: np.ndarray) -> np.ndarray:
    return air_velocity_jacobian(x)[1:2, :]


def heading(x: np.ndarray) -> np.ndarray:
    """Magnetic heading, relative to the runway (rad; declination known)."""
    return np.array([x[PSI]])


def heading_jacobian(x: np.ndarray) -> np.ndarray:
    Hm = np.zeros((1, N_STATES))
    Hm[0, PSI] = 1.0
    return Hm


def slant_range(x: np.ndarray) -> np.ndarray:
    """A downward rangefinder at the CG over a flat runway: h / (cos phi cos theta) (m)."""
    return np.array([x[H] / (math.cos(x[PHI]) * math.cos(x[THETA]))])


def slant_range_jacobian(x: np.ndarray) -> np.ndarray:
    cf, ct = math.cos(x[PHI]), math.cos(x[THETA])
    rng = x[H] / (cf * ct)
    Hm = np.zeros((1, N_STATES))
    Hm[0, H] = 1.0 / (cf * ct)
    Hm[0, PHI] = rng * math.tan(x[PHI])
    Hm[0, THETA] = rng * math.tan(x[THETA])
    return Hm


MEASUREMENTS = {  # sensor kind -> (h, H, indices of angle components in z that wrap)
    "gnss_position": (gnss_position, gnss_position_jacobian, ()),
    "gnss_velocity": (gnss_velocity, gnss_velocity_jacobian, ()),
    "baro": (baro_height, baro_height_jacobian, ()),
    "pitot": (airspeed, airspeed_jacobian, ()),
    "sideslip": (side_air_velocity, side_air_velocity_jacobian, ()),
    "magnetometer": (heading, heading_jacobian, (0,)),
    "rangefinder": (slant_range, slant_range_jacobian, ()),
}
