"""How strong a Dryden turbulence the AE-2 lands in: the default start, turbulence W20 of 1-4 m/s and
MIL-F-8785C's light (7.7 m/s), eight seeds each (true state). Per landing: within the criteria or not, the
touchdown sink and bank, and on the glideslope the share of steps with the throttle demand beyond 0..1 and
the bank command's range. Per intensity: in the flare, the standard deviation of the airplane's climb rate
about the path's (what scatters the touchdown sink) beside that of the vertical gust itself.

    python benchmarks/turbulence_limit.py
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ae2ctl.airframe.model import load_model
from ae2ctl.environment.wind import TURBULENCE_LEVELS, WindConfig
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.sim.fdm import Fdm


def main() -> None:
    fdm, model = Fdm(), load_model()
    for w20 in (1.0, 2.0, 3.0, 4.0, TURBULENCE_LEVELS["light"][0]):
        cells, sink_sd, gust_sd = [], [], []
        for seed in range(1, 9):
            wind = WindConfig(turbulence="light", turbulence_w20_mps=w20)
            run = run_landing(replace(Scenario(wind=wind), seed=seed), None, fdm=fdm, model=model, figures=False)
            s, log = run.summary, run.result.log
            on_glideslope = np.array(log.text("phase")) == "glideslope"
            throttle = log.column("throttle_cmd")[on_glideslope]
            phi_cmd = log.column("phi_cmd_deg")[on_glideslope]
            phase = np.array(log.text("phase"))
            flare = (phase == "flare") | (phase == "decrab")
            t, h_cmd = log.column("t_s"), log.column("h_cmd_m")
            sink_sd.append(np.std((log.column("h_dot_mps") - np.gradient(h_cmd, t))[flare]))
            gust_sd.append(np.std(log.column("wind_up_mps")[flare]))
            cells.append(f"{'ok' if s['success'] else 'NO'} sink {s['touchdown_sink_mps']:.2f} bank "
                         f"{s['touchdown_phi_deg']:+.1f}, throttle pinned {np.mean((throttle < 0) | (throttle > 1)):.0%}"
                         f", phi* {phi_cmd.min():+.0f}..{phi_cmd.max():+.0f}")
        landed = sum(c.startswith("ok") for c in cells)
        print(f"W20 {w20:.1f} m/s, {landed} of {len(cells)} within the criteria: " + " | ".join(cells), flush=True)
        print(f"    in the flare: climb rate about the path's sd {np.mean(sink_sd):.2f} m/s, vertical gust sd "
              f"{np.mean(gust_sd):.2f} m/s", flush=True)


if __name__ == "__main__":
    main()
