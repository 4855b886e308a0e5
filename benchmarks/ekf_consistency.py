"""The EKF's consistency over seeded landings flown on it: NEES, NIS, RMS errors.

    python benchmarks/ekf_consistency.py [--landings 30] [--turbulence light] [--wind-speed-mps 0] [--json]
    python benchmarks/ekf_consistency.py --wind calm|steady|gust|downburst|all [--sensor-file FILE] [--aero-scale-sd 0.1]
                                         [--lift-model-error-fraction 0]

Each landing is the default scenario with seed 1..N (turbulence and sensor noise from the seed), flown on
the EKF; the truth, the estimate and the covariance are sampled every 0.5 s in flight after the first
10 s. Prints the fraction of samples whose NEES (position, velocity, attitude, wind: 12 states) lies in
the two-sided 95 % chi-square band (by height: also the fractions below it, where the filter's covariance is
too large, and above it, and each state's squared error over its variance), the mean NIS of each sensor over its dimension (1 when consistent),
the lag-1 autocorrelation of the NIS series and of each component of the whitened innovations (0 when
white), the RMS error of each state and of the wind. ``--wind`` flies one of the wind table's non-turbulent
winds instead (steady: its 5 m/s quartering wind; gust and downburst: its glideslope gust and its downburst);
``--wind all`` flies the four, one after the other, and prints first a table of the NEES in its band by wind and
height band against the 90 % target.
``--aero-scale-sd``: every aerodynamic term group of the airplane JSBSim flies times N(1, sd), drawn per landing
from its seed (the scenario's ``[airframe]``), the filter keeping the nominal model.
Not a test: it takes minutes (two processes) and reports what it measures.
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np

from ae2ctl.core.progress import Progress
from ae2ctl.airframe.polynomials import GROUPS
from ae2ctl.studies.consistency import consistency, record_landing
from ae2ctl.scenarios.airframe_differences import AirframeDifferences
from ae2ctl.environment.wind import WindConfig
from ae2ctl.scenarios.landing import Scenario

try:  # the wind table's winds (benchmarks/ is not a package: run from the repository root or benchmarks/)
    from wind_table import WINDS
except ImportError:  # pragma: no cover - run as benchmarks/ekf_consistency.py from elsewhere
    from benchmarks.wind_table import WINDS

NAMED_WINDS = {"calm": "calm", "steady": "5 m/s quartering (from 45 deg)",
               "gust": "gust on the glideslope (4 m/s from the right at x = -800 m)",
               "downburst": "downburst on the approach (6 m/s outflow, R 400 m, at x = -900 m)"}


def _one(args):
    seed, wind, sensor_file, aero_scale_sd, lift_fraction = args
    if lift_fraction is not None:  # another EkfTuning.lift_model_error_fraction for this process's filters
        import dataclasses

        import ae2ctl.estimation.ekf as E
        base = E.tuning_for_turbulence
        E.tuning_for_turbulence = lambda w20, b=E.EkfTuning(): dataclasses.replace(
            base(w20, b), lift_model_error_fraction=lift_fraction)
    scenario = replace(Scenario(), seed=seed, estimator="ekf", wind=wind, sensor_file=sensor_file)
    if aero_scale_sd > 0.0:
        rng = np.random.default_rng([seed, 1])
        factors = tuple((g.name, max(0.0, float(rng.normal(1.0, aero_scale_sd)))) for g in GROUPS)
        scenario = replace(scenario, airframe=AirframeDifferences(aero_scale=factors))
    return record_landing(scenario)


def _fly(args, wind: WindConfig) -> dict:
    """The consistency figures of ``args.landings`` seeded landings in ``wind``."""
    progress = Progress(args.landings, "landings", counted_as=None)
    runs = []
    with ProcessPoolExecutor(2) as pool:
        for run in pool.map(_one, [(seed, wind, args.sensor_file, args.aero_scale_sd, args.lift_model_error_fraction)
                                   for seed in range(1, args.landings + 1)]):
            runs.append(run)
            progress.advance()
    return consistency(runs)


NEES_TARGET = 0.90  # of the samples in the 95 % band, in every height band


def _print_winds_table(by_wind: dict[str, dict]) -> None:
    bands = list(next(iter(by_wind.values()))["nees_inside_band_fraction_by_height"])
    print(f"NEES (12 states) inside its 95 % band, by height band (target: at least {NEES_TARGET:.0%} in each):\n")
    print("| wind | landings | within the criteria | all | " + " | ".join(bands) + " | target met |")
    print("|---|---:|---:|---:|" + "---:|" * len(bands) + "---|")
    for name, figures in by_wind.items():
        per_band = figures["nees_inside_band_fraction_by_height"]
        met = all(v >= NEES_TARGET for v in per_band.values())
        print(f"| {name} | {figures['landings']} | {figures['landings_within_criteria']} | "
              f"{figures['nees_inside_band_fraction']:.1%} | " + " | ".join(f"{per_band[b]:.1%}" for b in bands)
              + f" | {'yes' if met else 'no'} |")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--landings", type=int, default=30)
    parser.add_argument("--turbulence", default="light", choices=("none", "light", "moderate", "severe"))
    parser.add_argument("--wind-speed-mps", type=float, default=0.0)
    parser.add_argument("--wind", choices=(*NAMED_WINDS, "all"),
                        help="a wind of the wind table instead of the two above (all: the four in turn)")
    parser.add_argument("--sensor-file", default="", help="a sensor data file (default: the aircraft's sensors.toml)")
    parser.add_argument("--aero-scale-sd", type=float, default=0.0,
                        help="the airplane's aerodynamic term groups times N(1, sd), per landing (default 0)")
    parser.add_argument("--lift-model-error-fraction", type=float, default=None,
                        help="the filter's EkfTuning.lift_model_error_fraction (default: the tuning's, 0.05)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.wind == "all":
        by_wind = {name: _fly(args, WINDS[NAMED_WINDS[name]]) for name in NAMED_WINDS}
        if args.json:
            print(json.dumps(by_wind, indent=2))
            return
        _print_winds_table(by_wind)
        for name, figures in by_wind.items():
            _report(figures, name)
            print()
        return
    if args.wind:
        wind = WINDS[NAMED_WINDS[args.wind]]
        args.turbulence, args.wind_speed_mps = "none", wind.speed_mps
    else:
        wind = WindConfig(speed_mps=args.wind_speed_mps, from_deg=30.0, turbulence=args.turbulence)
    figures = _fly(args, wind)
    if args.json:
        print(json.dumps(figures, indent=2))
        return
    _report(figures, args.wind or f"turbulence {args.turbulence}, mean wind {args.wind_speed_mps:g} m/s")


def _report(figures: dict, what: str) -> None:
    """One run's figures, a line per kind."""
    print(f"{figures['landings']} landings on the EKF, {what}: "
          f"{figures['landings_within_criteria']} within the criteria; {figures['samples']} samples")
    lo, hi = figures["nees_band_12_dof"]
    print(f"NEES (12 states) inside [{lo:.2f}, {hi:.2f}]: {figures['nees_inside_band_fraction']:.1%} "
          f"(median {figures['nees_median']:.1f}; consistent: 12)")
    print("  by height: " + "  ".join(f"{k} {v:.1%}" for k, v in figures["nees_inside_band_fraction_by_height"].items()))
    print("  below the band (the covariance too large) / above it (too small), by height: " + "  ".join(
        f"{k} {v:.1%}/{figures['nees_above_band_fraction_by_height'][k]:.1%}"
        for k, v in figures["nees_below_band_fraction_by_height"].items()))
    for k, per_state in figures["normalised_error_squared_by_height"].items():
        print(f"  error^2 / variance, {k} (1 when consistent): " + "  ".join(
            f"{name} {v:.2f}" for name, v in per_state.items()))
    print("NIS / dimension (1 when consistent):  " + "  ".join(
        f"{k} {v:.2f}" for k, v in figures["nis_mean_over_dimension"].items()))
    print("NIS lag-1 autocorrelation:             " + "  ".join(
        f"{k} {v:+.2f}" for k, v in figures["nis_lag1_autocorrelation"].items()))
    print("innovations' lag-1 autocorrelation (whitened, per component; white: 0):  " + "  ".join(
        f"{k} {'/'.join(f'{c:+.2f}' for c in v)}" for k, v in figures["innovation_lag1_autocorrelation"].items()))
    print("RMS error: " + "  ".join(f"{k} {v:.3g}" for k, v in figures["rms_error"].items()))
    print(f"wind estimate error (RMS of the vector): {figures['wind_error_rms_mps']:.2f} m/s; rejected: {figures['rejected']}")
    print(f"height error below 10 m (RMS): {figures['height_error_rms_below_10_m_m']:.3f} m; horizontal wind error after "
          f"30 s (RMS of the vector): {figures['horizontal_wind_error_rms_after_30_s_mps']:.2f} m/s")


if __name__ == "__main__":
    main()
