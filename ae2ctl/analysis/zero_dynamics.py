"""Zero dynamics of the NDI design (appendix of thesis chapter 3).

With the outputs u, p, q, r, phi, theta, psi held at their trim values by the inputs, the
remaining states v and w evolve by (3.33-3.34):

    v_dot = p w - r u + g sin(phi) cos(theta) + Ya/m
    w_dot = q u - p v + g cos(phi) cos(theta) + Za/m

where the surfaces are those that keep p_dot = q_dot = r_dot = 0 (3.35: U_a = g_r^-1 (-f_r)).
A_vw is the Jacobian of (v_dot, w_dot) with respect to (v, w) at trim, by central differences.
"""

from __future__ import annotations

import math

import numpy as np

from ..airframe.model import AircraftModel
from .trim import SEA_LEVEL_DENSITY, STANDARD_GRAVITY, Trim, trim_model


def _vw_dot(model: AircraftModel, trim: Trim, v: float, w: float) -> np.ndarray:
    u, theta, g, rho, m = trim.airspeed_mps * math.cos(trim.alpha), trim.theta, trim.gravity_mps2, \
        trim.density_kgpm3, model.inertia.mass_kg
    Vt = math.sqrt(u * u + v * v + w * w)
    alpha, beta = math.atan2(w, u), math.asin(v / Vt)
    _, Mt = model.thrust(trim.throttle)  # throttle held at trim, as in the thesis (U_a only, 3.35)
    # surfaces that null the three moments (p = q = r = 0, so f_r is the moments themselves)
    base = model.aero(Vt, alpha, beta, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, rho)
    G = np.array([base.dL, base.dM, base.dN])
    rhs = -np.array([base.L0, base.M0 + Mt, base.N0])
    de, da, dr = np.linalg.solve(G, rhs)
    a = model.aero(Vt, alpha, beta, 0.0, 0.0, 0.0, de, da, dr, rho)
    return np.array([a.Y / m,                          # (3.33) with p = r = 0, phi = 0
                     g * math.cos(theta) + a.Z / m])   # (3.34) with p = q = 0, phi = 0


def zero_dynamics(model: AircraftModel, airspeed_mps: float, density_kgpm3: float = SEA_LEVEL_DENSITY,
                  gravity_mps2: float = STANDARD_GRAVITY):
    """(A_vw, eigenvalues) at the level trim of ``airspeed_mps``."""
    trim = trim_model(model, airspeed_mps, 100.0, density_kgpm3, gravity_mps2)
    v0, w0 = 0.0, airspeed_mps * math.sin(trim.alpha)
    A = np.zeros((2, 2))
    for j, (dv, dw) in enumerate(((1e-4, 0.0), (0.0, 1e-4))):
        plus = _vw_dot(model, trim, v0 + dv, w0 + dw)
        minus = _vw_dot(model, trim, v0 - dv, w0 - dw)
        A[:, j] = (plus - minus) / (2e-4)
    return A, np.linalg.eigvals(A)


THESIS_EIGENVALUES = {15.0: (-0.5397, -0.0111), 20.0: (-0.3148, -0.0125), 25.0: (-0.0128, -0.0011)}
