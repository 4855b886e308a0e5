"""Golden regressions: a manoeuvre's log and a landing's touchdown, against committed data.

On a difference the test prints a table of the worst differences per column. Rewrite the
golden files after an intended change with ``python -m pytest tests/test_golden.py --update-golden``
(and say why in the commit).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.scenarios.maneuver import run_maneuver
import pytest

pytestmark = [pytest.mark.jsbsim]

GOLDEN = Path(__file__).parent / "golden"
COLUMNS = ["t_s", "x_m", "h_m", "Vt_mps", "alpha_deg", "theta_deg", "q_dps", "theta_cmd_deg", "elevator_deg",
           "throttle", "phi_deg", "psi_deg"]
RTOL, ATOL = 1e-6, 1e-6  # same JSBSim and numpy: the same numbers; a release that moves them shows here


def _difference_table(ours: pd.DataFrame, golden: pd.DataFrame) -> str:
    rows = []
    for col in golden.columns:
        diff = np.abs(ours[col].to_numpy() - golden[col].to_numpy())
        i = int(np.argmax(diff))
        rows.append(f"  {col:>14}  max |diff| {diff[i]:.3e} at t = {golden['t_s'].iloc[i]:7.2f} s "
                    f"(golden {golden[col].iloc[i]:.6g}, now {ours[col].iloc[i]:.6g})")
    return "\n".join(rows)


@pytest.mark.slow
def test_pitch_maneuver_log_matches_golden(root, update_golden):
    run = run_maneuver("pitch", None, figures=False)
    log = run.result.log
    ours = pd.DataFrame({c: log.column(c) for c in COLUMNS}).iloc[::60].reset_index(drop=True)
    path = GOLDEN / "pitch_maneuver.csv"
    if update_golden:
        ours.to_csv(path, index=False, float_format="%.12g")
    assert path.exists(), f"{path} is missing: create it with --update-golden"
    golden = pd.read_csv(path)
    assert list(golden.columns) == COLUMNS and len(golden) == len(ours)
    close = np.isclose(ours.to_numpy(), golden.to_numpy(), rtol=RTOL, atol=ATOL)
    assert close.all(), "the pitch manoeuvre moved from its golden log:\n" + _difference_table(ours, golden)


@pytest.mark.slow
def test_default_landing_touchdown_matches_golden(update_golden):
    summary = run_landing(Scenario(), None, figures=False).summary
    keys = [k for k in summary if k.startswith("touchdown_")]
    ours = {k: summary[k] for k in keys if isinstance(summary[k], float)}
    path = GOLDEN / "landing_default.json"
    if update_golden:
        path.write_text(json.dumps(ours, indent=2) + "\n")
    assert path.exists(), f"{path} is missing: create it with --update-golden"
    golden = json.loads(path.read_text())
    assert golden.keys() == ours.keys()
    bad = {k: (golden[k], ours[k]) for k in golden if not np.isclose(ours[k], golden[k], rtol=RTOL, atol=ATOL)}
    assert not bad, "the default landing moved: " + ", ".join(f"{k}: golden {g:.6g}, now {o:.6g}"
                                                             for k, (g, o) in bad.items())
