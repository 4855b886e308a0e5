"""PNG figures of runs, laid out like the thesis's (Figs. 3.6-3.16 and 4.5-4.10)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .log import RunLog  # noqa: E402


def _panel(fig, rows: int, log: RunLog, items, t_column: str = "t_s"):
    t = log.column(t_column)
    axes = fig.subplots(rows, 1, sharex=True)
    for ax, (columns, label) in zip(axes, items):
        for col in columns:
            style = "--" if "_cmd" in col else "-"
            ax.plot(t, log.column(col), style, label=col, linewidth=1.0)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if len(columns) > 1:
            ax.legend(loc="best", fontsize=7)
    axes[-1].set_xlabel("time (s)")
    return axes


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def maneuver_figures(log: RunLog, axis: str, out_dir: Path) -> list[Path]:
    """Commanded vs actual angle; longitudinal states; lateral states; controls."""
    out_dir.mkdir(parents=True, exist_ok=True)
    name = {"pitch": "theta", "heading": "psi", "bank": "phi"}[axis]
    paths = []
    fig = plt.figure(figsize=(8, 4))
    ax = fig.subplots(1, 1)
    ax.plot(log.column("t_s"), log.column(f"{name}_cmd_deg"), "--", label="command")
    ax.plot(log.column("t_s"), log.column(f"{name}_deg"), label="actual")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{name} (deg)")
    ax.set_title(f"{axis} 3-2-1-1: command and response")
    ax.grid(True, alpha=0.3)
    ax.legend()
    paths.append(_save(fig, out_dir / f"{axis}_command.png"))
    fig = plt.figure(figsize=(8, 9))
    _panel(fig, 5, log, [(("Vt_mps",), "Vt (m/s)"), (("alpha_deg",), "alpha (deg)"),
                         (("theta_cmd_deg", "theta_deg"), "theta (deg)"), (("q_cmd_dps", "q_dps"), "q (deg/s)"),
                         (("h_m",), "h (m)")])
    paths.append(_save(fig, out_dir / "longitudinal_states.png"))
    fig = plt.figure(figsize=(8, 9))
    _panel(fig, 5, log, [(("beta_deg",), "beta (deg)"), (("phi_cmd_deg", "phi_deg"), "phi (deg)"),
                         (("psi_cmd_deg", "psi_deg"), "psi (deg)"), (("p_cmd_dps", "p_dps"), "p (deg/s)"),
                         (("r_cmd_dps", "r_dps"), "r (deg/s)")])
    paths.append(_save(fig, out_dir / "lateral_states.png"))
    paths.append(controls_figure(log, out_dir))
    return paths


def controls_figure(log: RunLog, out_dir: Path) -> Path:
    """Surface demands and positions, throttle."""
    fig = plt.figure(figsize=(8, 8))
    _panel(fig, 4, log, [(("elevator_cmd_deg", "elevator_deg"), "elevator (deg)"),
                         (("aileron_cmd_deg", "aileron_deg"), "aileron (deg)"),
                         (("rudder_cmd_deg", "rudder_deg"), "rudder (deg)"),
                         (("throttle_cmd", "throttle"), "throttle")])
    return _save(fig, out_dir / "controls.png")
