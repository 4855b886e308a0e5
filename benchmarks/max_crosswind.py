"""The largest crosswind in which every landing criterion holds: the default start in W20 crosswinds
from either side, a line per wind speed, on the true state or on the EKF.

    python benchmarks/max_crosswind.py [--estimator truth|ekf] [--sensor-file FILE] [--speeds 4,4.25,4.5,4.75,5]
"""

from __future__ import annotations

import argparse

from ae2ctl.airframe.model import load_model
from ae2ctl.environment.wind import WindConfig, shear_speed_mps
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.sim.fdm import Fdm


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--estimator", default="truth", choices=("truth", "ekf"))
    parser.add_argument("--sensor-file", default="", help="with --estimator ekf: a sensor data file")
    parser.add_argument("--speeds", default="4,4.25,4.5,4.75,5", help="W20 crosswinds to fly, m/s, comma-separated")
    args = parser.parse_args()
    fdm, model = Fdm(), load_model()
    largest = None
    for W in (float(v) for v in args.speeds.split(",")):
        out, ok = [], True
        for frm in (90.0, 270.0):
            scenario = Scenario(wind=WindConfig(speed_mps=W, from_deg=frm), estimator=args.estimator,
                                sensor_file=args.sensor_file if args.estimator == "ekf" else "")
            s = run_landing(scenario, None, fdm=fdm, model=model, figures=False).summary
            ok = ok and s["success"]
            out.append(f"from {frm:.0f}: {'ok' if s['success'] else 'NO'} drift {s['touchdown_drift_mps']:+.2f} "
                       f"y {s['touchdown_y_m']:+.2f} phi {s['touchdown_phi_deg']:+.2f} {s['failure_reasons'][:1]}")
        if ok:
            largest = W if largest is None else max(largest, W)
        print(f"W20 {W} (at 1 m {shear_speed_mps(W, 1.0):.2f}, at 30 m {shear_speed_mps(W, 30.0):.2f}):",
              " | ".join(out), flush=True)
    print(f"largest crosswind meeting every criterion from both sides on the {args.estimator}: "
          f"{'none of those flown' if largest is None else f'{largest:g} m/s W20'}")


if __name__ == "__main__":
    main()
