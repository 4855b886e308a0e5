"""The continuous-discrete EKF's equations, one function each, on float64 arrays.

State order and frames: :mod:`ae2ctl.estimation.kinematics`. The covariance moves with the discrete transition
Phi and process noise Qd of x' = F x + G w over an interval (:func:`discretise`, :func:`predict_covariance`,
:func:`propagate_covariance`); a measurement z = h(x) + v, with the innovation y = z - h(x), its Jacobian H and
independent noises (R diagonal), corrects the state and the covariance (:func:`update`, Joseph form). The tests
check each against filterpy's statement of the same equation (``van_loan_discretization``,
``ExtendedKalmanFilter.update``), which the filter does not import: filterpy's ``predict`` is linear, its update
allocates and inverts S on every call, and importing it (it imports ``scipy.stats``) costs more than a landing's
start-up.
"""

from __future__ import annotations

import math

import numpy as np

from . import kinematics as K
from .compiled import jit

# noise inputs: gyro noise (3), accel noise (3), gyro bias walk (3), accel bias walk (3), horizontal wind (2),
# vertical wind (1), baro drift (1), GNSS error (3)
N_NOISE = 19


@jit
def noise_input_matrix(x: np.ndarray) -> np.ndarray:
    """G: how each continuous noise input enters x' (N_STATES x N_NOISE).

    omega = gyro - bg - n_g: the Euler rates get -E n_g and the velocity's -omega x v gets -[v]x n_g;
    v' gets -n_a; the biases, the wind, the barometer's and the GNSS's errors are driven by their own.
    """
    u, v, w, phi, theta = x[K.U], x[K.V], x[K.W], x[K.PHI], x[K.THETA]
    sf, cf, ct = math.sin(phi), math.cos(phi), math.cos(theta)
    tt = math.tan(theta)
    G = np.zeros((K.N_STATES, N_NOISE))
    U, V, W, PHI, THETA, PSI = K.U, K.V, K.W, K.PHI, K.THETA, K.PSI
    # the gyro's noise: -[v]x on the velocity, -E on the Euler rates
    G[U, 1], G[U, 2], G[V, 0], G[V, 2], G[W, 0], G[W, 1] = w, -v, -w, u, v, -u
    G[PHI, 0], G[PHI, 1], G[PHI, 2] = -1.0, -sf * tt, -cf * tt
    G[THETA, 1], G[THETA, 2] = -cf, sf
    G[PSI, 1], G[PSI, 2] = -sf / ct, -cf / ct
    for i in range(3):
        G[U + i, 3 + i] = -1.0  # the accelerometer's noise
        G[9 + i, 6 + i] = 1.0  # the gyro's bias walk
        G[12 + i, 9 + i] = 1.0  # the accelerometer's bias walk
        G[K.EX + i, 16 + i] = 1.0  # the GNSS's error
    G[K.WX, 12] = G[K.WY, 13] = G[K.WD, 14] = 1.0
    G[K.BBARO, 15] = 1.0
    return G


@jit
def discretise(A: np.ndarray, Q_dt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Phi and Qd of x' = F x + G w over Delta from A = F Delta and Q_dt = G Qc G^T Delta, to second order:
    Phi = I + A + A^2/2, Qd = Q_dt + (A Q_dt + Q_dt A^T)/2 + A Q_dt A^T/3 (van Loan's series, truncated)."""
    AQ = A @ Q_dt
    return np.eye(len(A)) + A + 0.5 * (A @ A), Q_dt + 0.5 * (AQ + AQ.T) + (AQ @ A.T) / 3.0


@jit
def predict_covariance(P: np.ndarray, Phi: np.ndarray, Qd: np.ndarray) -> np.ndarray:
    """Phi P Phi^T + Qd, made exactly symmetric (the products' rounding is not)."""
    M = Phi @ P @ Phi.T + Qd
    return 0.5 * (M + M.T)


@jit
def propagate_covariance(P: np.ndarray, x: np.ndarray, F0: np.ndarray, cells: np.ndarray, F_integral: np.ndarray,
                         qc: np.ndarray, dt_s: float) -> np.ndarray:
    """P moved over ``dt_s``: A = the integral of F over it (F's constant entries ``F0`` times ``dt_s``; its
    state-dependent ones, at the flat indices ``cells``, given by ``F_integral``), Q_dt = G Qc G^T dt_s with G at
    ``x`` and Qc = diag(``qc``); then :func:`discretise` and :func:`predict_covariance`."""
    A = F0 * dt_s
    flat = A.reshape(-1)
    for k in range(len(cells)):
        flat[cells[k]] = F_integral[k]
    G = noise_input_matrix(x)
    Phi, Qd = discretise(A, (G * (qc * dt_s)) @ G.T)
    return predict_covariance(P, Phi, Qd)


@jit
def normalised_innovation(P: np.ndarray, H: np.ndarray, y: np.ndarray, R: np.ndarray) -> tuple[float, np.ndarray]:
    """(the normalised innovation squared y^T S^-1 y, S = H P H^T + R) of the innovations ``y`` with Jacobian ``H``
    and noise covariance ``R``; raises ``numpy.linalg.LinAlgError`` when S is singular (or, 1 x 1, not positive)."""
    S = (H @ P) @ H.T + R
    if len(y) == 1:
        if S[0, 0] <= 0.0:
            raise np.linalg.LinAlgError("singular innovation covariance")
        return y[0] * y[0] / S[0, 0], S
    return y @ np.linalg.solve(S, y), S


@jit
def stack_rows(y_all: np.ndarray, H_all: np.ndarray, r_all: np.ndarray, row: int, y: np.ndarray, H: np.ndarray,
               R: np.ndarray) -> int:
    """Copy one reading's innovations ``y``, Jacobian ``H`` and noise variances (``R``'s diagonal) into the stacked
    arrays from ``row`` on; the next free row."""
    for i in range(len(y)):
        y_all[row + i] = y[i]
        H_all[row + i, :] = H[i, :]
        r_all[row + i] = R[i, i]
    return row + len(y)


@jit
def check_estimate(x: np.ndarray, P: np.ndarray, check_covariance: bool) -> int:
    """0 when the state is finite and (``check_covariance``) the covariance finite with a positive diagonal; 1 for a
    NaN or an infinity, 2 for a variance <= 0."""
    if not np.isfinite(x.sum()):
        return 1
    if check_covariance:
        if not np.isfinite(P.sum()):
            return 1
        if not np.diag(P).min() > 0.0:
            return 2
    return 0


@jit
def update(x: np.ndarray, P: np.ndarray, y: np.ndarray, H: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The corrected (x, P): x + K y and (I - K H) P (I - K H)^T + K R K^T (Joseph form), for the innovations ``y``
    formed at x, their Jacobian ``H`` (m x n) and independent noises of variances ``r`` (R = diag(r)).

    With B = P H^T, S = H B + R and the gain K = B S^-1 the Joseph form is P - (K B^T + B K^T) + K S K^T (for any
    K: the gain's rounding enters to second order), made exactly symmetric."""
    B = P @ H.T
    S = H @ B
    for i in range(len(S)):
        S[i, i] += r[i]
    if len(S) == 1:
        K = B / S[0, 0]
    else:
        K = np.linalg.solve(S, np.ascontiguousarray(B.T)).T  # S is symmetric
    KB = K @ B.T
    M = P - (KB + KB.T) + (K @ S) @ K.T
    return x + K @ y, 0.5 * (M + M.T)
