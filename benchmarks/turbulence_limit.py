"""How strong a Dryden turbulence the AE-2 lands in: the default start, W20 of the turbulence 1-4 m/s,
four seeds each (true state). MIL-F-8785C's light turbulence is W20 = 7.7 m/s (15 kt).

    python benchmarks/turbulence_limit.py
"""

from dataclasses import replace
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.environment.wind import WindConfig
from ae2ctl.sim.fdm import Fdm
from ae2ctl.airframe.model import load_model
fdm = Fdm(); model = load_model()
for w20 in (1.0, 2.0, 3.0, 4.0):
    res = []
    for seed in (1, 2, 3, 4):
        s = run_landing(replace(Scenario(wind=WindConfig(turbulence="light", turbulence_w20_mps=w20)), seed=seed), None, fdm=fdm, model=model, figures=False).summary
        res.append(f"{'ok' if s['success'] else 'NO'} sink {s['touchdown_sink_mps']:.2f} phi {s['touchdown_phi_deg']:+.1f} dx {s['touchdown_x_m']-100:+.1f}")
    print(w20, " | ".join(res), flush=True)
