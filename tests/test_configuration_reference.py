"""docs/configuration.md against the code: every key each parser takes has its line, with the parser's own range,
and the committed page is the one the code writes (``python -m ae2ctl.cli.configuration > docs/configuration.md``
after a change)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from ae2ctl.batch.config import TOP_KEYS, parse_config
from ae2ctl.core.errors import UserError
from ae2ctl.environment.wind import WindConfig
from ae2ctl.cli import configuration as C
from ae2ctl.scenarios.airframe_differences import AirframeDifferences
from ae2ctl.scenarios.landing_scenario import SCENARIO_RANGES, LandingCriteria, Scenario
from ae2ctl.sensors.config import SENSOR_RANGES, SENSOR_TABLES
from ae2ctl.sensors.suite import SensorFaults

PAGE = Path(__file__).parents[1] / "docs" / "configuration.md"


def _fields(cls) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}


def test_the_committed_page_is_the_generated_one():
    assert PAGE.read_text() == C.markdown(), "run: python -m ae2ctl.cli.configuration > docs/configuration.md"


@pytest.mark.parametrize("documented, taken", [
    (C.SCENARIO_KEYS, _fields(Scenario)), (C.WIND_KEYS, _fields(WindConfig)), (C.FAULT_KEYS, _fields(SensorFaults)),
    (C.AIRFRAME_KEYS, _fields(AirframeDifferences)), (C.CRITERIA_KEYS, _fields(LandingCriteria)),
    (C.BATCH_KEYS, set(TOP_KEYS)), (C.SENSOR_SECTIONS, set(SENSOR_TABLES)),
], ids=["scenario", "wind", "sensor_faults", "airframe", "criteria", "batch", "sensor sections"])
def test_every_key_the_code_takes_is_documented_and_no_other(documented, taken):
    assert set(documented) == taken


def test_every_sensor_file_key_is_documented_and_checked():
    for section, cls in SENSOR_TABLES.items():
        assert set(SENSOR_RANGES[section]) == _fields(cls), section  # every key of the file has its range
        assert set(SENSOR_RANGES[section]) <= set(C.SENSOR_KEYS), section


def test_the_uncertainty_keys_are_the_parsers():
    with pytest.raises(UserError) as error:
        parse_config("runs = 1\n[uncertainty]\nnot_a_key = 1\n")
    listed = str(error.value).split("expected some of ")[1].strip(" )")
    assert {k.strip() for k in listed.split(",")} == set(C.UNCERTAINTY_KEYS)


def test_the_ranges_on_the_page_are_the_parsers():
    rows = {k: r for k, _d, r, _m in C.scenario_rows()}
    for key, (lo, hi) in SCENARIO_RANGES.items():
        assert rows[key].startswith(f"{lo:g}..{hi:g}"), key
    # and a value just outside one is refused with that range in the message
    with pytest.raises(UserError, match=r"10\.\.30"):
        Scenario().replace(approach_bank_deg=31.0).validated()
