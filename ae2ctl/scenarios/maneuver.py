"""The 3-2-1-1 manoeuvres of thesis section 3.6 under the NDI autopilot (`ae2ctl run maneuver`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from ..airframe.model import AircraftModel
from ..analysis.identify import model_for
from ..analysis.trim import Trim, trim_jsbsim, trim_model
from ..control.choice import controller_for
from ..control.ndi import NdiGains
from ..core.errors import UserError
from ..estimation.truth import FullStatePassThrough
from ..guidance.sequence_3211 import AXES, ManeuverGuidance, Sequence3211
from ..sensors.truth import PerfectStateSensor
from ..sim.fdm import Fdm
from ..sim.loop import Envelope, RunResult, simulate
from . import figure_worker
from .common import figure_format, initial_from_trim, inputs_from_trim, open_run_directory, write_run
from ..core.angles import wrap_deg


@dataclass
class ManeuverRun:
    """A 3-2-1-1 manoeuvre run: the result, its trim, and the tracking figures."""

    result: RunResult
    trim: Trim
    tracking: dict
    summary: dict


def _worst(values) -> float:
    """The largest of the steps' figures that were flown (NaN: a step the run did not reach); NaN if none."""
    flown = [v for v in values if v == v]
    return max(flown) if flown else float("nan")


def tracking_report(log, axis: str, switch_times_s: tuple[float, ...], trim: Trim,
                    settle_band_deg: float = 0.5) -> dict:
    """Per step of the sequence: time for |error| to fall below the band and stay there until the next step.

    Also the largest airspeed deviation from trim and the largest excursion of the held axes.
    """
    t = log.column("t_s")
    column = {"pitch": "theta", "heading": "psi", "bank": "phi"}[axis]
    actual, cmd = log.column(f"{column}_deg"), log.column(f"{column}_cmd_deg")
    error = wrap_deg(actual - cmd)
    steps = []
    ends = list(switch_times_s[1:]) + [float(t[-1])]
    for start, end in zip(switch_times_s, ends):
        window = (t >= start) & (t < end)
        tw, ew = t[window], abs(error[window])
        if not tw.size:  # the run ended (a failure) before this step of the sequence
            steps.append({"start_s": start, "end_s": end, "settling_time_s": float("nan"),
                          "max_abs_error_after_3s_deg": float("nan"), "final_abs_error_deg": float("nan")})
            continue
        outside = tw[ew >= settle_band_deg]
        settle = float(outside[-1] - start + (t[1] - t[0])) if outside.size else 0.0
        steady = float(ew[tw >= min(start + 3.0, end)].max()) if (tw >= min(start + 3.0, end)).any() else float("nan")
        steps.append({"start_s": start, "end_s": end, "settling_time_s": settle,
                      "max_abs_error_after_3s_deg": steady, "final_abs_error_deg": float(ew[-1])})
    held = {"pitch": ("phi", "psi"), "heading": ("phi", "theta"), "bank": ("theta", "psi")}[axis]
    held_dev = {}
    for name in held:
        a, c = log.column(f"{name}_deg"), log.column(f"{name}_cmd_deg")
        held_dev[f"{name}_max_abs_error_deg"] = float(abs(wrap_deg(a - c)).max())
    return {"axis": axis, "band_deg": settle_band_deg, "steps": steps,
            "worst_settling_time_s": _worst(s["settling_time_s"] for s in steps),
            "worst_error_after_3s_deg": _worst(s["max_abs_error_after_3s_deg"] for s in steps),
            "airspeed_max_abs_deviation_mps": float(abs(log.column("Vt_mps") - trim.airspeed_mps).max()),
            "held_axes": held_dev,
            "saturated_steps": int(log.column("saturated").sum())}


def run_maneuver(axis: str, out_dir: Path | None = None, airspeed_mps: float | None = None, altitude_m: float = 100.0,
                 amplitude_deg: float = 5.0, unit_s: float = 5.0, duration_s: float | None = None,
                 aircraft: str = "ae2", fdm: Fdm | None = None, model: AircraftModel | None = None,
                 figures: bool | str = True, gains=None, start_s: float = 5.0, inner_loop: str | None = None) -> ManeuverRun:
    """Section 3.6: the 20 m/s, 100 m trim at x = -1200 m; a 3-2-1-1 on ``axis`` after ``start_s`` (5 s).

    ``airspeed_mps`` None: the aircraft's approach speed (the AE-2's 20 m/s, another's 1.3 x its stall speed,
    :mod:`~ae2ctl.scenarios.profile`); ``gains`` None: the aircraft's NDI gains; ``inner_loop``: the rate loop
    (``"ndi"`` or ``"indi"``, as a landing scenario's key; None: the aircraft's).
    """
    if not (math.isfinite(amplitude_deg) and 0 < abs(amplitude_deg) <= 45):
        raise UserError(f"--amplitude-deg {amplitude_deg}: expected 0 < |amplitude| <= 45 deg")
    if not (math.isfinite(unit_s) and 0.5 <= unit_s <= 60):
        raise UserError(f"--unit-s {unit_s}: expected 0.5..60 s")
    from .landing_scenario import INNER_LOOPS
    if inner_loop is not None and inner_loop not in INNER_LOOPS:
        raise UserError(f"--inner-loop {inner_loop!r}: expected one of {', '.join(INNER_LOOPS)}")
    if axis not in AXES:
        raise UserError(f"--axis {axis!r}: expected one of {', '.join(AXES)}")
    sequence = Sequence3211(math.radians(amplitude_deg), unit_s, start_s)
    from .profile import profile_for

    fdm = fdm or Fdm(aircraft)
    model = model or model_for(fdm)
    profile = profile_for(model)
    airspeed_mps = profile.scenario.airspeed_mps if airspeed_mps is None else airspeed_mps
    gains = gains or profile.ndi
    inner_loop = inner_loop or profile.scenario.inner_loop
    trim = trim_jsbsim(fdm, airspeed_mps, altitude_m)
    if axis == "pitch":
        _check_pitch_reach(model, trim, amplitude_deg)
    worker = figure_worker.start() if figures and out_dir is not None else None  # before the lock: never holds it
    try:
        run_dir = open_run_directory(out_dir)
        try:
            return _fly_maneuver(fdm, model, trim, axis, sequence, amplitude_deg, unit_s, duration_s, run_dir,
                                 aircraft, figures, gains, worker, profile.envelope, inner_loop)
        finally:
            if run_dir is not None:
                run_dir.close()
    finally:
        if worker is not None:
            worker.close()


def _fly_maneuver(fdm: Fdm, model: AircraftModel, trim: Trim, axis: str, sequence: Sequence3211,
                  amplitude_deg: float, unit_s: float, duration_s: float | None, run_dir, aircraft: str,
                  figures: bool | str, gains, worker=None, envelope: Envelope = Envelope(),
                  inner_loop: str = "ndi") -> ManeuverRun:
    inputs = inputs_from_trim(trim)
    start = fdm.initialize(initial_from_trim(trim), inputs)
    controller = controller_for(inner_loop, model, fdm.dt_s, gains or NdiGains(), trim.gravity_mps2)
    controller.reset(start, trim.throttle)
    guidance = ManeuverGuidance(axis, trim.theta, start.u_air, start.psi, sequence)
    duration = duration_s if duration_s is not None else sequence.switch_times_s[-1] + 20.0
    result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), guidance, controller, duration, model=model,
                      envelope=envelope)
    tracking = tracking_report(result.log, axis, sequence.switch_times_s, trim)
    summary = {"kind": "maneuver", "aircraft": aircraft, "axis": axis, "success": result.success,
               "failure_reasons": result.failure_reasons, "amplitude_deg": amplitude_deg, "unit_s": unit_s,
               "switch_times_s": list(sequence.switch_times_s), "trim": trim.as_json(), "tracking": tracking}
    if run_dir is not None:
        if figures:
            write_run(run_dir, result.log, summary, "maneuver", figure_format(figures), worker=worker)
        else:
            write_run(run_dir, result.log, summary)
    return ManeuverRun(result, trim, tracking, summary)


def _check_pitch_reach(model: AircraftModel, trim: Trim, amplitude_deg: float) -> None:
    """A pitch step the airplane cannot hold in a steady climb or descent at the trim speed is refused.

    Holding theta = theta_trim + A at constant speed is a steady climb with gamma ~ A; it needs
    the elevator and throttle of that trim.
    """
    for sign in (1.0, -1.0):
        try:
            trim_model(model, trim.airspeed_mps, trim.altitude_m, trim.density_kgpm3, trim.gravity_mps2,
                       gamma_rad=math.radians(sign * amplitude_deg))
        except UserError as exc:
            raise UserError(f"--amplitude-deg {amplitude_deg}: a pitch of {sign * amplitude_deg:+g} deg about "
                            f"trim cannot be held at {trim.airspeed_mps:g} m/s ({exc})") from None
