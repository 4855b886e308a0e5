"""The sensor data file of an airplane (``aircraft/<name>/sensors.toml``): loading and validation.

One table per sensor (``imu``, ``gnss``, ``baro``, ``pitot``, ``magnetometer``, ``rangefinder``),
each with its rate, delay and noise (every key required but the baro's ``offset_sd_m``); every problem
is one :class:`~ae2ctl.core.errors.UserError` naming the file, the entry and what is expected, before
anything runs.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import MISSING, dataclass, fields
from pathlib import Path

from ..core.errors import UserError


@dataclass(frozen=True)
class ImuConfig:
    """Gyros (rad/s) and accelerometers (m/s^2) at the CG; densities per sqrt(Hz), walks per sqrt(s)."""

    rate_hz: float
    delay_s: float
    gyro_noise_density_rps_rthz: float
    gyro_turn_on_bias_max_dps: float
    gyro_bias_walk_rps_rts: float
    accel_noise_density_mps2_rthz: float
    accel_turn_on_bias_max_mps2: float
    accel_bias_walk_mps2_rts: float


@dataclass(frozen=True)
class GnssConfig:
    """Position (runway frame, h up) with a Gauss-Markov error, and velocity over the ground."""

    rate_hz: float
    delay_s: float
    position_sd_horizontal_m: float
    position_sd_vertical_m: float
    position_correlation_time_s: float
    velocity_sd_mps: float


@dataclass(frozen=True)
class BaroConfig:
    """Barometric height above the runway: an offset at the start, white noise and a random-walk drift."""

    rate_hz: float
    delay_s: float
    noise_sd_m: float
    drift_walk_m_rts: float
    # the offset at the start of the flight (the field's pressure and temperature since the altimeter was set): drawn
    # per run from N(0, this); the EKF's prior on its baro bias
    offset_sd_m: float = 1.0


@dataclass(frozen=True)
class PitotConfig:
    """True airspeed from the pitot-static system."""

    rate_hz: float
    delay_s: float
    noise_sd_mps: float


@dataclass(frozen=True)
class MagnetometerConfig:
    """Heading relative to the runway (declination known)."""

    rate_hz: float
    delay_s: float
    noise_sd_deg: float


@dataclass(frozen=True)
class RangefinderConfig:
    """Downward slant range to the ground; nothing above ``max_range_m``."""

    rate_hz: float
    delay_s: float
    noise_sd_m: float
    noise_fraction_of_range: float
    max_range_m: float


SENSOR_TABLES = {"imu": ImuConfig, "gnss": GnssConfig, "baro": BaroConfig, "pitot": PitotConfig,
                 "magnetometer": MagnetometerConfig, "rangefinder": RangefinderConfig}
# Where each entry must lie, (low, high) in its key's unit: from a tactical-grade unit's figures to about a hundred
# times a hobby-grade one's, so that a typo (a bias of 1000 deg/s, a GNSS at 1e-9 Hz) is refused before it flies.
# Noises that the EKF divides by (the GNSS, baro, pitot and magnetometer sds) must be above zero.
SENSOR_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "imu": {"rate_hz": (10.0, 1000.0), "delay_s": (0.0, 0.1), "gyro_noise_density_rps_rthz": (0.0, 0.05),
            "gyro_turn_on_bias_max_dps": (0.0, 10.0), "gyro_bias_walk_rps_rts": (0.0, 1e-2),
            "accel_noise_density_mps2_rthz": (0.0, 0.5), "accel_turn_on_bias_max_mps2": (0.0, 2.0),
            "accel_bias_walk_mps2_rts": (0.0, 0.05)},
    "gnss": {"rate_hz": (0.5, 100.0), "delay_s": (0.0, 1.0), "position_sd_horizontal_m": (0.001, 50.0),
             "position_sd_vertical_m": (0.001, 50.0), "position_correlation_time_s": (0.1, 3600.0),
             "velocity_sd_mps": (0.001, 10.0)},
    "baro": {"rate_hz": (1.0, 1000.0), "delay_s": (0.0, 1.0), "noise_sd_m": (0.001, 20.0),
             "drift_walk_m_rts": (0.0, 1.0), "offset_sd_m": (0.0, 50.0)},
    "pitot": {"rate_hz": (1.0, 1000.0), "delay_s": (0.0, 1.0), "noise_sd_mps": (0.001, 10.0)},
    "magnetometer": {"rate_hz": (1.0, 1000.0), "delay_s": (0.0, 1.0), "noise_sd_deg": (0.01, 30.0)},
    "rangefinder": {"rate_hz": (1.0, 1000.0), "delay_s": (0.0, 1.0), "noise_sd_m": (0.0, 5.0),
                    "noise_fraction_of_range": (0.0, 0.2), "max_range_m": (1.0, 500.0)},
}


@dataclass(frozen=True)
class SensorSuiteConfig:
    """Every sensor of an airplane (see ``aircraft/ae2/sensors.toml`` for the figures and their sources)."""

    source: Path
    imu: ImuConfig
    gnss: GnssConfig
    baro: BaroConfig
    pitot: PitotConfig
    magnetometer: MagnetometerConfig
    rangefinder: RangefinderConfig


def sensor_file(aircraft: str, root: Path | None = None) -> Path:
    """``sensors.toml`` beside the aircraft's XML (``aircraft/<name>/`` under the JSBSim root for the AE-2); an
    aircraft without one (the jsbsim package's) is a UserError naming ``--sensor-file``."""
    from ..airframe.catalog import find_aircraft

    source = find_aircraft(aircraft, root)
    path = source.folder / "sensors.toml"
    if source.data_file is None and not path.is_file():
        raise UserError(f"aircraft {aircraft!r} has no sensor data file ({path} does not exist): give one with "
                        f"--sensor-file FILE (aircraft/ae2/sensors.toml shows the format)")
    return path


def load_sensor_config(path: Path, sim_rate_hz: float) -> SensorSuiteConfig:
    """Read and check a sensor data file; ``sim_rate_hz``: the rate sensors are read at (the autopilot's),
    no sensor may sample faster."""
    from ..core.textfile import read_text_file
    text = read_text_file(path, f"{path}", "sensor data file (TOML, one table per sensor: "
                          f"{', '.join(SENSOR_TABLES)})")
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{path}: not valid TOML ({exc}): fix the syntax at that line") from None
    unknown = sorted(set(table) - set(SENSOR_TABLES))
    if unknown:
        raise UserError(f"{path}: unknown sensor [{unknown[0]}]: expected one of {', '.join(SENSOR_TABLES)}")
    configs = {}
    for name, cls in SENSOR_TABLES.items():
        entry = table.get(name)
        if not isinstance(entry, dict):
            raise UserError(f"{path}: [{name}] is missing: expected a table with "
                            f"{', '.join(f.name for f in fields(cls))}")
        names = [f.name for f in fields(cls)]
        optional = {f.name: f.default for f in fields(cls) if f.default is not MISSING}
        extra = sorted(set(entry) - set(names))
        if extra:
            raise UserError(f"{path}: entry '{name}.{extra[0]}' is unknown: expected {', '.join(names)}")
        values = {}
        for key in names:
            where = f"{path}: entry '{name}.{key}'"
            if key not in entry:
                if key in optional:
                    values[key] = optional[key]
                    continue
                raise UserError(f"{where} is missing: expected a number")
            value = entry[key]
            lo, hi = SENSOR_RANGES[name][key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise UserError(f"{where} is {value!r}: expected a number in {lo:g}..{hi:g}")
            if not lo <= value <= hi:
                raise UserError(f"{where} is {value:g}: expected {lo:g}..{hi:g}")
            values[key] = float(value)
        if values["rate_hz"] > sim_rate_hz * (1 + 1e-9):
            raise UserError(f"{path}: entry '{name}.rate_hz' is {values['rate_hz']:g}: expected at most the "
                            f"simulation's rate, {sim_rate_hz:g} Hz (sensors are read at each autopilot step: "
                            f"--control-rate-hz)")
        if values["delay_s"] > 1.0:
            raise UserError(f"{path}: entry '{name}.delay_s' is {values['delay_s']:g}: expected at most 1 s")
        configs[name] = cls(**values)
    return SensorSuiteConfig(path, **configs)
