"""``ae2ctl bench``: raw JSBSim steps per second of an aircraft beside the closed loop's, in one run.

Raw: ``FGFDMExec.run()`` with the trim inputs held, nothing else. Closed loop (``--loop``):

- ``landing`` (default, the main job): the whole default landing of ``ae2ctl land``, from the
  start 2 km out through approach, glideslope, flare, touchdown and rollout: every
  :func:`~ae2ctl.sim.loop.simulate` step (true state read, sensors, estimator, on-board
  aerodynamics, landing guidance, NDI, inputs, ``run()``, checks, a log row);
- ``maneuver``: a 3-2-1-1 bank sequence from the approach-speed trim (the AE-2's 20 m/s) for ``--seconds``.

Another aircraft (``--aircraft c172p``) flies its own default landing (:mod:`~ae2ctl.scenarios.profile`); its
on-board model is identified (or read from its cache) before any block is timed.

Raw and closed-loop blocks alternate and each figure is the best of ``repeats`` blocks, so that
a busy moment of the machine does not pass for the code's speed. The raw block runs as many
steps as the closed-loop block.
"""

from __future__ import annotations

import math
import time

from ..analysis.identify import model_for
from ..control.choice import controller_for
from ..environment.wind import WindConfig, WindField
from ..estimation.truth import FullStatePassThrough
from ..guidance.sequence_3211 import ManeuverGuidance, Sequence3211
from ..scenarios.common import initial_from_trim, inputs_from_trim
from ..sensors.truth import PerfectStateSensor
from ..sim.fdm import Fdm
from ..sim.loop import RunResult, simulate
from ..analysis.trim import trim_jsbsim

TARGET_RATIO = 0.25  # the closed loop's steps per second over raw JSBSim's, on the true state
TARGET_RATIO_EKF = 0.15  # the same, flown on the EKF (its sensors and filter are the loop's work too)
LOOPS = ("landing", "maneuver")


def benchmark(seconds_per_block: float = 20.0, repeats: int = 3, aircraft: str = "ae2", loop: str = "landing",
              wind: WindConfig = WindConfig(), control_rate_hz: float = 120.0, estimator: str = "truth",
              inner_loop: str | None = None) -> dict:
    """Steps per second, raw and closed loop, and their ratio (``loop``: which closed loop is timed).

    With ``wind`` (landing loop only) the closed loop includes the wind update every step, and the raw
    blocks run JSBSim with the same turbulence; a landing that fails in it is still timed (and said).
    """
    from dataclasses import replace

    from ..scenarios.landing import landing_loop, setup_landing
    from ..scenarios.profile import profile_for

    fdm = Fdm(aircraft)  # an identified model is identified (or read from its cache) here, before any timing
    model = model_for(fdm)
    profile = profile_for(model)
    scenario = replace(profile.scenario, wind=wind, control_rate_hz=control_rate_hz, estimator=estimator,
                       inner_loop=inner_loop or profile.scenario.inner_loop)
    landing = setup_landing(scenario, fdm, model) if loop == "landing" else None  # checked, trimmed, planned
    if landing is None:
        scenario.validated(profile.ranges)
    trim = landing.trim if landing is not None else trim_jsbsim(fdm, scenario.airspeed_mps, 100.0)
    inputs = inputs_from_trim(trim)

    def fly_closed_loop() -> tuple[RunResult, float]:
        if loop == "landing":
            setup = landing_loop(landing, fdm, model)
            t0 = time.perf_counter()
            result = setup.fly(fdm, model, scenario.rollout_s)
        else:
            start = fdm.initialize(initial_from_trim(trim), inputs)
            controller = controller_for(scenario.inner_loop, model, fdm.dt_s, profile.ndi, trim.gravity_mps2)
            controller.reset(start, trim.throttle)
            guidance = ManeuverGuidance("bank", trim.theta, start.u_air, start.psi,
                                        Sequence3211(math.radians(5.0), 2.0))
            t0 = time.perf_counter()
            result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), guidance, controller,
                              seconds_per_block, model=model)
        elapsed = time.perf_counter() - t0
        if not result.success and wind.calm and estimator == "truth":
            raise RuntimeError(f"benchmark run failed: {result.failure_reasons}")
        return result, elapsed

    raw, closed, steps = [], [], 0
    for _ in range(repeats):  # raw and closed-loop blocks alternate, so both see the same machine
        result, elapsed = fly_closed_loop()
        steps = int(round(result.end_time_s / fdm.dt_s))
        closed.append(steps / elapsed)

        fdm.initialize(initial_from_trim(trim), inputs)
        if not wind.calm:  # the same JSBSim work in the raw blocks: its turbulence on, the mean wind set once
            WindField(wind, scenario.seed).start(fdm)
        run = fdm.exec.run
        t0 = time.perf_counter()
        for _ in range(steps):
            run()
        raw.append(steps / (time.perf_counter() - t0))
    best_raw, best_closed = max(raw), max(closed)
    what = ("the default landing (ae2ctl land), start to end of rollout" if loop == "landing"
            else f"3-2-1-1 bank sequence, {seconds_per_block:g} s") + f", rate loop {scenario.inner_loop}"
    if estimator != "truth":
        what += f", flown on the {estimator} estimator (landing {'succeeded' if result.success else 'failed'})"
    if not wind.calm:
        what += (f", in wind {wind.speed_mps:g} m/s from {wind.from_deg:g} deg, turbulence {wind.turbulence}"
                 f" (landing {'succeeded' if result.success else 'failed: ' + '; '.join(result.failure_reasons)})")
    return {"aircraft": aircraft, "loop": loop, "loop_description": what, "dt_s": fdm.dt_s, "estimator": estimator,
            "inner_loop": scenario.inner_loop,
            "wind": {"speed_mps": wind.speed_mps, "from_deg": wind.from_deg, "turbulence": wind.turbulence},
            "control_rate_hz": control_rate_hz if loop == "landing" else 1.0 / fdm.dt_s, "steps_per_block": steps,
            "repeats": repeats,
            "raw_steps_per_s": best_raw, "closed_loop_steps_per_s": best_closed,
            "ratio": best_closed / best_raw, "target_ratio": TARGET_RATIO if estimator == "truth" else TARGET_RATIO_EKF,
            "autopilot_cost_in_fdm_steps": best_raw / best_closed - 1.0,
            "realtime_factor_closed_loop": best_closed * fdm.dt_s,
            "raw_steps_per_s_all_blocks": raw, "closed_loop_steps_per_s_all_blocks": closed}
