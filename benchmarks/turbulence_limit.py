"""How strong a Dryden turbulence the AE-2 lands in: the default start, turbulence W20 of 1-4 m/s and
MIL-F-8785C's light (7.7 m/s), eight seeds each (true state). Per landing: within the criteria or not, the
touchdown sink and bank, and on the glideslope the share of steps with the throttle demand beyond 0..1 and
the bank command's range. Per intensity: in the flare, the standard deviation of the airplane's climb rate
about the path's (what scatters the touchdown sink) beside that of the vertical gust itself. First, the two
time scales that say whether the airplane follows that gust: its heave time constant 1/Z_w at the touchdown
speed (Z_w = -dZ/dalpha / (m V), from the aircraft model) and the time the airplane takes to fly JSBSim's
vertical scale length near the ground (L_w = h, with h clipped at 10 ft in FGWinds' MIL-F-8785C model).

    python benchmarks/turbulence_limit.py
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ae2ctl.core.progress import Progress
from ae2ctl.airframe.model import load_model
from ae2ctl.analysis.trim import trim_airspeed_for_alpha
from ae2ctl.core.units import FT_TO_M
from ae2ctl.environment.wind import TURBULENCE_LEVELS, WindConfig
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.sim.fdm import Fdm


def main() -> None:
    fdm, model = Fdm(), load_model()
    alpha_td, rho = math.radians(Scenario().touchdown_pitch_deg), 1.225
    V_td = trim_airspeed_for_alpha(model, alpha_td, rho)

    def Z(alpha: float) -> float:
        return model.aero(V_td, alpha, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, rho, 0.0).Z

    Z_w = -(Z(alpha_td + 1e-4) - Z(alpha_td - 1e-4)) / 2e-4 / (model.inertia.mass_kg * V_td)
    L_w = 10.0 * FT_TO_M
    print(f"at the touchdown speed {V_td:.1f} m/s: heave time constant 1/Z_w {1.0 / Z_w:.2f} s; the vertical gust's "
          f"scale near the ground L_w {L_w:.2f} m, flown in {L_w / V_td:.2f} s", flush=True)
    levels = (1.0, 2.0, 3.0, 4.0, TURBULENCE_LEVELS["light"][0])
    progress = Progress(8 * len(levels), "landings")
    for w20 in levels:
        cells, sink_sd, gust_sd = [], [], []
        for seed in range(1, 9):
            wind = WindConfig(turbulence="light", turbulence_w20_mps=w20)
            run = run_landing(replace(Scenario(wind=wind), seed=seed), None, fdm=fdm, model=model, figures=False)
            s, log = run.summary, run.result.log
            phase = np.array(log.text("phase"))
            on_glideslope = phase == "glideslope"
            throttle = log.column("throttle_cmd")[on_glideslope]
            phi_cmd = log.column("phi_cmd_deg")[on_glideslope]
            flare = (phase == "flare") | (phase == "decrab")
            t, h_cmd = log.column("t_s"), log.column("h_cmd_m")
            sink_sd.append(np.std((log.column("h_dot_mps") - np.gradient(h_cmd, t))[flare]))
            gust_sd.append(np.std(log.column("wind_up_mps")[flare]))
            cells.append(f"{'ok' if s['success'] else 'NO'} sink {s['touchdown_sink_mps']:.2f} bank "
                         f"{s['touchdown_phi_deg']:+.1f}, throttle pinned {np.mean((throttle < 0) | (throttle > 1)):.0%}"
                         f", phi* {phi_cmd.min():+.0f}..{phi_cmd.max():+.0f}")
            progress.advance(s["success"])
        landed = sum(c.startswith("ok") for c in cells)
        print(f"W20 {w20:.1f} m/s, {landed} of {len(cells)} within the criteria: " + " | ".join(cells), flush=True)
        print(f"    in the flare: climb rate about the path's sd {np.mean(sink_sd):.2f} m/s, vertical gust sd "
              f"{np.mean(gust_sd):.2f} m/s", flush=True)


if __name__ == "__main__":
    main()
