"""The command line (help, python -m), the open-loop command, and the JSBSim script."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]



@pytest.mark.parametrize("args", [(), ("trim",), ("run",), ("run", "open-loop"), ("generate",)])
def test_help(ae2ctl_cli, args):
    out = ae2ctl_cli(*args, "--help")
    assert out.returncode == 0 and "usage: ae2ctl" in out.stdout


def test_console_script_exists():
    exe = shutil.which("ae2ctl", path=str(Path(sys.executable).parent))
    assert exe, "the ae2ctl console script is not installed beside this Python"
    out = subprocess.run([exe, "--help"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and "trim" in out.stdout


def test_run_open_loop_command(ae2ctl_cli, tmp_path):
    out = ae2ctl_cli("run", "open-loop", "--airspeed-mps", "20", "--altitude-m", "100", "--duration-s", "5",
               "--perturb", "theta_deg=3", "q_dps=-5", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["perturbation"] == {"theta_deg": 3.0, "q_dps": -5.0}
    log = pd.read_csv(tmp_path / "log.csv")
    assert log["theta_deg"].iloc[0] == pytest.approx(summary["trim"]["theta_deg"] + 3.0)


@pytest.mark.parametrize("args, words", [
    (("--perturb", "gamma=1"), "--perturb 'gamma=1'"),
    (("--perturb", "phi_deg=x"), "not a number"),
    (("--duration-s", "-3"), "--duration-s"),
    (("--airspeed-mps", "7"), "no trim"),
])
def test_run_open_loop_bad_input(ae2ctl_cli, tmp_path, args, words):
    out = ae2ctl_cli("run", "open-loop", "--out", str(tmp_path), *args)
    assert out.returncode == 2 and words in out.stderr and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_jsbsim_runs_the_cruise_script_as_is(root, tmp_path):
    scratch = tmp_path / "root"
    for folder in ("aircraft", "systems", "scripts"):
        shutil.copytree(root / folder, scratch / folder)
    exe = shutil.which("jsbsim", path=str(Path(sys.executable).parent)) or shutil.which("jsbsim")
    assert exe, "the jsbsim command of the jsbsim package is not installed"
    env = {k: v for k, v in os.environ.items() if k != "JSBSIM_DEBUG"}  # JSBSim's own messages on
    out = subprocess.run([exe, "--root", ".", "--script", "scripts/ae2_cruise.xml"], cwd=scratch,
                         capture_output=True, text=True, timeout=120, env=env)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert "Trim successful" in out.stdout
    log = pd.read_csv(scratch / "ae2_cruise.csv")
    late = log[log["t_s"] > 1.0]
    assert (late["Vt_fps"] - 20.0 / 0.3048).abs().max() < 0.1 / 0.3048  # holds 20 m/s within 0.1 m/s
    assert (late["h_ft"] - 100.0 / 0.3048).abs().max() < 0.5 / 0.3048
