"""The NDI autopilot flying JSBSim's AE-2 through the 3-2-1-1 manoeuvres of section 3.6, with either rate loop."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from ae2ctl.airframe.model import AircraftModel
from ae2ctl.sim.log import CONTROL_COLUMNS, STATE_COLUMNS
from ae2ctl.scenarios.maneuver import run_maneuver
from ae2ctl.analysis.zero_dynamics import zero_dynamics

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]


@pytest.fixture(scope="module")
def runs(root):
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm(root=root)
    runs = {axis: run_maneuver(axis, None, fdm=fdm, figures=False, inner_loop="ndi") for axis in ("pitch", "heading", "bank")}
    runs.update({(axis, "indi"): run_maneuver(axis, None, fdm=fdm, figures=False, inner_loop="indi")
                 for axis in ("pitch", "heading", "bank")})
    return runs


@pytest.mark.parametrize("axis", ["pitch", "heading", "bank", ("pitch", "indi"), ("heading", "indi"),
                                  ("bank", "indi")])
@pytest.mark.slow
def test_each_step_settles_within_3_s_and_stays(runs, axis):
    run = runs[axis]
    assert run.result.success, run.result.failure_reasons
    steps = run.tracking["steps"]
    assert len(steps) == 5  # +, -, +, - and the return to trim
    for s in steps:
        assert s["settling_time_s"] <= 3.0, s
        assert s["max_abs_error_after_3s_deg"] < 0.5, s


@pytest.mark.slow
@pytest.mark.parametrize("axis", ["pitch", "heading", "bank", ("pitch", "indi"), ("heading", "indi"),
                                  ("bank", "indi")])
def test_airspeed_and_held_axes(runs, axis):
    tr = runs[axis].tracking
    assert tr["airspeed_max_abs_deviation_mps"] < 0.5
    for name, value in tr["held_axes"].items():
        assert value < 1.0, name


@pytest.mark.slow
def test_the_commanded_angle_really_moves(runs):
    log = runs["bank"].result.log
    t, phi = log.column("t_s"), log.column("phi_deg")
    assert phi[(t > 12) & (t < 20)].mean() == pytest.approx(5.0, abs=0.05)
    assert phi[(t > 27) & (t < 30)].mean() == pytest.approx(-5.0, abs=0.05)


def test_saturation_is_flagged_not_nan(root):
    from ae2ctl.sim.fdm import Fdm
    run = run_maneuver("bank", None, amplitude_deg=40.0, unit_s=3.0, fdm=Fdm(root=root), figures=False)
    log = run.result.log
    assert log.column("saturated").max() == 1.0  # a 40 deg step needs more aileron than there is
    for name in ("aileron_cmd_deg", "aileron_deg", "p_cmd_dps"):
        assert np.isfinite(log.column(name)).all()
    assert np.abs(log.column("aileron_deg")).max() <= 15.0 + 1e-9


@pytest.mark.slow
def test_maneuver_command_writes_log_summary_and_figures(ae2ctl_cli, tmp_path):
    out = ae2ctl_cli("run", "maneuver", "--axis", "pitch", "--out",
                          str(tmp_path), timeout=300)
    assert out.returncode == 0, out.stderr
    log = pd.read_csv(tmp_path / "log.csv")
    expected = [c for c, _ in STATE_COLUMNS] + [c for c, _ in CONTROL_COLUMNS]
    assert expected == list(log.columns)[: len(expected)]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["tracking"]["worst_settling_time_s"] <= 3.0
    for name in ("pitch_command.png", "longitudinal_states.png", "lateral_states.png", "controls.png"):
        assert (tmp_path / name).stat().st_size > 10_000


@pytest.mark.parametrize("args, words", [
    (("--axis", "roll"), "--axis 'roll'"),
    (("--axis", "pitch", "--amplitude-deg", "12"), "cannot be held"),
    (("--axis", "pitch", "--amplitude-deg", "x"), "--amplitude-deg"),
])
@pytest.mark.slow
def test_maneuver_bad_input(ae2ctl_cli, tmp_path, args, words):
    out = ae2ctl_cli("run", "maneuver", *args, "--out", str(tmp_path), timeout=120)
    assert out.returncode == 2 and words in out.stderr and "Traceback" not in out.stderr


def test_zero_dynamics_are_stable_and_match_their_analytic_estimate(model: AircraftModel):
    for V in (15.0, 20.0, 25.0):
        A, eig = zero_dynamics(model, V)
        assert (eig.real < 0).all()
        # w_dot ~ -qbar S CZ_alpha/(m V) w: the heave eigenvalue is -rho V S CZ_alpha/(2 m) (CZ_alpha per rad)
        cz_alpha = model.data.coefficients["z10"] * 180 / np.pi
        estimate = -1.225 * V * model.wing_area_m2 * cz_alpha / (2 * model.inertia.mass_kg)
        assert A[1, 1] == pytest.approx(estimate, rel=0.1)


@pytest.mark.slow
def test_bench_times_the_landing_loop_beside_raw_jsbsim_in_one_run(ae2ctl_cli):
    """What `ae2ctl bench` promises: which loop it timed, both figures from the same run, the whole landing."""
    out = ae2ctl_cli("bench", "--repeats", "1", "--json", timeout=300)
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)
    assert figures["loop"] == "landing" and "default landing" in figures["loop_description"]
    assert figures["control_rate_hz"] == pytest.approx(120.0)
    # a block is the whole default landing: its ~110 s of flight, touchdown and rollout included
    assert 90.0 / figures["dt_s"] < figures["steps_per_block"] < 200.0 / figures["dt_s"]
    assert len(figures["raw_steps_per_s_all_blocks"]) == len(figures["closed_loop_steps_per_s_all_blocks"]) == 1
    # the closed loop runs JSBSim's step and more: it cannot be faster than JSBSim alone
    assert 0 < figures["closed_loop_steps_per_s"] < figures["raw_steps_per_s"]


@pytest.mark.slow
def test_bench_text_names_the_loop_and_the_target(ae2ctl_cli):
    out = ae2ctl_cli("bench", "--loop", "maneuver", "--seconds", "0.5",
                          "--repeats", "1", timeout=120)
    assert out.returncode == 0, out.stderr
    assert "loop timed: 3-2-1-1 bank sequence" in out.stdout and "target >= 0.25" in out.stdout
    assert "raw JSBSim" in out.stdout and "closed loop" in out.stdout


@pytest.mark.slow
def test_bench_on_the_ekf_names_the_ekf_s_target(ae2ctl_cli):
    """The EKF's loop has its own target (0.15 of raw JSBSim), not the true state's 0.25."""
    out = ae2ctl_cli("bench", "--estimator", "ekf", "--repeats", "1", "--json", timeout=300)
    assert out.returncode == 0, out.stderr
    figures = json.loads(out.stdout)
    assert figures["estimator"] == "ekf" and figures["target_ratio"] == 0.15
