"""ae2ctl: JSBSim-based flight dynamics, NDI control and autonomous landing of small fixed-wing UAVs.

From Python:

    import ae2ctl
    result = ae2ctl.land(x0_m=-1500, wind={"speed_mps": 4, "from_deg": 90})
    result.success, result.failure_reasons, result.to_dataframe()

:func:`land`, :class:`LandingResult`, :func:`default_roles`, :class:`Roles`, :func:`fly_maneuver` and :func:`trim`
(:mod:`ae2ctl.api`); ``ae2ctl.batch.run`` for Monte Carlo batches;
:class:`Scenario` and :class:`LandingCriteria` (a landing's keys and its success criteria); :class:`UserError`
(bad input, with the command line's one-line message); the role protocols in :mod:`ae2ctl.roles`.
"""

__version__ = "0.1.0"

_EXPORTS = {
    "land": "ae2ctl.api", "LandingResult": "ae2ctl.api", "default_roles": "ae2ctl.api", "Roles": "ae2ctl.api",
    "fly_maneuver": "ae2ctl.api", "ManeuverResult": "ae2ctl.api", "trim": "ae2ctl.api",
    "Scenario": "ae2ctl.scenarios.landing_scenario", "LandingCriteria": "ae2ctl.scenarios.landing_scenario",
    "UserError": "ae2ctl.core.errors",
}
__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    """The exports load on first use, so that ``import ae2ctl`` (and the command line's start) stays light."""
    if name in _EXPORTS:
        import importlib
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'ae2ctl' has no attribute {name!r}")
