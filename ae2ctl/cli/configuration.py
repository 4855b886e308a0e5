"""What a user can configure, key by key: scenario files, ``[wind]`` and its gusts and downburst, ``[sensor_faults]``,
``[airframe]``, ``[criteria]``, batch files with ``[vary]`` and ``[uncertainty]``, and sensor data files.

The meanings are here; the defaults, ranges and choices come from the code that checks them (the dataclasses'
fields, the parsers' range tables), so ``docs/configuration.md``, written from this module (``python -m
ae2ctl.cli.configuration > docs/configuration.md``), says what the parsers do. The tests hold the page to the
code: a key added, removed or given another range without its line here, or without the page regenerated, fails them.
"""

from __future__ import annotations

import dataclasses

from ..airframe.polynomials import GROUPS
from ..batch.config import DISTRIBUTIONS, MAX_RUNS, UNCERTAINTY_RANGES
from ..environment.turbulence import TURBULENCE_MODELS
from ..environment.wind import (DOWNBURST_RANGES, DOWNBURST_REQUIRED, GUST_RANGES, GUST_REQUIRED, TURBULENCE_LEVELS,
                                WIND_RANGES, Downburst, Gust, WindConfig)
from ..sensors.config import SENSOR_RANGES, SENSOR_TABLES
from ..sensors.suite import FAULT_RANGES, FAULT_TIME_RANGE_S, SensorFaults
from ..scenarios.airframe_differences import AERO_SCALE_RANGE, PAYLOAD_MASS_RANGE_KG, PAYLOAD_X_RANGE_M, AirframeDifferences
from ..scenarios.landing_scenario import (AIRCRAFT_RANGED, ESTIMATORS, INNER_LOOPS, SCENARIO_RANGES, SEED_RANGE, LandingCriteria,
                               Scenario)

SCENARIO_KEYS: dict[str, str] = {
    "x0_m": "start: along the runway from the threshold (negative: before it), m",
    "y0_m": "start: right of the centre line, m",
    "h0_m": "start: height above the runway, m",
    "psi0_deg": "start: heading relative to the runway, deg",
    "airspeed_mps": "start: airspeed, trimmed level flight, m/s",
    "touchdown_x_m": "the planned touchdown point, past the threshold, m",
    "touchdown_sink_mps": "the planned touchdown sink rate, m/s",
    "glideslope_deg": "the glideslope's angle, deg",
    "aim_point_x_m": "where the glideslope meets the runway, m",
    "touchdown_pitch_deg": "the planned pitch at touchdown (it sets the touchdown speed), deg",
    "rollout_s": "how long the run goes on after the touchdown, s",
    "max_duration_s": "the run's time limit, s (0: sized from the planned path and the wind)",
    "seed": "the random seed of the turbulence, the sensors' noise and the EKF's alignment: the same seed, the same "
            "run, bit for bit",
    "control_rate_hz": "the autopilot's rate (sensors to inputs), Hz; it divides JSBSim's 120 Hz",
    "log_rate_hz": "log.csv's rows per second, Hz; it divides JSBSim's 120 Hz",
    "approach_bank_deg": "the approach from anywhere: the bank of its turns at the airspeed plus the mean wind, deg",
    "final_length_m": "the approach from anywhere: the straight, aligned final before the glideslope, m",
    "pattern_height_max_m": "the approach from anywhere: the highest final height it may choose, m",
    "gate_height_m": "the stabilised-approach gate's height on the glideslope (approach from anywhere; 0: none), m",
    "gust_angle_gain": "the pitch law's answer to a vertical gust: 0, the thesis's (4.16); 1, the nose turned down by "
                       "the gust's angle of attack (design note N32; the AE-2 family's laws, refused for a stock "
                       "aircraft)",
    "estimator": "what the autopilot flies on",
    "sensor_file": "the EKF's sensor data file (\"\": aircraft/<name>/sensors.toml); relative: from the working "
                   "directory, else from the JSBSim root",
    "inner_loop": "the rate loop: indi (incremental, measures the moments; the AE-2's) or ndi (the thesis's)",
    "wind": "the [wind] table (below)",
    "sensor_faults": "the [sensor_faults] table (below): faults injected into the EKF's readings",
    "airframe": "the [airframe] table (below): JSBSim's airplane differs from the autopilot's model",
}

WIND_KEYS: dict[str, str] = {
    "speed_mps": "mean wind W20 at 6.1 m (20 ft); below, MIL-F-8785C's logarithmic shear, m/s",
    "from_deg": "the direction the wind blows FROM, deg true",
    "turbulence": "MIL-F-8785C Dryden turbulence: W20 of 15, 30, 45 kt",
    "turbulence_w20_mps": "another W20 for the turbulence's intensity, m/s (with turbulence set)",
    "turbulence_model": "dryden: the project's, all six components for the aircraft's span; jsbsim: JSBSim's own",
    "gusts": "[[wind.gusts]]: 1-cosine gusts, any number (below)",
    "downburst": "[wind.downburst]: an Oseguera-Bowles downburst (below)",
}

GUST_KEYS: dict[str, str] = {
    "start_x_m": "the gust starts when the airplane passes this x, m",
    "rise_s": "its rise, s", "hold_s": "its hold at full speed, s", "fall_s": "its fall, s",
    "speed_mps": "its horizontal speed, m/s", "from_deg": "the direction it blows from, deg true",
    "up_mps": "its vertical speed, upwards, m/s",
}

DOWNBURST_KEYS: dict[str, str] = {
    "x_m": "its centre, along the runway, m", "y_m": "its centre, right of the centre line, m",
    "max_outflow_mps": "the strongest horizontal outflow, m/s", "radius_m": "the downdraft column's radius, m",
    "height_m": "the height of the strongest outflow, m",
}

FAULT_KEYS: dict[str, str] = {
    "gnss_dropout_s": "[start, end]: no GNSS report between these times, s",
    "rangefinder_dropout_s": "[start, end]: no range between these times, s ([0, 7200]: no rangefinder at all)",
    "rangefinder_spike_t_s": "the time of one range reading with a spike added, s",
    "rangefinder_spike_m": "the spike added to it, m",
    "pitot_frozen_from_s": "the airspeed reading stays at its value from this time on, s",
    "rangefinder_stuck_from_s": "the range reading stays at its value from this time on, s",
    "magnetometer_offset_deg": "added to every heading reading, deg",
}

AIRFRAME_KEYS: dict[str, str] = {
    "aero_scale": "a table of factors on the aerodynamic term groups JSBSim flies ({CZ_alpha = 1.1})",
    "payload_mass_kg": "a point-mass payload the autopilot's model does not know, kg",
    "payload_x_m": "its position aft of the CG along the body x axis, m",
}

CRITERIA_KEYS: dict[str, str] = {
    "max_along_error_m": "the touchdown's largest distance from the target along the runway, m",
    "max_cross_error_m": "its largest distance from the centre line, m",
    "max_sink_mps": "the largest sink rate at touchdown, m/s",
    "pitch_range_deg": "[low, high]: the pitch at touchdown, deg",
    "max_abs_bank_deg": "the largest bank at touchdown, deg",
    "max_drift_mps": "the largest ground velocity along the body's y axis at touchdown, m/s",
}

BATCH_KEYS: dict[str, str] = {
    "runs": f"how many runs (1..{MAX_RUNS:,})",
    "seed": "the master seed: each run's seed and draws come from it and the run's index",
    "aircraft": "the aircraft flown: ae2, a JSBSim aircraft's name (c172p, ...) or a folder",
    "scenario": "the [scenario] table: scenario keys fixed for every run (no seed)",
    "vary": "the [vary] table: scenario keys drawn per run (below); dotted keys reach into tables (\"wind.speed_mps\")",
    "criteria": "the [criteria] table: the success criteria (as a scenario file's)",
    "uncertainty": "the [uncertainty] table: the airplane JSBSim flies drawn away from the model (below)",
}

DISTRIBUTION_FORMS: dict[str, str] = {
    "uniform": "{uniform = [low, high]}: drawn uniformly between them",
    "normal": "{normal = [mean, sd]}: drawn from a normal distribution (min, max: clipped to these)",
    "choice": "{choice = [a, b, ...]}: one of the values, each as likely",
}

UNCERTAINTY_KEYS: dict[str, str] = {
    "aero_scale_sd": "each aerodynamic term group times N(1, this) (clipped at 0), drawn per run",
    "payload_mass_sd_kg": "an unknown payload of |N(0, this)| kg, drawn per run",
    "payload_x_sd_m": "at N(0, this) m aft of the CG",
    "aero_scale_groups": "the term groups aero_scale_sd applies to (default: all)",
}

SENSOR_SECTIONS: dict[str, str] = {
    "imu": "the inertial unit (gyros and accelerometers)", "gnss": "the GNSS receiver (position and velocity)",
    "baro": "the barometric altimeter", "pitot": "the airspeed sensor", "magnetometer": "the heading reference",
    "rangefinder": "the downward range sensor",
}

SENSOR_KEYS: dict[str, str] = {
    "rate_hz": "reports per second, Hz", "delay_s": "age of a report when it arrives, s",
    "gyro_noise_density_rps_rthz": "gyro white noise density, rad/s/sqrt(Hz)",
    "gyro_turn_on_bias_max_dps": "gyro turn-on bias, drawn uniformly within +-this, deg/s",
    "gyro_bias_walk_rps_rts": "gyro bias random walk, rad/s/sqrt(s)",
    "accel_noise_density_mps2_rthz": "accelerometer white noise density, m/s^2/sqrt(Hz)",
    "accel_turn_on_bias_max_mps2": "accelerometer turn-on bias, within +-this, m/s^2",
    "accel_bias_walk_mps2_rts": "accelerometer bias random walk, m/s^2/sqrt(s)",
    "position_sd_horizontal_m": "horizontal position error's sd (a Gauss-Markov process), m",
    "position_sd_vertical_m": "vertical position error's sd, m",
    "position_correlation_time_s": "the position error's correlation time, s",
    "velocity_sd_mps": "velocity noise sd, m/s",
    "noise_sd_m": "white noise sd, m", "drift_walk_m_rts": "drift random walk, m/sqrt(s)",
    "offset_sd_m": "offset at the start (drawn per run from N(0, this); the EKF's prior on it), m",
    "noise_sd_mps": "white noise sd, m/s", "noise_sd_deg": "white noise sd, deg",
    "noise_fraction_of_range": "noise sd growing with the range, as a fraction of it",
    "max_range_m": "the longest range it reports, m",
}


def _fmt(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, tuple):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)


def _range(lo: float, hi: float) -> str:
    if isinstance(lo, int) and isinstance(hi, int):
        return f"{lo}..{hi}"
    return f"{lo:g}..{hi:g}"


def _defaults(cls) -> dict:
    out = {}
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            out[f.name] = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            out[f.name] = f.default_factory()  # type: ignore[misc]
    return out


def scenario_rows() -> list[tuple[str, str, str, str]]:
    """(key, default, range or choices, meaning) of every scenario key."""
    defaults = _defaults(Scenario)
    choices = {"estimator": " or ".join(ESTIMATORS), "inner_loop": " or ".join(INNER_LOOPS),
               "seed": _range(*SEED_RANGE), "sensor_file": "a path", "wind": "a table", "sensor_faults": "a table",
               "airframe": "a table"}
    rows = []
    for name in defaults:
        if name in SCENARIO_RANGES:
            what = _range(*SCENARIO_RANGES[name])
            if name in AIRCRAFT_RANGED:
                what += " (the AE-2's; another aircraft's from its stall speed)"
        else:
            what = choices[name]
        default = "a table" if name in ("wind", "sensor_faults", "airframe") else _fmt(defaults[name])
        rows.append((name, default, what, SCENARIO_KEYS[name]))
    return rows


def wind_rows() -> list[tuple[str, str, str, str]]:
    d = _defaults(WindConfig)
    rows = [("speed_mps", _fmt(d["speed_mps"]), _range(*WIND_RANGES["speed_mps"]), WIND_KEYS["speed_mps"]),
            ("from_deg", _fmt(d["from_deg"]), _range(*WIND_RANGES["from_deg"]), WIND_KEYS["from_deg"]),
            ("turbulence", _fmt(d["turbulence"]), ", ".join(TURBULENCE_LEVELS), WIND_KEYS["turbulence"]),
            ("turbulence_w20_mps", "that of turbulence", _range(*WIND_RANGES["turbulence_w20_mps"]),
             WIND_KEYS["turbulence_w20_mps"]),
            ("turbulence_model", _fmt(d["turbulence_model"]), ", ".join(TURBULENCE_MODELS), WIND_KEYS["turbulence_model"]),
            ("gusts", "none", "a list of tables", WIND_KEYS["gusts"]),
            ("downburst", "none", "a table", WIND_KEYS["downburst"])]
    return rows


def _table_rows(cls, ranges: dict, meanings: dict, required: tuple[str, ...]) -> list[tuple[str, str, str, str]]:
    d = _defaults(cls)
    return [(k, "required" if k in required else _fmt(d.get(k)), _range(*ranges[k]), meanings[k]) for k in ranges]


def fault_rows() -> list[tuple[str, str, str, str]]:
    d = _defaults(SensorFaults)
    return [(k, _fmt(d[k]), _range(*FAULT_RANGES.get(k, FAULT_TIME_RANGE_S)), FAULT_KEYS[k]) for k in d]


def airframe_rows() -> list[tuple[str, str, str, str]]:
    d = _defaults(AirframeDifferences)
    return [("aero_scale", "none (every factor 1)", f"factors {_range(*AERO_SCALE_RANGE)} of the groups "
             + ", ".join(g.name for g in GROUPS), AIRFRAME_KEYS["aero_scale"]),
            ("payload_mass_kg", _fmt(d["payload_mass_kg"]), _range(*PAYLOAD_MASS_RANGE_KG), AIRFRAME_KEYS["payload_mass_kg"]),
            ("payload_x_m", _fmt(d["payload_x_m"]), _range(*PAYLOAD_X_RANGE_M), AIRFRAME_KEYS["payload_x_m"])]


def criteria_rows() -> list[tuple[str, str, str, str]]:
    d = _defaults(LandingCriteria)
    return [(k, _fmt(d[k]), "> 0" if k != "pitch_range_deg" else "low < high", CRITERIA_KEYS[k]) for k in d]


def batch_rows() -> list[tuple[str, str, str, str]]:
    defaults = {"runs": "required", "seed": "1", "aircraft": '"ae2"', "scenario": "none", "vary": "none",
                "criteria": "the defaults", "uncertainty": "none"}
    return [(k, defaults[k], "", BATCH_KEYS[k]) for k in BATCH_KEYS]


def uncertainty_rows() -> list[tuple[str, str, str, str]]:
    rows = [(k, "0", _range(*UNCERTAINTY_RANGES[k]), UNCERTAINTY_KEYS[k]) for k in UNCERTAINTY_RANGES]
    return rows + [("aero_scale_groups", "all", "names of the term groups", UNCERTAINTY_KEYS["aero_scale_groups"])]


def sensor_rows(section: str) -> list[tuple[str, str, str, str]]:
    defaults = _defaults(SENSOR_TABLES[section])
    return [(k, _fmt(defaults[k]) if k in defaults else "required", _range(*r), SENSOR_KEYS[k])
            for k, r in SENSOR_RANGES[section].items()]


def markdown() -> str:
    """docs/configuration.md."""

    def table(rows) -> list[str]:
        out = ["| key | default | range or choices | meaning |", "|---|---|---|---|"]
        out += [f"| `{k}` | {d} | {r} | {m.replace('|', '/')} |" for k, d, r, m in rows]
        return out + [""]

    lines = ["# Configuration reference", "",
             "Every key a scenario file, a batch file or a sensor data file takes, with its default and the range the",
             "parser checks (a value outside it is refused in one line naming the key and its range, exit 2, before",
             "anything flies). Generated from the code's own tables (`python -m ae2ctl.cli.configuration >",
             "docs/configuration.md`); the tests fail when a key changes without this page. Units are in the names.",
             "",
             "## Scenario file (`ae2ctl land --scenario FILE`, a batch's `[scenario]`)", "",
             "Top-level keys; each has a command-line flag of the same name (`x0_m` is `--x0-m`). The AE-2's ranges; a",
             "stock aircraft's speeds, distances and heights are scaled to its stall speed.", ""]
    lines += table(scenario_rows())
    lines += ["### `[wind]`", ""] + table(wind_rows())
    lines += ["### `[[wind.gusts]]`", ""] + table(_table_rows(Gust, GUST_RANGES, GUST_KEYS, GUST_REQUIRED))
    lines += ["### `[wind.downburst]`", ""] + table(_table_rows(Downburst, DOWNBURST_RANGES, DOWNBURST_KEYS,
                                                                DOWNBURST_REQUIRED))
    lines += ["### `[sensor_faults]` (flown on the EKF)", ""] + table(fault_rows())
    lines += ["### `[airframe]`", ""] + table(airframe_rows())
    lines += ["### `[criteria]` (what a successful touchdown is)", ""] + table(criteria_rows())
    lines += ["## Batch file (`ae2ctl batch FILE --out DIR`)", ""] + table(batch_rows())
    lines += ["### `[vary]`: one distribution per key", ""]
    lines += [f"- `{k}`: {DISTRIBUTION_FORMS[k]}" for k in DISTRIBUTIONS] + [""]
    lines += ["### `[uncertainty]`", ""] + table(uncertainty_rows())
    lines += ["## Sensor data file (`aircraft/<name>/sensors.toml`, `--sensor-file FILE`)", "",
              "One table per sensor, every key required (`aircraft/ae2/sensors.toml` holds the AE-2's figures and "
              "their sources).", ""]
    for section, meaning in SENSOR_SECTIONS.items():
        lines += [f"### `[{section}]`: {meaning}", ""] + table(sensor_rows(section))
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
