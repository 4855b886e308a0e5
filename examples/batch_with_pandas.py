"""A Monte Carlo batch from Python, analysed with pandas.

    python examples/batch_with_pandas.py [OUT_DIR]

ae2ctl.batch.run takes the batch's configuration as a dict (the tables of a batch file: runs, seed, [scenario],
[vary]) and returns its results as a DataFrame, one row per run (results.csv's columns: the drawn keys, the
touchdown, success, failure_reasons). Given a folder it also writes results.csv and report.md there and resumes
from it. Here: 12 landings in a crosswind drawn 0-6 m/s from the right, with the start dispersed; the script
prints the success rate and how the touchdown's drift and cross-track error grow with the crosswind.
"""

from __future__ import annotations

import sys

import pandas as pd

import ae2ctl
import ae2ctl.batch

config = {
    "runs": 12,
    "seed": 7,
    "scenario": {"x0_m": -1500.0, "h0_m": 60.0, "wind": {"from_deg": 90.0}},
    "vary": {"y0_m": {"uniform": [-50, 50]}, "airspeed_mps": {"uniform": [18, 21]},
             "wind.speed_mps": {"uniform": [0, 6]}},
}
out_dir = sys.argv[1] if len(sys.argv) > 1 else None  # None: a temporary folder, no report
frame = ae2ctl.batch.run(config, out_dir, workers=2, progress=False)

print(f"{frame.success.sum()} of {len(frame)} landings within the criteria")
frame["crosswind"] = pd.cut(frame["wind.speed_mps"], [0, 2, 4, 6], labels=["0-2 m/s", "2-4 m/s", "4-6 m/s"],
                            include_lowest=True)
table = frame.groupby("crosswind", observed=True).agg(
    runs=("run", "size"), landed=("success", "sum"),
    worst_drift_mps=("touchdown_drift_mps", lambda d: d.abs().max()),
    worst_y_m=("touchdown_y_m", lambda y: y.abs().max()))
print(table.round(2).to_string())
failed = frame[~frame.success]
for _, row in failed.iterrows():
    print(f"run {row.run}: crosswind {row['wind.speed_mps']:.1f} m/s: {row.failure_reasons}")
