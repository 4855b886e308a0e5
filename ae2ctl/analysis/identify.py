"""The on-board model of an aircraft ae2ctl has no data file for, identified from JSBSim itself.

Nothing about a stock airplane is typed in: everything below is read from, or measured on, the loaded FDM.

- Geometry, mass, inertia (point masses included) and the CG: JSBSim's ``metrics/*`` and ``inertia/*``.
- Surfaces: each standard command ``fcs/{elevator,aileron,rudder}-cmd-norm`` at -1, -0.5, 0, 0.5, 1 and the
  deflection JSBSim's FCS makes of it (``fcs/elevator-pos-rad``, ``fcs/left-aileron-pos-rad``,
  ``fcs/rudder-pos-rad``): the limits, and the map from a wanted deflection back to a command.
- Stall: the lift coefficient over alpha -5..30 deg (``run_ic``, no integration); CL_max is its first peak and
  the wing's stall speed ``sqrt(2 m g / (rho S CL_max))`` at sea level. The elevator may not reach it: the
  highest alpha that 90 % of the nose-up deflection holds at idle (the fitted Cm) gives a second speed; the
  stall speed the landing is planned from is the higher of the two.
- Aerodynamics: ``N_SAMPLES`` states drawn at random (seeded) over alpha -5 deg .. 1 deg below the stall,
  sideslip +-15 deg, the non-dimensional rates, 1.0-2.2 times the stall speed and every command's range, each
  set with ``run_ic`` (about 15 us here) and JSBSim's aerodynamic forces and moments about the CG read back;
  the six coefficients are fitted by least squares on the features of :data:`FEATURES` (linear in the
  deflections, so that the NDI can invert them exactly, eq. 3.24; the normal force's alpha dependence a linear
  spline with a knot every degree, :func:`~ae2ctl.airframe.identified.features_of`). A fit that leaves more than
  ``MAX_RELATIVE_RESIDUAL`` of a coefficient's spread unexplained, or finds no control power, is refused.
  The propeller turns while sampling: its rpm is set by JSBSim's steady state at each of
  :data:`THROTTLE_LEVELS` at the approach speed and held over a sixth of the samples (``run_ic`` recomputes its
  thrust and slipstream at each state), so that a slipstream term (the c172p's elevator works in
  ``aero/function/qbar-induced-psf``: at full power it is 2.3 times as effective as at idle) is fitted
  through the thrust coefficient's features.
- Thrust: JSBSim's own trim (engines at their steady state) in level flight and in a 3 deg descent at the
  approach speed gives two (throttle, thrust) points: thrust = idle + throttle (max - idle); the propulsion's
  pitching moment at the level trim gives the thrust line's offset; a throttle step from the level trim gives
  the thrust's time constant (63 % of the step).

The result is a plain dictionary (JSON), cached under the JSBSim root's ``.cache/identified/`` (or
``$AE2CTL_CACHE``) with the SHA-256 of the aircraft's XML files and of this module: an edited XML, or another
identification, is identified again.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from ..airframe.identified import FEATURES, SURFACES, IdentifiedAircraft, alpha_hats, features_of
from ..airframe.model import AircraftModel, load_model
from ..core.errors import UserError
from ..core.units import FT_TO_M, LBF_TO_N, LBFFT_TO_NM, SLUG_TO_KG

IDENTIFICATION_VERSION = 7
N_SAMPLES = 1500
# rms residual / rms of the coefficient about its mean, beyond which a fit is refused: the moments and the lift
# are what the NDI inverts; the axial force (drag and thrust's reaction) only feeds the speed loop
MAX_RELATIVE_RESIDUAL = {"CX": 0.5, "CY": 0.25, "CZ": 0.25, "Cl": 0.25, "Cm": 0.25, "Cn": 0.25}
SLUGFT2_TO_KGM2 = SLUG_TO_KG * FT_TO_M * FT_TO_M
POSITION_PROPERTIES = ("fcs/elevator-pos-rad", "fcs/left-aileron-pos-rad", "fcs/rudder-pos-rad")
COMMAND_POINTS = (-1.0, -0.5, 0.0, 0.5, 1.0)

THROTTLE_LEVELS = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)  # the propeller's rpm is set at each, then held over its samples


def feature_columns(names: tuple[str, ...], a, b, ph, qh, rh, de, da, dr, T, adh) -> np.ndarray:
    """The feature matrix (samples x features) of ``names`` at arrays of states (``a@K``: the alpha spline's hat at
    K deg, :func:`~ae2ctl.airframe.identified.alpha_hats`)."""
    one = np.ones_like(a)
    table = {"1": one, "a": a, "a2": a * a, "a3": a * a * a, "b": b, "b2": b * b, "ab": a * b, "ph": ph, "qh": qh,
             "rh": rh, "de": de, "da": da, "dr": dr, "T": T, "deT": de * T, "drT": dr * T, "adh": adh}
    knots = [int(n[2:]) for n in names if n.startswith("a@")]
    if knots:
        table.update({f"a@{k}": column for k, column in zip(knots, alpha_hats(a, knots).T)})
    return np.column_stack([table[n] for n in names])


def cache_path(source, root: Path) -> Path:
    """Where the identified model of ``source`` (an :class:`~ae2ctl.airframe.catalog.AircraftSource`) is cached."""
    import hashlib

    folder = Path(os.environ.get("AE2CTL_CACHE", root / ".cache")) / "identified"
    code = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:8]  # a changed identification: identified again
    return folder / f"{source.name}-{source.digest()[:16]}-{code}.json"


def identified_data(fdm) -> dict:
    """The identified model of the FDM's aircraft: from the cache when its XML is unchanged, else identified now,
    in a child process (``python -m ae2ctl.analysis.identify NAME``).

    Some stock aircraft make JSBSim abort the process (an uncaught C++ exception: the fokker50 asks for a
    FlightGear property, ``/controls/engines/engine/throttle``); in a child, that ends as a one-line error
    naming the aircraft and what JSBSim said, before any flight, and the caller's process lives on.
    """
    import subprocess
    import sys

    path = cache_path(fdm.source, fdm.root)
    if path.is_file():
        try:
            cached = json.loads(path.read_text())
        except (OSError, ValueError):
            cached = None
        if _complete(cached, fdm.source):
            return cached  # else (broken, emptied, of another version) identified again and rewritten
    env = dict(os.environ, AE2CTL_ROOT=str(fdm.root), JSBSIM_DEBUG="0")
    try:
        done = subprocess.run([sys.executable, "-m", "ae2ctl.analysis.identify", fdm.aircraft], capture_output=True,
                              text=True, timeout=600, env=env)
    except subprocess.TimeoutExpired:
        raise UserError(f"aircraft {fdm.aircraft!r}: identifying its on-board model took over 600 s") from None
    said = [line.strip() for line in done.stderr.splitlines() if line.strip()]
    if done.returncode != 0:
        ours = [line for line in said if line.startswith("ae2ctl: error: ")]
        if ours:
            raise UserError(ours[-1].removeprefix("ae2ctl: error: "))
        how = f"signal {-done.returncode}" if done.returncode < 0 else f"exit status {done.returncode}"
        raise UserError(f"aircraft {fdm.aircraft!r}: JSBSim ended the process while its on-board model was "
                        f"identified ({how}" + (f": {' '.join(said[-1].split())[:200]}" if said else "") +
                        "): this aircraft cannot be flown by ae2ctl")
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    return json.loads(lines[-1])


CACHED_KEYS = ("version", "aircraft", "digest", "wing_area_m2", "span_m", "chord_m", "mass_kg", "Ixx_kgm2", "Iyy_kgm2",
               "Izz_kgm2", "Ixz_kgm2", "surface_maps_rad", "command_points", "stall_speed_mps", "alpha_stall_rad",
               "alpha_range_rad", "coefficients", "idle_thrust_N", "max_thrust_N", "thrust_offset_above_cg_m",
               "thrust_lag_s", "wheels_from_cg_m", "ground_effect")


def _complete(data: object, source) -> bool:
    """True when a cache file's content is a whole identification of this version, of ``source`` as it is now."""
    return (isinstance(data, dict) and all(k in data for k in CACHED_KEYS)
            and data["version"] == IDENTIFICATION_VERSION and data["digest"] == source.digest())


def _write_cache(path: Path, data: dict) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp-{os.getpid()}")
        tmp.write_text(json.dumps(data, indent=1))
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only root: identified again next time (about a second)


def _read(ex, name: str) -> float:
    return ex.get_property_value(name)


def _set_state(ex, V_mps: float, alpha: float, beta: float, p: float, q: float, r: float, h_m: float) -> None:
    ex["ic/h-agl-ft"] = h_m / FT_TO_M
    ex["ic/vt-fps"] = V_mps / FT_TO_M
    ex["ic/alpha-rad"] = alpha
    ex["ic/beta-rad"] = beta
    ex["ic/theta-rad"] = alpha
    ex["ic/phi-rad"] = 0.0
    ex["ic/p-rad_sec"], ex["ic/q-rad_sec"], ex["ic/r-rad_sec"] = p, q, r


def identify(fdm) -> dict:
    """Identify the on-board model of ``fdm``'s aircraft (see the module docstring); UserError when it cannot."""
    name = fdm.aircraft
    ex = fdm.exec
    fdm.initialize_for_identification()
    S = _read(ex, "metrics/Sw-sqft") * FT_TO_M ** 2
    b = _read(ex, "metrics/bw-ft") * FT_TO_M
    c = _read(ex, "metrics/cbarw-ft") * FT_TO_M
    if not (S > 0 and b > 0 and c > 0):
        raise UserError(f"aircraft {name!r}: its <metrics> give wing area {S:g} m^2, span {b:g} m, chord {c:g} m: "
                        f"the model needs all three positive")
    mass = _read(ex, "inertia/mass-slugs") * SLUG_TO_KG
    inertia = {k: _read(ex, f"inertia/{k.lower()}-slugs_ft2") * SLUGFT2_TO_KGM2 for k in ("Ixx", "Iyy", "Izz", "Ixz")}
    inertia["Ixz"] = -inertia["Ixz"]  # JSBSim's element is -integral(x z dm) (see generate.py)
    cg_m = [_read(ex, f"inertia/cg-{axis}-in") * FT_TO_M / 12.0 for axis in "xyz"]
    g = 9.80665
    rho0 = 1.225

    # surfaces: command -> deflection
    maps = []
    h_id = 1000.0
    _set_state(ex, 30.0, 0.05, 0.0, 0.0, 0.0, 0.0, h_id)
    for surface, position in zip(SURFACES, POSITION_PROPERTIES):
        values = []
        for cmd in COMMAND_POINTS:
            ex[f"fcs/{surface}-cmd-norm"] = cmd
            ex.run_ic()
            values.append(_read(ex, position))
        ex[f"fcs/{surface}-cmd-norm"] = 0.0
        if not all(math.isfinite(v) for v in values) or max(values) - min(values) < math.radians(1.0):
            raise UserError(f"aircraft {name!r}: fcs/{surface}-cmd-norm moves {position} by less than 1 deg over "
                            f"-1..1: the autopilot flies through JSBSim's standard commands and needs each surface")
        steps = np.diff(values)
        if not (np.all(steps >= 0) or np.all(steps <= 0)):
            raise UserError(f"aircraft {name!r}: {position} is not monotonic in fcs/{surface}-cmd-norm "
                            f"({', '.join(f'{v:.3f}' for v in values)} rad at {COMMAND_POINTS}): its FCS shapes "
                            f"the command (rate limits, a fly-by-wire law) and the map cannot be inverted")
        maps.append(values)
    ex.run_ic()

    def coefficients_at(V, alpha, beta, p, q, r, cmds, h_m=h_id):
        _set_state(ex, V, alpha, beta, p, q, r, h_m)
        for surface, cmd in zip(SURFACES, cmds):
            ex[f"fcs/{surface}-cmd-norm"] = cmd
        ex.run_ic()
        qS = _read(ex, "aero/qbar-psf") * _read(ex, "metrics/Sw-sqft") * LBF_TO_N
        forces = [_read(ex, f"forces/fb{k}-aero-lbs") * LBF_TO_N / qS for k in "xyz"]
        moments = [_read(ex, f"moments/{k}-aero-lbsft") * LBFFT_TO_NM / qS for k in "lmn"]
        positions = [_read(ex, pp) for pp in POSITION_PROPERTIES]
        state = (_read(ex, "aero/alpha-rad"), _read(ex, "aero/beta-rad"), _read(ex, "velocities/vt-fps") * FT_TO_M)
        Tc = _read(ex, "forces/fbx-prop-lbs") * LBF_TO_N / qS
        adh = _read(ex, "aero/alphadot-rad_sec") * c / (2.0 * state[2])
        return forces, [moments[0] / b, moments[1] / c, moments[2] / b], positions, state, Tc, adh

    # stall: the first peak of CL over alpha
    alphas = np.radians(np.arange(-5.0, 30.01, 0.5))
    cl = []
    for a in alphas:
        (fx, _fy, fz), _m, _pos, _st, _tc, _adh = coefficients_at(40.0, float(a), 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0))
        cl.append(-fz * math.cos(a) + fx * math.sin(a))
    cl = np.array(cl)
    peak = next((i for i in range(1, len(cl) - 1) if cl[i] >= cl[i + 1] and cl[i] > 0.3), int(np.argmax(cl)))
    cl_max, alpha_stall = float(cl[peak]), float(alphas[peak])
    if not (math.isfinite(cl_max) and cl_max > 0.3):
        raise UserError(f"aircraft {name!r}: its lift coefficient never exceeds 0.3 over alpha -5..30 deg "
                        f"(CL_max {cl_max:.2f}): no wing ae2ctl can land with")
    v_stall = math.sqrt(2.0 * mass * g / (rho0 * S * cl_max))

    fdm.start_engines()

    # the aerodynamic samples
    rng = np.random.default_rng(20261214)
    n = N_SAMPLES
    alpha_hi = alpha_stall - math.radians(1.0)
    A = rng.uniform(math.radians(-5.0), alpha_hi, n)
    B = rng.uniform(math.radians(-15.0), math.radians(15.0), n)  # a decrab slips ~11 deg, a held bank more
    V = rng.uniform(1.0, 2.2, n) * v_stall
    PH, QH, RH = rng.uniform(-0.05, 0.05, n), rng.uniform(-0.02, 0.02, n), rng.uniform(-0.05, 0.05, n)
    CMD = rng.uniform(-1.0, 1.0, (n, 3))
    rows = []
    per_level = -(-n // len(THROTTLE_LEVELS))
    for k in range(n):
        if k % per_level == 0:  # the propeller's rpm at this throttle, at the approach speed
            throttle = THROTTLE_LEVELS[k // per_level]
            for i in range(max(1, fdm.engines)):
                ex[f"fcs/throttle-cmd-norm[{i}]"] = throttle
            _set_state(ex, 1.3 * v_stall, 0.05, 0.0, 0.0, 0.0, 0.0, h_id)
            ex.run_ic()
            ex.get_propulsion().get_steady_state()
        p, q, r = PH[k] * 2 * V[k] / b, QH[k] * 2 * V[k] / c, RH[k] * 2 * V[k] / b
        forces, moments, positions, (a_read, b_read, v_read), Tc, adh = coefficients_at(V[k], A[k], B[k], p, q, r,
                                                                                      CMD[k])
        rows.append((a_read, b_read, PH[k], QH[k], RH[k], *positions, Tc, adh, *forces, *moments))
    ex.run_ic()
    data = np.array(rows)
    if not np.all(np.isfinite(data)):
        raise UserError(f"aircraft {name!r}: JSBSim's aerodynamics gave non-finite forces over the sampled states "
                        f"(alpha -5..{math.degrees(alpha_hi):.0f} deg): the model cannot be identified")
    a, bb, ph, qh, rh, de, da, dr, Tc, adh = (data[:, i] for i in range(10))
    targets = dict(zip(("CX", "CY", "CZ", "Cl", "Cm", "Cn"), (data[:, 10 + i] for i in range(6))))
    fits, quality = {}, {}
    for coefficient in FEATURES:
        names = features_of(coefficient, float(a.max()))
        X = feature_columns(names, a, bb, ph, qh, rh, de, da, dr, Tc, adh)
        y = targets[coefficient]
        theta, *_ = np.linalg.lstsq(X, y, rcond=None)
        spread = float(np.std(y))
        residual = float(np.sqrt(np.mean((X @ theta - y) ** 2)))
        relative = residual / spread if spread > 0 else 0.0
        limit = MAX_RELATIVE_RESIDUAL[coefficient]
        if not np.all(np.isfinite(theta)) or relative > limit:
            raise UserError(f"aircraft {name!r}: the identified {coefficient} leaves {relative:.0%} of JSBSim's "
                            f"spread unexplained (limit {limit:.0%}): its aerodynamics are not "
                            f"smooth enough below the stall for the on-board model")
        fits[coefficient] = dict(zip(names, (float(t) for t in theta)))
        quality[coefficient] = {"rms_residual": residual, "relative_residual": relative}
    # the elevator's reach: the highest alpha whose pitching moment 90 % of the nose-up deflection still balances
    # at idle (no slipstream); the J3Cub's +-8 deg elevator holds 4.6 deg, far below its wing's 15 deg stall
    cm = fits["Cm"]
    up = min(maps[0]) if cm["de"] < 0 else max(maps[0])
    grid = np.radians(np.arange(-5.0, math.degrees(alpha_hi) + 1e-9, 0.1))
    balance = cm["1"] + cm["a"] * grid + cm["a2"] * grid ** 2 + cm["a3"] * grid ** 3 + cm["de"] * 0.9 * up
    held = grid[balance >= 0.0] if cm["de"] * up > 0 else grid[balance <= 0.0]
    alpha_held = float(held.max()) if held.size else math.radians(-5.0)
    cz = fits["CZ"]
    one = np.array([alpha_held])
    zero = np.zeros(1)
    names = tuple(cz)
    cl_held = -float(feature_columns(names, one, zero, zero, zero, zero, np.array([0.9 * up]), zero, zero, zero,
                                     zero)[0] @ np.array([cz[n] for n in names])) * math.cos(alpha_held)
    if not cl_held > 0.2:
        raise UserError(f"aircraft {name!r}: its elevator cannot hold an angle of attack with lift (at most "
                        f"{math.degrees(alpha_held):.1f} deg, CL {cl_held:.2f}): no speed to land at")
    v_held = math.sqrt(2.0 * mass * g / (rho0 * S * cl_held))
    thrust = _identify_thrust(fdm, 1.3 * max(v_stall, v_held))  # at the approach speed (JSBSim's trims)
    wheels = [[c.location_m[0] - cg_m[0], c.location_m[1] - cg_m[1], c.location_m[2] - cg_m[2]]
              for c in _wheels(fdm)]
    on_wheels_m = max(0.0, -min((w[2] for w in wheels), default=0.0))  # the CG's height on its wheels, level
    ground_effect = _identify_ground_effect(name, coefficients_at, 1.3 * max(v_stall, v_held), b, on_wheels_m,
                                            h_id, min(alpha_hi, alpha_held))

    for coefficient, surface in (("Cm", "de"), ("Cl", "da"), ("Cn", "dr")):
        if abs(fits[coefficient][surface]) < 1e-4:
            raise UserError(f"aircraft {name!r}: no control power identified ({coefficient}_{surface} = "
                            f"{fits[coefficient][surface]:.2g} per rad)")

    return {
        "version": IDENTIFICATION_VERSION, "aircraft": name, "digest": fdm.source.digest(),
        "wing_area_m2": S, "span_m": b, "chord_m": c, "mass_kg": mass, **{f"{k}_kgm2": v for k, v in inertia.items()},
        "surface_maps_rad": dict(zip(SURFACES, maps)), "command_points": list(COMMAND_POINTS),
        "cl_max": cl_max, "alpha_stall_rad": alpha_stall, "wing_stall_speed_mps": v_stall,
        "elevator_limited_alpha_rad": alpha_held, "elevator_limited_speed_mps": v_held,
        "stall_speed_mps": max(v_stall, v_held),
        "alpha_range_rad": [math.radians(-5.0), min(alpha_hi, alpha_held)],
        "coefficients": fits, "fit_quality": quality, "samples": n, **thrust,
        "wheels_from_cg_m": wheels, "ground_effect": ground_effect,
    }


# heights of the wheels above the ground, over the span, at which the ground effect is measured (above the last
# one the wing is out of it)
GROUND_EFFECT_HEIGHTS_OVER_SPAN = (0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 1.5)


def _identify_ground_effect(name: str, coefficients_at, V_mps: float, span_m: float, on_wheels_m: float,
                            h_free_m: float, alpha_max_rad: float) -> dict:
    """The lift's and the drag's coefficients in ground effect (JSBSim's aircraft scale them by tables of the
    wing's height over the span, ``aero/function/kCLge``, ``kCDge``): the wind-axis coefficients with the wheels
    at each of :data:`GROUND_EFFECT_HEIGHTS_OVER_SPAN` times the span above the ground (the CG ``on_wheels_m``
    higher) less the same at ``h_free_m``, at the approach speed ``V_mps``, surfaces neutral, at five angles of
    attack from 0 to ``alpha_max_rad`` (increments, not factors: a factor on the lift is not defined where the lift
    is zero, and the drag's change, in its induced part, grows with alpha). Zero for an aircraft without ground
    effect."""
    alphas = [float(a) for a in np.linspace(0.0, max(alpha_max_rad, math.radians(2.0)), 5)]

    def lift_drag(h_m: float) -> np.ndarray:
        out = []
        for a in alphas:
            (fx, _fy, fz), *_rest = coefficients_at(V_mps, a, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0), h_m)
            ca, sa = math.cos(a), math.sin(a)
            out.append((fx * sa - fz * ca, -fx * ca - fz * sa))
        return np.array(out)

    free = lift_drag(h_free_m)
    heights = [on_wheels_m + k * span_m for k in GROUND_EFFECT_HEIGHTS_OVER_SPAN]
    increments = [lift_drag(h) - free for h in heights]
    lift = [[float(v) for v in d[:, 0]] for d in increments]
    drag = [[float(v) for v in d[:, 1]] for d in increments]
    if not all(math.isfinite(v) for row in lift + drag for v in row):
        raise UserError(f"aircraft {name!r}: JSBSim's aerodynamics gave non-finite forces near the ground "
                        f"({heights[0]:.1f}..{heights[-1]:.1f} m): its ground effect cannot be identified")
    return {"height_m": heights, "alpha_rad": alphas, "delta_CL": lift, "delta_CD": drag}


def _wheels(fdm):
    from ..sim.aircraft_xml import contact_list

    return [c for c in contact_list(fdm.source.xml_path) if c.is_wheel]


def trim_level(fdm, V_mps: float):
    """JSBSim's level trim at ``V_mps``, 300 m up; UserError naming the aircraft when there is none."""
    from .trim import trim_jsbsim
    from ..core.errors import NoTrimError

    try:
        return trim_jsbsim(fdm, V_mps, 300.0)
    except NoTrimError as exc:
        raise UserError(f"aircraft {fdm.aircraft!r} does not trim in level flight at its approach speed "
                        f"{V_mps:.1f} m/s (1.3 x its stall speed): {exc}") from None


def _identify_thrust(fdm, V_mps: float) -> dict:
    """Thrust against throttle, its offset and its lag, from JSBSim's trims at ``V_mps`` (see the module docstring)."""
    from .trim import trim_jsbsim
    from ..core.errors import NoTrimError

    ex = fdm.exec
    points = []
    for gamma_deg in (0.0, -3.0):
        try:
            trim = trim_jsbsim(fdm, V_mps, 300.0, gamma_rad=math.radians(gamma_deg))
        except NoTrimError as exc:
            raise UserError(f"aircraft {fdm.aircraft!r} does not trim at its approach speed {V_mps:.1f} m/s "
                            f"(1.3 x its stall speed), flight-path angle {gamma_deg:g} deg: {exc}") from None
        T = _read(ex, "forces/fbx-prop-lbs") * LBF_TO_N
        points.append((trim.throttle, T, _read(ex, "moments/m-prop-lbsft") * LBFFT_TO_NM))
    (t0, T0, M0), (t1, T1, _M1) = points
    if abs(t0 - t1) < 1e-3:
        raise UserError(f"aircraft {fdm.aircraft!r}: its trims in level flight and a 3 deg descent need the same "
                        f"throttle ({t0:.3f}): the thrust cannot be identified")
    slope = (T0 - T1) / (t0 - t1)
    idle = T0 - slope * t0
    offset = -M0 / T0 if abs(T0) > 1e-6 else 0.0
    # the thrust's response to a throttle step from the level trim
    trim = trim_level(fdm, V_mps)
    start = _read(ex, "forces/fbx-prop-lbs")
    step = 0.15 if trim.throttle < 0.8 else -0.15
    for i in range(max(1, fdm.engines)):
        ex[f"fcs/throttle-cmd-norm[{i}]"] = trim.throttle + step
    history = []
    for _ in range(int(4.0 / fdm.dt_s)):
        ex.run()
        history.append(_read(ex, "forces/fbx-prop-lbs"))
    history = np.array(history) - start
    final = history[-1]
    lag = 0.1
    if abs(final) > 1e-6:
        reached = np.nonzero(np.abs(history) >= 0.632 * abs(final))[0]
        lag = max(fdm.dt_s, float((reached[0] + 1) * fdm.dt_s)) if reached.size else 4.0
    return {"idle_thrust_N": idle, "max_thrust_N": idle + slope, "thrust_offset_above_cg_m": offset,
            "thrust_lag_s": lag, "thrust_identified_at_mps": V_mps}


if __name__ == "__main__":  # the child process of identified_data: identify, cache, print the model as JSON
    import sys

    from ..sim.fdm import Fdm, quiet_stdout

    try:
        with quiet_stdout():
            child_fdm = Fdm(sys.argv[1])
            model_data = identify(child_fdm)
        _write_cache(cache_path(child_fdm.source, child_fdm.root), model_data)
    except UserError as error:
        print(f"ae2ctl: error: {error}", file=sys.stderr)
        sys.exit(2)
    print(json.dumps(model_data))


def model_for(fdm) -> AircraftModel:
    """The on-board model of the FDM's aircraft: its data file's polynomials
    (:class:`~ae2ctl.airframe.model.PolynomialAircraft`), or the model identified from JSBSim (:func:`identified_data`,
    cached) for an aircraft without one (:class:`~ae2ctl.airframe.identified.IdentifiedAircraft`), whose command
    map it gives the FDM (:attr:`~ae2ctl.sim.fdm.Fdm.command_of`)."""
    if fdm.source.data_file is not None:
        return load_model(fdm.aircraft, fdm.root)
    model = IdentifiedAircraft(identified_data(fdm))
    fdm.command_of = model.command_of  # how the FDM turns a commanded deflection into the FCS's command
    return model
