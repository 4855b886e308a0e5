"""What moves a stock aircraft's calm-air touchdown along the runway: the figures behind the user guide's stock-aircraft table (docs/user-guide.md).

    python benchmarks/stock_flare_causes.py

1. The c172p's default landing, and the same with JSBSim's ground effect taken out of the airplane (a copy of its
   folder whose ``aero/function/kCLge`` table is 1 everywhere): what the ground effect costs.
2. The identified model's lift against JSBSim's through that landing's flare (CG below 8 m), in % of JSBSim's:
   the error the on-board model still has with its ground effect.
3. The pa28's default landing with its flare's pitch floor at 0 deg (the default) and at -2 deg (the floor rises
   from the glideslope's pitch as the flare descends, design note N30: where it ends matters only near the ground).
"""

from __future__ import annotations

import re
import shutil
import tempfile
from dataclasses import replace
from pathlib import Path

from ae2ctl.airframe.catalog import find_aircraft
from ae2ctl.airframe.model import aero_at
from ae2ctl.analysis.identify import model_for
from ae2ctl.scenarios.landing import run_landing
from ae2ctl.scenarios.profile import profile_for
from ae2ctl.sim import onboard
from ae2ctl.sim.fdm import Fdm

LBF_TO_N = 4.4482216152605


def without_ground_effect(name: str, folder: Path) -> Path:
    """A copy of stock aircraft ``name`` in ``folder`` whose kCLge table is 1 at every height."""
    source = find_aircraft(name).folder
    target = folder / name
    shutil.copytree(source, target)
    xml = target / f"{name}.xml"
    text = xml.read_text()

    def flatten(match: re.Match) -> str:
        return re.sub(r"(<tableData>)(.*?)(</tableData>)",
                      lambda t: t.group(1) + re.sub(r"(\d+\.\d+)(\s+)(\d+\.\d+)", r"\g<1>\g<2>1.0000", t.group(2))
                      + t.group(3), match.group(0), flags=re.S)

    xml.write_text(re.sub(r'<function name="aero/function/kCLge">.*?</function>', flatten, text, flags=re.S))
    return target


def land(aircraft: str, floor_deg: float | None = None, lift_errors: list | None = None) -> dict:
    """The aircraft's default calm landing (its summary); ``lift_errors`` collects (h, the model's normal force
    minus JSBSim's, % of JSBSim's)."""
    fdm = Fdm(aircraft)
    model = model_for(fdm)
    profile = profile_for(model)
    gains = profile.guidance if floor_deg is None else replace(profile.guidance, flare_pitch_min_deg=floor_deg)
    original = onboard.OnBoard.update

    def update(self, step, fdm_, truth):
        out = original(self, step, fdm_, truth)
        if lift_errors is not None and truth.h < 8.0 and step % 12 == 0 and truth.h_dot < -0.3:
            jsbsim_z = fdm_.exec["forces/fbz-aero-lbs"] * LBF_TO_N
            lift_errors.append((truth.h, 100.0 * (jsbsim_z - aero_at(self._model, truth).Z) / -jsbsim_z))
        return out

    onboard.OnBoard.update = update
    try:
        return run_landing(profile.scenario, None, fdm.aircraft, fdm, model, guidance_gains=gains,
                           figures=False).summary
    finally:
        onboard.OnBoard.update = original


def along(summary: dict) -> str:
    return f"{summary['touchdown_x_m'] - summary['target_x_m']:+.2f} m"


def main() -> None:
    errors: list = []
    print(f"c172p, calm: {along(land('c172p', lift_errors=errors))}")
    with tempfile.TemporaryDirectory() as folder:
        print(f"c172p without JSBSim's ground effect (kCLge = 1): "
              f"{along(land(str(without_ground_effect('c172p', Path(folder)))))}")
    below = [e for h, e in errors]
    print(f"c172p: the model's lift minus JSBSim's through the flare (CG below 8 m, descending): "
          f"{min(below):+.1f} .. {max(below):+.1f} % of JSBSim's")
    for floor in (0.0, -2.0):
        print(f"pa28, calm, flare pitch floor {floor:g} deg: {along(land('pa28', floor_deg=floor))}")


if __name__ == "__main__":
    main()
