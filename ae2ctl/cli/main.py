"""The ``ae2ctl`` command line. Every user error ends in one line on stderr and exit status 2."""

from __future__ import annotations

import argparse
import errno
import json
import math
import os
import re
import signal
import sys
from pathlib import Path
from typing import Sequence

from ..core.errors import UserError

# One BLAS thread (as a Dask worker sets for its tasks): the EKF's 22 x 22 products are too small to share, and with
# threads each costs about twice as long. Set before numpy is imported; a value the user exported wins.
for _threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_threads, "1")


# argparse takes "-3e3" for an option unless it looks like a negative number; it only knows "-3" and "-3.5"
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors that point at the command's --help, and negative numbers in any notation."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserError(f"{message} (see `{self.prog} --help`)")


def _ranged(name: str, lo: float, hi: float, unit: str = ""):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number; expected {lo:g}..{hi:g} {unit}".strip())
        if not (math.isfinite(value) and lo <= value <= hi):
            raise argparse.ArgumentTypeError(f"{text} is out of range; expected {lo:g}..{hi:g} {unit}".strip())
        return value
    parse.__name__ = name
    return parse


def _number(name: str):
    def parse(text: str) -> float:
        try:
            return float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number")
    parse.__name__ = name
    return parse


def _count(name: str, lo: int, hi: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number; expected {lo}..{hi}")
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{text} is out of range; expected {lo}..{hi}")
        return value
    parse.__name__ = name
    return parse


def _non_empty(kind: str):
    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f"an empty value: expected {kind}")
        return text
    parse.__name__ = kind
    return parse


def _folder(text: str) -> Path:
    """A folder argument that is not empty (``--out ""`` would mean the working directory)."""
    return Path(_non_empty("a folder")(text))


def _out_dir(text: str) -> Path:
    """--out DIR: checked when parsed (a folder, or creatable, and writable), before anything runs."""
    from ..sim.rundir import RunDirectory
    _non_empty("a folder")(text)
    try:
        RunDirectory(text).check()
    except UserError as exc:
        raise argparse.ArgumentTypeError(f"{text}: {str(exc).split(': ', 1)[1]}") from None
    return Path(text)


AIRSPEED = _ranged("airspeed", 5.0, 60.0, "m/s")
ALTITUDE = _ranged("altitude", 0.0, 5000.0, "m")
DENSITY = _ranged("density", 0.3, 1.5, "kg/m^3")
DURATION = _ranged("duration", 0.01, 3600.0, "s")


def _add_aircraft(p: argparse.ArgumentParser, default: str | None = "ae2") -> None:
    p.add_argument("--aircraft", default=default, metavar="NAME|PATH",
                   help="an aircraft of the project's aircraft/, of the jsbsim package (c172p, pa28, J3Cub, ...), "
                        "or a folder NAME/ holding NAME.xml (default: " +
                        ("ae2)" if default else "the configuration's aircraft key, else ae2)"))


def _aircraft_defaults(aircraft: str):
    """(the FDM or None, the aircraft's landing profile): the AE-2 family's needs no FDM."""
    from ..airframe.catalog import find_aircraft
    from ..scenarios.profile import AircraftProfile, profile_for
    if find_aircraft(aircraft).data_file is not None:
        return None, AircraftProfile()
    from ..analysis.identify import model_for
    from ..sim.fdm import Fdm
    fdm = Fdm(aircraft)
    model = model_for(fdm)
    return (fdm, model), profile_for(model)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every command."""
    parser = _Parser(prog="ae2ctl", description="Fly, trim and land the AE-2 (and other aircraft) in JSBSim.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("generate", help="write the JSBSim aircraft and system files from the aircraft data file",
                       description="Generate aircraft/<name>/<name>.xml, its engines and init files, and "
                                   "systems/<name>_*.xml from aircraft/<name>/<name>.toml.")
    _add_aircraft(p)
    p.add_argument("--check", action="store_true", help="only report files that differ; exit 1 if any")

    p = sub.add_parser("trim", help="trimmed level flight (Table 2.5)",
                       description="Trim in wings-level flight. --engine model solves the Python model's balance "
                                   "(density 1.225 and g = 9.81 by default, as the thesis); --engine jsbsim runs "
                                   "JSBSim's own trim in its atmosphere.")
    _add_aircraft(p)
    p.add_argument("--airspeed-mps", type=AIRSPEED, required=True, help="true airspeed, m/s")
    p.add_argument("--altitude-m", type=ALTITUDE, default=100.0, help="height above the runway, m (default 100)")
    p.add_argument("--engine", choices=("model", "jsbsim"), default="model", help="who trims (default: model)")
    p.add_argument("--density-kgpm3", type=DENSITY, default=None,
                   help="air density, kg/m^3 (model: default 1.225; jsbsim: offsets the atmosphere's temperature)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")

    p = sub.add_parser("run", help="simulation runs (open-loop, ...)")
    run_sub = p.add_subparsers(dest="run_kind", metavar="KIND", parser_class=_Parser)
    p = run_sub.add_parser("open-loop", help="start from trim, perturb at t = 0, hold the trim inputs",
                           description="Open-loop run from JSBSim's trim; writes DIR/log.csv and DIR/summary.json.")
    _add_aircraft(p)
    p.add_argument("--airspeed-mps", type=AIRSPEED, default=20.0, help="trim airspeed, m/s (default 20)")
    p.add_argument("--altitude-m", type=ALTITUDE, default=100.0, help="trim height, m (default 100)")
    p.add_argument("--duration-s", type=DURATION, default=60.0, help="run length, s (default 60)")
    p.add_argument("--perturb", nargs="*", default=[], metavar="NAME=VALUE",
                   help="initial perturbations: Vt_mps, alpha_deg, beta_deg, theta_deg, phi_deg, psi_deg, "
                        "p_dps, q_dps, r_dps, h_m (e.g. alpha_deg=2)")
    p.add_argument("--out", type=_out_dir, required=True, metavar="DIR", help="output folder")

    p = run_sub.add_parser("maneuver", help="NDI autopilot: 3-2-1-1 on one axis (thesis section 3.6)",
                           description="Start from the 20 m/s, 100 m trim at x = -1200 m; after 5 s a 3-2-1-1 "
                                       "sequence about trim on the chosen axis, the others held. Writes DIR/log.csv, "
                                       "DIR/summary.json (with the tracking figures) and figures.")
    _add_aircraft(p)
    p.add_argument("--axis", required=True, help="pitch, heading or bank")
    p.add_argument("--amplitude-deg", type=_ranged("amplitude", -45.0, 45.0, "deg"), default=5.0,
                   help="step size about trim, deg (default 5)")
    p.add_argument("--unit-s", type=_ranged("unit", 0.5, 60.0, "s"), default=5.0,
                   help="length of one unit of the 3-2-1-1, s (default 5)")
    p.add_argument("--airspeed-mps", type=AIRSPEED, default=None,
                   help="trim airspeed, m/s (default: the aircraft's approach speed, the AE-2's 20)")
    p.add_argument("--altitude-m", type=ALTITUDE, default=100.0, help="trim height, m (default 100)")
    p.add_argument("--inner-loop", choices=("ndi", "indi"), default=None,
                   help="the autopilot's rate loop: indi (incremental, the AE-2's default) or ndi (the thesis's, the "
                        "stock aircraft's default)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--figure-format", choices=("png", "pdf", "svg"), default="png",
                   help="the figures' file format (default png)")
    p.add_argument("--out", type=_out_dir, required=True, metavar="DIR", help="output folder")

    landing_help = ("Land from a start point: approach line, glideslope, exponential flare to the touchdown point "
                    "and sink rate; NDI autopilot; JSBSim's gear decides the touchdown; a short rollout follows. "
                    "Flags override the --scenario file, which overrides the defaults.")
    for parent, name in ((run_sub, "landing"), (sub, "land")):
        p = parent.add_parser(name, help="land the AE-2 (the main job)" if name == "land" else "a landing run",
                              description=landing_help)
        _add_landing_flags(p)

    p = sub.add_parser("landing-table", help="fly the 12 table starts and print the touchdown table (Table 4.2)",
                       description="Lands from 12 starts spread over x0 -1500..-3000 m, y0 -300..300 m, psi0 "
                                   "-90..90 deg, h0 60..150 m, 15-22 m/s; prints a Markdown table. The other "
                                   "scenario values (targets, [wind], seed, [criteria]) come from --scenario and "
                                   "the wind flags: the table of landings in a given wind.")
    _add_aircraft(p)
    p.add_argument("--scenario", type=Path, default=None, metavar="FILE",
                   help="TOML scenario for everything but the start (targets, [wind] with gusts and downburst, seed, "
                        "[criteria])")
    _add_wind_flags(p)
    p.add_argument("--seed", type=_count("seed", 0, 2**31 - 1), default=None, help="turbulence seed (default 1)")
    _add_estimator_flag(p)
    p.add_argument("--out", type=_out_dir, default=None, metavar="DIR", help="also write each run and table.csv here")

    p = sub.add_parser("batch", help="a Monte Carlo batch of landings on Dask (resumable)",
                       description="Flies the runs of a batch configuration (TOML: runs, seed, [scenario], [vary], "
                                   "[criteria]) on a Dask cluster and appends each finished run to DIR/results.csv; "
                                   "the same command on the same DIR flies only the runs not yet there. Writes "
                                   "DIR/report.md and figures at the end.")
    p.add_argument("config", type=_folder, help="batch configuration file (TOML)")
    p.add_argument("--out", type=_folder, default=None, metavar="DIR", help="the batch's folder (required to run)")
    p.add_argument("--workers", type=_count("workers", 1, 256), default=None,
                   help="local worker processes (default: the cores)")
    p.add_argument("--scheduler", type=_non_empty("a scheduler address (tcp://HOST:PORT)"), default=None,
                   metavar="ADDRESS",
                   help="an existing Dask scheduler (tcp://HOST:PORT) instead of a local cluster")
    p.add_argument("--limit", type=_count("limit", 1, 10**6), default=None, help="stop after this many more runs")
    p.add_argument("--keep-logs", action="store_true", help="keep each run's folder (log.csv, scenario.toml) in DIR/runs/")
    p.add_argument("--scenario-of", type=_count("scenario-of", 0, 10**6), default=None, metavar="N",
                   help="print run N's scenario file (replay it with `ae2ctl land --scenario FILE`) and exit")
    _add_aircraft(p, default=None)

    p = sub.add_parser("report", help="redraw a batch's report.md and figures from its results.csv")
    p.add_argument("dir", type=_folder, help="the batch's folder")

    p = sub.add_parser("bench", help="raw JSBSim steps/s beside closed-loop steps/s, in one run",
                       description="Times FGFDMExec.run() alone and the whole closed-loop step (state, sensors, "
                                   "estimator, guidance, NDI, inputs, run, checks, log) of the chosen loop, in "
                                   "alternating blocks; prints both and their ratio (target >= 0.25; on the EKF 0.15).")
    _add_aircraft(p)
    p.add_argument("--loop", choices=("landing", "maneuver"), default="landing",
                   help="landing: the default landing of `ae2ctl land`, start to rollout (default); maneuver: a "
                        "3-2-1-1 bank sequence of --seconds")
    p.add_argument("--seconds", type=_ranged("seconds", 0.5, 600.0, "s"), default=20.0,
                   help="simulated seconds per maneuver block (default 20; the landing block is the whole landing)")
    p.add_argument("--repeats", type=_count("repeats", 1, 50), default=5, help="timed blocks, best kept (default 5)")
    _add_wind_flags(p)
    p.add_argument("--control-rate-hz", type=_ranged("--control-rate-hz", 10.0, 120.0, "Hz"), default=120.0,
                   help="the autopilot's rate in the landing loop, dividing JSBSim's 120 Hz (default 120)")
    _add_estimator_flag(p, "truth", sensor_file=False)
    p.add_argument("--inner-loop", choices=("ndi", "indi"), default=None,
                   help="the autopilot's rate loop (default: the aircraft's, the AE-2's indi)")
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("zero-dynamics", help="eigenvalues of the v, w internal dynamics (chapter 3 appendix)")
    _add_aircraft(p)
    p.add_argument("--json", action="store_true", help="print JSON")

    p = sub.add_parser("aircraft-sweep", help="load, identify, trim and fly 10 s every aircraft the jsbsim package ships",
                       description="Each aircraft of the jsbsim package (or those named) in its own process: "
                                   "loaded, its on-board model identified, trimmed at 1.3 x its stall speed and "
                                   "flown 10 s under the autopilot with a 3-2-1-1 of bank; a Markdown table of "
                                   "which fly and, for the others, at which stage and why not.")
    p.add_argument("names", nargs="*", help="aircraft names (default: all of the package's)")
    p.add_argument("--workers", type=_count("workers", 1, 64), default=2, help="processes at a time (default 2)")
    p.add_argument("--json", action="store_true", help="print JSON rows")
    return parser


def _add_wind_flags(p: argparse.ArgumentParser) -> None:
    from ..environment.turbulence import TURBULENCE_MODELS
    from ..environment.wind import TURBULENCE_LEVELS, WIND_RANGES
    lo, hi = WIND_RANGES["speed_mps"]
    p.add_argument("--wind-speed-mps", type=_ranged("--wind-speed-mps", lo, hi, "m/s"), default=None,
                   help=f"mean wind W20 at 6.1 m (20 ft), m/s; its shear below follows MIL-F-8785C; {lo:g}..{hi:g}")
    lo, hi = WIND_RANGES["from_deg"]
    p.add_argument("--wind-from-deg", type=_ranged("--wind-from-deg", lo, hi, "deg"), default=None,
                   help="direction the wind blows FROM, deg true (the runway points north by default)")
    p.add_argument("--turbulence", choices=tuple(TURBULENCE_LEVELS), default=None,
                   help="MIL-F-8785C Dryden turbulence: light, moderate, severe = W20 of 15, 30, 45 kt")
    p.add_argument("--turbulence-model", choices=TURBULENCE_MODELS, default=None,
                   help="dryden: MIL-F-8785C's spectra for all six components at the aircraft's span (the default); "
                        "jsbsim: JSBSim's own model (its rolling gust from Yeager's approximation)")
    lo, hi = WIND_RANGES["turbulence_w20_mps"]
    p.add_argument("--turbulence-w20-mps", type=_ranged("--turbulence-w20-mps", lo, hi, "m/s"), default=None,
                   help="another W20 for the turbulence's intensity, m/s")


def _add_estimator_flag(p: argparse.ArgumentParser, default: str | None = None, sensor_file: bool = True) -> None:
    from ..scenarios.landing_scenario import ESTIMATORS
    p.add_argument("--estimator", choices=ESTIMATORS, default=default,
                   help="what the autopilot flies on: truth (JSBSim's true state, the default) or ekf (the sensors "
                        "of aircraft/<name>/sensors.toml and the EKF)")
    if sensor_file:
        from ..scenarios.landing_scenario import INNER_LOOPS
        p.add_argument("--inner-loop", choices=INNER_LOOPS, default=None,
                       help="the autopilot's rate loop: indi (incremental: the moments measured, only the surfaces' "
                            "effect modelled; the AE-2's default) or ndi (the thesis's inversion of the model's "
                            "moments; the stock aircraft's default)")
        p.add_argument("--sensor-file", type=_non_empty("a sensor data file"), default=None, metavar="FILE",
                       help="another sensor data file for --estimator ekf (default aircraft/<name>/sensors.toml)")


def _add_landing_flags(p: argparse.ArgumentParser) -> None:
    from ..scenarios.landing_scenario import AIRCRAFT_RANGED, SCENARIO_RANGES
    _add_aircraft(p)
    p.add_argument("--scenario", type=Path, default=None, metavar="FILE",
                   help="TOML scenario (keys as the flags: x0_m = -2000 ...; a [criteria] table for success); "
                        "a run writes its own as scenario.toml")
    for flag, help_text in (("--x0-m", "start along the runway axis, m (default -2000)"),
                            ("--y0-m", "start right of the centre line, m (default 0)"),
                            ("--h0-m", "start height, m (default 100)"),
                            ("--psi0-deg", "start heading relative to the runway, deg (default 0)"),
                            ("--airspeed-mps", "start (approach) airspeed, m/s (default 20)"),
                            ("--touchdown-x-m", "touchdown point, m past the threshold (default 100)"),
                            ("--touchdown-sink-mps", "touchdown sink rate, m/s (default 0.3)"),
                            ("--glideslope-deg", "glideslope angle, 3..5 deg (default 4)"),
                            ("--aim-point-x-m", "glideslope ground intercept, m (default 60)"),
                            ("--touchdown-pitch-deg", "touchdown pitch; the touchdown speed is its trim (default 6)"),
                            ("--control-rate-hz", "the autopilot's rate, dividing JSBSim's 120 Hz (default 120)"),
                            ("--log-rate-hz", "log.csv's rows per second, dividing JSBSim's 120 Hz (default 120: "
                                              "every step)"),
                            ("--approach-bank-deg", "the approach from anywhere's turns: their bank at the highest "
                                                    "ground speed the mean wind gives (default 20)"),
                            ("--final-length-m", "its straight final before the glideslope, m (default 400)"),
                            ("--pattern-height-max-m", "the highest final it may choose, m (default 150)"),
                            ("--gate-height-m", "the stabilised-approach gate on the glideslope, m above the runway; "
                                                "0: none (default 15)"),
                            ("--gust-angle-gain", "the pitch law's answer to a vertical gust: 0 the thesis's law, 1 the "
                                                  "nose turned down by the gust's angle of attack (default 0)")):
        key = flag[2:].replace("-", "_")
        lo, hi = SCENARIO_RANGES[key]
        unit = "" if key == "gust_angle_gain" else flag.rsplit("-", 1)[1].replace("mps", "m/s").replace("hz", "Hz")
        if key in AIRCRAFT_RANGED:  # the aircraft's range, checked with the scenario (Scenario.validated)
            p.add_argument(flag, type=_number(flag), default=None,
                           help=f"{help_text}; the AE-2's {lo:g}..{hi:g}, another aircraft's from its stall speed")
        else:
            p.add_argument(flag, type=_ranged(flag, lo, hi, unit), default=None, help=f"{help_text}; {lo:g}..{hi:g}")
    _add_wind_flags(p)
    p.add_argument("--seed", type=_count("seed", 0, 2**31 - 1), default=None,
                   help="random seed of the turbulence and the sensor noise (default 1): the same seed, the same run")
    _add_estimator_flag(p)
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--figure-format", choices=("png", "pdf", "svg"), default="png",
                   help="the figures' file format (default png)")
    p.add_argument("--out", type=_out_dir, default="runs/land", metavar="DIR",
                   help="output folder (default runs/land)")


def _cmd_land(args: argparse.Namespace) -> int:
    from ..scenarios.landing import load_criteria, load_scenario, report, run_landing
    from ..scenarios.landing_scenario import WIND_FLAGS, with_overrides
    overrides = {name: getattr(args, name) for name in ("x0_m", "y0_m", "h0_m", "psi0_deg", "airspeed_mps",
                                                        "touchdown_x_m", "touchdown_sink_mps", "glideslope_deg",
                                                        "aim_point_x_m", "touchdown_pitch_deg", "control_rate_hz",
                                                        "log_rate_hz", "approach_bank_deg", "final_length_m",
                                                        "pattern_height_max_m", "gate_height_m", "gust_angle_gain",
                                                        "seed", "estimator",
                                                        "sensor_file", "inner_loop", *WIND_FLAGS)
                 if getattr(args, name) is not None}
    flying, profile = _aircraft_defaults(args.aircraft)
    base = profile.scenario
    scenario = load_scenario(args.scenario, overrides, base) if args.scenario else with_overrides(base, overrides)
    criteria = load_criteria(args.scenario, profile.criteria) if args.scenario else profile.criteria
    fdm, model = flying or (None, None)
    run = run_landing(scenario, args.out, args.aircraft, fdm, model, criteria=criteria,
                      figures=False if args.no_figures else args.figure_format)
    print(report(run.summary))
    print(f"wrote {args.out}/log.csv, summary.json, scenario.toml" + ("" if args.no_figures else " and figures"))
    return 0 if run.summary["success"] else 1


def _cmd_landing_table(args: argparse.Namespace) -> int:
    from ..scenarios.landing import load_criteria, load_scenario
    from ..scenarios.landing_scenario import WIND_FLAGS, with_overrides
    from ..scenarios.landing_table import landing_table, table_markdown
    overrides = {name: getattr(args, name) for name in ("seed", "estimator", "sensor_file", "inner_loop", *WIND_FLAGS)
                 if getattr(args, name) is not None}
    _flying, profile = _aircraft_defaults(args.aircraft)
    base = (load_scenario(args.scenario, overrides, profile.scenario) if args.scenario
            else with_overrides(profile.scenario, overrides))
    criteria = load_criteria(args.scenario, profile.criteria) if args.scenario else profile.criteria
    rows = landing_table(base=base, out_dir=args.out, aircraft=args.aircraft, criteria=criteria)
    print(table_markdown(rows, base.touchdown_x_m))
    return 0 if all(r["success"] for r in rows) else 1


def _cmd_generate(args: argparse.Namespace) -> int:
    from ..airframe.catalog import find_aircraft
    from ..airframe.generate import generate
    source = find_aircraft(args.aircraft)
    if source.data_file is None:
        raise UserError(f"aircraft {args.aircraft!r} has no data file (aircraft/{source.name}/{source.name}.toml): "
                        f"generate writes the XML of the AE-2 family from one; {source.name} flies from its own "
                        f"{source.xml_path.name} as it is")
    changed = generate(args.aircraft, check_only=args.check)
    if args.check:
        for path in changed:
            print(f"differs from a fresh generation: {path}")
        return 1 if changed else 0
    print(f"generated {len(changed)} changed file(s)" + "".join(f"\n  {p}" for p in changed))
    return 0


def _cmd_trim(args: argparse.Namespace) -> int:
    from ..analysis.trim import SEA_LEVEL_DENSITY, trim_jsbsim, trim_model
    if args.engine == "model":
        model = _model_of(args.aircraft)
        rho = args.density_kgpm3 if args.density_kgpm3 is not None else SEA_LEVEL_DENSITY
        trim = trim_model(model, args.airspeed_mps, args.altitude_m, rho)
    else:
        from ..sim.fdm import Fdm
        trim = trim_jsbsim(Fdm(args.aircraft), args.airspeed_mps, args.altitude_m, args.density_kgpm3)
    values = trim.as_json()
    if args.json:
        print(json.dumps(values, indent=2))
    else:
        for key, value in values.items():
            print(f"{key:>15} {value:10.4f}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    if args.run_kind == "open-loop":
        from ..scenarios.open_loop import parse_perturbations, run_open_loop
        run = run_open_loop(args.airspeed_mps, args.altitude_m, args.duration_s,
                            parse_perturbations(args.perturb), args.out, args.aircraft)
        dev = run.summary["max_abs_deviation_from_start"]
        print(f"open-loop {args.duration_s:g} s from the {args.airspeed_mps:g} m/s trim: "
              f"{'ok' if run.result.success else 'FAILED: ' + '; '.join(run.result.failure_reasons)}")
        print("largest deviation from the start: " + ", ".join(f"{k} {v:.4g}" for k, v in dev.items()))
        print(f"wrote {args.out / 'log.csv'} and {args.out / 'summary.json'}")
        return 0 if run.result.success else 1
    if args.run_kind == "landing":
        return _cmd_land(args)
    if args.run_kind == "maneuver":
        from ..scenarios.maneuver import run_maneuver
        run = run_maneuver(args.axis, args.out, args.airspeed_mps, args.altitude_m, args.amplitude_deg, args.unit_s,
                           aircraft=args.aircraft, figures=False if args.no_figures else args.figure_format,
                           inner_loop=args.inner_loop)
        tr = run.tracking
        status = "ok" if run.result.success else "FAILED: " + "; ".join(run.result.failure_reasons)
        print(f"{args.axis} 3-2-1-1 of {args.amplitude_deg:g} deg: {status}")
        print(f"worst settling time into +/-{tr['band_deg']:g} deg: {tr['worst_settling_time_s']:.2f} s; "
              f"worst error 3 s after a step: {tr['worst_error_after_3s_deg']:.3f} deg")
        print(f"airspeed within {tr['airspeed_max_abs_deviation_mps']:.3f} m/s of trim; held axes: "
              + ", ".join(f"{k} {v:.3f}" for k, v in tr["held_axes"].items())
              + f"; saturated steps: {tr['saturated_steps']}")
        print(f"wrote {args.out}/log.csv, summary.json and figures")
        return 0 if run.result.success else 1
    raise UserError("run: expected a kind: open-loop, maneuver, landing (see `ae2ctl run --help`)")


def _cmd_bench(args: argparse.Namespace) -> int:
    from ..studies.bench import benchmark
    from ..environment.wind import parse_wind
    table = {k: v for k, v in (("speed_mps", args.wind_speed_mps), ("from_deg", args.wind_from_deg),
                               ("turbulence", args.turbulence), ("turbulence_w20_mps", args.turbulence_w20_mps),
                               ("turbulence_model", args.turbulence_model))
             if v is not None}
    wind = parse_wind(table, where="--wind: ")
    if args.loop != "landing" and not wind.calm:
        raise UserError("bench: wind flags apply to --loop landing only")
    if args.loop != "landing" and args.control_rate_hz != 120.0:
        raise UserError("bench: --control-rate-hz applies to --loop landing only")
    if args.loop != "landing" and args.estimator != "truth":
        raise UserError("bench: --estimator applies to --loop landing only")
    figures = benchmark(args.seconds, args.repeats, args.aircraft, args.loop, wind, args.control_rate_hz,
                        args.estimator, args.inner_loop)
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        print(f"{figures['aircraft']} at dt = {figures['dt_s']:.6f} s (control at {figures['control_rate_hz']:g} Hz), "
              f"best of {figures['repeats']} blocks of {figures['steps_per_block']} steps")
        print(f"  loop timed: {figures['loop_description']}")
        print(f"  raw JSBSim          {figures['raw_steps_per_s']:12,.0f} steps/s")
        print(f"  closed loop ({figures['estimator']:5s}) {figures['closed_loop_steps_per_s']:12,.0f} steps/s "
              f"({figures['realtime_factor_closed_loop']:.0f}x real time)")
        print(f"  ratio               {figures['ratio']:12.3f}   (target >= {figures['target_ratio']})")
        print(f"  autopilot cost      {figures['autopilot_cost_in_fdm_steps']:12.2f} FDM steps per step")
    return 0


def _model_of(aircraft: str):
    """The on-board model: the data file's (no JSBSim), or identified from JSBSim for another aircraft."""
    from ..airframe.catalog import find_aircraft
    from ..airframe.model import load_model
    from ..analysis.identify import model_for
    if find_aircraft(aircraft).data_file is not None:
        return load_model(aircraft)
    from ..sim.fdm import Fdm
    return model_for(Fdm(aircraft))


def _cmd_zero_dynamics(args: argparse.Namespace) -> int:
    from ..airframe.catalog import find_aircraft
    from ..analysis.zero_dynamics import THESIS_EIGENVALUES, zero_dynamics
    if find_aircraft(args.aircraft).data_file is None:
        raise UserError(f"zero-dynamics --aircraft {args.aircraft}: the command sets the AE-2 family's internal "
                        f"dynamics beside the thesis's eigenvalues at {min(THESIS_EIGENVALUES):g}-"
                        f"{max(THESIS_EIGENVALUES):g} m/s; it takes an aircraft with a data file (ae2)")
    model = _model_of(args.aircraft)
    rows = []
    for V, thesis in THESIS_EIGENVALUES.items():
        _, eig = zero_dynamics(model, V)
        ours = sorted(eig.real, reverse=True)
        rows.append({"airspeed_mps": V, "eigenvalues_per_s": ours, "thesis_eigenvalues_per_s": list(thesis)})
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print("  Vt_mps   ours (1/s)            thesis (1/s)")
        for r in rows:
            print(f"  {r['airspeed_mps']:6.1f}   {r['eigenvalues_per_s'][0]:8.4f} {r['eigenvalues_per_s'][1]:8.4f}"
                  f"     {r['thesis_eigenvalues_per_s'][0]:8.4f} {r['thesis_eigenvalues_per_s'][1]:8.4f}")
    return 0


def _cmd_batch(args: argparse.Namespace) -> int:
    from ..batch.config import load_config
    from ..batch import run
    from ..batch.runner import summary_json
    from ..scenarios.landing_scenario import scenario_toml
    config = load_config(args.config)
    if args.aircraft is not None and args.aircraft != config.aircraft:
        raise UserError(f"--aircraft {args.aircraft}: {args.config} flies {config.aircraft!r}; set aircraft = "
                        f"{args.aircraft!r} in it (the batch's folder keeps the configuration with its runs)")
    if args.scenario_of is not None:
        if args.scenario_of >= config.runs:
            raise UserError(f"--scenario-of {args.scenario_of}: the batch has runs 0..{config.runs - 1}")
        _flying, profile = _aircraft_defaults(config.aircraft)
        scenario, _drawn = config.run_scenario(args.scenario_of, profile.scenario)
        print(scenario_toml(scenario, config.criteria_object(profile.criteria)), end="")
        return 0
    if args.out is None:
        raise UserError("batch: --out DIR is required: the folder the results go to (and resume from)")
    frame = run(config, args.out, args.workers, True, scheduler=args.scheduler, limit=args.limit,
                keep_logs=args.keep_logs)
    print(summary_json(frame))
    print(f"wrote {args.out}/results.csv and {args.out / 'report.md'}")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from ..batch.config import load_config
    from ..batch.report import write_report
    saved = args.dir / "batch.toml"
    if saved.exists():
        config = load_config(saved)
        criteria = config.criteria_object(_aircraft_defaults(config.aircraft)[1].criteria)
    else:
        criteria = None
    path = write_report(args.dir, criteria) if criteria else write_report(args.dir)
    print(f"wrote {path}")
    return 0


def _cmd_aircraft_sweep(args: argparse.Namespace) -> int:
    import dataclasses

    from ..studies.sweep import sweep, table_markdown
    rows = sweep(tuple(args.names) or None, args.workers)
    if args.json:
        print(json.dumps([dataclasses.asdict(r) for r in rows], indent=1))
    else:
        print(table_markdown(rows))
    return 0


COMMANDS = {"aircraft-sweep": _cmd_aircraft_sweep, "batch": _cmd_batch, "report": _cmd_report, "generate": _cmd_generate, "trim": _cmd_trim, "run": _cmd_run, "bench": _cmd_bench,
            "zero-dynamics": _cmd_zero_dynamics, "land": _cmd_land, "landing-table": _cmd_landing_table}


class Terminated(BaseException):
    """SIGTERM arrived: unwinds like Ctrl-C (run directories release their locks, no summary is written)."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise Terminated()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ae2ctl`` console script and ``python -m ae2ctl``."""
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        parser = build_parser()  # inside: a Ctrl-C while its modules import is one line too
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        status = COMMANDS[args.command](args)
        sys.stdout.flush()  # a full or broken standard output fails here, inside the handlers below
        return status
    except UserError as exc:
        print(f"ae2ctl: error: {exc}", file=sys.stderr)
        return 2
    except Terminated:
        print("ae2ctl: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
    except KeyboardInterrupt:
        print("ae2ctl: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output went away (`ae2ctl land | head -3`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EDQUOT, errno.EIO):
            raise
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # the interpreter's last flush stays quiet
        print(f"ae2ctl: error: the output could not be written ({exc.strerror}): free space or send it elsewhere",
              file=sys.stderr)
        return 2
    finally:
        signal.signal(signal.SIGTERM, previous)


def console() -> None:
    """The console script and ``python -m ae2ctl``: :func:`main`, then exit with its status.

    After Ctrl-C (status 130) the exit handlers run here and the process ends with ``os._exit``: CPython marks a
    KeyboardInterrupt raised inside ``exec`` of a string (a dataclass being created while a module is imported)
    as unhandled even once caught, and then ends the process with SIGINT instead of the status given."""
    status = main()
    if status == 130:
        import atexit
        sys.stdout.flush()
        sys.stderr.flush()
        atexit._run_exitfuncs()  # noqa: SLF001 - what a normal exit runs (weakref finalizers, Dask's clusters)
        os._exit(status)
    sys.exit(status)


if __name__ == "__main__":
    console()
