"""How the airplane JSBSim flies differs from the model the autopilot inverts: a scenario's ``[airframe]`` table.

The on-board model stays nominal; JSBSim's aircraft gets each named aerodynamic term group scaled
(``aero/<aircraft>/scale/<group>``, written into the XML ae2ctl generates) and a payload as its point mass. A batch's
``[uncertainty]`` draws these per run; a run's scenario file carries them, so that ``ae2ctl land --scenario``
flies the same airplane again.

    [airframe]
    aero_scale = {CZ_alpha = 1.08, Cm_de = 0.93}   # factors on the term groups (ae2ctl.airframe.polynomials)
    payload_mass_kg = 0.4                          # a point mass, kg
    payload_x_m = 0.02                             # its place aft of the CG along the body x, m
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from dataclasses import dataclass

from ..core.errors import UserError
from ..core.units import KG_TO_LB, M_TO_IN

AERO_SCALE_RANGE = (0.0, 5.0)  # a batch's draws clip at 0
PAYLOAD_MASS_RANGE_KG = (0.0, 1000.0)
PAYLOAD_X_RANGE_M = (-10.0, 10.0)


@dataclass(frozen=True)
class AirframeDifferences:
    """Term-group factors ((group, factor), ...) and a point-mass payload: kg, and m aft of the CG along the body x
    axis (JSBSim's structural x, as a batch's ``payload_x_m`` column)."""

    aero_scale: tuple[tuple[str, float], ...] = ()
    payload_mass_kg: float = 0.0
    payload_x_m: float = 0.0

    @property
    def any(self) -> bool:
        """True when JSBSim's airplane differs from the nominal one."""
        return bool(self.aero_scale) or self.payload_mass_kg > 0.0

    def jsbsim_properties(self) -> dict[str, float]:
        """The JSBSim properties that make the difference, set after every reset (Fdm.properties_after_reset).
        The CG is the structural frame's origin in the XML ae2ctl generates."""
        from ..airframe.generate import scale_property
        props = {scale_property(group): factor for group, factor in self.aero_scale}
        if self.payload_mass_kg > 0.0:
            props["inertia/pointmass-weight-lbs"] = self.payload_mass_kg * KG_TO_LB
            props["inertia/pointmass-location-X-inches"] = self.payload_x_m * M_TO_IN
        return props


@contextmanager
def flying(fdm, airframe: AirframeDifferences):
    """Within the block, JSBSim's airplane (``fdm``, an :class:`~ae2ctl.sim.fdm.Fdm`) has ``airframe``'s differences
    after every reset; after it, the properties it had (the next initialisation restores the XML's values)."""
    nominal = fdm.properties_after_reset
    fdm.properties_after_reset = {**nominal, **airframe.jsbsim_properties()}
    try:
        yield fdm
    finally:
        fdm.properties_after_reset = nominal


def parse_airframe(table: object, where: str = "") -> AirframeDifferences:
    """An ``[airframe]`` table, or a UserError naming the key, its range and the fix."""
    from ..airframe.polynomials import GROUPS
    if not isinstance(table, dict):
        raise UserError(f"{where}airframe must be a table ([airframe])")
    known = ("aero_scale", "payload_mass_kg", "payload_x_m")
    unknown = sorted(set(table) - set(known))
    if unknown:
        raise UserError(f"{where}airframe.{unknown[0]} is unknown: expected some of {', '.join(known)}")
    groups = [g.name for g in GROUPS]
    scales: list[tuple[str, float]] = []
    raw = table.get("aero_scale", {})
    if not isinstance(raw, dict):
        raise UserError(f"{where}airframe.aero_scale must be a table of factors ({{CZ_alpha = 1.1}})")
    for group, factor in raw.items():
        if group not in groups:
            raise UserError(f"{where}airframe.aero_scale.{group} is unknown: expected some of {', '.join(groups)}")
        lo, hi = AERO_SCALE_RANGE
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not math.isfinite(factor) or \
                not lo <= factor <= hi:
            raise UserError(f"{where}airframe.aero_scale.{group} = {factor!r}: expected a factor in {lo:g}..{hi:g}")
        scales.append((group, float(factor)))
    values = {}
    for key, (lo, hi), unit in (("payload_mass_kg", PAYLOAD_MASS_RANGE_KG, "kg"),
                                ("payload_x_m", PAYLOAD_X_RANGE_M, "m")):
        if key in table:
            value = table[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or \
                    not lo <= value <= hi:
                raise UserError(f"{where}airframe.{key} = {value!r}: expected a number in {lo:g}..{hi:g} {unit}")
            values[key] = float(value)
    return AirframeDifferences(aero_scale=tuple(scales), **values)


def airframe_toml(airframe: AirframeDifferences) -> list[str]:
    """The ``[airframe]`` table's lines (none for the nominal airplane)."""
    if not airframe.any:
        return []
    lines = ["[airframe]  # JSBSim's airplane differs from the autopilot's model by these"]
    if airframe.aero_scale:
        lines.append("aero_scale = {" + ", ".join(f"{g} = {f!r}" for g, f in airframe.aero_scale) + "}")
    if airframe.payload_mass_kg > 0.0:
        lines += [f"payload_mass_kg = {airframe.payload_mass_kg!r}", f"payload_x_m = {airframe.payload_x_m!r}"]
    return lines
