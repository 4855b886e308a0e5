"""A landing scenario and its success criteria: the values, their ranges, the TOML file that holds them.

Light on purpose (no JSBSim): the CLI's flags and a batch's configurations read it.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

from ..core.errors import UserError
from ..core.types import State
from ..core.units import R2D
from ..environment.wind import WindConfig, parse_wind, wind_toml
from ..guidance.path import GLIDESLOPE_RANGE_DEG
from ..sensors.suite import SensorFaults, parse_sensor_faults, sensor_faults_toml
from .airframe_differences import AirframeDifferences, airframe_toml, parse_airframe


# Where each scenario value must lie (in its key's unit); the CLI's flags take the same ranges.
# (touchdown_sink_mps from 0.05 m/s: slower, the exponential flare aims a few mm below the ground and floats)
SCENARIO_RANGES: dict[str, tuple[float, float]] = {
    "x0_m": (-20000.0, 3000.0), "y0_m": (-5000.0, 5000.0), "h0_m": (1.0, 2000.0), "psi0_deg": (-180.0, 180.0),
    "airspeed_mps": (12.0, 28.0), "touchdown_x_m": (0.0, 2000.0), "touchdown_sink_mps": (0.05, 5.0),
    "glideslope_deg": GLIDESLOPE_RANGE_DEG, "aim_point_x_m": (-2000.0, 2000.0), "touchdown_pitch_deg": (2.0, 8.0),
    "rollout_s": (0.0, 60.0), "max_duration_s": (0.0, 7200.0), "control_rate_hz": (10.0, 120.0),
    "log_rate_hz": (1.0, 120.0),
    "approach_bank_deg": (10.0, 30.0), "final_length_m": (300.0, 5000.0), "pattern_height_max_m": (20.0, 2000.0),
    "gate_height_m": (0.0, 100.0), "gust_angle_gain": (0.0, 2.0),
}
SEED_RANGE = (0, 2**31 - 1)
# the values whose range is the aircraft's (ae2ctl.scenarios.profile): their flags take any number and the
# scenario's check names the aircraft's range, before the run
AIRCRAFT_RANGED = ("airspeed_mps", "touchdown_pitch_deg")
ESTIMATORS = ("truth", "ekf")  # what the autopilot flies on: the true state, or the EKF on the sensor suite
# the autopilot's rate loop: the thesis's inversion of the model's moments, or the incremental one
# (ae2ctl.control.indi) that measures them
INNER_LOOPS = ("ndi", "indi")
FDM_RATE_HZ = 120.0  # JSBSim's rate (ae2ctl.sim.fdm.DEFAULT_DT_S): the autopilot's rate divides it


@dataclass(frozen=True)
class Scenario:
    """A landing: where it starts and what touchdown it aims for. Keys carry their units."""

    x0_m: float = -2000.0
    y0_m: float = 0.0
    h0_m: float = 100.0
    psi0_deg: float = 0.0
    airspeed_mps: float = 20.0
    touchdown_x_m: float = 100.0
    touchdown_sink_mps: float = 0.3
    glideslope_deg: float = 4.0
    aim_point_x_m: float = 60.0
    touchdown_pitch_deg: float = 6.0
    rollout_s: float = 3.0
    max_duration_s: float = 0.0  # 0: sized from the path (see duration_limit_s)
    seed: int = 1  # turbulence's random seed: the same seed, the same run, bit for bit
    control_rate_hz: float = 120.0  # the autopilot's rate (sensors to inputs); 120: every JSBSim step
    log_rate_hz: float = 120.0  # log.csv's rows per second, dividing JSBSim's 120 Hz; 120: every JSBSim step
    # the approach from anywhere (a start the direct approach cannot fly): its turns' bank at the ground speed the
    # mean wind gives, the straight final before the glideslope, the highest final it may choose
    approach_bank_deg: float = 20.0
    final_length_m: float = 400.0
    pattern_height_max_m: float = 150.0
    gate_height_m: float = 15.0  # the stabilised-approach gate on the glideslope (0: none; see ApproachGuidance)
    # the pitch law's answer to a vertical gust (LandingGains.gust_angle_gain): 0, the thesis's law (4.16); 1, the
    # nose turned down by the gust's angle of attack, its nose-to-velocity angle low-passed (design note N32)
    gust_angle_gain: float = 0.0
    estimator: str = "truth"  # "truth": the true state; "ekf": the sensors of aircraft/<name>/sensors.toml and the EKF
    # another sensor data file for the EKF ("": aircraft/<name>/sensors.toml); relative: from the working directory,
    # else from the JSBSim root (so "aircraft/ae2/sensors_rtk.toml" is found from anywhere)
    sensor_file: str = ""
    # "indi": the incremental rate loop (ae2ctl.control.indi), the AE-2's; "ndi": the thesis's (3.19-3.25), the
    # stock aircraft's (ae2ctl.scenarios.profile)
    inner_loop: str = "indi"
    wind: WindConfig = WindConfig()  # the [wind] table (ae2ctl.environment.wind)
    sensor_faults: SensorFaults = SensorFaults()  # the [sensor_faults] table (ae2ctl.sensors.suite), for the EKF
    # the [airframe] table (ae2ctl.scenarios.airframe_differences): JSBSim's airplane differs from the autopilot's model
    airframe: AirframeDifferences = AirframeDifferences()


    def __post_init__(self) -> None:
        """``wind``, ``sensor_faults`` and ``airframe`` given as tables (dicts, as a scenario file gives them:
        ``Scenario(wind={"speed_mps": 4, "from_deg": 90})``) become their objects, checked as the file's are."""
        tables = {name: getattr(self, name) for name in ("wind", "sensor_faults", "airframe")
                  if isinstance(getattr(self, name), dict)}
        if tables:
            parsed = Scenario().replace(**tables)
            for name in tables:
                object.__setattr__(self, name, getattr(parsed, name))
    @classmethod
    def from_toml(cls, path: "str | Path", base: "Scenario | None" = None) -> "Scenario":
        """The scenario of a TOML file (top-level keys, ``[wind]``, ``[sensor_faults]``, ``[airframe]``) over
        ``base`` (None: the AE-2's defaults); its ``[criteria]`` are read by :func:`load_criteria`."""
        return load_scenario(Path(path), base=base if base is not None else cls())

    def replace(self, **keys) -> "Scenario":
        """This scenario with ``keys`` over it, each as a scenario file gives it (``x0_m=-1500``,
        ``wind={"speed_mps": 4, "from_deg": 90}``: a table replaces the whole table) or as the object itself
        (a :class:`~ae2ctl.environment.wind.WindConfig`, ...). A bad key or value: a UserError naming it."""
        objects = {k: v for k, v in keys.items() if isinstance(v, (WindConfig, SensorFaults, AirframeDifferences))}
        table = {k: v for k, v in keys.items() if k not in objects}
        known = {f.name for f in fields(Scenario)}
        for name, value in objects.items():
            expected = {"wind": WindConfig, "sensor_faults": SensorFaults, "airframe": AirframeDifferences}.get(name)
            if expected is None or not isinstance(value, expected):
                raise UserError(f"{name} = {value!r}: expected {'a ' + expected.__name__ if expected else 'one of '}"
                                f"{'' if expected else ', '.join(sorted(known))}")
        return replace(scenario_from_table(table, "", self), **objects)

    def to_toml(self, criteria: "LandingCriteria | None" = None) -> str:
        """This scenario (and ``criteria``) as a TOML scenario file (:func:`scenario_toml`)."""
        return scenario_toml(self, criteria)

    def validated(self, ranges: dict[str, tuple[float, float]] | None = None) -> "Scenario":
        """This scenario, or a UserError naming the first value out of its range (``ranges``: the aircraft's,
        :func:`~ae2ctl.scenarios.profile.profile_for`; None: the AE-2's ``SCENARIO_RANGES``)."""
        ranges = ranges or SCENARIO_RANGES
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not SEED_RANGE[0] <= self.seed <= SEED_RANGE[1]:
            raise UserError(f"--seed {self.seed!r}: expected a whole number in {SEED_RANGE[0]}..{SEED_RANGE[1]}")
        if self.estimator not in ESTIMATORS:
            raise UserError(f"--estimator {self.estimator!r}: expected one of {', '.join(ESTIMATORS)}")
        if self.inner_loop not in INNER_LOOPS:
            raise UserError(f"--inner-loop {self.inner_loop!r}: expected one of {', '.join(INNER_LOOPS)}")
        if self.sensor_file and self.estimator != "ekf":
            raise UserError("--sensor-file is the EKF's sensor suite: set estimator = 'ekf' (or --estimator ekf)")
        if self.sensor_faults.any and self.estimator != "ekf":
            raise UserError("[sensor_faults] act on the sensor suite: set estimator = 'ekf' (or --estimator ekf)")
        if not isinstance(self.airframe, AirframeDifferences):
            raise UserError(f"airframe {self.airframe!r}: expected an [airframe] table")
        if not isinstance(self.wind, WindConfig):
            raise UserError(f"wind {self.wind!r}: expected a [wind] table")
        for key, slowest in (("control_rate_hz", 10.0), ("log_rate_hz", 1.0)):
            rate = getattr(self, key)
            every = FDM_RATE_HZ / rate if isinstance(rate, (int, float)) and not isinstance(rate, bool) and rate > 0 \
                else math.nan
            if not (every == every and abs(every - round(every)) < 1e-9):
                rates = ", ".join(f"{FDM_RATE_HZ / n:g}" for n in range(1, int(FDM_RATE_HZ) + 1)
                                  if FDM_RATE_HZ % n == 0 and FDM_RATE_HZ / n >= slowest)
                shown = f"{rate:g}" if isinstance(rate, (int, float)) and not isinstance(rate, bool) else repr(rate)
                raise UserError(f"{_flag(key)} {shown}: expected a rate that divides JSBSim's {FDM_RATE_HZ:g} Hz: "
                                f"{rates}")
        for f in fields(self):
            if f.name not in ranges:
                continue
            value = getattr(self, f.name)
            lo, hi = ranges[f.name]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise UserError(f"{_flag(f.name)} {value!r}: expected a number in {lo:g}..{hi:g}")
            if not lo <= value <= hi:
                raise UserError(f"{_flag(f.name)} {value:g}: expected {lo:g}..{hi:g}")
        return self


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _read_toml(path: Path) -> dict:
    from ..core.textfile import read_text_file
    text = read_text_file(path, f"--scenario {path}", "a scenario file (TOML)")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"--scenario {path}: not valid TOML ({exc})") from None


def load_scenario(path: Path, overrides: dict[str, float] | None = None, base: Scenario = Scenario()) -> Scenario:
    """Read a TOML scenario (top-level keys are Scenario's fields) over ``base`` (an aircraft's defaults),
    then apply ``overrides``.

    An optional ``[criteria]`` table sets the success criteria (see :func:`load_criteria`).
    """
    raw = _read_toml(path)
    raw.pop("criteria", None)
    return with_overrides(scenario_from_table(raw, f"--scenario {path}: ", base), overrides or {})


def scenario_from_table(raw: dict, where: str = "", base: Scenario = Scenario()) -> Scenario:
    """A Scenario from a scenario file's table (its top-level keys, ``[wind]``...); ``where`` prefixes errors."""
    known = {f.name for f in fields(Scenario)}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise UserError(f"{where}unknown keys {', '.join(unknown)}; expected some of {', '.join(sorted(known))}")
    values: dict = {}
    for key, value in raw.items():
        if key == "wind":
            try:
                values["wind"] = parse_wind(value)
            except UserError as exc:
                raise UserError(f"{where}{exc}") from None
        elif key == "seed":
            if isinstance(value, bool) or not isinstance(value, int):
                raise UserError(f"{where}seed = {value!r}: expected a whole number")
            values["seed"] = value
        elif key == "sensor_faults":
            values["sensor_faults"] = parse_sensor_faults(value, where=where)
        elif key == "airframe":
            values["airframe"] = parse_airframe(value, where=where)
        elif key == "sensor_file":
            if not isinstance(value, str):
                raise UserError(f"{where}sensor_file = {value!r}: expected a path (a string)")
            values["sensor_file"] = value
        elif key == "estimator":
            if value not in ESTIMATORS:
                raise UserError(f"{where}estimator = {value!r}: expected one of {', '.join(ESTIMATORS)}")
            values["estimator"] = value
        elif key == "inner_loop":
            if value not in INNER_LOOPS:
                raise UserError(f"{where}inner_loop = {value!r}: expected one of {', '.join(INNER_LOOPS)}")
            values["inner_loop"] = value
        elif isinstance(value, bool) or not isinstance(value, (int, float)):
            raise UserError(f"{where}{key} = {value!r}: expected a number")
        else:
            values[key] = float(value)
    return replace(base, **values)


WIND_FLAGS = ("wind_speed_mps", "wind_from_deg", "turbulence", "turbulence_w20_mps", "turbulence_model")


def with_overrides(scenario: Scenario, overrides: dict) -> Scenario:
    """The scenario with flag values over it: scenario keys, ``seed``, and the wind flags (``wind_speed_mps`` ...)."""
    overrides = dict(overrides)
    wind = {name.removeprefix("wind_"): overrides.pop(name) for name in WIND_FLAGS if name in overrides}
    if wind:
        table = {"speed_mps": scenario.wind.speed_mps, "from_deg": scenario.wind.from_deg,
                 "turbulence": scenario.wind.turbulence, "turbulence_model": scenario.wind.turbulence_model}
        if scenario.wind.turbulence_w20_mps is not None:
            table["turbulence_w20_mps"] = scenario.wind.turbulence_w20_mps
        table.update(wind)
        parsed = parse_wind(table, where="--wind: ")
        overrides["wind"] = replace(parsed, gusts=scenario.wind.gusts, downburst=scenario.wind.downburst)
    return replace(scenario, **overrides)


def scenario_toml(s: Scenario, criteria: "LandingCriteria | None" = None) -> str:
    """The scenario (and its success criteria) as a TOML file a user can edit and pass back with --scenario."""
    lines = ["# ae2ctl landing scenario (ae2ctl land --scenario FILE); units in the key names"]
    lines += [f"{f.name} = {getattr(s, f.name)!r}" for f in fields(s)
              if f.name not in ("wind", "sensor_faults", "airframe")]
    c = criteria or LandingCriteria()
    lines += ["", "[criteria]  # what counts as a successful touchdown"]
    lines += [f"{k} = {list(v) if isinstance(v, tuple) else v!r}" for k, v in asdict(c).items()]
    lines += [""] + wind_toml(s.wind)
    faults = sensor_faults_toml(s.sensor_faults)
    lines += ([""] + faults) if faults else []
    airframe = airframe_toml(s.airframe)
    lines += ([""] + airframe) if airframe else []
    return "\n".join(lines) + "\n"


def load_criteria(path: Path, base: "LandingCriteria | None" = None) -> "LandingCriteria":
    """The ``[criteria]`` table of a scenario file over ``base`` (an aircraft's defaults; no table: those)."""
    return criteria_from_table(_read_toml(path).get("criteria", {}), f"--scenario {path}: ", base)


def criteria_from_table(table: object, where: str = "", base: "LandingCriteria | None" = None) -> "LandingCriteria":
    """The criteria of a ``[criteria]`` table over ``base`` (None: the AE-2's defaults); ``where`` prefixes errors."""
    if not isinstance(table, dict):
        raise UserError(f"{where}criteria must be a table ([criteria])")
    known = {f.name for f in fields(LandingCriteria)}
    unknown = sorted(set(table) - known)
    if unknown:
        raise UserError(f"{where}unknown criteria {', '.join(unknown)}; expected some of "
                        f"{', '.join(sorted(known))}")
    values: dict = {}
    for key, value in table.items():
        if key == "pitch_range_deg":
            if (not isinstance(value, list) or len(value) != 2
                    or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                               for v in value)
                    or value[0] >= value[1]):
                raise UserError(f"{where}criteria.pitch_range_deg = {value!r}: expected [min, max] deg, "
                                f"finite, min < max")
            values[key] = (float(value[0]), float(value[1]))
        elif (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value)
              or not value > 0):
            raise UserError(f"{where}criteria.{key} = {value!r}: expected a positive finite number "
                            f"(for no limit, a large one such as 1e6)")
        else:
            values[key] = float(value)
    return replace(base or LandingCriteria(), **values)


@dataclass(frozen=True)
class LandingCriteria:
    """What a successful touchdown is (the defaults are the project's landing criteria; each is configurable)."""

    max_along_error_m: float = 10.0
    max_cross_error_m: float = 1.0
    max_sink_mps: float = 0.5
    pitch_range_deg: tuple[float, float] = (0.0, 8.0)
    max_abs_bank_deg: float = 5.0
    max_drift_mps: float = 1.5  # ground velocity along the body's y axis at touchdown: what loads the gear sideways

    def failures(self, td: State, target_x_m: float, struck: tuple[str, ...]) -> list[str]:
        """Why a touchdown misses the criteria (empty when it meets them)."""
        out = []
        if abs(td.x - target_x_m) > self.max_along_error_m:
            out.append(f"touchdown {td.x - target_x_m:+.1f} m from the target along the runway "
                       f"(limit {self.max_along_error_m:g} m)")
        if abs(td.y) > self.max_cross_error_m:
            out.append(f"touchdown {td.y:+.2f} m off the centre line (limit {self.max_cross_error_m:g} m)")
        if -td.h_dot > self.max_sink_mps:
            out.append(f"sink rate {-td.h_dot:.2f} m/s (limit {self.max_sink_mps:g} m/s)")
        lo, hi = self.pitch_range_deg
        if not lo <= td.theta * R2D <= hi:
            out.append(f"pitch {td.theta * R2D:.1f} deg outside {lo:g}..{hi:g} deg")
        if abs(td.phi * R2D) > self.max_abs_bank_deg:
            out.append(f"bank {td.phi * R2D:+.1f} deg (limit {self.max_abs_bank_deg:g} deg)")
        if abs(td.v) > self.max_drift_mps:
            out.append(f"sideways drift {td.v:+.2f} m/s at touchdown (limit {self.max_drift_mps:g} m/s)")
        if struck:
            out.append(f"structure contact at touchdown: {', '.join(struck)}")
        return out
