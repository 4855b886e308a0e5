"""What the turbulence costs the landing loop: `ae2ctl bench`'s figures in calm air and in light turbulence, taken in
the same run (blocks alternating), for each turbulence model; the issue's target is a light-turbulence ratio of at
least 0.9 of the calm one.

    python benchmarks/turbulence_cost.py [--repeats 3]

The raw blocks run JSBSim as the closed loop does: with the "jsbsim" model its turbulence on, with the "dryden" model
(the project's, computed in Python and written every step) plain JSBSim.
"""

from __future__ import annotations

import argparse

from ae2ctl.environment.wind import WindConfig
from ae2ctl.studies.bench import benchmark


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    winds = {"calm": WindConfig(), "light, dryden": WindConfig(turbulence="light"),
             "light, jsbsim": WindConfig(turbulence="light", turbulence_model="jsbsim")}
    best: dict[str, dict] = {}
    for _ in range(args.repeats):  # each configuration once per round: all see the same machine
        for name, wind in winds.items():
            figures = benchmark(repeats=1, wind=wind)
            if name not in best or figures["ratio"] > best[name]["ratio"]:
                best[name] = figures
    calm = best["calm"]["ratio"]
    print(f"best of {args.repeats} rounds; steps/s raw JSBSim beside the landing loop's")
    for name, f in best.items():
        print(f"  {name:14s} raw {f['raw_steps_per_s']:9,.0f}  loop {f['closed_loop_steps_per_s']:8,.0f}  "
              f"ratio {f['ratio']:.3f}  ({f['ratio'] / calm:.2f} of calm; target >= 0.9)")


if __name__ == "__main__":
    main()
