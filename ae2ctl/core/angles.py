"""Angles wrapped to one turn, and values held within bounds: the one place for each."""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi


def wrap_rad(angle):
    """An angle (rad; a float or a numpy array) wrapped to [-pi, pi)."""
    return (angle + math.pi) % TWO_PI - math.pi


def wrap_deg(angle):
    """An angle (deg; a float or a numpy array) wrapped to [-180, 180)."""
    return (angle + 180.0) % 360.0 - 180.0


def clamp(value: float, lo: float, hi: float) -> float:
    """``value`` held within [lo, hi]."""
    return lo if value < lo else hi if value > hi else value
