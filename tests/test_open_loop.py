"""Open-loop runs from trim (Figs. 2.36-2.41): trim holds, perturbations decay."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from ae2ctl.sim.log import STATE_COLUMNS
from ae2ctl.scenarios.open_loop import run_open_loop

pytestmark = [pytest.mark.jsbsim]


def test_trim_holds_for_60_s(fdm, tmp_path):
    run = run_open_loop(20.0, 100.0, 60.0, {}, tmp_path, fdm=fdm)
    assert run.result.success
    dev = run.summary["max_abs_deviation_from_start"]
    assert dev["Vt_mps"] < 0.1 and dev["h_m"] < 0.5
    for angle in ("theta_deg", "alpha_deg", "beta_deg", "phi_deg"):
        assert dev[angle] < 0.1, angle
    log = pd.read_csv(tmp_path / "log.csv")
    assert log["t_s"].iloc[-1] == pytest.approx(60.0, abs=1e-6)
    assert abs(np.degrees(np.unwrap(np.radians(log["psi_deg"])))).max() < 0.1
    assert json.loads((tmp_path / "summary.json").read_text())["success"] is True


def _envelopes(t, deviation, width=10.0, until=60.0):
    return [float(np.abs(deviation[(t >= a) & (t < a + width)]).max()) for a in np.arange(0.0, until, width)]


TRIM_KEY = {"Vt_mps": "airspeed_mps", "alpha_deg": "alpha_deg", "theta_deg": "theta_deg"}

# perturbation, logged column, trim key of its reference (None: zero), fast mode (decays within 10 s)?
PERTURBATIONS = [
    ({"Vt_mps": 2.0}, "Vt_mps", "airspeed_mps", False),     # Fig. 2.38, phugoid
    ({"alpha_deg": 2.0}, "alpha_deg", "alpha_deg", True),   # Fig. 2.38, short period
    ({"theta_deg": 3.0}, "theta_deg", "theta_deg", False),  # Fig. 2.39, phugoid
    ({"q_dps": -5.0}, "q_dps", None, True),                 # Fig. 2.39, short period
    ({"beta_deg": 5.0}, "beta_deg", None, True),            # Fig. 2.40, Dutch roll
    ({"phi_deg": 5.0}, "phi_deg", None, False),             # Figs. 2.40-2.41, spiral
]


@pytest.mark.parametrize("perturbation, column, reference, fast", PERTURBATIONS,
                         ids=[next(iter(p[0])) for p in PERTURBATIONS])
def test_perturbation_decays(fdm, perturbation, column, reference, fast):
    run = run_open_loop(20.0, 100.0, 60.0, perturbation, None, fdm=fdm)
    assert run.result.success, run.result.failure_reasons
    log = run.result.log
    t = log.column("t_s")
    ref = run.trim.as_json()[reference] if reference else 0.0
    size = abs(next(iter(perturbation.values())))
    deviation = log.column(column) - ref
    env = _envelopes(t, deviation)
    assert abs(deviation[0]) == pytest.approx(size, rel=1e-6)  # the perturbation was applied at t = 0
    assert all(b < a for a, b in zip(env, env[1:])), f"{column} envelope does not shrink: {env}"
    if fast:
        assert env[1] < 0.05 * size, f"{column}: {env[1]:.3f} left after 10 s"
    else:
        assert env[-1] < 0.5 * size, f"{column}: {env[-1]:.3f} left in the last 10 s"
    # everything else settles too: no mode is left growing
    trim = run.trim.as_json()
    for other in ("Vt_mps", "alpha_deg", "q_dps", "beta_deg", "p_dps", "r_dps"):
        e = _envelopes(t, log.column(other) - trim.get(TRIM_KEY.get(other, ""), 0.0))
        assert e[-1] <= max(e[0], 1e-3) + 1e-9, f"{other} grows after {perturbation}: {e}"


def test_log_columns_and_pandas(fdm, tmp_path):
    run_open_loop(20.0, 100.0, 2.0, {"phi_deg": 5.0}, tmp_path, fdm=fdm)
    log = pd.read_csv(tmp_path / "log.csv")
    assert list(log.columns) == [c for c, _ in STATE_COLUMNS]
    assert all(dtype.kind == "f" or dtype.kind == "i" for dtype in log.dtypes)
    assert len(log) == 2 * 120 + 1
    assert log["phi_deg"].iloc[0] == pytest.approx(5.0)
    assert log["thrust_N"].iloc[0] == pytest.approx(15.0 * log["throttle"].iloc[0])
    assert math.isclose(log["x_m"].iloc[0], -1200.0, abs_tol=1e-6)
