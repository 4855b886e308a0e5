"""The incremental rate loop flying the AE-2 in JSBSim: selected by the scenario's ``inner_loop``, it lands where
the airplane's centre of gravity is not the model's, which the thesis's inversion cannot (its pitching moment
is then wrong by the weight times the CG's move, more than its bounded rate integral supplies)."""

from __future__ import annotations

import math

import pytest

from ae2ctl.scenarios.airframe_differences import AirframeDifferences
from ae2ctl.core.errors import UserError
from ae2ctl.scenarios.landing import Scenario, run_landing
from ae2ctl.scenarios.landing_scenario import scenario_from_table

pytestmark = [pytest.mark.jsbsim]


def _cg_moved(model, fraction_of_chord: float) -> AirframeDifferences:
    """A payload of 20 % of the mass that moves the CG ``fraction_of_chord`` aft (negative: forward)."""
    mass, payload = model.inertia.mass_kg, 0.2 * model.inertia.mass_kg
    return AirframeDifferences((), payload, fraction_of_chord * model.chord_m * (mass + payload) / payload)


@pytest.mark.parametrize("fraction", [0.1, -0.1])
@pytest.mark.slow
def test_indi_lands_with_the_cg_a_tenth_of_the_chord_off_where_ndi_does_not(fdm, model, fraction):
    moved = _cg_moved(model, fraction)
    ndi = run_landing(Scenario(inner_loop="ndi", airframe=moved), None, fdm=fdm, model=model, figures=False).summary
    indi = run_landing(Scenario(inner_loop="indi", airframe=moved), None, fdm=fdm, model=model, figures=False).summary
    assert not ndi["success"]
    assert indi["success"], indi["failure_reasons"]
    assert abs(indi["touchdown_x_m"] - indi["target_x_m"]) < 1.0


@pytest.mark.slow
def test_indi_lands_the_default_start_as_the_ndi_does(fdm, model):
    ndi = run_landing(Scenario(inner_loop="ndi"), None, fdm=fdm, model=model, figures=False).summary
    indi = run_landing(Scenario(inner_loop="indi"), None, fdm=fdm, model=model, figures=False).summary
    assert indi["success"] and ndi["success"]
    assert abs(indi["touchdown_x_m"] - ndi["touchdown_x_m"]) < 0.5
    assert abs(indi["touchdown_sink_mps"] - ndi["touchdown_sink_mps"]) < 0.02


def test_the_inner_loop_key_is_checked():
    assert scenario_from_table({"inner_loop": "indi"}).inner_loop == "indi"
    with pytest.raises(UserError, match="inner_loop = 'pid': expected one of ndi, indi"):
        scenario_from_table({"inner_loop": "pid"}, "--scenario s.toml: ")
    with pytest.raises(UserError, match="--inner-loop 'pid'"):
        Scenario(inner_loop="pid").validated()


@pytest.mark.parametrize("factor", [0.8, 1.2])
@pytest.mark.slow
def test_an_elevator_effectiveness_20_percent_off_moves_the_ndi_touchdown_metres_and_the_indi_one_less_than_1_m(
        fdm, model, factor):
    """docs/model_sensitivity.md: Cm_de is the term group that moves the NDI's touchdown most."""
    wrong = AirframeDifferences((("Cm_de", factor),))
    ndi = run_landing(Scenario(inner_loop="ndi", airframe=wrong), None, fdm=fdm, model=model, figures=False).summary
    indi = run_landing(Scenario(inner_loop="indi", airframe=wrong), None, fdm=fdm, model=model, figures=False).summary
    assert ndi["success"] and indi["success"]
    assert abs(ndi["touchdown_x_m"] - ndi["target_x_m"]) > 3.0
    assert abs(indi["touchdown_x_m"] - indi["target_x_m"]) < 1.0


@pytest.mark.slow
def test_with_the_cg_a_fifth_of_the_chord_aft_the_elevator_has_no_nose_down_travel_left(fdm, model, tmp_path):
    """docs/model_sensitivity.md: no law lands this airplane; the elevator sits at its +5 deg limit on final."""
    import pandas as pd
    run = run_landing(Scenario(inner_loop="indi", airframe=_cg_moved(model, 0.2)), tmp_path / "run", fdm=fdm,
                      model=model, figures=False)
    assert not run.summary["success"]
    log = pd.read_csv(tmp_path / "run" / "log.csv")
    final = log[(log.x_m > -300) & (log.phase != "rollout")]
    limit_deg = math.degrees(model.limits.elevator_rad[1])
    assert (final.elevator_deg > limit_deg - 0.01).mean() > 0.8
