"""The EKF's consistency on landings flown on it: NEES, NIS, RMS errors (thesis section 5.2.4's checks).

:func:`record_landing` flies one landing of a scenario on the EKF and samples, every ``every_s``,
the truth (the filter's state vector of it: :func:`~ae2ctl.estimation.ekf.true_state_vector`), the
estimate and its covariance; :func:`consistency` turns samples into the figures
``benchmarks/ekf_consistency.py`` prints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..estimation import kinematics as K
from ..estimation.ekf import true_state_vector
from ..core.angles import wrap_rad

# the states the NEES is taken over: position, velocity, attitude and the wind (the rigid body's and the air's)
NEES_STATES = (K.X, K.Y, K.H, K.U, K.V, K.W, K.PHI, K.THETA, K.PSI, K.WX, K.WY, K.WD)
# chi-square 2.5 % and 97.5 % points of 12 degrees of freedom (scipy.stats.chi2.ppf; tested)
NEES_BAND_12 = (4.403789, 23.336664)
HEIGHT_BANDS_M = ((1.0, 5.0), (5.0, 15.0), (15.0, 40.0), (40.0, 1000.0))  # the NEES's share in band is also given per band


@dataclass
class RecordedLanding:
    """One landing's summary and its samples: times (s), truth and estimate (N x 22), covariances (N x 22 x 22)."""

    summary: dict
    t: np.ndarray
    truth: np.ndarray
    estimate: np.ndarray
    covariance: np.ndarray
    nis: list  # (kind, NIS, dimension) of every update the filter made
    rejected: dict
    innovations: list | None = None  # (kind, innovation, predicted covariance S) of every update


def record_landing(scenario, aircraft: str = "ae2", every_s: float = 0.5, skip_s: float = 10.0,
                   shadow: bool = False) -> RecordedLanding:
    """Fly ``scenario`` on the EKF and sample truth, estimate and covariance every ``every_s`` after ``skip_s``.

    ``shadow``: fly on the true state instead, the sensors and the EKF running beside it (the filter judged
    on a flight its errors do not steer).
    """
    from ..analysis.identify import model_for
    from ..scenarios.landing import LandingCriteria, landing_loop, landing_summary, setup_landing
    from ..sim.fdm import Fdm

    scenario = replace(scenario, estimator="ekf")
    fdm = Fdm(aircraft)
    model = model_for(fdm)
    fdm.properties_after_reset = scenario.airframe.jsbsim_properties()  # the scenario's wrong airplane, if any
    setup = setup_landing(scenario, fdm, model)
    trim, V_td = setup.trim, setup.V_td
    loop = landing_loop(setup, fdm, model)
    sensors, estimator = loop.sensors, loop.estimator
    estimator.record_innovations = True
    samples: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
    next_t = [skip_s]
    last_truth = {}

    class RecordingSensors:
        def measure(self, fdm_, truth):
            last_truth["state"] = truth
            return sensors.measure(fdm_, truth)

    class RecordingEstimator:
        def estimate(self, measurements):
            state = estimator.estimate(measurements)
            truth = last_truth["state"]
            if truth.t + 1e-9 >= next_t[0] and truth.h > 1.0:  # in flight: the gear carries no weight
                next_t[0] += every_s
                samples.append((truth.t, true_state_vector(truth, sensors), estimator.filter.x.copy(),
                                estimator.filter.P.copy()))
            return truth if shadow else state

    loop.sensors, loop.estimator = RecordingSensors(), RecordingEstimator()
    result = loop.fly(fdm, model, scenario.rollout_s)
    summary = landing_summary(scenario, loop.guidance.path, V_td, result, LandingCriteria(), trim, loop.limit_s)
    t = np.array([s[0] for s in samples])
    return RecordedLanding(summary, t, np.array([s[1] for s in samples]), np.array([s[2] for s in samples]),
                           np.array([s[3] for s in samples]), list(estimator.nis_history), dict(estimator.rejected),
                           list(estimator.innovation_history))


LOW_HEIGHT_M = 10.0  # the height below which the height error is reported on its own (the flare's)
WIND_SETTLED_AFTER_S = 30.0  # the flight time after which the horizontal wind error is reported on its own


def errors(run: RecordedLanding) -> np.ndarray:
    """Estimate minus truth (heading wrapped), N x 22."""
    e = run.estimate - run.truth
    e[:, K.PSI] = wrap_rad(e[:, K.PSI])
    return e


def nees(run: RecordedLanding, states=NEES_STATES) -> np.ndarray:
    """Normalised estimation error squared over ``states`` at each sample."""
    idx = list(states)
    e = errors(run)[:, idx]
    P = run.covariance[:, idx][:, :, idx]
    return np.einsum("ni,ni->n", e, np.linalg.solve(P, e[:, :, None])[:, :, 0])


def whitened_innovations(run: RecordedLanding) -> dict[str, np.ndarray]:
    """Each sensor's innovations whitened by their predicted covariance, L^-1 y with S = L L^T (n x dimension):
    white, zero-mean and of unit variance in every component when the filter is consistent."""
    out: dict[str, list[np.ndarray]] = {}
    for kind, y, S in run.innovations or ():
        out.setdefault(kind, []).append(np.linalg.solve(np.linalg.cholesky(S), y))
    return {kind: np.array(v) for kind, v in out.items()}


def lag1_autocorrelation(series: np.ndarray) -> float:
    """The sample autocorrelation of a series at lag 1 (0 for white noise, within +-2/sqrt(n))."""
    x = series - series.mean()
    return float(np.dot(x[:-1], x[1:]) / np.dot(x, x)) if len(x) > 2 and np.dot(x, x) > 0 else 0.0


def consistency(runs: list[RecordedLanding]) -> dict:
    """The figures of a batch: NEES inside its band, mean NIS per sensor and its lag-1 autocorrelation,
    RMS error per state, and how many landings met the criteria."""
    lo, hi = NEES_BAND_12
    values = np.concatenate([nees(r) for r in runs])
    heights = np.concatenate([r.truth[:, K.H] for r in runs])
    e = np.concatenate([errors(r) for r in runs])
    variances = np.concatenate([np.diagonal(r.covariance, axis1=1, axis2=2) for r in runs])
    by_height, below_by_height, above_by_height, normalised_by_height = {}, {}, {}, {}
    for a, b in HEIGHT_BANDS_M:
        band = (heights >= a) & (heights < b)
        inside = values[band]
        if len(inside):
            key = f"{a:g}-{b:g} m"
            by_height[key] = float(np.mean((inside >= lo) & (inside <= hi)))
            below_by_height[key] = float(np.mean(inside < lo))  # the filter pessimistic: its covariance too large
            above_by_height[key] = float(np.mean(inside > hi))  # overconfident
            # each NEES state's squared error over its variance (1 when consistent; < 1: the variance too large)
            normalised_by_height[key] = {K.STATE_NAMES[i]: float(np.mean(e[band, i] ** 2 / variances[band, i]))
                                         for i in NEES_STATES}
    nis: dict[str, list[tuple[float, int]]] = {}
    whiteness: dict[str, list[float]] = {}
    for r in runs:
        per_kind: dict[str, list[float]] = {}
        for kind, value, dim in r.nis:
            nis.setdefault(kind, []).append((value, dim))
            per_kind.setdefault(kind, []).append(value / dim)
        for kind, series in per_kind.items():
            x = np.array(series) - 1.0
            if len(x) > 20 and np.std(x) > 0:
                whiteness.setdefault(kind, []).append(float(np.corrcoef(x[:-1], x[1:])[0, 1]))
    innovation_lag1: dict[str, list[list[float]]] = {}
    for r in runs:
        for kind, w in whitened_innovations(r).items():
            if len(w) > 20:
                innovation_lag1.setdefault(kind, []).append([lag1_autocorrelation(w[:, j]) for j in range(w.shape[1])])
    scale = {K.PHI: 180 / math.pi, K.THETA: 180 / math.pi, K.PSI: 180 / math.pi}
    units = {K.PHI: "deg", K.THETA: "deg", K.PSI: "deg"}
    rms = {f"{K.STATE_NAMES[i]}_{units.get(i, 'si')}": float(np.sqrt(np.mean(e[:, i] ** 2)) * scale.get(i, 1.0))
           for i in range(K.N_STATES)}
    wind = e[:, [K.WX, K.WY, K.WD]]
    times = np.concatenate([r.t for r in runs])
    low = heights < LOW_HEIGHT_M
    settled = times >= WIND_SETTLED_AFTER_S
    return {
        "landings": len(runs), "landings_within_criteria": sum(bool(r.summary["success"]) for r in runs),
        "samples": int(len(values)), "nees_band_12_dof": [lo, hi],
        "nees_inside_band_fraction": float(np.mean((values >= lo) & (values <= hi))),
        "nees_median": float(np.median(values)),
        "nees_inside_band_fraction_by_height": by_height,
        "nees_below_band_fraction_by_height": below_by_height,
        "nees_above_band_fraction_by_height": above_by_height,
        "normalised_error_squared_by_height": normalised_by_height,
        "nis_mean_over_dimension": {k: float(np.mean([v / d for v, d in vals])) for k, vals in sorted(nis.items())},
        "nis_lag1_autocorrelation": {k: float(np.mean(v)) for k, v in sorted(whiteness.items())},
        # per component, mean over the landings: the whiteness test of the innovations themselves (the NIS series'
        # autocorrelation above also sees the innovations' variance change with the turbulence near the ground)
        "innovation_lag1_autocorrelation": {k: np.mean(v, axis=0).round(4).tolist()
                                            for k, v in sorted(innovation_lag1.items())},
        "rms_error": rms,
        "wind_error_rms_mps": float(np.sqrt(np.mean(np.sum(wind ** 2, axis=1)))),
        # the height above the runway where the flare flies it, and the horizontal wind once the filter has had
        # WIND_SETTLED_AFTER_S to find it (NaN where no sample qualifies)
        "height_error_rms_below_10_m_m": float(np.sqrt(np.mean(e[low, K.H] ** 2))) if low.any() else math.nan,
        "horizontal_wind_error_rms_after_30_s_mps": (float(np.sqrt(np.mean(np.sum(wind[settled, :2] ** 2, axis=1))))
                                                     if settled.any() else math.nan),
        "rejected": {k: sum(r.rejected.get(k, 0) for r in runs) for k in runs[0].rejected} if runs else {},
    }
