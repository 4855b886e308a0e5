"""``ae2ctl bench``: raw JSBSim steps per second of the AE-2 beside the closed-loop loop, in one run.

Raw: ``FGFDMExec.run()`` with the trim inputs held, nothing else. Closed loop: the whole
:func:`~ae2ctl.sim.simulate` step as a user runs it (truth state read, 3-2-1-1 guidance,
NDI autopilot, inputs written, ``run()``, a log row). Each figure is the best of ``repeats``
timed blocks, so that a busy moment of the machine does not pass for the code's speed.
"""

from __future__ import annotations

import math
import time

from ..airframe.model import load_model
from ..control.ndi import NdiController
from ..estimation.truth import FullStatePassThrough
from ..guidance.sequence_3211 import ManeuverGuidance, Sequence3211
from ..scenarios.common import initial_from_trim, inputs_from_trim
from ..sensors.truth import PerfectStateSensor
from ..sim.fdm import Fdm
from ..sim.loop import simulate
from .trim import trim_jsbsim


def benchmark(seconds_per_block: float = 20.0, repeats: int = 3, aircraft: str = "ae2") -> dict:
    """Steps per second, raw and closed loop, and their ratio."""
    fdm = Fdm(aircraft)
    model = load_model(aircraft, fdm.root)
    trim = trim_jsbsim(fdm, 20.0, 100.0)
    inputs = inputs_from_trim(trim, model)
    n = int(round(seconds_per_block / fdm.dt_s))

    raw, closed = [], []
    for _ in range(repeats):  # raw and closed-loop blocks alternate, so both see the same machine
        fdm.initialize(initial_from_trim(trim), inputs)
        run = fdm.exec.run
        t0 = time.perf_counter()
        for _ in range(n):
            run()
        raw.append(n / (time.perf_counter() - t0))

        start = fdm.initialize(initial_from_trim(trim), inputs)
        controller = NdiController(model, fdm.dt_s, gravity_mps2=trim.gravity_mps2)
        controller.reset(start, trim.throttle)
        guidance = ManeuverGuidance("bank", trim.theta, start.u, start.psi, Sequence3211(math.radians(5.0), 2.0))
        t0 = time.perf_counter()
        result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), guidance, controller, seconds_per_block,
                          model=model)
        elapsed = time.perf_counter() - t0
        if not result.success:
            raise RuntimeError(f"benchmark run failed: {result.failure_reasons}")
        closed.append(n / elapsed)
    best_raw, best_closed = max(raw), max(closed)
    return {"aircraft": aircraft, "dt_s": fdm.dt_s, "steps_per_block": n, "repeats": repeats,
            "raw_steps_per_s": best_raw, "closed_loop_steps_per_s": best_closed,
            "ratio": best_closed / best_raw, "target_ratio": 0.25,
            "autopilot_cost_in_fdm_steps": best_raw / best_closed - 1.0,
            "realtime_factor_closed_loop": best_closed * fdm.dt_s}
