"""Trim against Table 2.5, model and JSBSim engines, and the no-trim errors."""

from __future__ import annotations

import json
import math

import pytest

from ae2ctl.core.errors import NoTrimError
from ae2ctl.analysis.trim import trim_jsbsim, trim_model

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]

# Table 2.5 (throttle at 25 m/s: the DATASHEET's 0.548, the printed 0.36 being a typo)
TABLE_2_5 = [  # V, alpha deg, de deg, throttle
    (15.0, 7.21, -9.81, 0.28),
    (20.0, 3.15, -3.29, 0.36),
    (25.0, 1.29, -1.17, 0.548),
]


@pytest.mark.parametrize("V, alpha, de, throttle", TABLE_2_5)
def test_model_trim_reproduces_table_2_5(model, V, alpha, de, throttle):
    t = trim_model(model, V, 100.0, 1.225, 9.81)
    assert math.degrees(t.alpha) == pytest.approx(alpha, abs=0.05)
    assert math.degrees(t.theta) == pytest.approx(alpha, abs=0.05)
    assert math.degrees(t.elevator) == pytest.approx(de, abs=0.1)
    assert t.throttle == pytest.approx(throttle, abs=0.015)


@pytest.mark.parametrize("V", [15.0, 20.0, 25.0])
def test_jsbsim_trim_agrees_with_model_at_same_density(fdm, model, V):
    j = trim_jsbsim(fdm, V, 100.0, density_kgpm3=1.225)
    assert j.density_kgpm3 == pytest.approx(1.225, rel=1e-9)
    m = trim_model(model, V, 100.0, j.density_kgpm3, j.gravity_mps2)
    print(f"\n{V:g} m/s: JSBSim - model at the same density and gravity: alpha "
          f"{math.degrees(j.alpha - m.alpha):+.1e} deg, elevator {math.degrees(j.elevator - m.elevator):+.1e} deg, "
          f"throttle {j.throttle - m.throttle:+.1e}")
    assert math.degrees(j.alpha) == pytest.approx(math.degrees(m.alpha), abs=0.05)
    assert math.degrees(j.elevator) == pytest.approx(math.degrees(m.elevator), abs=0.1)
    assert j.throttle == pytest.approx(m.throttle, abs=0.015)
    assert abs(j.gamma) < 1e-6
    # and against the thesis's own model trim (rho 1.225, g 9.81): JSBSim's airplane holds up
    # 9.78 m/s^2 (Earth rotation), still within the same tolerances
    thesis = trim_model(model, V, 100.0, 1.225, 9.81)
    assert math.degrees(j.alpha) == pytest.approx(math.degrees(thesis.alpha), abs=0.05)
    assert math.degrees(j.elevator) == pytest.approx(math.degrees(thesis.elevator), abs=0.1)


def test_jsbsim_trim_in_its_own_atmosphere(fdm, model):
    j = trim_jsbsim(fdm, 20.0, 100.0)
    assert 1.20 < j.density_kgpm3 < 1.22  # ISA at 100 m
    m = trim_model(model, 20.0, 100.0, j.density_kgpm3, j.gravity_mps2)
    assert math.degrees(j.alpha) == pytest.approx(math.degrees(m.alpha), abs=0.05)


@pytest.mark.parametrize("V, reason", [(9.0, "alpha"), (40.0, "throttle")])
def test_no_trim_is_an_error_with_a_reason(model, V, reason):
    with pytest.raises(NoTrimError, match=reason):
        trim_model(model, V)



@pytest.mark.slow
def test_cli_trim_json_keys(ae2ctl_cli):
    out = ae2ctl_cli("trim", "--airspeed-mps", "20", "--altitude-m", "100", "--json")
    assert out.returncode == 0, out.stderr
    values = json.loads(out.stdout)
    assert list(values) == ["airspeed_mps", "gravity_mps2", "altitude_m", "density_kgpm3", "alpha_deg", "beta_deg",
                            "theta_deg", "throttle", "elevator_deg", "aileron_deg", "rudder_deg"]
    assert values["alpha_deg"] == pytest.approx(3.15, abs=0.05)


def test_cli_trim_jsbsim_engine_json_is_clean(ae2ctl_cli):
    out = ae2ctl_cli("trim", "--airspeed-mps", "20", "--engine", "jsbsim", "--density-kgpm3", "1.225", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["alpha_deg"] == pytest.approx(3.15, abs=0.05)


@pytest.mark.parametrize("args, words", [
    (("--airspeed-mps", "8"), "no trim"),
    (("--airspeed-mps", "45"), "throttle"),
    (("--airspeed-mps", "fast"), "--airspeed-mps"),
    (("--airspeed-mps", "200"), "out of range"),
    (("--airspeed-mps", "20", "--density-kgpm3", "-1"), "--density-kgpm3"),
    (("--airspeed-mps", "20", "--aircraft", "nope"), "unknown aircraft"),
])
@pytest.mark.slow
def test_cli_trim_bad_input_is_one_line(ae2ctl_cli, args, words):
    out = ae2ctl_cli("trim", *args)
    assert out.returncode != 0
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], out.stderr
    assert "Traceback" not in out.stderr


def test_cli_jsbsim_no_trim_is_one_line_and_stdout_stays_clean(ae2ctl_cli):
    out = ae2ctl_cli("trim", "--airspeed-mps", "45", "--engine", "jsbsim", "--json")
    assert out.returncode == 2 and out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "JSBSim's trim did not converge" in lines[0]
