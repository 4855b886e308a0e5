"""``ae2ctl aircraft-sweep``: every aircraft the jsbsim package ships, loaded, identified, trimmed and flown 10 s.

For each aircraft: does JSBSim load it; has it an engine and wheels (a BOGEY below the CG that brakes or
steers); is an on-board model identified from it (:mod:`ae2ctl.analysis.identify`); does JSBSim trim it in
level flight at its approach speed (1.3 x its stall speed); and does the autopilot (the NDI with the
aircraft's gains) hold that trim for 10 s while flying a 3-2-1-1 of 5 deg of bank with 1 s units from t = 2 s
(the table's bank error is the largest at the end of a unit, before the next step).
Each aircraft runs in its own process (a JSBSim that crashes on one airplane ends that row, not the sweep),
and a row that fails says at which stage and why.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass

from ..core.errors import UserError
from ..core.progress import Progress

FLIGHT_S = 10.0
TIMEOUT_S = 120.0


@dataclass
class SweepRow:
    """One aircraft's outcome: ``stage`` is where it stopped (``flown`` when it got through)."""

    aircraft: str
    stage: str
    ok: bool
    reason: str = ""
    stall_speed_mps: float = math.nan
    approach_speed_mps: float = math.nan
    trim_throttle: float = math.nan
    bank_error_deg: float = math.nan  # the largest bank error at the end of a 1 s unit of the 3-2-1-1


def fly_one(name: str) -> SweepRow:
    """Load, identify, trim and fly ``name`` for 10 s (in this process)."""
    from ..analysis.identify import model_for
    from ..scenarios.maneuver import run_maneuver
    from ..scenarios.profile import profile_for
    from ..sim.fdm import Fdm

    row = SweepRow(name, "load", False)
    try:
        fdm = Fdm(name)
        row.stage = "identify"
        model = model_for(fdm)
        profile = profile_for(model)
        row.stall_speed_mps, row.approach_speed_mps = profile.stall_speed_mps, profile.scenario.airspeed_mps
        row.stage = "trim"
        run = run_maneuver("bank", None, profile.scenario.airspeed_mps, 300.0, amplitude_deg=5.0, unit_s=1.0,
                           duration_s=FLIGHT_S, fdm=fdm, model=model, figures=False, start_s=2.0)
        row.stage, row.trim_throttle = "fly", run.trim.throttle
        if not run.result.success:
            row.reason = "; ".join(run.result.failure_reasons)
            return row
        # the error just before each step of the sequence, and at its end
        row.bank_error_deg = max(step["final_abs_error_deg"] for step in run.tracking["steps"][:-1])
        row.stage, row.ok = "flown", True
    except UserError as exc:  # the stage it stopped at is the row's stage (a NoTrimError stops at "trim")
        row.reason = str(exc)
    except Exception as exc:  # noqa: BLE001 - a row records what JSBSim or ae2ctl raised; the sweep goes on
        row.reason = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
    return row


def _run_in_process(name: str) -> SweepRow:
    try:
        done = subprocess.run([sys.executable, "-m", "ae2ctl.studies.sweep", name], capture_output=True, text=True,
                              timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return SweepRow(name, "timeout", False, f"no answer within {TIMEOUT_S:g} s")
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if done.returncode != 0 or not lines:
        how = f"signal {-done.returncode}" if done.returncode < 0 else f"exit status {done.returncode}"
        said = [line.strip() for line in done.stderr.splitlines() if line.strip()]
        return SweepRow(name, "crash", False, f"JSBSim ended the process ({how})" +
                        (f": {' '.join(said[-1].split())[:160]}" if said else ""))
    return SweepRow(**json.loads(lines[-1]))


def sweep(names: tuple[str, ...] | None = None, workers: int = 2) -> list[SweepRow]:
    """Every aircraft of the jsbsim package (or ``names``), each in its own process, ``workers`` at a time."""
    from ..airframe.catalog import package_aircraft

    if names:
        from ..airframe.catalog import find_aircraft
        for name in names:  # an unknown name is the user's error, before anything runs
            find_aircraft(name)
    names = names or package_aircraft()
    progress = Progress(len(names), "aircraft", counted_as="fly")
    rows: dict[str, SweepRow] = {}
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(_run_in_process, name): name for name in names}
        for future in as_completed(futures):
            rows[futures[future]] = row = future.result()
            progress.advance(row.ok)
    return [rows[name] for name in names]


def table_markdown(rows: list[SweepRow]) -> str:
    """The sweep as a Markdown table."""
    def f(x: float, digits: int = 1) -> str:
        return "" if math.isnan(x) else f"{x:.{digits}f}"

    lines = ["| aircraft | result | stall m/s | approach m/s | trim throttle | bank error deg | why not |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        result = "flies" if r.ok else f"stops at {r.stage}"
        why = r.reason.replace("|", "/")
        lines.append(f"| {r.aircraft} | {result} | {f(r.stall_speed_mps)} | {f(r.approach_speed_mps)} | "
                     f"{f(r.trim_throttle, 2)} | {f(r.bank_error_deg, 2)} | {why} |")
    flown = sum(r.ok for r in rows)
    lines.append(f"\n{flown} of {len(rows)} aircraft trim and fly {FLIGHT_S:g} s under the autopilot.")
    return "\n".join(lines)


if __name__ == "__main__":  # one aircraft, in its own process: its row as one JSON line
    import dataclasses
    import os

    os.environ.setdefault("JSBSIM_DEBUG", "0")
    from ..sim.fdm import quiet_stdout

    with quiet_stdout():
        outcome = fly_one(sys.argv[1])
    print(json.dumps(dataclasses.asdict(outcome)))
