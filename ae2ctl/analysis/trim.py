"""Trimmed flight of an :class:`~ae2ctl.airframe.model.AircraftModel` (thesis section 2.5).

The model trim solves the longitudinal balance in body axes for wings-level flight at a
flight-path angle gamma (Table 2.5 is gamma = 0): unknowns alpha, elevator and throttle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..airframe.model import AircraftModel
from ..core.errors import NoTrimError, UserError
from ..core.types import InitialState, Inputs
from ..sim.fdm import Fdm, jsbsim, quiet_stdout
from ..core.units import DEG, LBF_TO_N, M_TO_FT, SLUG_TO_KG, SLUGFT3_TO_KGM3

STANDARD_GRAVITY = 9.81  # thesis value (section 2.5)
SEA_LEVEL_DENSITY = 1.225  # thesis value, kg/m^3


@dataclass(frozen=True)
class Trim:
    """A trimmed flight condition, SI (angles rad). :meth:`as_json` gives the CLI's units."""

    airspeed_mps: float
    altitude_m: float
    density_kgpm3: float
    gravity_mps2: float
    alpha: float
    theta: float
    throttle: float
    elevator: float
    gamma: float = 0.0
    beta: float = 0.0
    aileron: float = 0.0
    rudder: float = 0.0

    def as_json(self) -> dict[str, float]:
        """The trim with unit-suffixed keys (the `ae2ctl trim --json` schema)."""
        return {
            "airspeed_mps": self.airspeed_mps,
            "gravity_mps2": self.gravity_mps2,
            "altitude_m": self.altitude_m,
            "density_kgpm3": self.density_kgpm3,
            "alpha_deg": math.degrees(self.alpha),
            "beta_deg": math.degrees(self.beta),
            "theta_deg": math.degrees(self.theta),
            "throttle": self.throttle,
            "elevator_deg": math.degrees(self.elevator),
            "aileron_deg": math.degrees(self.aileron),
            "rudder_deg": math.degrees(self.rudder),
        }


def _residual(model: AircraftModel, V: float, rho: float, g: float, gamma: float,
              alpha: float, de: float, throttle: float) -> np.ndarray:
    m = model.inertia.mass_kg
    theta = alpha + gamma
    T, Mt = model.thrust(throttle)
    aero = model.aero(V, alpha, 0.0, 0.0, 0.0, 0.0, de, 0.0, 0.0, rho, T)
    weight = m * g
    # body-axis force and moment balance, eq. 2.1-2.6 with all rates zero
    return np.array([
        (aero.X + T - weight * math.sin(theta)) / weight,
        (aero.Z + weight * math.cos(theta)) / weight,
        (aero.M + Mt) / (weight * model.chord_m),
    ])


def trim_model(model: AircraftModel, airspeed_mps: float, altitude_m: float = 100.0,
               density_kgpm3: float = SEA_LEVEL_DENSITY, gravity_mps2: float = STANDARD_GRAVITY,
               gamma_rad: float = 0.0) -> Trim:
    """Trim the model in steady wings-level flight; :class:`NoTrimError` where there is none."""
    if not (math.isfinite(airspeed_mps) and airspeed_mps > 0):
        raise UserError(f"airspeed {airspeed_mps} m/s: expected a positive number")
    V, rho, g = airspeed_mps, density_kgpm3, gravity_mps2
    from scipy.optimize import fsolve  # here, not at the top: `ae2ctl land` never needs it (0.3 s of import)

    best = None
    for alpha0 in (3.0, 8.0, 14.0, 0.0):
        x0 = np.array([math.radians(alpha0), math.radians(-3.0), 0.4])
        x, _info, ier, _msg = fsolve(lambda x: _residual(model, V, rho, g, gamma_rad, *x), x0,
                                     full_output=True, xtol=1e-13)
        err = float(np.max(np.abs(_residual(model, V, rho, g, gamma_rad, *x))))
        if ier == 1 and err < 1e-9 and model.alpha_range_rad[0] <= x[0] <= model.alpha_range_rad[1]:
            best = x
            break
    where = f"at {V:g} m/s, density {rho:g} kg/m^3"
    if best is None:
        raise NoTrimError(f"no trim {where}: no level-flight balance within alpha "
                          f"{math.degrees(model.alpha_range_rad[0]):g}..{math.degrees(model.alpha_range_rad[1]):g} deg "
                          f"(below stall speed?)")
    alpha, de, throttle = (float(v) for v in best)
    lo, hi = model.limits.elevator_rad
    if not lo <= de <= hi:
        raise NoTrimError(f"no trim {where}: needs elevator {math.degrees(de):.2f} deg, beyond "
                          f"{math.degrees(lo):g}..{math.degrees(hi):g} deg")
    if not 0.0 <= throttle <= 1.0:
        raise NoTrimError(f"no trim {where}: needs throttle {throttle:.3f}, beyond 0..1")
    return Trim(V, altitude_m, rho, g, alpha, alpha + gamma_rad, throttle, de, gamma=gamma_rad)


def level_throttle(model: AircraftModel, airspeed_mps: float, density_kgpm3: float = SEA_LEVEL_DENSITY,
                   gravity_mps2: float = STANDARD_GRAVITY, gamma_rad: float = 0.0) -> float:
    """Throttle of the model's steady wings-level flight at ``airspeed_mps`` and flight-path angle ``gamma_rad``.

    A Newton solve of :func:`trim_model`'s balance (no scipy import: a landing plans with it); it may
    be outside 0..1 (a descent steeper than idle allows is negative): the caller judges.
    """
    V, rho, g = airspeed_mps, density_kgpm3, gravity_mps2
    x, converged = _newton(lambda x: _residual(model, V, rho, g, gamma_rad, *x),
                           np.array([math.radians(4.0), math.radians(-3.0), 0.4]), tol=1e-12)
    if not converged:
        raise NoTrimError(f"no steady flight at {V:g} m/s, flight-path angle {math.degrees(gamma_rad):g} deg")
    return float(x[2])


def trim_airspeed_for_alpha(model: AircraftModel, alpha_rad: float, density_kgpm3: float = SEA_LEVEL_DENSITY,
                            gravity_mps2: float = STANDARD_GRAVITY) -> float:
    """Level-flight trim airspeed at which the airplane flies at angle of attack ``alpha_rad``.

    Used by landing guidance (thesis section 4.2.2): in the flare pitch ~ alpha, so the
    touchdown speed is the trim speed for the touchdown pitch angle.
    """
    m, rho, g = model.inertia.mass_kg, density_kgpm3, gravity_mps2

    def residual(x: np.ndarray) -> np.ndarray:
        V, de, throttle = x
        T, Mt = model.thrust(throttle)
        aero = model.aero(V, alpha_rad, 0.0, 0.0, 0.0, 0.0, de, 0.0, 0.0, rho, T)
        w = m * g
        return np.array([(aero.X + T - w * math.sin(alpha_rad)) / w, (aero.Z + w * math.cos(alpha_rad)) / w,
                         (aero.M + Mt) / (w * model.chord_m)])

    stall = getattr(model, "stall_speed_mps", None)  # an identified model knows its stall; the AE-2 starts at 18 m/s
    x, converged = _newton(residual, np.array([1.2 * stall if stall else 18.0, math.radians(-5.0), 0.3]))
    if not converged or np.max(np.abs(residual(x))) > 1e-8 or x[0] <= 0:
        raise NoTrimError(f"no level trim at alpha {math.degrees(alpha_rad):g} deg (Newton did not converge)")
    return float(x[0])


def _newton(residual, x0: np.ndarray, tol: float = 1e-13, max_iterations: int = 50) -> tuple[np.ndarray, bool]:
    """Newton's method with a central-difference Jacobian, for the small smooth balances of a trim.

    Used where importing scipy.optimize (0.3-0.4 s) would cost more than the solve: the landing's
    touchdown-speed trim runs on every `ae2ctl land`. Converged when every residual is below ``tol``.
    """
    x = np.array(x0, dtype=float)
    for _ in range(max_iterations):
        r = residual(x)
        if not np.all(np.isfinite(r)):
            return x, False
        if np.max(np.abs(r)) < tol:
            return x, True
        jacobian = np.empty((r.size, x.size))
        for j in range(x.size):
            h = 1e-6 * max(1.0, abs(x[j]))
            step = np.zeros_like(x)
            step[j] = h
            jacobian[:, j] = (residual(x + step) - residual(x - step)) / (2.0 * h)
        try:
            x = x - np.linalg.solve(jacobian, r)
        except np.linalg.LinAlgError:
            return x, False
    return x, bool(np.max(np.abs(residual(x))) < tol)


def _set_density(fdm: Fdm, altitude_m: float, density_kgpm3: float) -> None:
    """Offset JSBSim's standard-atmosphere temperature so that the density at altitude is ``density_kgpm3``."""
    def density_at(delta_T_R: float) -> float:
        fdm.delta_T_R = delta_T_R
        fdm.initialize(InitialState(x=0.0, h=altitude_m, Vt=20.0), Inputs())
        return fdm["atmosphere/rho-slugs_ft3"] * SLUGFT3_TO_KGM3

    d0, r0 = 0.0, density_at(0.0)
    d1 = d0 + (r0 / density_kgpm3 - 1.0) * 518.67  # rho ~ 1/T: first guess
    r1 = density_at(d1)
    for _ in range(20):
        if abs(r1 - density_kgpm3) < 1e-12 * density_kgpm3 or r1 == r0:
            break
        d0, r0, d1 = d1, r1, d1 + (density_kgpm3 - r1) * (d1 - d0) / (r1 - r0)
        r1 = density_at(d1)
    if abs(r1 - density_kgpm3) > 1e-9 * density_kgpm3:
        raise UserError(f"density {density_kgpm3} kg/m^3 cannot be reached at {altitude_m} m in JSBSim's atmosphere")


def _trim_with_steady_engines(fdm: Fdm, airspeed_mps: float, altitude_m: float, gamma_rad: float) -> bool:
    """A longitudinal trim of a stock aircraft on JSBSim's own accelerations, the engines restarted at each try.

    JSBSim's trim first tries the throttle's ends; at idle and a low airspeed a piston engine falls below its idle
    rpm and stops, and the trim calls udot untrimmable (the pa28 below 45 m/s). Here Newton's method moves alpha,
    the elevator command and the throttle; each evaluation is JSBSim's ``run_ic`` with the engines running at
    their steady state (``get_steady_state``), and the residual its udot, wdot (over g) and qdot. Leaves the FDM
    at the trim (as JSBSim's trim does); False when Newton does not converge within the controls' ranges.
    """
    ex = fdm.exec
    h_ft, v_fps = altitude_m * M_TO_FT, airspeed_mps * M_TO_FT

    def residual(x: np.ndarray) -> np.ndarray:
        alpha, elevator, throttle = float(x[0]), float(x[1]), float(x[2])
        ex["ic/h-agl-ft"], ex["ic/vt-fps"] = h_ft, v_fps
        ex["ic/alpha-rad"], ex["ic/beta-rad"], ex["ic/theta-rad"] = alpha, 0.0, alpha + gamma_rad
        ex["ic/p-rad_sec"] = ex["ic/q-rad_sec"] = ex["ic/r-rad_sec"] = 0.0
        ex["fcs/elevator-cmd-norm"] = elevator
        for i in range(max(1, fdm.engines)):
            ex[f"fcs/throttle-cmd-norm[{i}]"] = throttle
        ex.run_ic()
        if ex["propulsion/engine/set-running"] < 0.5:  # stopped at a low throttle: started again
            fdm.start_engines()
            ex.run_ic()
        ex.get_propulsion().get_steady_state()
        ex.run_ic()
        g = STANDARD_GRAVITY * M_TO_FT  # the accelerations' scale (ft/s^2): their size against the weight
        return np.array([ex["accelerations/udot-ft_sec2"] / g, ex["accelerations/wdot-ft_sec2"] / g,
                         ex["accelerations/qdot-rad_sec2"]])

    fdm["fcs/pitch-trim-cmd-norm"] = 0.0
    lo, hi = np.array([-0.1, -1.0, 0.0]), np.array([0.4, 1.0, 1.0])
    steps = np.array([1e-3, 1e-3, 1e-3])  # the engine's steady state is iterated: finite differences need room
    for start in ((0.05, 0.0, 0.5), (0.12, -0.3, 0.7), (0.0, 0.2, 0.3)):
        x = np.array(start)
        r = residual(x)
        for _ in range(40):
            if np.max(np.abs(r)) < 1e-6:
                residual(x)  # leave the FDM at the trim
                return True
            jacobian = np.column_stack([(residual(x + np.eye(3)[j] * steps[j]) - r) / steps[j] for j in range(3)])
            try:
                dx = np.linalg.solve(jacobian, -r)
            except np.linalg.LinAlgError:
                break
            scale = 1.0
            for _ in range(8):  # halve the step until the residual falls
                trial = np.clip(x + scale * dx, lo, hi)
                r_trial = residual(trial)
                if np.max(np.abs(r_trial)) < np.max(np.abs(r)):
                    break
                scale *= 0.5
            x, r = trial, r_trial
    return False


def trim_jsbsim(fdm: Fdm, airspeed_mps: float, altitude_m: float = 100.0,
                density_kgpm3: float | None = None, gamma_rad: float = 0.0) -> Trim:
    """Trim the FDM with JSBSim's own trim (longitudinal) in JSBSim's atmosphere.

    With ``density_kgpm3`` the atmosphere's temperature is offset (``atmosphere/delta-T``)
    so that the density at ``altitude_m`` is the one asked for. ``gravity_mps2`` of the
    result is the specific force the trimmed airplane holds up (JSBSim's gravity less the
    centrifugal part of the Earth's rotation), so that a model trim with the same density
    and gravity is the like-for-like comparison.
    """
    if not (math.isfinite(airspeed_mps) and airspeed_mps > 0):
        raise UserError(f"airspeed {airspeed_mps} m/s: expected a positive number")
    fdm.delta_T_R = 0.0
    if density_kgpm3 is not None:
        _set_density(fdm, altitude_m, density_kgpm3)
    fdm.initialize(InitialState(x=0.0, h=altitude_m, Vt=airspeed_mps, alpha=math.radians(3.0),
                                theta=math.radians(3.0) + gamma_rad), Inputs(throttle=0.4))
    fdm["fcs/pitch-trim-cmd-norm"] = 0.0
    with quiet_stdout():  # JSBSim explains a failed trim on stdout; ours is the one-line error below
        ok = jsbsim.FGTrim(fdm.exec, jsbsim.TrimMode.LONGITUDINAL).do_trim()
    where = f"at {airspeed_mps:g} m/s, {altitude_m:g} m in JSBSim's atmosphere"
    if ok is False and fdm.standard_controls:
        ok = _trim_with_steady_engines(fdm, airspeed_mps, altitude_m, gamma_rad)
    if ok is False:
        raise NoTrimError(f"no trim {where}: JSBSim's trim did not converge (below stall speed or beyond full throttle?)")
    throttle = fdm["fcs/throttle-cmd-norm"]
    elevator = fdm["fcs/elevator-pos-deg"] * DEG
    alpha, theta = fdm["aero/alpha-rad"], fdm["attitude/theta-rad"]
    if not 0.0 <= throttle <= 1.0:
        raise NoTrimError(f"no trim {where}: needs throttle {throttle:.3f}, beyond 0..1")
    weight_N = math.sqrt(sum(fdm[f"forces/fb{a}-total-lbs"] ** 2 for a in "xyz")) * LBF_TO_N
    mass_kg = fdm["inertia/mass-slugs"] * SLUG_TO_KG
    rho = fdm["atmosphere/rho-slugs_ft3"] * SLUGFT3_TO_KGM3
    fdm["fcs/pitch-trim-cmd-norm"] = 0.0  # the trim is handed back as an elevator PWM command instead
    return Trim(airspeed_mps, altitude_m, rho, weight_N / mass_kg, alpha, theta, throttle, elevator,
                gamma=theta - alpha)
