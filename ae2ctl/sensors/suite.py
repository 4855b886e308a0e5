"""The sensor suite of a small UAV: IMU, GNSS, barometer, pitot, magnetometer, laser rangefinder.

Each sensor reads JSBSim's truth (the loop's true state, and the specific force JSBSim computes at
the eyepoint, which the AE-2's XML puts at the CG) and reports at its own rate, with its own noise,
bias and delay (:mod:`ae2ctl.sensors.config`). Noise is drawn from one generator per sensor, all
derived from the scenario's seed: the same seed, the same readings. Besides the sensors the suite
reports each step the servo positions (the potentiometer feedback the actuator controller of
eq. 3.31 uses; taken exact) and the air density (from the air data computer; taken exact).

Readings (:class:`~ae2ctl.core.types.Reading`), SI, runway frame (x along, y right, h up):
``imu`` (p, q, r, fx, fy, fz: body rates and specific force, body axes), ``gnss_position`` (x, y, h),
``gnss_velocity`` (x_dot, y_dot, h_dot), ``baro`` (h), ``pitot`` (Vt), ``magnetometer`` (psi),
``rangefinder`` (slant range), ``servos`` (elevator, aileron, rudder, rad), ``air`` (rho, kg/m^3).
A GNSS receiver reports latitude, longitude and altitude; converting them to the runway frame is
exact arithmetic (:class:`~ae2ctl.sim.runway.Runway`) and is left out here.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..core.types import Measurements, Reading, State
from ..core.units import FT_TO_M
from .config import SensorSuiteConfig
from ..core.angles import wrap_rad

_SENSORS = ("imu", "gnss", "baro", "pitot", "magnetometer", "rangefinder")
_BLOCK = 2048


class _Normals:
    """Standard normal draws from one generator, a block at a time (one numpy call per block)."""

    def __init__(self, rng: np.random.Generator, width: int) -> None:
        self._rng, self._width = rng, width
        self._rows: list[list[float]] = []

    def __call__(self) -> list[float]:
        if not self._rows:
            self._rows = self._rng.standard_normal((_BLOCK, self._width)).tolist()
            self._rows.reverse()
        return self._rows.pop()


@dataclass(frozen=True)
class SensorFaults:
    """Faults injected into the readings (times in s of simulation time; None: no such fault).

    ``gnss_dropout_s``: (start, end) with no GNSS report; ``rangefinder_dropout_s``: (start, end) with
    no range; ``rangefinder_spike_t_s`` and ``rangefinder_spike_m``: metres added to the one reading at
    that time; ``pitot_frozen_from_s``: the airspeed reading stays at its value from that time on;
    ``rangefinder_stuck_from_s``: the range reading stays at its value from that time on (reported at the
    sensor's rate, whatever the height); ``magnetometer_offset_deg``: added to every heading reading (a
    misaligned or uncalibrated magnetometer). No rangefinder at all: ``rangefinder_dropout_s = [0, 7200]``.
    The scenario file's ``[sensor_faults]`` table takes the same keys.
    """

    gnss_dropout_s: tuple[float, float] | None = None
    rangefinder_dropout_s: tuple[float, float] | None = None
    rangefinder_spike_t_s: float | None = None
    rangefinder_spike_m: float = 0.0
    pitot_frozen_from_s: float | None = None
    rangefinder_stuck_from_s: float | None = None
    magnetometer_offset_deg: float | None = None

    @property
    def any(self) -> bool:
        return any(v is not None for v in (self.gnss_dropout_s, self.rangefinder_dropout_s,
                                           self.rangefinder_spike_t_s, self.pitot_frozen_from_s,
                                           self.rangefinder_stuck_from_s, self.magnetometer_offset_deg))

    def description(self) -> str:
        """The injected faults as their keys and values (``gnss_dropout_s = [90.0, 120.0]``), for a failure reason."""
        return ", ".join(f"{k} = {list(v) if isinstance(v, tuple) else v!r}" for k, v in vars(self).items()
                         if v is not None and not (k == "rangefinder_spike_m" and self.rangefinder_spike_t_s is None))


FAULT_TIME_RANGE_S = (0.0, 7200.0)  # a fault's times, s of simulation time (the longest run, max_duration_s)
FAULT_RANGES = {"rangefinder_spike_m": (-100.0, 100.0),  # metres added to one range reading
                "magnetometer_offset_deg": (-180.0, 180.0)}  # degrees added to every heading reading
_FAULT_UNITS = {"rangefinder_spike_m": " m", "magnetometer_offset_deg": " deg"}


def parse_sensor_faults(table: object, where: str = "") -> SensorFaults:
    """A ``[sensor_faults]`` table, or a UserError naming the key and what is expected."""
    from ..core.errors import UserError
    if not isinstance(table, dict):
        raise UserError(f"{where}sensor_faults must be a table ([sensor_faults])")
    known = [f for f in SensorFaults.__dataclass_fields__]
    values: dict = {}
    for key, value in table.items():
        if key not in known:
            raise UserError(f"{where}sensor_faults.{key} is unknown: expected some of {', '.join(known)}")
        if key.endswith("dropout_s"):
            if (not isinstance(value, list) or len(value) != 2
                    or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0
                               for v in value) or value[0] >= value[1]):
                raise UserError(f"{where}sensor_faults.{key} = {value!r}: expected [start, end] s, 0 <= start < end")
            values[key] = (float(value[0]), float(value[1]))
        else:
            lo, hi = FAULT_RANGES.get(key, FAULT_TIME_RANGE_S)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or \
                    not lo <= value <= hi:
                raise UserError(f"{where}sensor_faults.{key} = {value!r}: expected a number in {lo:g}..{hi:g}"
                                + _FAULT_UNITS.get(key, " s"))
            values[key] = float(value)
    if "rangefinder_spike_m" in values and "rangefinder_spike_t_s" not in values:
        raise UserError(f"{where}sensor_faults.rangefinder_spike_m without rangefinder_spike_t_s: give the spike's "
                        f"time (s) too")
    return SensorFaults(**values)


def sensor_faults_toml(faults: SensorFaults) -> list[str]:
    """The ``[sensor_faults]`` table's lines (none when there is no fault)."""
    if not faults.any:
        return []
    lines = ["[sensor_faults]  # faults injected into the sensor readings (estimator = 'ekf')"]
    for key, value in vars(faults).items():
        if value is None or (key == "rangefinder_spike_m" and faults.rangefinder_spike_t_s is None):
            continue
        lines.append(f"{key} = {list(value) if isinstance(value, tuple) else value!r}")
    return lines


@dataclass
class _Schedule:
    period_s: float
    delay_s: float = 0.0  # from the sample's time to its report's
    next_t: float = 0.0
    queue: deque = field(default_factory=deque)

    def due(self, t: float) -> bool:
        if t + 1e-9 >= self.next_t:
            self.next_t += self.period_s
            if self.next_t <= t:  # a long pause (or the first call after a late start): no backlog
                self.next_t = t + self.period_s
            return True
        return False


class SensorSuite:
    """The ``Sensors`` role with real sensors (see the module docstring); one instance per run."""

    def __init__(self, config: SensorSuiteConfig, seed: int, gravity_mps2: float = 9.80665,
                 faults: SensorFaults | None = None) -> None:
        self.config, self.faults = config, faults or SensorFaults()
        streams = np.random.SeedSequence([int(seed), 0x5E45]).spawn(len(_SENSORS))
        rngs = {name: np.random.default_rng(s) for name, s in zip(_SENSORS, streams)}
        c = config
        self._schedules = {name: _Schedule(1.0 / getattr(c, name).rate_hz, getattr(c, name).delay_s)
                           for name in _SENSORS}
        imu = c.imu
        rng = rngs["imu"]
        self.gyro_bias = (rng.uniform(-1.0, 1.0, 3) * math.radians(imu.gyro_turn_on_bias_max_dps)).tolist()
        self.accel_bias = (rng.uniform(-1.0, 1.0, 3) * imu.accel_turn_on_bias_max_mps2).tolist()
        self._imu_noise = _Normals(rng, 12)
        dt = 1.0 / imu.rate_hz
        self._gyro_sd = imu.gyro_noise_density_rps_rthz * math.sqrt(imu.rate_hz)
        self._accel_sd = imu.accel_noise_density_mps2_rthz * math.sqrt(imu.rate_hz)
        self._gyro_walk = imu.gyro_bias_walk_rps_rts * math.sqrt(dt)
        self._accel_walk = imu.accel_bias_walk_mps2_rts * math.sqrt(dt)
        g = c.gnss
        rng = rngs["gnss"]
        self._gnss_sd = (g.position_sd_horizontal_m, g.position_sd_horizontal_m, g.position_sd_vertical_m)
        self.gnss_error = [sd * n for sd, n in zip(self._gnss_sd, rng.standard_normal(3).tolist())]  # stationary start
        self._gnss_a = math.exp(-1.0 / (g.rate_hz * g.position_correlation_time_s))
        self._gnss_noise = _Normals(rng, 6)
        self.baro_drift = c.baro.offset_sd_m * float(rngs["baro"].standard_normal())  # the offset at the start, m
        self._baro_noise = _Normals(rngs["baro"], 2)
        self._pitot_noise = _Normals(rngs["pitot"], 1)
        self._mag_noise = _Normals(rngs["magnetometer"], 1)
        self._range_noise = _Normals(rngs["rangefinder"], 1)
        self._pitot_frozen: float | None = None
        self._range_stuck: float | None = None
        self._accel_getters = None
        self._measurements = Measurements()
        sch = self._schedules
        self._imu_s, self._gnss_s, self._baro_s, self._pitot_s, self._mag_s, self._range_s = (
            sch[name] for name in _SENSORS)

    def _release(self, name: str, t: float, reading: Reading | None, out: list[Reading]) -> None:
        """Queue a reading for its delay; hand over those whose time has come."""
        schedule = self._schedules[name]
        queue = schedule.queue
        if reading is not None:
            if not queue and schedule.delay_s == 0.0:  # nothing waiting and no delay: handed over now
                out.append(reading)
                return
            queue.append((reading.t_valid_s + schedule.delay_s, reading))
        while queue and queue[0][0] <= t + 1e-9:
            out.append(queue.popleft()[1])

    def measure(self, fdm, truth: State) -> Measurements:  # noqa: D102 - see Sensors
        if self._accel_getters is None:
            pm = fdm.exec.get_property_manager()
            self._accel_getters = [pm.get_node(f"accelerations/a-pilot-{a}-ft_sec2", True).get_double_value
                                   for a in "xyz"]
        t, s, c, faults = truth.t, truth, self.config, self.faults
        out: list[Reading] = [Reading("servos", t, (s.elevator, s.aileron, s.rudder)), Reading("air", t, (s.rho,))]
        reading = None
        if self._imu_s.due(t):
            n = self._imu_noise()
            bg, ba = self.gyro_bias, self.accel_bias
            for i in range(3):
                bg[i] += self._gyro_walk * n[6 + i]
                ba[i] += self._accel_walk * n[9 + i]
            fx, fy, fz = (get() * FT_TO_M for get in self._accel_getters)
            gs, as_ = self._gyro_sd, self._accel_sd
            reading = Reading("imu", t, (s.p + bg[0] + gs * n[0], s.q + bg[1] + gs * n[1], s.r + bg[2] + gs * n[2],
                                         fx + ba[0] + as_ * n[3], fy + ba[1] + as_ * n[4], fz + ba[2] + as_ * n[5]))
        if reading is not None or self._imu_s.queue:  # (nothing to release otherwise)
            self._release("imu", t, reading, out)

        position = velocity = None
        if self._gnss_s.due(t):
            n = self._gnss_noise()
            a = self._gnss_a
            b = math.sqrt(1.0 - a * a)
            e = self.gnss_error
            for i in range(3):
                e[i] = a * e[i] + b * self._gnss_sd[i] * n[i]
            sv = c.gnss.velocity_sd_mps
            dropped = faults.gnss_dropout_s is not None and faults.gnss_dropout_s[0] <= t < faults.gnss_dropout_s[1]
            if not dropped:
                position = Reading("gnss_position", t, (s.x + e[0], s.y + e[1], s.h + e[2]))
                velocity = Reading("gnss_velocity", t, (s.x_dot + sv * n[3], s.y_dot + sv * n[4], s.h_dot + sv * n[5]))
        if position is not None or self._gnss_s.queue:
            self._release("gnss", t, position, out)
            self._release("gnss", t, velocity, out)

        reading = None
        if self._baro_s.due(t):
            n = self._baro_noise()
            self.baro_drift += c.baro.drift_walk_m_rts * math.sqrt(1.0 / c.baro.rate_hz) * n[1]
            reading = Reading("baro", t, (s.h + self.baro_drift + c.baro.noise_sd_m * n[0],))
        if reading is not None or self._baro_s.queue:
            self._release("baro", t, reading, out)

        reading = None
        if self._pitot_s.due(t):
            value = s.Vt + c.pitot.noise_sd_mps * self._pitot_noise()[0]
            if faults.pitot_frozen_from_s is not None and t >= faults.pitot_frozen_from_s:
                if self._pitot_frozen is None:
                    self._pitot_frozen = value
                value = self._pitot_frozen
            reading = Reading("pitot", t, (value,))
        if reading is not None or self._pitot_s.queue:
            self._release("pitot", t, reading, out)

        reading = None
        if self._mag_s.due(t):
            psi = s.psi + math.radians(c.magnetometer.noise_sd_deg) * self._mag_noise()[0]
            if faults.magnetometer_offset_deg is not None:
                psi += math.radians(faults.magnetometer_offset_deg)
            reading = Reading("magnetometer", t, (wrap_rad(psi),))
        if reading is not None or self._mag_s.queue:
            self._release("magnetometer", t, reading, out)

        reading = None
        if self._range_s.due(t):
            n = self._range_noise()[0]
            slant = s.h / (math.cos(s.phi) * math.cos(s.theta))
            rf = c.rangefinder
            dropped = (faults.rangefinder_dropout_s is not None
                       and faults.rangefinder_dropout_s[0] <= t < faults.rangefinder_dropout_s[1])
            if 0.0 < slant <= rf.max_range_m and not dropped:
                value = slant + (rf.noise_sd_m + rf.noise_fraction_of_range * slant) * n
                spike_t = faults.rangefinder_spike_t_s
                if spike_t is not None and spike_t <= t < spike_t + 1.0 / rf.rate_hz:
                    value += faults.rangefinder_spike_m
                reading = Reading("rangefinder", t, (value,))
            stuck_t = faults.rangefinder_stuck_from_s
            if stuck_t is not None and t >= stuck_t and not dropped:
                if self._range_stuck is None and reading is not None:
                    self._range_stuck = reading.values[0]
                if self._range_stuck is not None:
                    reading = Reading("rangefinder", t, (self._range_stuck,))
        if reading is not None or self._range_s.queue:
            self._release("rangefinder", t, reading, out)

        m = self._measurements
        m.t, m.full_state, m.readings = t, None, out
        return m
