"""Bad input ends in one line on stderr and exit status 2, before anything is simulated (a test per case)."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ae2ctl.cli.main import build_parser, main
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.scenarios.landing_scenario import SCENARIO_RANGES

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]


def _error(capsys, *argv: str) -> str:
    """Run the CLI in this process; assert exit 2 and one line on stderr; return that line."""
    code = main(list(argv))
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ae2ctl: error: "), err
    return lines[0]


# --scenario that is not a readable text file ------------------------------------------------------

def test_scenario_that_is_a_folder(capsys, tmp_path):
    assert "is a folder, not a file" in _error(capsys, "land", "--scenario", str(tmp_path), "--out", str(tmp_path / "o"))


def test_scenario_that_is_binary(capsys, tmp_path):
    binary = tmp_path / "s.toml"
    binary.write_bytes(bytes(range(256)) * 4)
    assert "not a text file" in _error(capsys, "land", "--scenario", str(binary), "--out", str(tmp_path / "o"))


def test_scenario_that_cannot_be_read(capsys, tmp_path, monkeypatch):
    path = tmp_path / "s.toml"
    path.write_text("x0_m = -2000\n")
    real_open = Path.open

    def refuse(self, *args, **kwargs):
        if self == path:
            raise PermissionError(13, "Permission denied", str(self))
        return real_open(self, *args, **kwargs)
    monkeypatch.setattr(Path, "open", refuse)  # root reads a chmod-000 file, so the refusal is simulated
    assert "cannot be read (permission denied)" in _error(capsys, "land", "--scenario", str(path), "--out",
                                                         str(tmp_path / "o"))


# generated XML that is truncated, empty, malformed or stale -------------------------------------

@pytest.fixture()
def scratch_root(tmp_path, root, monkeypatch):
    for folder in ("aircraft", "systems"):
        shutil.copytree(root / folder, tmp_path / folder)
    monkeypatch.setenv("AE2CTL_ROOT", str(tmp_path))
    return tmp_path


def _land_in(ae2ctl_cli, root: Path, tmp_path: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, AE2CTL_ROOT=str(root))
    return ae2ctl_cli("land", "--no-figures", "--out", str(tmp_path / "o"), timeout=120, env=env)


@pytest.mark.parametrize("damage, words", [
    (lambda text: text[: len(text) // 2], "aircraft/ae2/ae2.xml line "),
    (lambda text: "", "aircraft/ae2/ae2.xml is empty"),
    (lambda text: text.replace("</metrics>", "</metric>", 1), "not well-formed XML (mismatched tag)"),
])
def test_broken_generated_xml(ae2ctl_cli, scratch_root, tmp_path, damage, words):
    xml = scratch_root / "aircraft" / "ae2" / "ae2.xml"
    xml.write_text(damage(xml.read_text()))
    out = _land_in(ae2ctl_cli, scratch_root, tmp_path)
    assert out.returncode == 2 and words in out.stderr and "run `ae2ctl generate --aircraft ae2`" in out.stderr, \
        out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert not (tmp_path / "o").exists()


def test_broken_generated_system_file(ae2ctl_cli, scratch_root, tmp_path):
    (scratch_root / "systems" / "ae2_servos.xml").write_text("<system name='x'>")
    out = _land_in(ae2ctl_cli, scratch_root, tmp_path)
    assert out.returncode == 2 and "systems/ae2_servos.xml line 1" in out.stderr


@pytest.mark.slow
def test_data_file_edited_without_generate_is_refused(ae2ctl_cli, scratch_root, tmp_path):
    data = scratch_root / "aircraft" / "ae2" / "ae2.toml"
    data.write_text(data.read_text().replace("mass_kg = 6.0", "mass_kg = 7.0"))
    assert "mass_kg = 7.0" in data.read_text()
    out = _land_in(ae2ctl_cli, scratch_root, tmp_path)
    assert out.returncode == 2 and "ae2.xml is stale: ae2.toml changed since it was generated: run " \
                                   "`ae2ctl generate --aircraft ae2`" in out.stderr, out.stderr
    # the fix the message names works: JSBSim then flies the 7 kg airplane the controller knows
    ae2ctl_cli("generate", check=True, timeout=60,
                   env=dict(os.environ, AE2CTL_ROOT=str(scratch_root)))
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm(root=scratch_root)
    assert fdm["inertia/mass-slugs"] * 14.593902937206364 == pytest.approx(7.0, rel=1e-6)


# starts that are accepted must be flyable ---------------------------------------------------------

@pytest.mark.slow
def test_a_far_start_lands_within_a_limit_sized_from_the_path():
    run = run_landing(Scenario(x0_m=-10000.0), None, figures=False)
    assert run.summary["success"], run.summary["failure_reasons"]
    assert run.summary["duration_limit_s"] > run.summary["touchdown_t_s"] > 400.0  # beyond the old fixed 400 s


def test_a_touchdown_pitch_that_floats_is_refused(capsys, tmp_path):
    line = _error(capsys, "land", "--touchdown-pitch-deg", "2", "--out", str(tmp_path / "o"))
    assert "--touchdown-pitch-deg 2" in line and "floats" in line and "expected --touchdown-pitch-deg at least" in line
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_the_lowest_accepted_touchdown_pitch_lands_within_the_criteria(capsys, tmp_path):
    line = _error(capsys, "land", "--touchdown-pitch-deg", "2", "--out", str(tmp_path / "o"))
    lowest = float(line.split("at least ")[1].split(" deg")[0])
    run = run_landing(Scenario(touchdown_pitch_deg=lowest), None, figures=False)
    assert run.summary["success"], (lowest, run.summary["failure_reasons"])


# messages that name the right flag and its real range ---------------------------------------------

@pytest.mark.parametrize("flag", ["--x0-m", "--y0-m", "--h0-m", "--psi0-deg", "--airspeed-mps", "--touchdown-x-m",
                                  "--touchdown-sink-mps", "--glideslope-deg", "--aim-point-x-m",
                                  "--touchdown-pitch-deg"])
def test_nan_for_a_landing_flag_names_its_real_range(capsys, tmp_path, flag):
    lo, hi = SCENARIO_RANGES[flag[2:].replace("-", "_")]
    line = _error(capsys, "land", flag, "nan", "--out", str(tmp_path / "o"))
    if flag in ("--airspeed-mps", "--touchdown-pitch-deg"):  # the aircraft's range: the AE-2's here
        assert f"{flag} nan: expected a number in {lo:g}..{hi:g}" in line
    else:
        assert f"argument {flag}: nan is out of range; expected {lo:g}..{hi:g}" in line
    assert "1e+09" not in line


def test_an_airspeed_out_of_another_aircrafts_range_names_that_range(capsys, tmp_path):
    from ae2ctl.analysis.identify import model_for
    from ae2ctl.scenarios.profile import profile_for
    from ae2ctl.sim.fdm import Fdm

    lo, hi = profile_for(model_for(Fdm("c172p"))).ranges["airspeed_mps"]
    assert lo > 28.0  # not the AE-2's range
    line = _error(capsys, "land", "--aircraft", "c172p", "--airspeed-mps", "20", "--out", str(tmp_path / "o"))
    assert line == f"ae2ctl: error: --airspeed-mps 20: expected {lo:g}..{hi:g}"
    assert not (tmp_path / "o").exists()


def test_a_sink_rate_that_needs_a_flare_above_the_start_names_the_sink_rate(capsys, tmp_path):
    line = _error(capsys, "land", "--touchdown-sink-mps", "1.12", "--out", str(tmp_path / "o"))
    assert line.startswith("ae2ctl: error: --touchdown-sink-mps 1.12:") and "--h0-m" not in line.split(":")[2]
    highest = float(line.split("below ")[-1].split(" m/s")[0])
    assert 0.3 < highest < 1.12


def test_a_start_far_above_the_glideslope_is_planned_down_in_orbits_not_refused():
    """2000 m up (the direct approach's steepest descent there, 4.0 deg, is no steeper than the glideslope): the
    approach from anywhere orbits down at the throttle's descent, judged in the air at the start."""
    from ae2ctl.api import _flying
    from ae2ctl.guidance.path import UnflyableStart
    from ae2ctl.scenarios.landing import approach_descent_deg, plan_route, prepare
    from ae2ctl.sim.fdm import Fdm  # noqa: F401 - the same FDM the CLI flies
    fdm, model = _flying("ae2")
    scenario = Scenario(h0_m=2000.0).validated()
    rho = 1.0066  # the standard atmosphere at 2000 m
    with pytest.raises(UnflyableStart, match="the start is above the glideslope"):
        prepare(scenario, model, rho, 9.81)
    _path, _V_td, plan = plan_route(scenario, model, rho, 9.81)
    assert plan is not None and plan.orbits >= 20
    steepest = math.tan(math.radians(approach_descent_deg(model, scenario.airspeed_mps, rho, 9.81)))
    assert (plan.h_start_m - plan.h_end_m) / (plan.change_to_m - plan.change_from_m) <= steepest + 1e-9


def test_negative_numbers_in_scientific_notation_are_values():
    args = build_parser().parse_args(["land", "--x0-m", "-3e3", "--y0-m", "-1.5E2", "--out", "/tmp/x"])
    assert args.x0_m == -3000.0 and args.y0_m == -150.0


def test_a_repeated_perturbation_is_refused(capsys, tmp_path):
    line = _error(capsys, "run", "open-loop", "--perturb", "theta_deg=2", "theta_deg=3", "--out", str(tmp_path))
    assert "theta_deg is given twice" in line


def test_repeats_must_be_a_whole_number(capsys):
    assert "argument --repeats: '1.5' is not a whole number" in _error(capsys, "bench", "--repeats", "1.5")


@pytest.mark.parametrize("item, words", [
    ("alpha_deg=1e308", "outside -30..30 deg"),
    ("Vt_mps=-20", "the start would be Vt = 0, outside 5..60 m/s"),
    ("h_m=-200", "the start would be h = -100"),
    ("q_dps=1000", "outside -360..360 deg/s"),
])
def test_impossible_perturbations_are_refused(capsys, tmp_path, item, words):
    line = _error(capsys, "run", "open-loop", "--perturb", item, "--out", str(tmp_path / "o"))
    assert f"--perturb {item.split('=')[0]}=" in line and words in line
    assert not (tmp_path / "o" / "log.csv").exists()


@pytest.mark.parametrize("value", ["inf", "nan", "-1"])
def test_a_criterion_must_be_positive_and_finite(capsys, tmp_path, value):
    path = tmp_path / "s.toml"
    path.write_text(f"[criteria]\nmax_sink_mps = {value}\n")
    line = _error(capsys, "land", "--scenario", str(path), "--out", str(tmp_path / "o"))
    assert "criteria.max_sink_mps" in line and "positive finite number" in line


def test_json_never_writes_an_infinity_as_null():
    from ae2ctl.sim.rundir import json_text
    assert json_text({"a": math.nan}) == '{\n  "a": null\n}\n'
    with pytest.raises(ValueError, match="infinite"):
        json_text({"a": math.inf})


@pytest.mark.slow
def test_a_closed_output_pipe_ends_quietly(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "ae2ctl", "land", "--no-figures", "--out", str(tmp_path / "o")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader goes away before the report is printed (as `| head -0` would)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 141, stderr
    assert b"Traceback" not in stderr and stderr.strip() == b""
    assert (tmp_path / "o" / "summary.json").exists()  # the run itself finished
