"""The EKF with a wrong on-board model: its lift reading's variance carries the model's normal-force uncertainty
(EkfTuning.lift_model_error_fraction), so that a lift the model gets wrong is not read as a wrong angle of attack
with full confidence. Two landings with JSBSim's normal force 10 % above the model's."""

from __future__ import annotations

import dataclasses

import pytest

import ae2ctl.estimation.ekf as E
from ae2ctl.studies.consistency import consistency, record_landing
from ae2ctl.scenarios.airframe_differences import AirframeDifferences
from ae2ctl.scenarios.landing import Scenario

pytestmark = [pytest.mark.jsbsim]


def _nees_in_band(monkeypatch, fraction: float) -> float:
    base = E.tuning_for_turbulence
    monkeypatch.setattr(E, "tuning_for_turbulence",
                        lambda w20, b=E.EkfTuning(): dataclasses.replace(base(w20, b), lift_model_error_fraction=fraction))
    wrong = AirframeDifferences(aero_scale=(("CZ_alpha", 1.1),))
    runs = [record_landing(Scenario(seed=seed, airframe=wrong)) for seed in (1, 2)]
    return consistency(runs)["nees_inside_band_fraction"]


@pytest.mark.slow
def test_the_lift_reading_s_model_uncertainty_keeps_the_filter_consistent(monkeypatch):
    assert E.EkfTuning().lift_model_error_fraction == pytest.approx(0.3)
    exact = _nees_in_band(monkeypatch, 0.0)
    uncertain = _nees_in_band(monkeypatch, 0.3)
    assert uncertain > exact + 0.15, (exact, uncertain)
    assert uncertain >= 0.9, uncertain  # the 95 % band at least 90 % of the time, as with the exact model
