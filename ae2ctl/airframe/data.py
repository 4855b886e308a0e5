"""Aircraft data files (``aircraft/<name>/<name>.toml``): loading and validation.

The data file is the one source of truth for an airplane: the JSBSim XML generator
and the Python aerodynamic model both read it. Every problem with the file is a
:class:`~ae2ctl.errors.UserError` naming the file and the entry.
"""

from __future__ import annotations

import hashlib
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ..core.errors import UserError
from ..core.paths import aircraft_dir


@dataclass(frozen=True)
class Surface:
    """Deflection range of one control surface, degrees (Table 2.2)."""

    min_deg: float
    max_deg: float


@dataclass(frozen=True)
class Contact:
    """A ground contact point: structural frame (x aft, y right, z up), metres from the CG."""

    name: str
    location_m: tuple[float, float, float]
    steerable: bool = False


@dataclass(frozen=True)
class AircraftData:
    """Everything the project knows about one airplane, SI units (angles in the fits: deg)."""

    name: str
    description: str
    source: Path
    span_m: float
    chord_m: float
    wing_area_m2: float
    mass_kg: float
    Ixx_kgm2: float
    Iyy_kgm2: float
    Izz_kgm2: float
    Ixz_kgm2: float
    max_thrust_N: float
    thrust_offset_above_cg_m: float
    thrust_lag_s: float
    servo_b_per_s: float
    servo_a_per_s: float
    surfaces: Mapping[str, Surface]
    alpha_min_deg: float
    alpha_max_deg: float
    beta_max_abs_deg: float
    gear_spring_N_per_m: float
    gear_damping_N_s_per_m: float
    gear_static_friction: float
    gear_dynamic_friction: float
    gear_rolling_friction: float
    wheels: tuple[Contact, ...]
    structure_spring_N_per_m: float
    structure_damping_N_s_per_m: float
    structure_points: tuple[Contact, ...]
    coefficients: Mapping[str, float]

    @property
    def servo_dc_gain(self) -> float:
        """Steady surface deflection per unit PWM command, deg (-a_act/b_act, eq. 2.46)."""
        return -self.servo_a_per_s / self.servo_b_per_s


class _Reader:
    """Typed access to a parsed TOML table with errors that name file and entry."""

    def __init__(self, source: Path, table: Mapping[str, Any], prefix: str = "") -> None:
        self.source, self.table, self.prefix = source, table, prefix

    def _where(self, key: str) -> str:
        return f"{self.source}: entry '{self.prefix}{key}'"

    def sub(self, key: str) -> "_Reader":
        value = self.table.get(key)
        if not isinstance(value, Mapping):
            raise UserError(f"{self._where(key)} is missing: expected a [{self.prefix}{key}] table")
        return _Reader(self.source, value, f"{self.prefix}{key}.")

    def number(self, key: str, positive: bool = False) -> float:
        if key not in self.table:
            raise UserError(f"{self._where(key)} is missing: expected a number")
        value = self.table[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise UserError(f"{self._where(key)} is {value!r}: expected a finite number")
        if positive and value <= 0:
            raise UserError(f"{self._where(key)} is {value}: expected a positive number")
        return float(value)

    def text(self, key: str) -> str:
        value = self.table.get(key)
        if not isinstance(value, str):
            raise UserError(f"{self._where(key)} is {value!r}: expected a string")
        return value

    def vector3(self, key: str) -> tuple[float, float, float]:
        value = self.table.get(key)
        if (not isinstance(value, list) or len(value) != 3
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
            raise UserError(f"{self._where(key)} is {value!r}: expected three numbers [x, y, z] in metres")
        return (float(value[0]), float(value[1]), float(value[2]))

    def contacts(self, key: str) -> tuple[Contact, ...]:
        points = self.sub(key)
        if not points.table:
            raise UserError(f"{self._where(key)} is empty: expected at least one contact point")
        return tuple(
            Contact(name, points.sub(name).vector3("location_m"), bool(points.sub(name).table.get("steerable", False)))
            for name in points.table
        )


def load_aircraft_data(path: Path, required_coefficients: frozenset[str] | None = None) -> AircraftData:
    """Read and validate an aircraft data file.

    ``required_coefficients``: the coefficient names the aerodynamic model needs; a missing
    or unknown name is an error (an unknown one is most likely a typo).
    """
    path = Path(path)
    try:
        with path.open("rb") as handle:
            raw = tomllib.load(handle)
    except FileNotFoundError:
        raise UserError(f"{path}: no such aircraft data file") from None
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{path}: not valid TOML ({exc}): fix the syntax at that line") from None

    top = _Reader(path, raw)
    geometry, mass, thrust, servo = top.sub("geometry"), top.sub("mass"), top.sub("thrust"), top.sub("servo")
    surfaces_table = top.sub("surfaces")
    surfaces: dict[str, Surface] = {}
    for name in ("elevator", "aileron", "rudder"):
        s = surfaces_table.sub(name)
        lo, hi = s.number("min_deg"), s.number("max_deg")
        if not lo < 0.0 < hi:
            raise UserError(f"{path}: entry 'surfaces.{name}': expected min_deg < 0 < max_deg, got {lo}, {hi}")
        surfaces[name] = Surface(lo, hi)
    envelope, gear, structure = top.sub("envelope"), top.sub("gear"), top.sub("structure")

    coefficients_table = top.sub("coefficients")
    coefficients = {name: coefficients_table.number(name) for name in coefficients_table.table}
    if required_coefficients is not None:
        missing = sorted(required_coefficients - coefficients.keys())
        unknown = sorted(coefficients.keys() - required_coefficients)
        if missing:
            raise UserError(f"{path}: [coefficients] lacks {', '.join(missing)}: every coefficient of the "
                            f"model must be given ({len(required_coefficients)} in all)")
        if unknown:
            raise UserError(f"{path}: [coefficients] has unknown entries {', '.join(unknown)}: "
                            f"expected only the model's coefficient names (a typo?)")

    return AircraftData(
        name=top.sub("aircraft").text("name"),
        description=top.sub("aircraft").text("description"),
        source=path,
        span_m=geometry.number("span_m", positive=True),
        chord_m=geometry.number("chord_m", positive=True),
        wing_area_m2=geometry.number("wing_area_m2", positive=True),
        mass_kg=mass.number("mass_kg", positive=True),
        Ixx_kgm2=mass.number("Ixx_kgm2", positive=True),
        Iyy_kgm2=mass.number("Iyy_kgm2", positive=True),
        Izz_kgm2=mass.number("Izz_kgm2", positive=True),
        Ixz_kgm2=mass.number("Ixz_kgm2"),
        max_thrust_N=thrust.number("max_thrust_N", positive=True),
        thrust_offset_above_cg_m=thrust.number("offset_above_cg_m"),
        thrust_lag_s=thrust.number("lag_time_constant_s", positive=True),
        servo_b_per_s=servo.number("b_act_per_s"),
        servo_a_per_s=servo.number("a_act_per_s", positive=True),
        surfaces=surfaces,
        alpha_min_deg=envelope.number("alpha_min_deg"),
        alpha_max_deg=envelope.number("alpha_max_deg"),
        beta_max_abs_deg=envelope.number("beta_max_abs_deg", positive=True),
        gear_spring_N_per_m=gear.number("spring_N_per_m", positive=True),
        gear_damping_N_s_per_m=gear.number("damping_N_s_per_m", positive=True),
        gear_static_friction=gear.number("static_friction", positive=True),
        gear_dynamic_friction=gear.number("dynamic_friction", positive=True),
        gear_rolling_friction=gear.number("rolling_friction", positive=True),
        wheels=gear.contacts("wheels"),
        structure_spring_N_per_m=structure.number("spring_N_per_m", positive=True),
        structure_damping_N_s_per_m=structure.number("damping_N_s_per_m", positive=True),
        structure_points=structure.contacts("points"),
        coefficients=coefficients,
    )


def data_file(name: str, root: Path | None = None) -> Path:
    """Path of the data file of aircraft ``name`` (an unknown name is a UserError)."""
    folder = aircraft_dir(name, root)
    path = folder / f"{name}.toml"
    if not path.is_file():
        raise UserError(f"aircraft {name!r} has no data file {path}")
    return path


def data_digest(data_path: Path) -> str:
    """SHA-256 (hex) of a data file's bytes, line endings as LF: the mark every file generated from it carries."""
    return hashlib.sha256(Path(data_path).read_bytes().replace(b"\r\n", b"\n")).hexdigest()
