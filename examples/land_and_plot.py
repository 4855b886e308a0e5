"""Land the AE-2 from Python in calm air and in a crosswind, and plot the two approaches with pandas.

    python examples/land_and_plot.py [OUT_DIR]

Prints each landing's touchdown and writes OUT_DIR/approaches.png (default: runs/examples): height and
cross-track over the last 400 m, the planned flare's start marked.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import ae2ctl  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/examples")
out.mkdir(parents=True, exist_ok=True)
runs = {"calm": ae2ctl.land(x0_m=-1500),
        "4 m/s crosswind from the right": ae2ctl.land(x0_m=-1500, wind={"speed_mps": 4, "from_deg": 90})}

fig, (ax_h, ax_y) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
for name, run in runs.items():
    s = run.summary
    print(f"{name}: {'within the criteria' if run.success else 'FAILED: ' + '; '.join(run.failure_reasons)}; "
          f"touchdown {s['touchdown_x_m'] - s['target_x_m']:+.2f} m along, {s['touchdown_y_m']:+.2f} m across, "
          f"sink {s['touchdown_sink_mps']:.2f} m/s, pitch {s['touchdown_theta_deg']:.1f} deg")
    df = run.to_dataframe()
    final = df[(df.x_m > -400) & (df.phase != "rollout")]
    ax_h.plot(final.x_m, final.h_m, label=name)
    ax_y.plot(final.x_m, final.y_m, label=name)
flare_x_m = runs["calm"].summary["path"]["flare_x_m"]
for ax in (ax_h, ax_y):
    ax.axvline(flare_x_m, color="grey", linestyle=":", label="flare begins (calm)")
    ax.grid(True, alpha=0.3)
ax_h.set_ylabel("height above the runway (m)")
ax_y.set_ylabel("right of the centre line (m)")
ax_y.set_xlabel("distance past the threshold (m)")
ax_h.set_title("AE-2 final approach and flare")
ax_h.legend(loc="upper right")
fig.tight_layout()
fig.savefig(out / "approaches.png", dpi=120)
print(f"wrote {out / 'approaches.png'}")
