"""The outputs reference (ae2ctl.scenarios.outputs, docs/outputs.md) names every key a run writes and nothing else."""

from __future__ import annotations

from pathlib import Path

import ae2ctl
from ae2ctl.scenarios import outputs
import pytest

pytestmark = [pytest.mark.jsbsim]

ROOT = Path(__file__).resolve().parent.parent


def test_docs_outputs_md_is_written_from_the_tables():
    assert (ROOT / "docs" / "outputs.md").read_text() == outputs.markdown(), \
        "run `python -m ae2ctl.scenarios.outputs > docs/outputs.md`"


@pytest.mark.slow
def test_a_landing_s_summary_has_the_documented_keys(tmp_path):
    conditional = {"estimator", "figures"}  # the EKF's, the figures' (when drawn)
    truth = ae2ctl.land(x0_m=-1500.0, h0_m=60.0)
    assert set(truth.summary) == set(outputs.LANDING_SUMMARY) - conditional
    assert set(truth.summary["path"]) == set(outputs.LANDING_SUMMARY_PATH)
    assert set(truth.summary["approach"]) == set(outputs.LANDING_SUMMARY_APPROACH)
    anywhere = ae2ctl.land(x0_m=-600.0, h0_m=150.0)
    assert anywhere.summary["approach"]["planned"] == "from anywhere"
    assert set(anywhere.summary["approach"]) == set(outputs.LANDING_SUMMARY_APPROACH)
    assert set(truth.summary["touchdown_state"]) <= set(outputs.LANDING_SUMMARY["touchdown_state"].replace(
        " (null: no touchdown)", "").replace("the true state at the touchdown: ", "").split(", "))
    ekf = ae2ctl.land(x0_m=-1500.0, h0_m=60.0, estimator="ekf")
    assert set(ekf.summary) == set(outputs.LANDING_SUMMARY) - {"figures"}
    assert set(ekf.summary["estimator"]) == set(outputs.LANDING_SUMMARY_ESTIMATOR)
    import json
    saved = json.loads((truth.save(tmp_path / "r") / "summary.json").read_text())
    assert set(saved) == set(outputs.LANDING_SUMMARY) - {"estimator"}


def test_a_maneuver_s_summary_has_the_documented_keys():
    run = ae2ctl.fly_maneuver("bank", amplitude_deg=3.0, unit_s=1.0)
    assert set(run.summary) == set(outputs.MANEUVER_SUMMARY) - {"figures"}


def test_a_batch_s_columns_are_documented():
    from ae2ctl.batch.config import parse_config
    from ae2ctl.batch.runner import _columns
    config = parse_config('runs = 2\nseed = 1\n[vary]\nx0_m = {uniform = [-3000, -1500]}\n'
                          '"wind.speed_mps" = {uniform = [0, 6]}\n'
                          '[uncertainty]\naero_scale_sd = 0.1\npayload_mass_sd_kg = 0.3\n')
    documented = set(outputs.RESULTS_COLUMNS)
    touchdown = outputs.RESULTS_COLUMNS["touchdown_x_m ... target_sink_mps"].replace(
        "the summary's ", "").split(", ")
    for column in _columns(config):
        known = (column in documented or column in ("x0_m", "wind.speed_mps") or column.startswith("scale.")
                 or column in touchdown)
        assert known, column


@pytest.mark.slow
def test_log_columns_are_the_documented_ones():
    from ae2ctl.estimation.ekf import LOG_COLUMNS
    from ae2ctl.sim.log import CONTROL_COLUMNS, ENVIRONMENT_COLUMNS, GUIDANCE_COLUMNS, STATE_COLUMNS
    names = {n for n, _ in STATE_COLUMNS + CONTROL_COLUMNS + GUIDANCE_COLUMNS + ENVIRONMENT_COLUMNS + LOG_COLUMNS}
    run = ae2ctl.land(x0_m=-1500.0, h0_m=60.0, estimator="ekf")
    assert set(run.to_dataframe().columns) == names
