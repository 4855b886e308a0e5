"""A scenario's [airframe] table: JSBSim's airplane differs from the autopilot's model by term-group factors and a
payload; checked like every scenario key, written back into scenario.toml, and set on JSBSim for one run only."""

from __future__ import annotations

import tomllib

import pytest

from ae2ctl.core.errors import UserError
from ae2ctl.scenarios.airframe_differences import AirframeDifferences
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.scenarios.landing_scenario import scenario_from_table, scenario_toml

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]


def test_the_table_round_trips_through_scenario_toml():
    table = {"airframe": {"aero_scale": {"CZ_alpha": 1.1, "Cm_de": 0.9}, "payload_mass_kg": 0.5, "payload_x_m": -0.02}}
    s = scenario_from_table(table)
    assert s.airframe == AirframeDifferences((("CZ_alpha", 1.1), ("Cm_de", 0.9)), 0.5, -0.02)
    written = tomllib.loads(scenario_toml(s))
    written.pop("criteria")
    assert scenario_from_table(written) == s
    assert "[airframe]" not in scenario_toml(Scenario())  # the nominal airplane writes no table


@pytest.mark.parametrize("table, words", [
    ({"aero_scale": {"CZ_nope": 1.1}}, "airframe.aero_scale.CZ_nope is unknown: expected some of CZ_alpha"),
    ({"aero_scale": {"CZ_alpha": -1.0}}, "airframe.aero_scale.CZ_alpha = -1.0: expected a factor in 0..5"),
    ({"aero_scale": {"CZ_alpha": True}}, "expected a factor"),
    ({"aero_scale": 1.1}, "airframe.aero_scale must be a table"),
    ({"payload_mass_kg": -1.0}, "airframe.payload_mass_kg = -1.0: expected a number in 0..1000 kg"),
    ({"payload_x_m": float("nan")}, "airframe.payload_x_m = nan: expected a number in -10..10 m"),
    ({"cg_m": 0.1}, "airframe.cg_m is unknown: expected some of aero_scale, payload_mass_kg, payload_x_m"),
])
def test_bad_airframe_keys_are_one_line_naming_the_key_and_its_range(table, words):
    with pytest.raises(UserError, match=words.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.")):
        scenario_from_table({"airframe": table}, "--scenario s.toml: ")


@pytest.mark.slow
def test_the_differences_last_one_run(fdm, model):
    moved = AirframeDifferences(payload_mass_kg=1.2, payload_x_m=0.18)  # the CG 3 cm aft
    before = dict(fdm.properties_after_reset)
    ndi = run_landing(Scenario(inner_loop="ndi", airframe=moved), None, fdm=fdm, model=model, figures=False).summary
    assert not ndi["success"]  # the NDI does not land it (docs/model_sensitivity.md)
    assert fdm.properties_after_reset == before
    nominal = run_landing(Scenario(inner_loop="ndi"), None, fdm=fdm, model=model, figures=False).summary
    assert nominal["success"]


@pytest.mark.slow
def test_a_stock_aircraft_refuses_an_airframe_table(ae2ctl_cli, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[airframe]\npayload_mass_kg = 10.0\n")
    done = ae2ctl_cli("land", "--aircraft", "c172p", "--scenario", str(path),
                           "--no-figures", "--out", str(tmp_path / "out"), timeout=300)
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "[airframe]" in done.stderr and "remove the [airframe]" in done.stderr
    assert not (tmp_path / "out").exists()
