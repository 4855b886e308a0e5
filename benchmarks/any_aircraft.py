"""Landings and 3-2-1-1s of stock JSBSim aircraft with their default (scaled) scenarios: the figures of the user guide's aircraft tables (docs/user-guide.md).

    python benchmarks/any_aircraft.py [c172p J3Cub ...]

For each aircraft: its identified stall speed and the profile's speeds; the default landing in calm air and in
5 m/s crosswinds from either side (touchdown errors against the aircraft's criteria); the 3-2-1-1 on each axis
(5 deg; the pitch one at 3 or 2 deg where 5 deg needs more than full throttle, and said).
"""

from __future__ import annotations

import sys
from dataclasses import replace

from ae2ctl.analysis.identify import model_for
from ae2ctl.core.errors import UserError
from ae2ctl.environment.wind import WindConfig
from ae2ctl.scenarios.landing import run_landing
from ae2ctl.scenarios.maneuver import run_maneuver
from ae2ctl.scenarios.profile import profile_for
from ae2ctl.sim.fdm import Fdm

WINDS = (("calm", WindConfig()), ("5 m/s from 90 deg", WindConfig(speed_mps=5.0, from_deg=90.0)),
         ("5 m/s from 270 deg", WindConfig(speed_mps=5.0, from_deg=270.0)))


def main(names: list[str]) -> None:
    for name in names:
        fdm = Fdm(name)
        model = model_for(fdm)
        profile = profile_for(model)
        sc, c = profile.scenario, profile.criteria
        print(f"\n## {name}: stall {model.stall_speed_mps:.1f} m/s, approach {sc.airspeed_mps:g} m/s, touchdown "
              f"pitch {sc.touchdown_pitch_deg:g} deg, start x0 {sc.x0_m:g} m h0 {sc.h0_m:g} m, criteria along "
              f"+-{c.max_along_error_m:g} m, cross +-{c.max_cross_error_m:g} m, sink {c.max_sink_mps:g} m/s\n")
        print("| wind | ok | along m | cross m | sink m/s | pitch deg | bank deg | drift m/s | why not |")
        print("|---|---|---|---|---|---|---|---|---|")
        for label, wind in WINDS:
            s = run_landing(replace(sc, wind=wind), None, name, fdm, model, figures=False).summary
            print(f"| {label} | {'yes' if s['success'] else 'NO'} | {s['touchdown_x_m'] - s['target_x_m']:+.2f} | "
                  f"{s['touchdown_y_m']:+.2f} | {s['touchdown_sink_mps']:.2f} | {s['touchdown_theta_deg']:.2f} | "
                  f"{s['touchdown_phi_deg']:+.2f} | {s['touchdown_drift_mps']:+.2f} | "
                  f"{'; '.join(s['failure_reasons'])} |")
        print("\n| 3-2-1-1 | amplitude deg | ok | worst settling s | worst error 3 s after a step deg | saturated steps |")
        print("|---|---|---|---|---|---|")
        for axis in ("pitch", "heading", "bank"):
            for amplitude in (5.0, 3.0, 2.0):
                try:
                    run = run_maneuver(axis, None, amplitude_deg=amplitude, fdm=fdm, model=model, figures=False)
                except UserError as exc:
                    print(f"| {axis} | {amplitude:g} | refused | | | {exc} |")
                    continue
                t = run.tracking
                print(f"| {axis} | {amplitude:g} | {'yes' if run.result.success else 'NO'} | "
                      f"{t['worst_settling_time_s']:.2f} | {t['worst_error_after_3s_deg']:.3f} | {t['saturated_steps']} |")
                break


if __name__ == "__main__":
    main(sys.argv[1:] or ["c172p", "J3Cub"])
