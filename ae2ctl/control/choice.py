"""The autopilot a scenario's ``inner_loop`` names."""

from __future__ import annotations

from ..airframe.model import AircraftModel
from .ndi import NdiController, NdiGains


def controller_for(inner_loop: str, model: AircraftModel, period_s: float, ndi_gains: NdiGains,
                   gravity_mps2: float) -> NdiController:
    """The autopilot with the rate loop ``inner_loop``: ``"ndi"`` (the thesis's, :mod:`~ae2ctl.control.ndi`) or
    ``"indi"`` (incremental, :mod:`~ae2ctl.control.indi`); ``period_s``: its step (s)."""
    if inner_loop == "indi":
        from .indi import IndiController
        return IndiController(model, period_s, ndi_gains, gravity_mps2=gravity_mps2)
    if inner_loop != "ndi":
        raise ValueError(f"inner loop {inner_loop!r}: expected ndi or indi")
    return NdiController(model, period_s, ndi_gains, gravity_mps2=gravity_mps2)
