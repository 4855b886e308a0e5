"""The landing table (`ae2ctl landing-table`): twelve starts, one landing each, like Table 4.2."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..analysis.identify import model_for
from ..core.progress import Progress
from ..sim.fdm import Fdm
from ..sim.rundir import RunDirectory
from .landing import LandingCriteria, Scenario, run_landing


# Twelve starts spread over x0 -1500..-3000 m, y0 -300..300 m, psi0 -90..90 deg, h0 60..150 m,
# 15-22 m/s (x0, y0, h0, psi0, airspeed). A start must leave 400 m of approach before it meets the
# glideslope from below, so the highest starts are the farthest (h0 <= (x_aim - x0 - 400) tan(gamma)).
TABLE_STARTS: tuple[tuple[float, float, float, float, float], ...] = (
    (-1500.0, 0.0, 60.0, 0.0, 20.0),
    (-1500.0, 300.0, 70.0, -90.0, 18.0),
    (-1800.0, -300.0, 80.0, 90.0, 20.0),
    (-1800.0, 150.0, 100.0, 45.0, 22.0),
    (-2000.0, -150.0, 110.0, -45.0, 16.0),
    (-2000.0, 300.0, 60.0, 90.0, 15.0),
    (-2200.0, -300.0, 120.0, 0.0, 19.0),
    (-2500.0, 0.0, 150.0, 30.0, 21.0),
    (-2500.0, 200.0, 90.0, -60.0, 17.0),
    (-2800.0, -200.0, 140.0, 60.0, 22.0),
    (-3000.0, 300.0, 150.0, -90.0, 20.0),
    (-3000.0, -300.0, 100.0, 90.0, 15.0),
)



def landing_table(starts=TABLE_STARTS, base: Scenario = Scenario(), out_dir: Path | None = None,
                  aircraft: str = "ae2", criteria: LandingCriteria | None = None) -> list[dict]:
    """Fly every start with the base scenario's targets; one row per landing (like Table 4.2).

    With ``out_dir``, each landing's files go to ``out_dir/NN`` and the table to ``out_dir/table.csv``
    as soon as each row is done, so an interrupted table keeps its finished rows.
    """
    table_dir = RunDirectory(out_dir) if out_dir is not None else None
    if table_dir is not None:
        table_dir.check()
    from .profile import profile_for

    fdm = Fdm(aircraft)
    model = model_for(fdm)
    profile = profile_for(model)
    criteria = criteria or profile.criteria
    if model.standard_controls:  # the starts scaled to this airplane's speeds
        starts = scaled_starts(starts, profile.distance_scale, profile.stall_speed_mps)

    if table_dir is None:
        return _fly_table(starts, base, None, aircraft, fdm, model, criteria)
    with table_dir:  # locked; the earlier table's rows and table.csv are removed first
        return _fly_table(starts, base, table_dir, aircraft, fdm, model, criteria)


def scaled_starts(starts, k: float, stall_speed_mps: float):
    """The table's starts for another airplane: distances and heights times ``k`` (see
    :mod:`~ae2ctl.scenarios.profile`); the airspeeds' span 15-22 m/s (the AE-2's slow to fast approaches) mapped
    onto 1.2-1.6 times the stall speed."""
    lo, hi = min(V for *_, V in TABLE_STARTS), max(V for *_, V in TABLE_STARTS)
    return tuple((float(round(x0 * k)), float(round(y0 * k)), float(round(min(1000.0, h0 * k))), psi0,
                  round(stall_speed_mps * (1.2 + 0.4 * (V - lo) / (hi - lo)), 1))
                 for x0, y0, h0, psi0, V in starts)


def _fly_table(starts, base: Scenario, table_dir: RunDirectory | None, aircraft: str, fdm: Fdm, model,
               criteria: LandingCriteria) -> list[dict]:
    rows: list[dict] = []
    progress = Progress(len(starts), "landings")
    for i, (x0, y0, h0, psi0, V) in enumerate(starts, 1):
        scenario = replace(base, x0_m=x0, y0_m=y0, h0_m=h0, psi0_deg=psi0, airspeed_mps=V)
        row_dir = table_dir.path / f"{i:02d}" if table_dir is not None else None
        run = run_landing(scenario, row_dir, aircraft, fdm, model, criteria=criteria, figures=False)
        s = run.summary
        row = {"x0_m": x0, "y0_m": y0, "h0_m": h0, "psi0_deg": psi0, "airspeed_mps": V}
        row.update({k: v for k, v in s.items() if k.startswith("touchdown_") and isinstance(v, float)})
        row["success"] = s["success"]
        row["failure_reasons"] = "; ".join(s["failure_reasons"])
        rows.append(row)
        if table_dir is not None:
            table_dir.write_with("table.csv", lambda path: _write_table_csv(rows, path))
        progress.advance(row["success"])
    return rows


def _write_table_csv(rows: list[dict], path: Path) -> None:
    import csv
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def table_markdown(rows: list[dict], target_x_m: float) -> str:
    """The landing table as Markdown, with the worst figures under it."""
    head = ("| x0 m | y0 m | h0 m | psi0 deg | V m/s | td x m | td y m | sink m/s | theta deg | phi deg | "
            "psi deg | drift m/s | Vt m/s | ok |")
    lines = [head, "|" + "---|" * 14]
    for r in rows:
        lines.append(f"| {r['x0_m']:.0f} | {r['y0_m']:.0f} | {r['h0_m']:.0f} | {r['psi0_deg']:.0f} | "
                     f"{r['airspeed_mps']:.0f} | {r['touchdown_x_m']:.2f} | {r['touchdown_y_m']:.2f} | "
                     f"{r['touchdown_sink_mps']:.3f} | {r['touchdown_theta_deg']:.2f} | {r['touchdown_phi_deg']:.2f} | "
                     f"{r['touchdown_psi_deg']:.2f} | {r['touchdown_drift_mps']:.2f} | {r['touchdown_Vt_mps']:.2f} | "
                     f"{'yes' if r['success'] else 'NO'} |")
    lines.append("")
    lines.append(summary_line(rows, target_x_m))
    return "\n".join(lines)


def summary_line(rows: list[dict], target_x_m: float) -> str:
    """'k of n within the criteria; worst ...' (runs without a touchdown count as failures, not as numbers)."""
    touched = [r for r in rows if r["touchdown_x_m"] == r["touchdown_x_m"]]
    text = f"{sum(r['success'] for r in rows)} of {len(rows)} within the criteria"
    if len(touched) < len(rows):
        text += f" ({len(rows) - len(touched)} without a touchdown)"
    if touched:
        thetas = [r["touchdown_theta_deg"] for r in touched]
        text += (f"; worst along-runway error {max(abs(r['touchdown_x_m'] - target_x_m) for r in touched):.2f} m, "
                 f"worst cross-track {max(abs(r['touchdown_y_m']) for r in touched):.2f} m, worst sink "
                 f"{max(r['touchdown_sink_mps'] for r in touched):.3f} m/s, worst drift "
                 f"{max(abs(r['touchdown_drift_mps']) for r in touched):.2f} m/s, pitch "
                 f"{min(thetas):.2f}..{max(thetas):.2f} deg")
    return text
