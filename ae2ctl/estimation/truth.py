"""The estimator of a perfect full-state sensor: it passes the reported state on unchanged."""

from __future__ import annotations

from ..core.errors import UserError
from ..core.types import Measurements, State


class FullStatePassThrough:
    """Hands on the state of a full-state sensor (:class:`~ae2ctl.sensors.truth.PerfectStateSensor`)."""

    def estimate(self, measurements: Measurements) -> State:  # noqa: D102 - see Estimator
        state = measurements.full_state
        if state is None:
            raise UserError("the pass-through estimator needs a full-state sensor (PerfectStateSensor)")
        return state
