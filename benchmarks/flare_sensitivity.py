"""Which estimate moves the touchdown: one landing on the EKF, flown again with groups of the estimated state
replaced by the true state (the rest still the filter's), and on the true state alone.

    python benchmarks/flare_sensitivity.py [--scenario FILE] [--sensor-file FILE]

Each line is the touchdown's along-runway position and sink for that landing; the group whose truth brings the
touchdown back to the true-state landing's is the one whose estimation error moves it. The default scenario is
the RTK landing-table start that lands farthest from the target (x0 -3000 m, y0 300 m, h0 150 m, psi0 -90 deg,
20 m/s, seed 1). Guidance and control see the state the estimator hands them, so replacing fields of that state
is all it takes.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from ae2ctl.scenarios import landing
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.scenarios.landing_scenario import load_scenario

GROUPS = {
    "air data (Vt, alpha, beta, air velocity)": ("Vt", "alpha", "beta", "u_air", "v_air", "w_air"),
    "airspeed alone (Vt, u_air)": ("Vt", "u_air"),
    "angle of attack alone (alpha, w_air)": ("alpha", "w_air"),
    "body rates (p, q, r)": ("p", "q", "r"),
    "attitude (phi, theta, psi)": ("phi", "theta", "psi"),
    "position and ground velocity": ("x", "y", "h", "x_dot", "y_dot", "h_dot", "u", "v", "w"),
    "wind (wind_x, wind_y, wind_down)": ("wind_x", "wind_y", "wind_down"),
}


class _TruthSpy:
    """The sensor suite, keeping the true state it is handed each step."""

    def __init__(self, sensors) -> None:
        self.sensors, self.truth = sensors, None

    def measure(self, fdm, truth):
        self.truth = truth
        return self.sensors.measure(fdm, truth)

    def __getattr__(self, name):
        return getattr(self.sensors, name)


class _PartlyTrue:
    """The EKF, its estimate's ``fields`` overwritten with the true state's."""

    def __init__(self, estimator, spy: _TruthSpy, fields: tuple[str, ...]) -> None:
        self.estimator, self.spy, self.fields = estimator, spy, fields
        self.log_columns = estimator.log_columns

    def estimate(self, measurements):
        s = self.estimator.estimate(measurements)
        for name in self.fields:
            setattr(s, name, getattr(self.spy.truth, name))
        return s

    def __getattr__(self, name):
        return getattr(self.estimator, name)


def fly(scenario: Scenario, fields: tuple[str, ...] | None) -> dict:
    """The landing's summary: on the EKF with ``fields`` from the truth (None: on the true state)."""
    if fields is None:
        return run_landing(replace(scenario, estimator="truth", sensor_file=""), None, figures=False).summary
    original = landing.ekf_roles

    def roles(*args, **kwargs):
        sensors, estimator = original(*args, **kwargs)
        spy = _TruthSpy(sensors)
        return spy, _PartlyTrue(estimator, spy, fields)

    landing.ekf_roles = roles
    try:
        return run_landing(replace(scenario, estimator="ekf"), None, figures=False).summary
    finally:
        landing.ekf_roles = original


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, help="a landing scenario (default: the RTK table's worst start)")
    parser.add_argument("--sensor-file", default="aircraft/ae2/sensors_rtk.toml")
    args = parser.parse_args()
    if args.scenario:
        scenario = load_scenario(args.scenario)
    else:
        scenario = Scenario(x0_m=-3000.0, y0_m=300.0, h0_m=150.0, psi0_deg=-90.0, airspeed_mps=20.0)
    scenario = replace(scenario, sensor_file=args.sensor_file)
    target = scenario.touchdown_x_m
    print(f"{'estimate flown':56s} {'touchdown x m':>14s} {'along error m':>14s} {'sink m/s':>9s}")
    cases = [("the true state (no EKF)", None), ("the EKF", ())] + [(f"the EKF, {k} true", v) for k, v in GROUPS.items()]
    for label, fields in cases:
        s = fly(scenario, fields)
        print(f"{label:56s} {s['touchdown_x_m']:14.2f} {s['touchdown_x_m'] - target:+14.2f} "
              f"{s['touchdown_sink_mps']:9.3f}", flush=True)


if __name__ == "__main__":
    main()
