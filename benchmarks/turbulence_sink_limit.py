"""The sink the AE-2 touches down with in light turbulence, beside what its heave mode allows and what the turbulence
criteria need.

    python benchmarks/turbulence_sink_limit.py [--landings 16]

Three rows, each a climb-rate scatter near the ground and the contact sink it gives (Rice's crossing-rate weighting,
ae2ctl.analysis.gust_response.contact_sink):

- the turbulence criteria's (sink mean <= 0.4 m/s, 95th percentile <= 0.8 m/s, ae2ctl.batch.statistics) largest
  scatter, at the flare's planned 0.3 m/s of descent;
- the airplane with its attitude held, following MIL-F-8785C's vertical gust below 10 ft through its heave lag
  (closed form, held_attitude_climb_rate_sd), at the same descent;
- the default laws flown (true state, seeds 1..N, the default start in light turbulence): the climb rate's mean and
  standard deviation over the last 2 s before each touchdown (pooled), the contact sinks measured, and Rice's
  prediction at the flown scatter beside them.
"""

from __future__ import annotations

import argparse
import math
import statistics

import numpy as np

import ae2ctl
from ae2ctl.airframe.model import load_model
from ae2ctl.analysis.gust_response import (contact_sink, heave_rate_per_s, held_attitude_climb_rate_sd,
                                           largest_climb_rate_sd)
from ae2ctl.batch.statistics import StatisticalCriteria
from ae2ctl.core.progress import Progress
from ae2ctl.environment.turbulence import low_altitude_scales
from ae2ctl.environment.wind import TURBULENCE_LEVELS

WINDOW_S = 2.0  # s before touchdown over which the flown climb rate is taken (about the last metre of the flare)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--landings", type=int, default=16)
    args = parser.parse_args()
    w20 = TURBULENCE_LEVELS["light"][0]
    scales = low_altitude_scales(w20, 0.0)  # below 10 ft: L_w clipped at 10 ft
    first = ae2ctl.land(seed=1, wind={"turbulence": "light"})
    V_td = first.summary["path"]["touchdown_speed_mps"]
    planned_sink = first.summary["scenario"]["touchdown_sink_mps"]
    Z_w = heave_rate_per_s(load_model("ae2"), V_td, math.radians(first.summary["scenario"]["touchdown_pitch_deg"]))
    criteria = StatisticalCriteria()
    max_mean, max_p95 = criteria.max_sink_mean_mps, criteria.max_sink_p95_mps

    progress = Progress(args.landings, "landings")
    climb: list[np.ndarray] = []
    sinks: list[float] = []
    for seed in range(1, args.landings + 1):
        run = first if seed == 1 else ae2ctl.land(seed=seed, wind={"turbulence": "light"})
        t_td = run.summary["touchdown_t_s"]
        if t_td is not None:
            log = run.to_dataframe()
            last = log[(log["t_s"] > t_td - WINDOW_S) & (log["t_s"] < t_td)]
            climb.append(last["h_dot_mps"].to_numpy())
            sinks.append(run.summary["touchdown_sink_mps"])
        progress.advance(run.success)
    flown = np.concatenate(climb)
    flown_descent, flown_sd = float(-np.mean(flown)), float(np.std(flown))

    allowed = largest_climb_rate_sd(planned_sink, max_mean, max_p95)
    held = held_attitude_climb_rate_sd(scales.sigma_w_mps, scales.L_w_m, V_td, Z_w)
    print(f"Light turbulence below 10 ft (MIL-F-8785C, W20 {w20:.1f} m/s): sigma_w {scales.sigma_w_mps:.2f} m/s, "
          f"L_w {scales.L_w_m:.2f} m; the AE-2 at its touchdown speed {V_td:.1f} m/s: heave time constant 1/Z_w "
          f"{1.0 / Z_w:.2f} s.\n")
    print("| | climb-rate sd near the ground | mean descent | contact sink mean | contact sink 95th percentile |")
    print("|---|---:|---:|---:|---:|")
    mean, p95 = contact_sink(planned_sink, allowed)
    print(f"| the turbulence criteria (mean <= {max_mean:g}, 95th percentile <= {max_p95:g} m/s): the largest scatter | "
          f"{allowed:.2f} m/s | {planned_sink:.2f} m/s | {mean:.2f} m/s | {p95:.2f} m/s |")
    mean, p95 = contact_sink(planned_sink, held)
    print(f"| the attitude held: the vertical gust through the heave lag (closed form) | {held:.2f} m/s | "
          f"{planned_sink:.2f} m/s | {mean:.2f} m/s | {p95:.2f} m/s |")
    mean, p95 = contact_sink(flown_descent, flown_sd)
    print(f"| flown: the default laws, {len(sinks)} landings, the last {WINDOW_S:g} s before touchdown | "
          f"{flown_sd:.2f} m/s | {flown_descent:.2f} m/s | {statistics.fmean(sinks):.2f} m/s measured ({mean:.2f} "
          f"predicted) | {np.percentile(sinks, 95):.2f} m/s measured ({p95:.2f} predicted) |")


if __name__ == "__main__":
    main()
