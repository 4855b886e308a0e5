"""What a wrong model breaks: the default landing on the true state with the airplane JSBSim flies differing from the
model the autopilot inverts in one thing at a time, a Markdown row per case.

    python benchmarks/model_sensitivity.py [--factors 0.8,0.9,1.1,1.2] [--only TEXT] [--inner-loops ndi,indi]

Each aerodynamic term group of the AE-2 (``airframe/polynomials.py``: ``aero/<name>/scale/<group>`` in JSBSim) is
scaled by each factor; then a payload of 10 % and 20 % of the mass at the CG; then the CG moved aft and forward by
10 % and 20 % of the chord with a payload of 20 % of the mass (the row names the pitch inertia it adds: a lighter
payload moved farther adds more, and an inertia the inversion does not know is another error). The on-board model stays nominal, as in a batch's
``[uncertainty]``. Each row: for each rate loop asked for (``--inner-loops``, the scenario's ``inner_loop``), the
touchdown's along-runway error, sink and pitch, and the criteria's verdict.
"""

from __future__ import annotations

import argparse
import math

from ae2ctl.airframe.model import load_model
from ae2ctl.airframe.polynomials import GROUPS
from ae2ctl.scenarios.airframe_differences import AirframeDifferences
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.sim.fdm import Fdm


def _fly(fdm: Fdm, model, airframe: AirframeDifferences, inner_loops: list[str]) -> str:
    return " | ".join(_fly_one(fdm, model, airframe, inner_loop) for inner_loop in inner_loops)


def _fly_one(fdm: Fdm, model, airframe: AirframeDifferences, inner_loop: str) -> str:
    s = run_landing(Scenario(inner_loop=inner_loop, airframe=airframe), None, fdm=fdm, model=model,
                    figures=False).summary
    x = s.get("touchdown_x_m")
    if x is None or math.isnan(x):
        return f"no touchdown | | | no: {'; '.join(s['failure_reasons'])[:80]}"
    verdict = "yes" if s["success"] else "no: " + "; ".join(s["failure_reasons"])[:80]
    return (f"{s['touchdown_x_m'] - s['target_x_m']:+.2f} | {s['touchdown_sink_mps']:.3f} | "
            f"{s['touchdown_theta_deg']:.2f} | {verdict}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--factors", default="0.8,0.9,1.1,1.2", help="the term groups' scale factors, comma-separated")
    parser.add_argument("--only", default="", help="only the cases whose name contains this text")
    parser.add_argument("--inner-loops", default="ndi", help="the rate loops to fly, comma-separated (ndi, indi)")
    args = parser.parse_args()
    loops = args.inner_loops.split(",")
    factors = [float(f) for f in args.factors.split(",")]
    fdm, model = Fdm(), load_model()
    mass, chord = model.inertia.mass_kg, model.chord_m
    columns = " | ".join(f"{name}: along-runway error m | sink m/s | pitch deg | within the criteria" for name in loops)
    print(f"| case | {columns} |")
    print("|---|" + "---|" * (4 * len(loops)))
    print(f"| nominal | {_fly(fdm, model, AirframeDifferences(), loops)} |", flush=True)
    for group in GROUPS:
        for k in factors:
            name = f"{group.name} x {k:g}"
            if args.only in name:
                print(f"| {name} | {_fly(fdm, model, AirframeDifferences(((group.name, k),)), loops)} |", flush=True)
    for share in (0.1, 0.2):
        name = f"payload {share:.0%} of the mass ({share * mass:.2f} kg) at the CG"
        if args.only in name:
            print(f"| {name} | {_fly(fdm, model, AirframeDifferences((), share * mass, 0.0), loops)} |",
                  flush=True)
    payload = 0.2 * mass
    for share in (0.1, 0.2, -0.1, -0.2):
        shift = share * chord  # the CG's move, aft positive
        x = shift * (mass + payload) / payload
        added = payload * x * x / model.inertia.Iyy
        name = (f"CG {abs(share):.0%} of the chord {'aft' if share > 0 else 'forward'} ({payload:.2f} kg at {x:+.2f} m "
                f"aft of the CG: Iyy +{added:.0%})")
        if args.only in name:
            print(f"| {name} | {_fly(fdm, model, AirframeDifferences((), payload, x), loops)} |",
                  flush=True)


if __name__ == "__main__":
    main()
