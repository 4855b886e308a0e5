"""Wind models, JSBSim's own wherever JSBSim has one, and the environment role that sets them each step.

- **Mean wind and its shear near the ground** (MIL-F-8785C, 3.7.2.1; Python, every step): the speed
  W20 at 6.1 m (20 ft) and the direction it blows FROM (degrees true, as a weather report gives it);
  ``u(h) = W20 ln(h/z0) / ln(6.1/z0)`` with z0 = 0.046 m (0.15 ft, the terminal flight phase), held at
  its 1 m value below 1 m; h is the CG's height above the runway. Written to
  ``atmosphere/wind-{north,east,down}-fps`` every step (so it is part of the loop, not of JSBSim scripts).
- **Turbulence** (intensity by W20: light, moderate, severe are 15, 30, 45 kt), by ``turbulence_model``:
  ``"dryden"`` (the default): MIL-F-8785C's Dryden spectra for all six components at the CG's height above the
  runway and the aircraft's span (:mod:`~ae2ctl.environment.turbulence`), seeded by the scenario's seed; u, v,
  w written every step to ``atmosphere/gust-{north,east,down}-fps`` (JSBSim's own turbulence off), the p, q, r
  gusts to ``atmosphere/dryden/{p,q,r}-rad_sec``, which the generated AE-2 family subtracts from its
  aerodynamic rates (a stock aircraft, reading ``velocities/p-aero-rad_sec``, feels the linear gusts only).
  ``"jsbsim"``: JSBSim's MIL-F-8785C model (``atmosphere/turb-type`` 3, the MIL-STD-1797A discrete form, its
  rolling gust from Yeager's approximation), with the probability-of-exceedance index (3, 4, 6) for its
  high-altitude table, seeded by ``atmosphere/randomseed``. JSBSim feeds it the altitude above sea level;
  :class:`~ae2ctl.sim.fdm.Fdm` keeps JSBSim's ground at its sea level and gives the air the runway's elevation
  instead (pressure and temperature of the standard atmosphere there), so a runway at any elevation gets the
  low-altitude scales. Either way a seed reproduces a run bit for bit.
- **Discrete gusts**: JSBSim's 1-cosine gust (``atmosphere/cosine-gust/*``, local frame), started when
  the airplane passes ``start_x_m``, so a gust hits the same point of the path whatever the speed.
  JSBSim runs one at a time: a gust that starts while another runs replaces it.
- **A downburst**: the analytic axisymmetric model of Oseguera and Bowles (1988, NASA TM-100632),
  horizontal outflow and downdraft as functions of the distance from its centre and the height,
  added to the mean wind every step. It conserves mass exactly (a test checks the divergence).

Every speed is m/s, every direction the one the wind blows from, degrees true; positions in the runway
frame (x along the runway from the threshold, y to its right), heights above the runway.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..core.errors import UserError
from ..core.units import FT_TO_M, M_TO_FT
from ..airframe.generate import ROTATIONAL_GUSTS
from .turbulence import TURBULENCE_MODELS, DrydenTurbulence

Z0_M = 0.046  # MIL-F-8785C surface roughness for the terminal flight phase (0.15 ft)
H20_M = 6.1  # 20 ft
SHEAR_FLOOR_M = 1.0
KT_TO_MPS = 0.514444
TURBULENCE_LEVELS: dict[str, tuple[float, int]] = {  # W20 (m/s) and JSBSim's probability-of-exceedance index
    "none": (0.0, 0), "light": (15 * KT_TO_MPS, 3), "moderate": (30 * KT_TO_MPS, 4), "severe": (45 * KT_TO_MPS, 6),
}


def shear_speed_mps(w20_mps: float, h_m: float) -> float:
    """Mean wind speed at height h (m above the runway) for W20 at 6.1 m: MIL-F-8785C's logarithmic profile."""
    h = h_m if h_m > SHEAR_FLOOR_M else SHEAR_FLOOR_M
    return w20_mps * math.log(h / Z0_M) / math.log(H20_M / Z0_M)


def from_to_ned(speed_mps: float, from_deg: float) -> tuple[float, float]:
    """(north, east) components, m/s, of a wind of ``speed_mps`` blowing FROM ``from_deg`` (true)."""
    a = math.radians(from_deg)
    return -speed_mps * math.cos(a), -speed_mps * math.sin(a)


@dataclass(frozen=True)
class Gust:
    """A 1-cosine gust: rises over ``rise_s``, holds ``hold_s``, falls over ``fall_s``; starts at ``start_x_m``."""

    start_x_m: float
    rise_s: float = 1.0
    hold_s: float = 1.0
    fall_s: float = 1.0
    speed_mps: float = 3.0  # horizontal, blowing from from_deg
    from_deg: float = 0.0
    up_mps: float = 0.0  # vertical, positive up


@dataclass(frozen=True)
class Downburst:
    """An Oseguera-Bowles downburst centred at (x_m, y_m): its strongest outflow and where it blows.

    ``radius_m``: radius R of the downdraft column; ``height_m``: height of the strongest outflow.
    The model's two heights are taken as z* = height_m / ln 2 (out of the boundary layer) and
    eps = z*/2 (in it), for which the outflow peaks at ``height_m``; its strength lambda is set so
    that the largest outflow, near r = 1.12 R, is ``max_outflow_mps``.
    """

    x_m: float
    y_m: float = 0.0
    max_outflow_mps: float = 10.0
    radius_m: float = 600.0
    height_m: float = 40.0

    @property
    def z_star_m(self) -> float:
        return self.height_m / math.log(2.0)

    @property
    def eps_m(self) -> float:
        return self.z_star_m / 2.0

    @property
    def lam_per_s(self) -> float:
        """lambda (1/s) from the largest outflow."""
        f_peak = math.exp(-self.height_m / self.z_star_m) - math.exp(-self.height_m / self.eps_m)
        return self.max_outflow_mps / (self.radius_m * _RADIAL_PEAK * f_peak)

    def velocity(self, x_m: float, y_m: float, h_m: float) -> tuple[float, float, float]:
        """Wind (runway x, runway y, up), m/s, at a point: radial outflow and the (negative) downdraft."""
        dx, dy = x_m - self.x_m, y_m - self.y_m
        r = math.hypot(dx, dy)
        R, zs, eps, lam = self.radius_m, self.z_star_m, self.eps_m, self.lam_per_s
        z = h_m if h_m > 0.0 else 0.0
        gauss = math.exp(-(r / R) ** 2)
        f = math.exp(-z / zs) - math.exp(-z / eps)
        if r > 1e-9:
            u = lam * R * R / (2.0 * r) * (1.0 - gauss) * f  # radial outflow
            ux, uy = u * dx / r, u * dy / r
        else:
            ux = uy = 0.0
        w = -lam * (eps * (math.exp(-z / eps) - 1.0) - zs * (math.exp(-z / zs) - 1.0)) * gauss
        return ux, uy, w


def _radial_peak() -> float:
    """max over x of (1 - exp(-x^2))/(2x): the radial shape's peak (at x = r/R ~ 1.1209), by bisection."""
    lo, hi = 0.5, 2.0  # root of 2 x^2 exp(-x^2) = 1 - exp(-x^2)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if 2 * mid * mid * math.exp(-mid * mid) - (1 - math.exp(-mid * mid)) > 0:
            lo = mid
        else:
            hi = mid
    return (1.0 - math.exp(-lo * lo)) / (2.0 * lo)


_RADIAL_PEAK = _radial_peak()


@dataclass(frozen=True)
class WindConfig:
    """The wind of a scenario (the ``[wind]`` table): mean wind, turbulence, gusts, a downburst."""

    speed_mps: float = 0.0  # W20: mean wind at 6.1 m
    from_deg: float = 0.0
    turbulence: str = "none"
    turbulence_w20_mps: float | None = None  # another W20 for the turbulence's intensity
    turbulence_model: str = "dryden"  # one of TURBULENCE_MODELS
    gusts: tuple[Gust, ...] = field(default_factory=tuple)
    downburst: Downburst | None = None

    @property
    def calm(self) -> bool:
        return (self.speed_mps == 0.0 and self.turbulence == "none" and not self.gusts
                and self.downburst is None)

    def turbulence_setting(self) -> tuple[float, int]:
        """(W20 m/s, JSBSim probability-of-exceedance index) of the turbulence."""
        w20, index = TURBULENCE_LEVELS[self.turbulence]
        if self.turbulence_w20_mps is not None and self.turbulence != "none":
            w20 = self.turbulence_w20_mps
        return w20, index


# the p, q, r gusts of the "dryden" model (rad/s, body axes): the AE-2 family's aerodynamics subtract them from
# JSBSim's aerodynamic rates (ae2ctl.airframe.generate)
ROTATIONAL_GUST_PROPERTIES = ROTATIONAL_GUSTS
TURBULENCE_LOG_COLUMNS: tuple[tuple[str, str], ...] = (
    ("turb_north_mps", "turbulence alone (no mean wind, shear, gusts or downburst), towards north, m/s"),
    ("turb_east_mps", "turbulence alone, towards east, m/s"),
    ("turb_up_mps", "turbulence alone, upwards, m/s"),
    ("turb_p_dps", "the turbulence's rolling gust, body axes (the aerodynamic roll rate is p_dps less this), deg/s"),
    ("turb_q_dps", "its pitching gust, body axes, deg/s"),
    ("turb_r_dps", "its yawing gust, body axes, deg/s"),
)
NO_TURBULENCE = (0.0,) * len(TURBULENCE_LOG_COLUMNS)


class WindField:
    """The environment role: sets JSBSim's wind before each step from the airplane's true position.

    Call :meth:`start` after :meth:`~ae2ctl.sim.fdm.Fdm.initialize` (it seeds and sets the turbulence)
    and :meth:`update` before every ``run()`` (the loop does).
    """

    def __init__(self, config: WindConfig, seed: int = 1, runway_heading_deg: float = 0.0) -> None:
        self.config = config
        self.seed = seed
        heading = math.radians(runway_heading_deg)
        self._ch, self._sh = math.cos(heading), math.sin(heading)
        n, e = from_to_ned(1.0, config.from_deg)
        self._unit_n, self._unit_e = n, e
        self._pending = sorted(config.gusts, key=lambda g: g.start_x_m)
        self._heading_rad = heading
        self._nodes: tuple = ()
        self._gust_nodes: tuple = ()
        self._rate_nodes: tuple = ()
        self._dryden: DrydenTurbulence | None = None
        self._acted = self._written = NO_TURBULENCE
        self._jsbsim_turbulence = False
        self._exec = None
        self.rotational_gusts_felt = False  # set by start: does the aircraft read ROTATIONAL_GUST_PROPERTIES?

    def start(self, fdm) -> None:
        """Seed and configure the turbulence; clear gusts; set the wind at the start position."""
        ex = fdm.exec
        w20, index = self.config.turbulence_setting()
        pm = ex.get_property_manager()
        dryden = bool(index) and self.config.turbulence_model == "dryden"
        ex["atmosphere/randomseed"] = float(self.seed)  # a new generator: the same seed, the same turbulence
        ex["atmosphere/turb-type"] = 3.0 if index and not dryden else 0.0
        ex["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = 0.0 if dryden else w20 * M_TO_FT
        ex["atmosphere/turbulence/milspec/severity"] = 0.0 if dryden else float(index)
        self._nodes = tuple(pm.get_node(f"atmosphere/wind-{a}-fps", True) for a in ("north", "east", "down"))
        self._gust_nodes = tuple(pm.get_node(f"atmosphere/gust-{a}-fps", True) for a in ("north", "east", "down"))
        self.rotational_gusts_felt = pm.hasNode(ROTATIONAL_GUST_PROPERTIES[0])
        self._rate_nodes = tuple(pm.get_node(name, True) for name in ROTATIONAL_GUST_PROPERTIES)
        for node in self._gust_nodes + self._rate_nodes:
            node.set_double_value(0.0)
        self._dryden = (DrydenTurbulence(w20, ex["metrics/bw-ft"] * FT_TO_M, fdm.dt_s, self.seed)
                        if dryden else None)
        self._jsbsim_turbulence = bool(index) and not dryden
        self._acted = self._written = NO_TURBULENCE
        self._exec = ex
        fdm.windy = True  # the state now reads the air-relative velocities and the wind
        self._pending = sorted(self.config.gusts, key=lambda g: g.start_x_m)

    def mean_wind_ned(self, x_m: float, y_m: float, h_m: float) -> tuple[float, float, float]:
        """Mean wind plus downburst at a point: (north, east, down), m/s (no turbulence, no gusts)."""
        W = shear_speed_mps(self.config.speed_mps, h_m) if self.config.speed_mps else 0.0
        n, e, d = W * self._unit_n, W * self._unit_e, 0.0
        if self.config.downburst is not None:
            ux, uy, up = self.config.downburst.velocity(x_m, y_m, h_m)
            ch, sh = self._ch, self._sh
            n += ux * ch - uy * sh
            e += ux * sh + uy * ch
            d -= up
        return n, e, d

    def update(self, fdm, truth) -> None:
        """Write the mean wind (and downburst) at the airplane, and the turbulence's next step; start a gust whose
        point it has passed."""
        n, e, d = self.mean_wind_ned(truth.x, truth.y, truth.h)
        nn, ne, nd = self._nodes
        nn.set_double_value(n * M_TO_FT)
        ne.set_double_value(e * M_TO_FT)
        nd.set_double_value(d * M_TO_FT)
        if self._dryden is not None:
            self._acted = self._written  # what the step just flown felt (the state read now is its result)
            u, v, w, p, q, r = self._dryden.step(truth.h, truth.Vt)
            heading = truth.psi + self._heading_rad  # true heading: the turbulence's axes turn with the airplane's
            c, s = math.cos(heading), math.sin(heading)
            north, east = u * c - v * s, u * s + v * c
            self._written = (north, east, -w, p, q, r)
            gn, ge, gd = self._gust_nodes
            gn.set_double_value(north * M_TO_FT)
            ge.set_double_value(east * M_TO_FT)
            gd.set_double_value(w * M_TO_FT)
            rp, rq, rr = self._rate_nodes
            rp.set_double_value(p)
            rq.set_double_value(q)
            rr.set_double_value(r)
        if self._pending and truth.x >= self._pending[0].start_x_m:
            self._start_gust(fdm, self._pending.pop(0))

    log_columns = TURBULENCE_LOG_COLUMNS

    def log_row(self) -> tuple[float, ...]:
        """The turbulence alone in :data:`TURBULENCE_LOG_COLUMNS`' order (SI, rad/s): the one that acted on the step
        whose result the row's state is, as in its total wind columns."""
        if self._dryden is not None:
            return self._acted
        if self._jsbsim_turbulence:
            ex = self._exec
            return (ex["atmosphere/turb-north-fps"] * FT_TO_M, ex["atmosphere/turb-east-fps"] * FT_TO_M,
                    -ex["atmosphere/turb-down-fps"] * FT_TO_M, ex["atmosphere/p-turb-rad_sec"],
                    ex["atmosphere/q-turb-rad_sec"], ex["atmosphere/r-turb-rad_sec"])
        return NO_TURBULENCE

    @staticmethod
    def _start_gust(fdm, gust: Gust) -> None:
        ex = fdm.exec
        n, e = from_to_ned(gust.speed_mps, gust.from_deg)
        down = -gust.up_mps
        magnitude = math.sqrt(n * n + e * e + down * down)
        if magnitude == 0.0:
            return
        g = "atmosphere/cosine-gust/"
        ex[g + "startup-duration-sec"] = gust.rise_s
        ex[g + "steady-duration-sec"] = gust.hold_s
        ex[g + "end-duration-sec"] = gust.fall_s
        ex[g + "magnitude-ft_sec"] = magnitude * M_TO_FT
        ex[g + "frame"] = 3.0  # local (north, east, down)
        ex[g + "X-velocity-ft_sec"] = n * M_TO_FT
        ex[g + "Y-velocity-ft_sec"] = e * M_TO_FT
        ex[g + "Z-velocity-ft_sec"] = down * M_TO_FT
        ex[g + "start"] = 1.0


# --- the [wind] table of a scenario file: its keys, their ranges, and back to TOML -------------------

WIND_RANGES: dict[str, tuple[float, float]] = {"speed_mps": (0.0, 25.0), "from_deg": (0.0, 360.0),
                                               "turbulence_w20_mps": (0.0, 30.0)}
GUST_RANGES: dict[str, tuple[float, float]] = {
    "start_x_m": (-20000.0, 2000.0), "rise_s": (0.05, 60.0), "hold_s": (0.0, 600.0), "fall_s": (0.05, 60.0),
    "speed_mps": (0.0, 30.0), "from_deg": (0.0, 360.0), "up_mps": (-20.0, 20.0)}
DOWNBURST_RANGES: dict[str, tuple[float, float]] = {
    "x_m": (-20000.0, 5000.0), "y_m": (-5000.0, 5000.0), "max_outflow_mps": (0.1, 40.0), "radius_m": (50.0, 5000.0),
    "height_m": (5.0, 500.0)}
GUST_REQUIRED = ("start_x_m",)
DOWNBURST_REQUIRED = ("x_m",)


def _number(where: str, key: str, value: object, lo: float, hi: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserError(f"{where}{key} = {value!r}: expected a number in {lo:g}..{hi:g}")
    if not lo <= value <= hi:
        raise UserError(f"{where}{key} = {value:g}: expected {lo:g}..{hi:g}")
    return float(value)


def _table(where: str, table: object, ranges: dict[str, tuple[float, float]], required: tuple[str, ...]) -> dict:
    if not isinstance(table, dict):
        raise UserError(f"{where.rstrip('.')} must be a table")
    unknown = sorted(set(table) - set(ranges))
    if unknown:
        raise UserError(f"{where}{unknown[0]}: unknown key; expected some of {', '.join(ranges)}")
    missing = [k for k in required if k not in table]
    if missing:
        raise UserError(f"{where}{missing[0]} is missing: expected a number in "
                        f"{ranges[missing[0]][0]:g}..{ranges[missing[0]][1]:g}")
    return {k: _number(where, k, v, *ranges[k]) for k, v in table.items()}


def parse_wind(table: object, where: str = "wind.") -> WindConfig:
    """A ``[wind]`` table (with ``[[wind.gusts]]`` and ``[wind.downburst]``) -> WindConfig; errors name the key."""
    if not isinstance(table, dict):
        raise UserError(f"{where.rstrip('.')} must be a table ([wind])")
    table = dict(table)
    gusts_raw = table.pop("gusts", [])
    downburst_raw = table.pop("downburst", None)
    turbulence = table.pop("turbulence", "none")
    if not isinstance(turbulence, str) or turbulence not in TURBULENCE_LEVELS:
        raise UserError(f"{where}turbulence = {turbulence!r}: expected one of {', '.join(TURBULENCE_LEVELS)}")
    model = table.pop("turbulence_model", "dryden")
    if not isinstance(model, str) or model not in TURBULENCE_MODELS:
        raise UserError(f"{where}turbulence_model = {model!r}: expected one of {', '.join(TURBULENCE_MODELS)}")
    values = _table(where, table, WIND_RANGES, ())
    if "turbulence_w20_mps" in values and turbulence == "none":
        raise UserError(f"{where}turbulence_w20_mps = {values['turbulence_w20_mps']:g} without turbulence: it sets "
                        f"the intensity of turbulence; set turbulence = light|moderate|severe (--turbulence) or "
                        f"remove it")
    if not isinstance(gusts_raw, list):
        raise UserError(f"{where}gusts must be a list of tables ([[wind.gusts]])")
    gusts = tuple(Gust(**_table(f"{where}gusts[{i}].", g, GUST_RANGES, GUST_REQUIRED)) for i, g in enumerate(gusts_raw))
    downburst = None
    if downburst_raw is not None:
        downburst = Downburst(**_table(f"{where}downburst.", downburst_raw, DOWNBURST_RANGES, DOWNBURST_REQUIRED))
    return WindConfig(speed_mps=values.get("speed_mps", 0.0), from_deg=values.get("from_deg", 0.0),
                      turbulence=turbulence, turbulence_w20_mps=values.get("turbulence_w20_mps"),
                      turbulence_model=model, gusts=gusts,
                      downburst=downburst)


def wind_toml(config: WindConfig) -> list[str]:
    """The ``[wind]`` table (and its gusts and downburst) as TOML lines that :func:`parse_wind` reads back."""
    lines = ["[wind]  # W20 at 6.1 m, direction blown FROM (deg true); turbulence none|light|moderate|severe",
             f"speed_mps = {config.speed_mps!r}", f"from_deg = {config.from_deg!r}",
             f"turbulence = {config.turbulence!r}", f"turbulence_model = {config.turbulence_model!r}"]
    if config.turbulence_w20_mps is not None:
        lines.append(f"turbulence_w20_mps = {config.turbulence_w20_mps!r}")
    for gust in config.gusts:
        lines += ["", "[[wind.gusts]]"] + [f"{k} = {getattr(gust, k)!r}" for k in GUST_RANGES]
    if config.downburst is not None:
        lines += ["", "[wind.downburst]"] + [f"{k} = {getattr(config.downburst, k)!r}" for k in DOWNBURST_RANGES]
    return lines
