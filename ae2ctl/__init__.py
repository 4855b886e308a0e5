"""ae2ctl: JSBSim-based flight dynamics, NDI control and autonomous landing of small fixed-wing UAVs."""

__version__ = "0.1.0"
