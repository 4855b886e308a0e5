"""PNG figures of runs, laid out like the thesis's (Figs. 3.6-3.16 and 4.5-4.10)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..sim.log import RunLog  # noqa: E402
from ..sim.rundir import FIGURES, RunDirectory  # noqa: E402


def warm_up() -> None:
    """Load the fonts and the Agg canvas once (the first figure of a process pays for them)."""
    import io
    fig = plt.figure(figsize=(2, 1))
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], label="x")
    ax.set_xlabel("x (m)")
    ax.legend(loc="upper right")
    fig.savefig(io.BytesIO(), dpi=50, format="png")
    plt.close(fig)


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
            ax.legend(loc="upper right", fontsize=7)  # "best" searches every point: slow
    axes[-1].set_xlabel("time (s)")
    return axes


def _save(fig, run_dir: RunDirectory, name: str) -> Path:
    if name not in FIGURES:  # a run folder clears the figures it knows of: an unlisted one would outlive its run
        raise ValueError(f"figure {name!r} is not in ae2ctl.sim.rundir.FIGURES: add it there")
    # fixed margins: tight_layout would draw the whole figure once more just to measure it
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.07, top=0.95, hspace=0.35)
    try:
        return run_dir.write_with(name, lambda path: fig.savefig(path, dpi=90, format="png", pil_kwargs={"compress_level": 1}))
    finally:
        plt.close(fig)


def maneuver_figures(log: RunLog, axis: str, run_dir: RunDirectory) -> list[Path]:
    """Commanded vs actual angle; longitudinal states; lateral states; controls."""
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
    ax.legend(loc="upper right")
    paths.append(_save(fig, run_dir, f"{axis}_command.png"))
    fig = plt.figure(figsize=(8, 9))
    _panel(fig, 5, log, [(("Vt_mps",), "Vt (m/s)"), (("alpha_deg",), "alpha (deg)"),
                         (("theta_cmd_deg", "theta_deg"), "theta (deg)"), (("q_cmd_dps", "q_dps"), "q (deg/s)"),
                         (("h_m",), "h (m)")])
    paths.append(_save(fig, run_dir, "longitudinal_states.png"))
    fig = plt.figure(figsize=(8, 9))
    _panel(fig, 5, log, [(("beta_deg",), "beta (deg)"), (("phi_cmd_deg", "phi_deg"), "phi (deg)"),
                         (("psi_cmd_deg", "psi_deg"), "psi (deg)"), (("p_cmd_dps", "p_dps"), "p (deg/s)"),
                         (("r_cmd_dps", "r_dps"), "r (deg/s)")])
    paths.append(_save(fig, run_dir, "lateral_states.png"))
    paths.append(controls_figure(log, run_dir))
    return paths


def controls_figure(log: RunLog, run_dir: RunDirectory) -> Path:
    """Surface demands and positions, throttle."""
    fig = plt.figure(figsize=(8, 8))
    _panel(fig, 4, log, [(("elevator_cmd_deg", "elevator_deg"), "elevator (deg)"),
                         (("aileron_cmd_deg", "aileron_deg"), "aileron (deg)"),
                         (("rudder_cmd_deg", "rudder_deg"), "rudder (deg)"),
                         (("throttle_cmd", "throttle"), "throttle")])
    return _save(fig, run_dir, "controls.png")


def landing_figures(log: RunLog, path, run_dir: RunDirectory) -> list[Path]:
    """Figs. 4.5-4.10: 3-D trajectory, x-y and x-h paths beside the plan, states, controls."""
    import numpy as np

    x, y, h = log.column("x_m"), log.column("y_m"), log.column("h_m")
    xs = np.linspace(path.x0, max(path.x_td + 50.0, float(x.max())), 2000)
    planned_h = np.array([path.height(v)[0] if v <= path.x_td else 0.0 for v in xs])
    planned_y = np.array([path.cross_track(v)[0] for v in xs])
    paths = []

    fig = plt.figure(figsize=(8, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(x, y, h, label="flown (CG)")
    ax.plot(xs, planned_y, planned_h, "--", label="planned (wheels)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("h (m)")
    ax.legend(loc="upper right")
    paths.append(_save(fig, run_dir, "trajectory_3d.png"))

    fig = plt.figure(figsize=(9, 7))
    ax1, ax2 = fig.subplots(2, 1)
    ax1.plot(x, y, label="flown")
    ax1.plot(xs, planned_y, "--", label="planned")
    ax1.set_ylabel("y (m)")
    ax1.set_title("top view (x-y)")
    ax1.legend(loc="upper right")
    ax1.grid(True, alpha=0.3)
    ax2.plot(x, h, label="flown (CG)")
    ax2.plot(x, log.column("h_cmd_m"), ":", label="commanded (CG)")
    ax2.plot(xs, planned_h, "--", label="planned (wheels)")
    ax2.axvline(path.xg, color="grey", linewidth=0.5)
    ax2.axvline(path.flare.xf, color="grey", linewidth=0.5)
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("h (m)")
    ax2.set_title("side view (x-h); lines at the glideslope entry and the flare")
    ax2.legend(loc="upper right")
    ax2.grid(True, alpha=0.3)
    paths.append(_save(fig, run_dir, "paths.png"))

    fig = plt.figure(figsize=(9, 7))
    near = x >= path.flare.xf - 100.0
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(x[near], h[near], label="flown (CG)")
    ax1.plot(x[near], log.column("h_cmd_m")[near], ":", label="commanded (CG)")
    sel = xs >= path.flare.xf - 100.0
    ax1.plot(xs[sel], planned_h[sel], "--", label="planned (wheels)")
    ax1.set_ylabel("h (m)")
    ax1.set_title("flare")
    ax1.legend(loc="upper right")
    ax1.grid(True, alpha=0.3)
    ax2.plot(x[near], -log.column("h_dot_mps")[near], label="sink rate")
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("sink (m/s)")
    ax2.grid(True, alpha=0.3)
    paths.append(_save(fig, run_dir, "flare.png"))

    fig = plt.figure(figsize=(8, 11.5))
    _panel(fig, 7, log, [(("Vt_mps", "Vg_mps"), "Vt, Vg (m/s)"),
                         (("wind_north_mps", "wind_east_mps", "wind_up_mps"), "wind (m/s)"),
                         (("alpha_deg", "beta_deg"), "alpha, beta (deg)"),
                         (("theta_cmd_deg", "theta_deg"), "theta (deg)"), (("phi_cmd_deg", "phi_deg"), "phi (deg)"),
                         (("psi_cmd_deg", "psi_deg", "track_deg"), "psi, track (deg)"),
                         (("q_dps", "p_dps", "r_dps"), "rates (deg/s)")])
    paths.append(_save(fig, run_dir, "states.png"))
    paths.append(controls_figure(log, run_dir))
    if "x_est_m" in log.columns:
        paths += estimation_figures(log, run_dir)
    return paths


# (estimate column, truth column, standard deviation column or None, label)
_ESTIMATION_PANELS = (
    ("x_est_m", "x_m", "x_sd_m", "x (m)"), ("y_est_m", "y_m", "y_sd_m", "y (m)"),
    ("h_est_m", "h_m", "h_sd_m", "h (m)"), ("u_est_mps", "u_mps", "u_sd_mps", "u (m/s)"),
    ("w_est_mps", "w_mps", "w_sd_mps", "w (m/s)"), ("phi_est_deg", "phi_deg", "phi_sd_deg", "phi (deg)"),
    ("theta_est_deg", "theta_deg", "theta_sd_deg", "theta (deg)"), ("psi_est_deg", "psi_deg", "psi_sd_deg", "psi (deg)"),
    ("Vt_est_mps", "Vt_mps", None, "Vt (m/s)"), ("alpha_est_deg", "alpha_deg", None, "alpha (deg)"),
)


def estimation_figures(log: RunLog, run_dir: RunDirectory) -> list[Path]:
    """Like the thesis's Figs. 5.1-5.7: each estimate's error with its +-3 sigma band, the wind estimate."""
    t = log.column("t_s")
    fig = plt.figure(figsize=(9, 13))
    axes = fig.subplots(len(_ESTIMATION_PANELS), 1, sharex=True)
    for ax, (est, truth, sd, label) in zip(axes, _ESTIMATION_PANELS):
        error = log.column(est) - log.column(truth)
        if truth == "psi_deg":
            error = (error + 180.0) % 360.0 - 180.0
        ax.plot(t, error, linewidth=0.8, label="estimate - truth")
        if sd is not None:
            band = 3.0 * log.column(sd)
            ax.fill_between(t, -band, band, color="grey", alpha=0.25, linewidth=0, label="+-3 sigma")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7)
    axes[0].set_title("estimation errors (EKF)")
    axes[-1].set_xlabel("time (s)")
    paths = [_save(fig, run_dir, "estimation_errors.png")]

    fig = plt.figure(figsize=(9, 7))
    axes = fig.subplots(3, 1, sharex=True)
    for ax, (name, label) in zip(axes, (("north", "north"), ("east", "east"), ("up", "up"))):
        ax.plot(t, log.column(f"wind_{name}_mps"), linewidth=0.8, label="true")
        ax.plot(t, log.column(f"wind_{name}_est_mps"), linewidth=1.0, label="estimated")
        ax.set_ylabel(f"wind {label} (m/s)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("time (s)")
    paths.append(_save(fig, run_dir, "wind_estimate.png"))
    return paths
