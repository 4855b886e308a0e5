"""Sensors: they read JSBSim and report :class:`~ae2ctl.core.types.Measurements` (one module per sensor kind)."""
