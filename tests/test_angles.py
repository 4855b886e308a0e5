"""The one angle wrap and the one clamp (ae2ctl.core.angles)."""

import math

import numpy as np
import pytest

from ae2ctl.core.angles import clamp, wrap_deg, wrap_rad


@pytest.mark.parametrize("angle, wrapped", [(0.0, 0.0), (math.pi, -math.pi), (-math.pi, -math.pi),
                                            (3 * math.pi / 2, -math.pi / 2), (-7.0, -7.0 + 2 * math.pi)])
def test_wrap_rad(angle, wrapped):
    assert wrap_rad(angle) == pytest.approx(wrapped)
    assert math.cos(wrap_rad(angle)) == pytest.approx(math.cos(angle))


def test_wrap_works_on_arrays_in_degrees_too():
    assert np.allclose(wrap_deg(np.array([190.0, -190.0, 359.0, 180.0])), [-170.0, 170.0, -1.0, -180.0])
    assert np.allclose(wrap_rad(np.radians([190.0, -190.0])), np.radians([-170.0, 170.0]))


def test_clamp():
    assert clamp(2.0, 0.0, 1.0) == 1.0 and clamp(-2.0, 0.0, 1.0) == 0.0 and clamp(0.3, 0.0, 1.0) == 0.3
