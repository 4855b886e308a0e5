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

# noise inputs: gyro noise (3), accel noise (3), gyro bias walk (3), accel bias walk (3), horizontal wind (2),
# vertical wind (1), baro drift (1), GNSS error (3)
N_NOISE = 19


def _noise_input_template() -> tuple[np.ndarray, np.ndarray]:
    G = np.zeros((K.N_STATES, N_NOISE))
    G[K.U:K.W + 1, 3:6] = -np.eye(3)
    G[K.BG, 6:9] = np.eye(3)
    G[K.BA, 9:12] = np.eye(3)
    G[K.WX, 12] = G[K.WY, 13] = G[K.WD, 14] = 1.0
    G[K.BBARO, 15] = 1.0
    G[K.EX, 16] = G[K.EY, 17] = G[K.EH, 18] = 1.0
    cells = [i * N_NOISE + j for i in (K.U, K.V, K.W, K.PHI, K.THETA, K.PSI) for j in (0, 1, 2)]
    return G, np.array(cells)


_G0, _G_CELLS = _noise_input_template()


def noise_input_matrix(x: np.ndarray) -> np.ndarray:
    """G: how each continuous noise input enters x' (N_STATES x N_NOISE).

    omega = gyro - bg - n_g: the Euler rates get -E n_g and the velocity's -omega x v gets -[v]x n_g;
    v' gets -n_a; the biases, the wind, the barometer's and the GNSS's errors are driven by their own.
    """
    u, v, w, phi, theta = x[K.U], x[K.V], x[K.W], x[K.PHI], x[K.THETA]
    sf, cf, ct = math.sin(phi), math.cos(phi), math.cos(theta)
    tt = math.tan(theta)
    G = _G0.copy()
    G.flat[_G_CELLS] = [0.0, w, -v, -w, 0.0, u, v, -u, 0.0,  # -[v]x
                        -1.0, -sf * tt, -cf * tt, 0.0, -cf, sf, 0.0, -sf / ct, -cf / ct]
    return G


def discretise(A: np.ndarray, Q_dt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Phi and Qd of x' = F x + G w over Delta from A = F Delta and Q_dt = G Qc G^T Delta, to second order:
    Phi = I + A + A^2/2, Qd = Q_dt + (A Q_dt + Q_dt A^T)/2 + A Q_dt A^T/3 (van Loan's series, truncated)."""
    AQ = A @ Q_dt
    return np.eye(len(A)) + A + 0.5 * (A @ A), Q_dt + 0.5 * (AQ + AQ.T) + (AQ @ A.T) / 3.0


def predict_covariance(P: np.ndarray, Phi: np.ndarray, Qd: np.ndarray) -> np.ndarray:
    """Phi P Phi^T + Qd, made exactly symmetric (the products' rounding is not)."""
    M = Phi @ P @ Phi.T + Qd
    return 0.5 * (M + M.T)


def propagate_covariance(P: np.ndarray, x: np.ndarray, F0: np.ndarray, cells: np.ndarray, F_integral: np.ndarray,
                         qc: np.ndarray, dt_s: float) -> np.ndarray:
    """P moved over ``dt_s``: A = the integral of F over it (F's constant entries ``F0`` times ``dt_s``; its
    state-dependent ones, at the flat indices ``cells``, given by ``F_integral``), Q_dt = G Qc G^T dt_s with G at
    ``x`` and Qc = diag(``qc``); then :func:`discretise` and :func:`predict_covariance`."""
    A = F0 * dt_s
    A.flat[cells] = F_integral
    G = noise_input_matrix(x)
    Phi, Qd = discretise(A, (G * (qc * dt_s)) @ G.T)
    return predict_covariance(P, Phi, Qd)


def update(x: np.ndarray, P: np.ndarray, y: np.ndarray, H: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The corrected (x, P): x + K y and (I - K H) P (I - K H)^T + K R K^T (Joseph form), for the innovations ``y``
    formed at x, their Jacobian ``H`` (m x n) and independent noises of variances ``r`` (R = diag(r)).

    With B = P H^T, S = H B + R and the gain K = B S^-1 the Joseph form is P - (K B^T + B K^T) + K S K^T (for any
    K: the gain's rounding enters to second order), made exactly symmetric."""
    B = P @ H.T
    S = H @ B
    S.flat[::len(S) + 1] += r
    if len(S) == 1:
        K = B / S[0, 0]
    else:
        K = np.linalg.solve(S, B.T).T  # S is symmetric
    KB = K @ B.T
    M = P - (KB + KB.T) + (K @ S) @ K.T
    return x + K @ y, 0.5 * (M + M.T)
