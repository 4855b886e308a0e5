"""What the vertical gust leaves of an airplane's climb rate near the ground, and the sink its wheels then touch with.

Two closed forms the turbulence study holds its landings against (``benchmarks/turbulence_sink_limit.py``,
docs/turbulence.md):

- **An airplane whose attitude is held follows the vertical gust** through its heave mode: with the pitch attitude
  fixed, an upward gust w_g raises the angle of attack by w_g / V and the lift with it, and the climb rate goes to
  w_g with the heave rate Z_w = -dZ/dalpha / (m V) (1/s): h_dot / w_g = Z_w / (s + Z_w). With MIL-F-8785C's Dryden w
  spectrum (:func:`ae2ctl.environment.turbulence.spectrum`) the climb rate's standard deviation is
  :func:`held_attitude_climb_rate_sd`. A law moves the angle of attack against the gust only if it turns the
  airplane faster than the heave mode does.
- **The first touch of the wheels is biased to the gusts' downward swings.** With a descent rate v (m/s, down +)
  scattered as N(mu, sd) while the wheels close the last metre, the wheels meet the ground at a rate proportional to
  v (Rice's crossing rate), so the sink they touch with has the density v N(v; mu, sd) / E[v+] for v > 0
  (:func:`contact_sink`): its mean is above mu by about sd, and its spread is the climb rate's, not the flare's
  planned sink. Checked against first-passage simulations in ``tests/test_gust_response.py`` (within 10 %).

Units: SI throughout (m/s, m, 1/s); descent rates positive down.
"""

from __future__ import annotations

import math

from scipy import integrate, optimize
from scipy.stats import norm

from ..airframe.model import AircraftModel


def heave_rate_per_s(model: AircraftModel, V_mps: float, alpha_rad: float, rho_kgpm3: float = 1.225) -> float:
    """Z_w (1/s): the model's lift slope at ``alpha_rad`` and ``V_mps`` over mass and speed, -dZ/dalpha / (m V)
    (surfaces neutral, no rates); 1/Z_w is the heave time constant."""
    def Z(alpha: float) -> float:
        return model.aero(V_mps, alpha, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, rho_kgpm3, 0.0).Z

    step = 1e-4
    return -(Z(alpha_rad + step) - Z(alpha_rad - step)) / (2.0 * step) / (model.inertia.mass_kg * V_mps)


def held_attitude_climb_rate_sd(sigma_w_mps: float, L_w_m: float, V_mps: float, heave_rate: float) -> float:
    """Standard deviation (m/s) of the climb rate of an airplane that holds its attitude in Dryden vertical turbulence
    of intensity ``sigma_w_mps`` and scale ``L_w_m``, flown at ``V_mps``, with heave rate ``heave_rate`` (Z_w, 1/s):
    sqrt of the integral over omega of |Z_w / (j omega + Z_w)|^2 Phi_w(omega)."""
    if not (sigma_w_mps >= 0.0 and L_w_m > 0.0 and V_mps > 0.0 and heave_rate > 0.0):
        raise ValueError("expected sigma_w >= 0 and L_w, V, Z_w > 0")
    T = L_w_m / V_mps

    def shape(omega: float) -> float:  # the one-sided Dryden w spectrum per sigma_w^2 (integrates to 1)
        x = (T * omega) ** 2
        return (T / math.pi) * (1.0 + 3.0 * x) / (1.0 + x) ** 2

    def followed(omega: float) -> float:
        return heave_rate ** 2 / (omega ** 2 + heave_rate ** 2) * shape(omega)

    total = integrate.quad(shape, 0.0, math.inf, limit=400)[0]
    kept = integrate.quad(followed, 0.0, math.inf, limit=400)[0]
    return sigma_w_mps * math.sqrt(kept / total)


def _positive_moments(mu: float, sd: float) -> tuple[float, float]:
    """E[v; v > 0] and E[v^2; v > 0] of v ~ N(mu, sd^2)."""
    z = mu / sd
    first = sd * norm.pdf(z) + mu * norm.cdf(z)
    second = (mu * mu + sd * sd) * norm.cdf(z) + mu * sd * norm.pdf(z)
    return first, second


def contact_sink_cdf(v_mps: float, mean_descent_mps: float, sd_mps: float) -> float:
    """P(contact sink <= ``v_mps``) for a descent rate N(mean, sd) weighted by the crossing rate (module docstring)."""
    mu, s = mean_descent_mps, sd_mps
    if v_mps <= 0.0:
        return 0.0
    first, _ = _positive_moments(mu, s)
    a, b = -mu / s, (v_mps - mu) / s
    part = mu * (norm.cdf(b) - norm.cdf(a)) + s * (norm.pdf(a) - norm.pdf(b))  # E[v; 0 < v <= v_mps]
    return part / first


def contact_sink(mean_descent_mps: float, sd_mps: float, percentile: float = 95.0) -> tuple[float, float]:
    """(mean, ``percentile``-th percentile) of the sink (m/s) the wheels touch with, for a descent rate scattered
    as N(``mean_descent_mps``, ``sd_mps``) near the ground (Rice's crossing-rate weighting, module docstring)."""
    if not sd_mps > 0.0:
        raise ValueError(f"sd {sd_mps!r}: expected > 0 m/s")
    first, second = _positive_moments(mean_descent_mps, sd_mps)
    target = percentile / 100.0
    high = abs(mean_descent_mps) + 12.0 * sd_mps
    p = optimize.brentq(lambda v: contact_sink_cdf(v, mean_descent_mps, sd_mps) - target, 0.0, high, xtol=1e-9)
    return float(second / first), float(p)


def largest_climb_rate_sd(mean_descent_mps: float, max_mean_mps: float, max_p95_mps: float) -> float:
    """The largest climb-rate standard deviation (m/s) whose contact sink (:func:`contact_sink`) has a mean within
    ``max_mean_mps`` and a 95th percentile within ``max_p95_mps`` at the mean descent ``mean_descent_mps``
    (0 when even a steady descent misses)."""
    def worst_margin(sd: float) -> float:
        mean, p95 = contact_sink(mean_descent_mps, sd)
        return max(mean - max_mean_mps, p95 - max_p95_mps)

    low, high = 1e-4, 5.0
    if worst_margin(low) > 0.0:
        return 0.0
    return float(optimize.brentq(worst_margin, low, high, xtol=1e-6))
