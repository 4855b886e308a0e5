"""The largest crosswind in which every landing criterion holds: the default start in W20 crosswinds
from either side (true state), a line per wind speed.

    python benchmarks/max_crosswind.py
"""

from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.environment.wind import WindConfig
from ae2ctl.environment.wind import shear_speed_mps
from ae2ctl.sim.fdm import Fdm
from ae2ctl.airframe.model import load_model
fdm = Fdm(); model = load_model()
for W in (4.0, 4.25, 4.5, 4.75, 5.0):
    out = []
    for frm in (90.0, 270.0):
        s = run_landing(Scenario(wind=WindConfig(speed_mps=W, from_deg=frm)), None, fdm=fdm, model=model, figures=False).summary
        out.append(f"from {frm:.0f}: {'ok' if s['success'] else 'NO'} drift {s['touchdown_drift_mps']:+.2f} y {s['touchdown_y_m']:+.2f} phi {s['touchdown_phi_deg']:+.2f} {s['failure_reasons'][:1]}")
    print(f"W20 {W} (at 1 m {shear_speed_mps(W, 1.0):.2f}, at 30 m {shear_speed_mps(W, 30.0):.2f}):", " | ".join(out), flush=True)
