"""The twelve landing-table starts in each wind below, one summary row per wind (the wind table of docs/wind.md).

    python benchmarks/wind_table.py [--seed N] [--estimator truth|ekf] [--sensor-file FILE] [--inner-loop ndi|indi]
                                    [--only TEXT]

Each wind is flown as `ae2ctl landing-table` flies it (true state, default targets and criteria).
Not a test: it takes a few minutes and reports what it measures, failures included.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from ae2ctl.environment.wind import Downburst, Gust, WindConfig
from ae2ctl.scenarios.landing import Scenario
from ae2ctl.scenarios.landing_table import landing_table, summary_line

WINDS: dict[str, WindConfig] = {
    "calm": WindConfig(),
    "6 m/s headwind": WindConfig(speed_mps=6.0, from_deg=0.0),
    "2 m/s tailwind": WindConfig(speed_mps=2.0, from_deg=180.0),
    "3 m/s crosswind from the right": WindConfig(speed_mps=3.0, from_deg=90.0),
    "3 m/s crosswind from the left": WindConfig(speed_mps=3.0, from_deg=270.0),
    "5 m/s quartering (from 45 deg)": WindConfig(speed_mps=5.0, from_deg=45.0),
    "light turbulence": WindConfig(turbulence="light"),
    "moderate turbulence": WindConfig(turbulence="moderate"),
    "gust on the glideslope (4 m/s from the right at x = -800 m)": WindConfig(
        gusts=(Gust(start_x_m=-800.0, rise_s=1.5, hold_s=1.0, fall_s=1.5, speed_mps=4.0, from_deg=90.0),)),
    "downburst on the approach (6 m/s outflow, R 400 m, at x = -900 m)": WindConfig(
        downburst=Downburst(x_m=-900.0, max_outflow_mps=6.0, radius_m=400.0, height_m=40.0)),
}


KINDS = (("along the runway", "along-runway error"), ("centre line", "cross-track error"), ("sink rate", "sink"),
         ("bank", "bank"), ("pitch", "pitch"), ("drift", "drift"), ("structure", "structure strike"),
         ("diverged", "diverged"), ("no touchdown", "no touchdown"), ("NaN", "NaN"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--estimator", choices=("truth", "ekf"), default="truth",
                        help="fly on the true state (default) or on the EKF")
    parser.add_argument("--sensor-file", default="", help="the EKF's sensor data file (default aircraft/ae2/sensors.toml;"
                        " aircraft/ae2/sensors_rtk.toml for an RTK GNSS)")
    parser.add_argument("--inner-loop", choices=("ndi", "indi"), default=None,
                        help="the autopilot's rate loop (default: the scenario's)")
    parser.add_argument("--only", default=None, help="only the winds whose name contains this text")
    args = parser.parse_args()
    print("| wind | result (the 12 starts of `ae2ctl landing-table`) |")
    print("|---|---|")
    for name, wind in WINDS.items():
        if args.only and args.only not in name:
            continue
        base = replace(Scenario(), wind=wind, seed=args.seed, estimator=args.estimator, sensor_file=args.sensor_file)
        if args.inner_loop:
            base = replace(base, inner_loop=args.inner_loop)
        rows = landing_table(base=base.validated())
        counts: dict[str, int] = {}
        for r in rows:
            kinds = {kind for reason in r["failure_reasons"].split("; ") if reason
                     for key, kind in KINDS if key in reason}
            for kind in kinds:
                counts[kind] = counts.get(kind, 0) + 1
        why = (" Runs failing on: " + ", ".join(f"{k} {n}" for k, n in sorted(counts.items(), key=lambda kv: -kv[1]))
               + ".") if counts else ""
        print(f"| {name} | {summary_line(rows, Scenario().touchdown_x_m)}.{why} |", flush=True)


if __name__ == "__main__":
    main()
