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
    AQ = _times(A, Q_dt)
    return np.eye(len(A)) + A + 0.5 * _times(A, A), Q_dt + 0.5 * (AQ + AQ.T) + _times_transpose(AQ, A) / 3.0


@jit
def predict_covariance(P: np.ndarray, Phi: np.ndarray, Qd: np.ndarray) -> np.ndarray:
    """Phi P Phi^T + Qd, made exactly symmetric (the products' rounding is not)."""
    M = _times_transpose(_times(Phi, P), Phi) + Qd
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
    Phi, Qd = discretise(A, _times_transpose(G * (qc * dt_s), G))
    return predict_covariance(P, Phi, Qd)


@jit
def propagate_covariance_in_place(P: np.ndarray, x: np.ndarray, rates: np.ndarray, g: float, F_start: np.ndarray,
                                  has_start: bool, F0: np.ndarray, cells: np.ndarray, qc: np.ndarray,
                                  dt_s: float) -> None:
    """P moved over ``dt_s`` in place (:func:`propagate_covariance`) with the integral of F by the trapezoid rule:
    F's state-dependent entries where P last moved (``F_start``; ``has_start`` False: none yet, F now for both
    ends) and now (at ``x`` and the body ``rates``, gravity ``g``), which ``F_start`` then keeps."""
    end = K.process_jacobian_values(x, rates, g)
    if not has_start:
        F_start[:] = end
    P[:, :] = propagate_covariance(P, x, F0, cells, (0.5 * dt_s) * (F_start + end), qc, dt_s)
    F_start[:] = end


@jit
def update(x: np.ndarray, P: np.ndarray, y: np.ndarray, H: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The corrected (x, P): x + K y and (I - K H) P (I - K H)^T + K R K^T (Joseph form), for the innovations ``y``
    formed at x, their Jacobian ``H`` (m x n) and independent noises of variances ``r`` (R = diag(r)).

    With B = P H^T, S = H B + R and the gain K = B S^-1 the Joseph form is P - (K B^T + B K^T) + K S K^T (for any
    K: the gain's rounding enters to second order), made exactly symmetric (each entry of the upper triangle computed
    from both halves, the lower one its mirror). Written as loops: for these sizes (n = 22, m <= 12) they are several
    times faster than BLAS calls."""
    n, m = P.shape[0], H.shape[0]
    B = _times_transpose(P, H)
    S = _times(H, B)
    for a in range(m):
        S[a, a] += r[a]
    K = _right_divide(B, S)
    KS = _times(K, S)
    x_new = x.copy()
    M = np.empty((n, n))
    for i in range(n):
        acc = 0.0
        for a in range(m):
            acc += K[i, a] * y[a]
        x_new[i] += acc
        for j in range(i, n):
            kb = 0.0
            ksk = 0.0
            for a in range(m):
                kb += K[i, a] * B[j, a] + B[i, a] * K[j, a]
                ksk += KS[i, a] * K[j, a] + KS[j, a] * K[i, a]
            value = 0.5 * (P[i, j] + P[j, i]) - kb + 0.5 * ksk
            M[i, j] = value
            M[j, i] = value
    return x_new, M


@jit
def _cholesky(S: np.ndarray) -> np.ndarray:
    """L with L L^T = S (symmetric); NaN in L when S is not positive definite."""
    m = len(S)
    L = np.zeros((m, m))
    for j in range(m):
        d = S[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if not d > 0.0:
            L[:, :] = np.nan
            return L
        L[j, j] = math.sqrt(d)
        for i in range(j + 1, m):
            acc = S[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / L[j, j]
    return L


@jit
def _cholesky_solve(L: np.ndarray, b: np.ndarray) -> np.ndarray:
    """S^-1 b from S's Cholesky factor L."""
    m = len(b)
    v = b.copy()
    for i in range(m):  # L v = b
        for k in range(i):
            v[i] -= L[i, k] * v[k]
        v[i] /= L[i, i]
    for i in range(m - 1, -1, -1):  # L^T u = v
        for k in range(i + 1, m):
            v[i] -= L[k, i] * v[k]
        v[i] /= L[i, i]
    return v


@jit
def _right_divide(B: np.ndarray, S: np.ndarray) -> np.ndarray:
    """B S^-1 for a symmetric positive definite S (each row of B solved with S's Cholesky factor)."""
    if len(S) == 1:
        return B / S[0, 0]
    L = _cholesky(S)
    out = np.empty_like(B)
    for i in range(B.shape[0]):
        out[i, :] = _cholesky_solve(L, B[i, :].copy())
    return out


@jit
def _times(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A B, as loops (small matrices)."""
    n, k, m = A.shape[0], A.shape[1], B.shape[1]
    out = np.zeros((n, m))
    for i in range(n):
        for j in range(k):
            a = A[i, j]
            if a != 0.0:
                for c in range(m):
                    out[i, c] += a * B[j, c]
    return out


@jit
def _times_transpose(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A B^T (small matrices): :func:`_times` with B's transpose (a view)."""
    return _times(A, B.T)


@jit
def past_state(x: np.ndarray, times_s: np.ndarray, increments: np.ndarray, newest: int, count: int,
               t_valid_s: float) -> np.ndarray:
    """The estimate ``x`` moved back to ``t_valid_s`` along the prediction: the propagation steps since then undone,
    every correction made since kept. ``times_s``, ``increments``: a ring of the last ``count`` steps' end times and
    changes of x, the newest at ``newest``."""
    n = len(times_s)
    back = np.zeros(len(x))
    moved = False
    for k in range(count):
        i = (newest - k) % n
        if times_s[i] <= t_valid_s + 1e-9:
            break
        back += increments[i]
        moved = True
    return x - back if moved else x.copy()


@jit
def fuse(x: np.ndarray, P: np.ndarray, times_s: np.ndarray, increments: np.ndarray, newest: int, count: int, m: int,
         codes: np.ndarray, t_valid_s: np.ndarray, z: np.ndarray, dims: np.ndarray, r: np.ndarray,
         aided_y: np.ndarray, aided_H: np.ndarray, chi2_gate: np.ndarray, nis: np.ndarray, accepted: np.ndarray,
         ys: np.ndarray, Ss: np.ndarray) -> int:
    """Gate a step's ``m`` readings and update x and P in place with those accepted, stacked (one Joseph-form
    :func:`update`).

    Reading i is of kind ``codes[i]`` (:data:`~ae2ctl.estimation.kinematics.KINDS`), valid at ``t_valid_s[i]``, with
    ``dims[i]`` values ``z[i, :dims[i]]`` of independent noise variances ``r[i, :dims[i]]``; its innovation is formed
    against the state at its time of validity (:func:`past_state`; ``times_s``, ``increments``, ``newest``,
    ``count``: the ring of the last propagation steps) and applied to the state now (the estimate's error taken as
    unchanged over a report's delay). A reading of code :data:`~ae2ctl.estimation.kinematics.MODEL_AIDED` has its
    one innovation and H row given (``aided_y[i]``, ``aided_H[i]``). The gate: the reading's normalised innovation
    squared within ``chi2_gate[dims[i]]``.

    Writes each reading's NIS (``nis``), whether it was accepted (``accepted``), its innovations (``ys[i, :d]``)
    and their covariance S (``Ss[i, :d, :d]``); returns 0, or 1 + the index of a reading whose S is singular
    (or not positive definite; nothing updated then).
    """
    n = len(x)
    rows = 0
    for i in range(m):
        rows += dims[i]
    y_all, H_all, r_all = np.empty(rows), np.empty((rows, n)), np.empty(rows)
    used = 0
    for i in range(m):
        d = dims[i]
        code = codes[i]
        accepted[i] = False
        nis[i] = np.nan
        if code == -1:
            y = aided_y[i:i + 1].copy()
            Hm = aided_H[i:i + 1, :].copy()
        else:
            past = past_state(x, times_s, increments, newest, count, t_valid_s[i])
            hx, Hm = K.measurement_model(code, past)
            y = K.residual(code, z[i, :d].copy(), hx)
        S = _times(Hm, _times_transpose(P, Hm))
        for j in range(d):
            S[j, j] += r[i, j]
        if d == 1:
            if S[0, 0] <= 0.0:
                return 1 + i
            value = y[0] * y[0] / S[0, 0]
        else:
            L = _cholesky(S)
            if np.isnan(L[0, 0]):  # not positive definite
                return 1 + i
            value = y @ _cholesky_solve(L, y)
        nis[i] = value
        ys[i, :d] = y
        Ss[i, :d, :d] = S
        if not value <= chi2_gate[d]:  # a NaN is rejected here (and the estimate's check ends the run)
            continue
        accepted[i] = True
        for j in range(d):
            y_all[used + j] = y[j]
            H_all[used + j, :] = Hm[j, :]
            r_all[used + j] = r[i, j]
        used += d
    if used > 0:
        x_new, P_new = update(x, P, y_all[:used], H_all[:used], r_all[:used])
        x[:] = x_new
        P[:, :] = P_new
    return 0
