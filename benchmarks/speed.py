"""The landing loop's speed beside raw JSBSim: `ae2ctl bench`'s figures for the main configurations, taken in one run.

    python benchmarks/speed.py [--repeats 5]

Each configuration is timed once per round (a raw block, then the landing), the rounds repeated and the best raw
and the best landing figure of each kept, so that every configuration sees the same machine: the ratios (closed-loop steps per second over raw JSBSim's, both on this run's
machine) compare, the absolute figures do not. The raw blocks run JSBSim as the closed loop does: with the "jsbsim"
turbulence model its turbulence on, with the "dryden" model (the project's, computed in Python and written every
step) plain JSBSim, so the turbulence's cost is the loop's. Targets: a ratio of 0.25 on the true state, 0.15 on the
EKF, and light turbulence at least 0.9 of the calm ratio.
"""

from __future__ import annotations

import argparse

from ae2ctl.environment.wind import WindConfig
from ae2ctl.studies.bench import benchmark

CONFIGURATIONS = {  # name: (benchmark() keywords, the target of its ratio)
    "true state, INDI (the default)": ({}, "0.25"),
    "true state, the thesis's NDI": ({"inner_loop": "ndi"}, "0.25"),
    "true state, autopilot at 60 Hz": ({"control_rate_hz": 60.0}, "0.25"),
    "EKF": ({"estimator": "ekf"}, "0.15"),
    "light turbulence, dryden": ({"wind": WindConfig(turbulence="light")}, "0.9 of the default"),
    "light turbulence, jsbsim": ({"wind": WindConfig(turbulence="light", turbulence_model="jsbsim")},
                                 "0.9 of the default"),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="rounds (default 5)")
    args = parser.parse_args()
    raw = {name: 0.0 for name in CONFIGURATIONS}
    loop = dict(raw)
    for _ in range(args.repeats):  # the best raw and the best loop figure of each, as `ae2ctl bench --repeats` keeps
        for name, (keywords, _) in CONFIGURATIONS.items():
            figures = benchmark(repeats=1, **keywords)
            raw[name] = max(raw[name], figures["raw_steps_per_s"])
            loop[name] = max(loop[name], figures["closed_loop_steps_per_s"])
    ratio = {name: loop[name] / raw[name] for name in CONFIGURATIONS}
    calm = ratio["true state, INDI (the default)"]
    print(f"`ae2ctl bench`'s default landing, the best of {args.repeats} rounds of each (steps per second):\n")
    print("| configuration | raw JSBSim | landing loop | ratio | target | of the default's ratio |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, (_, target) in CONFIGURATIONS.items():
        print(f"| {name} | {raw[name]:,.0f} | {loop[name]:,.0f} | {ratio[name]:.3f} | {target} | "
              f"{ratio[name] / calm:.2f} |")


if __name__ == "__main__":
    main()
