"""Landings from anywhere in the box: seeded random starts in calm air and in a 6 m/s mean wind from any direction.

    python benchmarks/approach_box.py [--runs N] [--workers W] [--out DIR] [--aircraft NAME]

The box (issue "Approach from anywhere"): x0 -5000..+3000 m (beyond the threshold too), y0 -3000..3000 m, h0
30..500 m, any heading, 15-22 m/s (for another aircraft: distances and heights times its distance scale, the
speeds mapped onto its 1.2-1.6 stall speeds), true state. Each set is an `ae2ctl batch` (resumable, bit for bit
whatever the workers) into DIR/calm and DIR/wind; the worst landing of each (farthest from its target along the
runway, or a failure) is flown again with its figures into DIR/<set>_worst/. Prints the counts, the failures'
reasons and the worst figures.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import ae2ctl
from ae2ctl.batch.config import parse_config
from ae2ctl.scenarios.landing import Scenario


def defaults(aircraft: str) -> tuple[Scenario, float, tuple[float, float]]:
    """The aircraft's default scenario, its distance scale and the box's airspeeds (m/s)."""
    if aircraft == "ae2":
        return Scenario(), 1.0, (15.0, 22.0)
    from ae2ctl.api import _flying
    from ae2ctl.scenarios.profile import profile_for
    profile = profile_for(_flying(aircraft)[1])
    Vs = profile.stall_speed_mps
    return profile.scenario, profile.distance_scale, (round(1.2 * Vs, 1), round(1.6 * Vs, 1))


def box(runs: int, wind: bool, aircraft: str) -> str:
    """The batch configuration of one set."""
    _scenario, k, speeds = defaults(aircraft)
    lines = [f"runs = {runs}", f"seed = {11 if wind else 10}", f'aircraft = "{aircraft}"', "[vary]",
             f"x0_m = {{uniform = [{-5000 * k:.0f}, {3000 * k:.0f}]}}",
             f"y0_m = {{uniform = [{-3000 * k:.0f}, {3000 * k:.0f}]}}",
             f"h0_m = {{uniform = [{30 * k:.0f}, {500 * k:.0f}]}}",
             "psi0_deg = {uniform = [-180, 180]}", f"airspeed_mps = {{uniform = [{speeds[0]}, {speeds[1]}]}}"]
    if wind:
        lines += ['"wind.speed_mps" = {choice = [6]}', '"wind.from_deg" = {uniform = [0, 360]}']
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("runs/approach_box"))
    parser.add_argument("--aircraft", default="ae2")
    args = parser.parse_args()
    for name, wind in (("calm", False), ("wind", True)):
        text = box(args.runs, wind, args.aircraft)
        frame = ae2ctl.batch.run(parse_config(text), args.out / name, args.workers, report=True)
        flown = frame[~frame["refused"]]
        ok = int(flown["success"].sum())
        error = (flown["touchdown_x_m"] - flown["target_x_m"]).abs()
        print(f"\n## {name}: {ok} of {len(flown)} flown within the criteria, {int(frame['refused'].sum())} refused; "
              f"worst along-runway error {error.max():.2f} m, worst |cross-track| "
              f"{flown['touchdown_y_m'].abs().max():.2f} m, worst sink {flown['touchdown_sink_mps'].max():.3f} m/s; "
              f"{int((flown['go_arounds'] > 0).sum())} went around")
        for _, row in frame[~frame["success"]].iterrows():
            print(f"- run {int(row['run'])}: {row['failure_reasons']}")
        failed = flown[~flown["success"]]
        worst = failed.index[0] if len(failed) else error.fillna(float("inf")).idxmax()
        run_number = int(frame.loc[worst, "run"])
        scenario, _drawn = parse_config(text).run_scenario(run_number, defaults(args.aircraft)[0])
        result = ae2ctl.land(scenario, aircraft=args.aircraft)
        folder = result.save(args.out / f"{name}_worst")
        print(f"worst: run {run_number}, flown again into {folder}")


if __name__ == "__main__":
    main()
