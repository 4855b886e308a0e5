"""The TOML writer behind ae2ctl.batch.run(dict): every example configuration survives the round trip."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from ae2ctl.core.errors import UserError
from ae2ctl.core.toml_text import toml_text

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.toml"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_an_example_configuration_round_trips(path):
    table = tomllib.loads(path.read_text())
    assert tomllib.loads(toml_text(table)) == table


def test_keys_that_need_quotes_and_nested_tables():
    table = {"runs": 2, "vary": {"wind.speed_mps": {"uniform": [0, 6.5]}},
             "scenario": {"wind": {"gusts": [{"start_x_m": -800.0, "speed_mps": 4.0}]}, "estimator": "ekf"}}
    assert tomllib.loads(toml_text(table)) == table


@pytest.mark.parametrize("bad", [{"x": float("nan")}, {"x": None}, {"s": {1: 2}}])
def test_values_toml_cannot_hold_are_a_user_error(bad):
    with pytest.raises(UserError):
        toml_text(bad)
