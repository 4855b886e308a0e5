"""The JSBSim adapter: load an aircraft, set its initial state, read its true state, write its inputs.

All values crossing this module are SI and in the runway frame (:mod:`ae2ctl.runway`);
JSBSim's English-unit properties stay inside. Property nodes are looked up once and cached
(~70 ns per access instead of ~130-900 ns through ``fdm[name]``).
"""

from __future__ import annotations

import contextlib
import math
import tempfile
import weakref
from math import atan2, hypot
from operator import call
import sys
from typing import Callable, Iterator
from pathlib import Path

import os

os.environ.setdefault("JSBSIM_DEBUG", "0")  # no banner on stdout (JSBSim reads it per FGFDMExec)
import jsbsim  # noqa: E402
import xml.etree.ElementTree as ET  # noqa: E402

from ..core.errors import UserError
from ..airframe.catalog import AircraftSource, find_aircraft, jsbsim_package_root
from ..core.paths import jsbsim_root
from ..core.types import Contacts, InitialState, Inputs, State
from .aircraft_xml import check_generated_files, contact_list, engine_count, servo_dc_gain
from .runway import Runway
from ..core.units import DEG, FT_TO_M, LBF_TO_N, LBFFT_TO_NM, M_TO_FT, R2D, SLUGFT3_TO_KGM3

DEFAULT_DT_S = 1.0 / 120.0


_STATE_PROPERTIES = {
    "t": "simulation/sim-time-sec",
    "lat": "position/lat-geod-rad", "lon": "position/long-gc-rad", "h_agl": "position/h-agl-ft",
    "u": "velocities/u-fps", "v": "velocities/v-fps", "w": "velocities/w-fps",
    "p": "velocities/p-rad_sec", "q": "velocities/q-rad_sec", "r": "velocities/r-rad_sec",
    "phi": "attitude/phi-rad", "theta": "attitude/theta-rad", "psi": "attitude/psi-rad",
    "Vt": "velocities/vt-fps", "alpha": "aero/alpha-rad", "beta": "aero/beta-rad",
    "de": "fcs/elevator-pos-deg", "da": "fcs/aileron-pos-deg", "dr": "fcs/rudder-pos-deg",
    "thrust": "propulsion/thrust-N", "rho": "atmosphere/rho-slugs_ft3", "h_dot": "velocities/h-dot-fps",
    "v_north": "velocities/v-north-fps", "v_east": "velocities/v-east-fps",
    "u_air": "velocities/u-aero-fps", "v_air": "velocities/v-aero-fps", "w_air": "velocities/w-aero-fps",
    "wind_n": "atmosphere/total-wind-north-fps", "wind_e": "atmosphere/total-wind-east-fps",
    "wind_d": "atmosphere/total-wind-down-fps",
}
_AIR_AND_WIND = ("u_air", "v_air", "w_air", "wind_n", "wind_e", "wind_d")  # the last entries above, in order
assert tuple(_STATE_PROPERTIES)[-len(_AIR_AND_WIND):] == _AIR_AND_WIND
# JSBSim's standard atmosphere (ISA troposphere), to give the air at ground level the runway's elevation
_LAPSE_R_PER_FT = 0.00356616
_T0_R, _P0_PSF = 518.67, 2116.228
_BAROMETRIC_EXPONENT = 5.25588


def standard_air_at(elevation_m: float) -> tuple[float, float]:
    """(temperature offset R, pressure psf) that make JSBSim's sea-level air the standard air at ``elevation_m``."""
    h_ft = elevation_m * M_TO_FT
    return -_LAPSE_R_PER_FT * h_ft, _P0_PSF * (1.0 - _LAPSE_R_PER_FT * h_ft / _T0_R) ** _BAROMETRIC_EXPONENT
# The log columns of Fdm.row, the true state as Fdm.state reads it (SI, rad; the log converts to each column's unit)
STATE_ROW_COLUMNS = ("t_s", "x_m", "y_m", "h_m", "Vt_mps", "alpha_deg", "beta_deg", "p_dps", "q_dps", "r_dps",
                     "phi_deg", "theta_deg", "psi_deg", "u_mps", "v_mps", "w_mps", "thrust_N", "elevator_deg",
                     "aileron_deg", "rudder_deg", "h_dot_mps", "wind_north_mps", "wind_east_mps", "wind_up_mps",
                     "Vg_mps", "track_deg")
_PWM_INPUTS = ("fcs/elevator-pwm-cmd", "fcs/aileron-pwm-cmd", "fcs/rudder-pwm-cmd")  # the AE-2 family's servos
_STANDARD_INPUTS = ("fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm", "fcs/rudder-cmd-norm")  # JSBSim's own FCS
# a stock aircraft's surfaces and thrust, read where the AE-2 family has its own properties
_STANDARD_STATE = {"da": "fcs/left-aileron-pos-deg", "thrust": "forces/fbx-prop-lbs"}


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Silence what JSBSim's C++ writes to standard output (trim's messages) for the duration."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


# JSBSim's planet, its own numbers (FGInertial: WGS84 in feet, rounded as JSBSim rounds them). The runway frame's
# WGS84 in metres, scaled to feet, differs by 3e-7 ft in the semi-axes: JSBSim then reads a start 2.6e-5 m away
_JSBSIM_A_FT, _JSBSIM_B_FT = 20925646.32546, 20855486.5951
_JSBSIM_E2 = 1.0 - (_JSBSIM_B_FT / _JSBSIM_A_FT) ** 2


def _ecef_ft(lat_geod_rad: float, lon_rad: float, height_ft: float) -> tuple[float, float, float]:
    """Earth-centred, Earth-fixed position (ft) of a geodetic latitude, longitude and height above JSBSim's
    ellipsoid."""
    sl, cl = math.sin(lat_geod_rad), math.cos(lat_geod_rad)
    n = _JSBSIM_A_FT / math.sqrt(1.0 - _JSBSIM_E2 * sl * sl)
    return ((n + height_ft) * cl * math.cos(lon_rad), (n + height_ft) * cl * math.sin(lon_rad),
            (n * (1.0 - _JSBSIM_E2) + height_ft) * sl)


def _ned_to_body(v_ned: tuple[float, float, float], phi: float, theta: float, psi: float) -> tuple[float, float, float]:
    """A north-east-down vector in body axes (the 3-2-1 Euler rotation)."""
    n, e, d = v_ned
    sf, cf, st, ct, sp, cp = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), math.sin(psi), math.cos(psi)
    return (ct * cp * n + ct * sp * e - st * d,
            (sf * st * cp - cf * sp) * n + (sf * st * sp + cf * cp) * e + sf * ct * d,
            (cf * st * cp + sf * sp) * n + (cf * st * sp - sf * cp) * e + cf * ct * d)


_POINT_MASS_PROPERTIES = ("inertia/pointmass-weight-lbs", "inertia/pointmass-location-X-inches",
                          "inertia/pointmass-location-Y-inches", "inertia/pointmass-location-Z-inches")


def _point_masses(pm) -> list[tuple[object, float]]:
    """(property node, value) of each point mass's weight (lbs) and location (inches), as JSBSim loaded them."""
    out: list[tuple[object, float]] = []
    i = 0
    while pm.hasNode(f"{_POINT_MASS_PROPERTIES[0]}[{i}]"):
        for name in _POINT_MASS_PROPERTIES:
            node = pm.get_node(f"{name}[{i}]", False)
            out.append((node, node.get_double_value()))
        i += 1
    return out


class Fdm:
    """One JSBSim FDM flying one aircraft, reusable across runs: the AE-2 family of the JSBSim root through its PWM
    servos, or any other aircraft (the jsbsim package's, a user's folder; :mod:`~ae2ctl.airframe.catalog`) through
    JSBSim's standard commands, its engines started at each initialisation."""

    def __init__(self, aircraft: str = "ae2", dt_s: float = DEFAULT_DT_S, root: Path | None = None,
                 runway: Runway | None = None) -> None:
        if not (math.isfinite(dt_s) and 0.0 < dt_s <= 0.05):
            raise UserError(f"time step {dt_s} s: expected 0 < dt <= 0.05 s")
        self.root = root or jsbsim_root()
        self.source: AircraftSource = find_aircraft(aircraft, self.root)
        self.aircraft = aircraft
        # the AE-2 family (a data file): PWM servos and its own systems; any other aircraft: JSBSim's
        # standard fcs/*-cmd-norm through the aircraft's own flight control system, engines started here
        self.standard_controls = self.source.data_file is None
        self.dt_s = dt_s
        self.delta_T_R = 0.0  # temperature offset of JSBSim's standard atmosphere, Rankine (JSBSim's unit)
        self.runway = runway or Runway()
        self.exec = jsbsim.FGFDMExec(str(self.root if not self.standard_controls else jsbsim_package_root()))
        self.exec.set_debug_level(0)
        self.exec.disable_output()
        self.exec.set_dt(dt_s)  # before load_model: actuators fix their step size at load (jsbsim-notes)
        if self.standard_controls:
            self.exec.set_aircraft_path(str(self.source.aircraft_path))
            fix = "check the file against JSBSim's aircraft format"
        else:
            check_generated_files(self.root, aircraft)  # stale or broken generated XML: one clear error, before JSBSim
            fix = f"run `ae2ctl generate --aircraft {aircraft}`"
        name = self.source.name
        # before JSBSim loads it: a model JSBSim cannot run (no engine) can abort the process when it is destroyed
        try:
            self.engines = engine_count(self.source.xml_path)
        except (ET.ParseError, OSError) as exc:
            raise UserError(f"JSBSim could not load aircraft {aircraft!r} from {self.source.xml_path} (not "
                            f"well-formed XML: {exc}): {fix}") from None
        if self.standard_controls and self.engines == 0:
            raise UserError(f"aircraft {aircraft!r} has no engine ({self.source.xml_path} has no <engine> in "
                            f"<propulsion>): ae2ctl flies powered airplanes; add an engine")
        try:
            with quiet_stdout():  # JSBSim reports a broken file on stdout too; ours is the one line below
                loaded = self.exec.load_model(name)
        except Exception as exc:  # JSBSim's own exceptions (LogExceptionError, ...) name what it could not read
            raise UserError(f"JSBSim could not load aircraft {aircraft!r} from {self.source.xml_path} "
                            f"({' '.join(str(exc).split())}): {fix}") from None
        if not loaded:
            raise UserError(f"JSBSim could not load aircraft {aircraft!r} from {self.source.xml_path}: {fix}")
        pm = self.exec.get_property_manager()
        properties = dict(_STATE_PROPERTIES, **(_STANDARD_STATE if self.standard_controls else {}))
        # JSBSim's fbx-prop is lbf; the AE-2 family's propulsion/thrust-N is newtons already
        self._thrust_to_N = LBF_TO_N if self.standard_controls else 1.0
        self._state_nodes = {key: pm.get_node(name, True) for key, name in properties.items()}
        self._state_getters = [node.get_double_value for node in self._state_nodes.values()]
        self._calm_getters = self._state_getters[:-len(_AIR_AND_WIND)]
        # True once a wind has been set (initialize with a wind, or an environment's start): until then the air
        # is calm and the state's air-relative velocities are the ground ones, not read (six reads a step saved)
        self.windy = False
        throttles = [f"fcs/throttle-cmd-norm[{i}]" for i in range(max(1, self.engines))]
        surfaces = _STANDARD_INPUTS if self.standard_controls else _PWM_INPUTS
        self._throttle_setters = tuple(pm.get_node(n, True).set_double_value for n in throttles)
        self._input_setters = tuple(pm.get_node(n, True).set_double_value for n in surfaces)
        self._wheels: list[tuple[str, object]] = []
        self._structure: list[tuple[str, object]] = []
        contacts = contact_list(self.source.xml_path)
        if not any(c.is_wheel for c in contacts):
            raise UserError(f"aircraft {aircraft!r} has no landing gear ({self.source.xml_path} has no BOGEY "
                            f"contact below its CG): ae2ctl lands airplanes on wheels; add the gear")
        # the farthest contact point from the CG: above this height nothing can touch the ground
        self.contact_reach_m = max((c.distance_m for c in contacts), default=0.0)
        for i, c in enumerate(contacts):  # JSBSim numbers every contact; a BOGEY's flags are under gear/
            node = pm.get_node(f"{'gear' if c.kind == 'BOGEY' else 'contact'}/unit[{i}]/WOW", True)
            (self._wheels if c.is_wheel else self._structure).append((c.name, node))
        self.exec["ic/terrain-elevation-ft"] = 0.0
        # the AE-2 family: PWM per radian of steady deflection (eq. 2.46's DC gain, deg per PWM unit, inverted)
        self._pwm_per_rad = 0.0 if self.standard_controls else R2D / servo_dc_gain(self.root, aircraft)
        # any other aircraft: (surface 0 elevator, 1 aileron, 2 rudder; deflection rad) -> standard command -1..1,
        # its FCS's map as identified (IdentifiedAircraft.command_of; set by analysis.identify.model_for)
        self.command_of: Callable[[int, float], float] | None = None
        self._frame = self.runway.frame_constants()
        self.row: tuple[float, ...] = ()  # the last state read as a log row (see state)
        # JSBSim property -> value set after every reset (a batch's model uncertainty: aero/<name>/scale/<group>,
        # which the reset would put back to the system file's default)
        self.properties_after_reset: dict[str, float] = {}
        self._ic_path: Path | None = None  # the initialisation file initialize() writes (see _load_initial_condition)
        # every point mass as the XML defines it (weight lbs, location inches): a reset keeps what a run set, so
        # each initialisation puts them back before the run's own properties (a batch's payload) are applied
        self._mass_as_loaded = _point_masses(pm)

    def restore_point_masses(self) -> None:
        """Put every point mass back to its weight and place in the aircraft's XML (JSBSim's reset does not)."""
        for node, value in self._mass_as_loaded:
            node.set_double_value(value)

    @property
    def point_mass_count(self) -> int:
        """How many point masses the aircraft's XML defines."""
        return len(self._mass_as_loaded) // 4

    def __getitem__(self, name: str) -> float:
        return self.exec[name]

    def __setitem__(self, name: str, value: float) -> None:
        self.exec[name] = value

    def initialize(self, initial: InitialState, inputs: Inputs,
                   wind_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> State:
        """Put the airplane at ``initial`` with ``inputs`` applied (actuators start settled) and run_ic.

        ``initial``'s airspeed, alpha and beta are relative to the air; ``wind_ned_mps`` (north, east,
        down, m/s) is the steady wind at the start, set before ``run_ic`` so that the airplane starts
        flying relative to the air it is in.
        """
        ex = self.exec
        ex.reset_to_initial_conditions(0)  # zeroes the lag states of servos and thrust (see generate.py)
        self.restore_point_masses()
        for name, value in self.properties_after_reset.items():
            ex[name] = value
        # JSBSim's ground stays at its sea level and the air gets the runway's elevation: its turbulence
        # takes the scales of the altitude above sea level, which is then the height above the runway
        elevation_dT_R, pressure_psf = standard_air_at(self.runway.elevation_m)
        ex["atmosphere/P-sl-psf"] = pressure_psf
        ex["atmosphere/delta-T"] = elevation_dT_R + self.delta_T_R  # the reset restores the standard atmosphere
        ex["atmosphere/turbulence/milspec/severity"] = 0.0
        ex["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = 0.0
        lat, lon, _alt = self.runway.to_geodetic(initial.x, initial.y, initial.h)
        psi_true = initial.psi + math.radians(self.runway.heading_deg)
        ca, sa, cb, sb = math.cos(initial.alpha), math.sin(initial.alpha), math.cos(initial.beta), math.sin(initial.beta)
        V = initial.Vt * M_TO_FT
        wu, wv, ww = _ned_to_body(wind_ned_mps, initial.phi, initial.theta, psi_true)
        body_velocity_fps = (V * ca * cb + wu * M_TO_FT, V * sb + wv * M_TO_FT, V * sa * cb + ww * M_TO_FT)
        self._load_initial_condition(_ecef_ft(lat, lon, initial.h * M_TO_FT), (initial.phi, initial.theta, psi_true),
                                     body_velocity_fps, (initial.p, initial.q, initial.r))
        self.set_inputs(inputs)
        if self.standard_controls:
            ex.run_ic()
            self.start_engines()
        else:
            self._settle_lags(inputs)
        ex.run_ic()  # clears the atmosphere's wind (to the initial condition's: none)
        if self.standard_controls:  # the propeller at the speed the throttle holds at this airspeed
            ex.get_propulsion().get_steady_state()
        self.windy = any(wind_ned_mps)
        for axis, value in zip(("north", "east", "down"), wind_ned_mps):
            ex[f"atmosphere/wind-{axis}-fps"] = value * M_TO_FT
        if any(wind_ned_mps):  # one pass of every model without integrating: airspeed, alpha, beta in the wind
            ex.suspend_integration()
            ex.run()
            ex.resume_integration()
        return self.state()

    def _load_initial_condition(self, ecef_ft: tuple[float, float, float], euler_rad: tuple[float, float, float],
                                body_velocity_fps: tuple[float, float, float],
                                body_rates_rps: tuple[float, float, float]) -> None:
        """Give JSBSim the whole initial condition at once, as an initialisation file (format 2: ECEF position,
        local Euler angles, body velocity over the ground, body rates).

        Set property by property (``ic/lat-geod-rad``, ``ic/phi-rad``, ...), each value is converted from the
        initial condition left by the last run (JSBSim keeps it across resets), so the same start came out
        1e-14 apart after different runs and a reused FDM's landings 5e-9 m apart; a file sets every quantity
        from its own numbers.
        """
        values = [float(value) for group in (ecef_ft, euler_rad, body_velocity_fps, body_rates_rps) for value in group]
        if not all(math.isfinite(value) for value in values):  # JSBSim aborts the process on a number it cannot read
            raise ValueError(f"initial condition not finite: {values}")
        x, y, z, phi, theta, psi, u, v, w, p, q, r = values
        text = (f'<?xml version="1.0"?>\n<initialize name="ae2ctl" version="2.0">\n'
                f'  <position frame="ECEF"><x unit="FT">{x!r}</x><y unit="FT">{y!r}</y><z unit="FT">{z!r}</z></position>\n'
                f'  <orientation unit="RAD" frame="LOCAL"><roll>{phi!r}</roll><pitch>{theta!r}</pitch>'
                f'<yaw>{psi!r}</yaw></orientation>\n'
                f'  <velocity unit="FT/SEC" frame="BODY"><x>{u!r}</x><y>{v!r}</y><z>{w!r}</z></velocity>\n'
                f'  <attitude_rate unit="RAD/SEC" frame="BODY"><roll>{p!r}</roll><pitch>{q!r}</pitch>'
                f'<yaw>{r!r}</yaw></attitude_rate>\n'
                f'  <elevation unit="FT">0.0</elevation>\n</initialize>\n')
        if self._ic_path is None:
            handle, name = tempfile.mkstemp(prefix="ae2ctl-ic-", suffix=".xml")
            os.close(handle)
            self._ic_path = Path(name)
            weakref.finalize(self, self._ic_path.unlink, missing_ok=True)
        self._ic_path.write_text(text)
        if not self.exec.load_ic(str(self._ic_path), False):
            raise RuntimeError(f"JSBSim did not read the initial condition it was given ({self._ic_path})")

    def _settle_lags(self, inputs: Inputs) -> None:
        """Start servos and thrust lag at the steady response to ``inputs`` (their init properties)."""
        for name, deflection_rad in (("elevator", inputs.elevator), ("aileron", inputs.aileron),
                                     ("rudder", inputs.rudder)):
            self.exec[f"fcs/{name}-servo-init-deg"] = deflection_rad * R2D
        self.exec["fcs/thrust-lag-init-norm"] = min(1.0, max(0.0, inputs.throttle))

    def initialize_for_identification(self) -> None:
        """Reset to a still-air start 300 m up with every command at 0 (run_ic done), engines as they were."""
        ex = self.exec
        ex.reset_to_initial_conditions(0)
        self.restore_point_masses()
        for name in ("fcs/pitch-trim-cmd-norm", "fcs/roll-trim-cmd-norm", "fcs/yaw-trim-cmd-norm",
                     "fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm", "fcs/rudder-cmd-norm", "fcs/flap-cmd-norm"):
            ex[name] = 0.0
        for axis in ("north", "east", "down"):
            ex[f"atmosphere/wind-{axis}-fps"] = 0.0
        ex["ic/h-agl-ft"] = 300.0 * M_TO_FT
        ex["ic/vt-fps"] = 30.0 * M_TO_FT
        ex.run_ic()

    def start_engines(self) -> None:
        """Start every engine as it needs: mixture rich, both magnetos (pistons), then JSBSim's set-running."""
        ex = self.exec
        for i in range(self.engines):
            ex[f"fcs/mixture-cmd-norm[{i}]"] = 1.0
            # variable-pitch propellers: 0 holds the blade at its pitch stop (27 deg on the pa28): with the governor
            # working (1.0), JSBSim 1.3.3's steady thrust is not monotonic in the throttle and the pa28 cannot trim
            ex[f"fcs/advance-cmd-norm[{i}]"] = 0.0
        ex["propulsion/magneto_cmd"] = 3.0
        ex.get_propulsion().init_running(-1)

    def set_inputs(self, inputs: Inputs) -> None:
        """Write the throttle (0..1) and the commanded deflections (rad) as the aircraft's own inputs: the AE-2
        family's servo PWM whose steady deflection they are (eq. 2.46), or any other aircraft's standard commands
        (:attr:`command_of`). They act on the next step."""
        for throttle in self._throttle_setters:
            throttle(inputs.throttle)
        elevator, aileron, rudder = self._input_setters
        if not self.standard_controls:
            k = self._pwm_per_rad
            elevator(inputs.elevator * k)
            aileron(inputs.aileron * k)
            rudder(inputs.rudder * k)
            return
        command_of = self.command_of
        if command_of is None:
            if inputs.elevator or inputs.aileron or inputs.rudder:
                raise RuntimeError(f"{self.aircraft}: a deflection needs the FCS's command map first "
                                   f"(Fdm.command_of, set by ae2ctl.analysis.identify.model_for)")
            elevator(0.0)
            aileron(0.0)
            rudder(0.0)
            return
        elevator(command_of(0, inputs.elevator))
        aileron(command_of(1, inputs.aileron))
        rudder(command_of(2, inputs.rudder))

    def step(self) -> bool:
        """Advance one time step; False when JSBSim says it should stop."""
        return bool(self.exec.run())

    def state(self, out: State | None = None) -> State:
        """Read the true state (into ``out`` when given, to avoid an allocation per step).

        The runway-frame conversions of :class:`~ae2ctl.runway.Runway` are inlined here: this
        runs every step.
        """
        if self.windy:
            (t, lat, lon, h_agl, u, v, w, p, q, r, phi, theta, psi, Vt, alpha, beta, de, da, dr, thrust, rho,
             h_dot, v_north, v_east, u_air, v_air, w_air, wind_n, wind_e, wind_d) = map(call, self._state_getters)
        else:  # calm (see __init__); the getters called in C, not a Python loop
            (t, lat, lon, h_agl, u, v, w, p, q, r, phi, theta, psi, Vt, alpha, beta, de, da, dr, thrust, rho,
             h_dot, v_north, v_east) = map(call, self._calm_getters)
            u_air, v_air, w_air, wind_n, wind_e, wind_d = u, v, w, 0.0, 0.0, 0.0
        lat0, lon0, M, N_cos, ch, sh, heading = self._frame
        s = out or State()
        north, east = (lat - lat0) * M, (lon - lon0) * N_cos
        s.t = t
        s.x = x = north * ch + east * sh
        s.y = y = -north * sh + east * ch
        s.h = h = h_agl * FT_TO_M
        s.u = u = u * FT_TO_M
        s.v = v = v * FT_TO_M
        s.w = w = w * FT_TO_M
        s.p, s.q, s.r = p, q, r
        s.phi, s.theta = phi, theta
        psi -= heading
        s.psi = psi = psi if -math.pi < psi <= math.pi else math.atan2(math.sin(psi), math.cos(psi))
        s.Vt = Vt = Vt * FT_TO_M
        s.alpha, s.beta = alpha, beta
        s.elevator = de = de * DEG
        s.aileron = da = da * DEG
        s.rudder = dr = dr * DEG
        s.thrust_N = thrust = thrust * self._thrust_to_N
        s.rho = rho * SLUGFT3_TO_KGM3
        s.h_dot = h_dot = h_dot * FT_TO_M
        v_north, v_east = v_north * FT_TO_M, v_east * FT_TO_M
        s.x_dot = x_dot = v_north * ch + v_east * sh
        s.y_dot = y_dot = -v_north * sh + v_east * ch
        s.u_air, s.v_air, s.w_air = u_air * FT_TO_M, v_air * FT_TO_M, w_air * FT_TO_M
        wind_n, wind_e, wind_d = wind_n * FT_TO_M, wind_e * FT_TO_M, wind_d * FT_TO_M
        s.wind_north, s.wind_east, s.wind_down = wind_n, wind_e, wind_d
        s.wind_x, s.wind_y = wind_n * ch + wind_e * sh, -wind_n * sh + wind_e * ch
        # the log's row (its columns: STATE_ROW_COLUMNS), from the locals: nothing read twice
        self.row = (t, x, y, h, Vt, alpha, beta, p, q, r, phi, theta, psi, u, v, w, thrust, de, da, dr, h_dot,
                    wind_n, wind_e, -wind_d, hypot(x_dot, y_dot), atan2(y_dot, x_dot))
        return s

    def contacts(self) -> Contacts:
        """Which contacts touch the ground now (JSBSim's own weight-on-wheels flags)."""
        wheels = any(n.get_double_value() > 0.5 for _name, n in self._wheels)  # type: ignore[attr-defined]
        struck = tuple(name for name, n in self._structure if n.get_double_value() > 0.5)  # type: ignore[attr-defined]
        return Contacts(wheels, struck)

    def wheels_on_ground(self) -> bool:
        """True when any wheel carries weight (the per-step touchdown check)."""
        for _name, n in self._wheels:
            if n.get_double_value() > 0.5:  # type: ignore[attr-defined]
                return True
        return False

    def aero_forces_moments(self) -> tuple[float, float, float, float, float, float]:
        """JSBSim's aerodynamic body forces (N) and moments about the CG (N m), x fwd, y right, z down."""
        ex = self.exec
        return (ex["forces/fbx-aero-lbs"] * LBF_TO_N, ex["forces/fby-aero-lbs"] * LBF_TO_N,
                ex["forces/fbz-aero-lbs"] * LBF_TO_N, ex["moments/l-aero-lbsft"] * LBFFT_TO_NM,
                ex["moments/m-aero-lbsft"] * LBFFT_TO_NM, ex["moments/n-aero-lbsft"] * LBFFT_TO_NM)
