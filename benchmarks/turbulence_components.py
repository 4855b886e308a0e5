"""Which turbulence component moves the touchdown: the default landing in light turbulence with some of the Dryden
model's six components left out.

    python benchmarks/turbulence_components.py [--landings 8]

Each row flies the same seeded landings (seeds 1..N, true state, the default laws) with the components it names
kept and the others zeroed in `DrydenTurbulence.step` (the gusts' states still advance, so each kept component is the
same series as in the full model). The row "none" is calm air flown through the same loop.
"""

from __future__ import annotations

import argparse
import math
import statistics

import ae2ctl
from ae2ctl.environment import turbulence

KEPT = {  # row: which of (u, v, w, p, q, r) is kept
    "all six": (1, 1, 1, 1, 1, 1),
    "without u": (0, 1, 1, 1, 1, 1),
    "without w and q": (1, 1, 0, 1, 0, 1),
    "without v, p and r": (1, 0, 1, 0, 1, 0),
    "u alone": (1, 0, 0, 0, 0, 0),
    "w and q alone": (0, 0, 1, 0, 1, 0),
    "none": (0, 0, 0, 0, 0, 0),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--landings", type=int, default=8)
    args = parser.parse_args()
    full_step = turbulence.DrydenTurbulence.step
    print(f"The default landing in light turbulence, seeds 1-{args.landings}, true state:\n")
    print("| components kept | within the criteria | sink mean m/s | sink max m/s | along-runway error mean +- sd m |")
    print("|---|---:|---:|---:|---:|")
    try:
        for name, kept in KEPT.items():
            def step(self, h_m, V_mps, kept=kept):
                self.last = tuple(value * keep for value, keep in zip(full_step(self, h_m, V_mps), kept))
                return self.last
            turbulence.DrydenTurbulence.step = step
            sinks, errors, ok = [], [], 0
            for seed in range(1, args.landings + 1):
                run = ae2ctl.land(seed=seed, wind={"turbulence": "light"})
                sinks.append(run.summary["touchdown_sink_mps"] or math.nan)
                errors.append((run.summary["touchdown_x_m"] or math.nan) - run.summary["scenario"]["touchdown_x_m"])
                ok += run.success
            print(f"| {name} | {ok} of {args.landings} | {statistics.fmean(sinks):.2f} | {max(sinks):.2f} | "
                  f"{statistics.fmean(errors):+.1f} +- {statistics.pstdev(errors):.1f} |")
    finally:
        turbulence.DrydenTurbulence.step = full_step


if __name__ == "__main__":
    main()
