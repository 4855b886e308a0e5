"""Figures of a run, laid out like the thesis's (Figs. 3.6-3.16, 4.5-4.10 and 5.1-5.7).

Each figure function takes a run's log as a pandas DataFrame (``log.csv``'s columns, in their units) and its
summary (``summary.json``'s dict) and returns ``{name: matplotlib Figure}``, so that a user's own run gets the
same figures::

    import ae2ctl
    from ae2ctl.scenarios.figures import landing_figures
    run = ae2ctl.land(estimator="ekf")
    figures = landing_figures(run.to_dataframe(), run.summary)
    figures["paths"].savefig("paths.pdf")

:func:`save_figures` writes them into a run directory (``NAME.png``, ``.pdf`` or ``.svg``), as ``ae2ctl land``
and ``ae2ctl run maneuver`` do (``--figure-format``).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..sim.rundir import FIGURE_FORMATS, FIGURE_NAMES, RunDirectory  # noqa: E402
from ..core.angles import wrap_deg  # noqa: E402

_LEGEND = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": 8, "borderaxespad": 0.0}  # off the data
_REFERENCE = {"color": "0.45", "linewidth": 0.8, "linestyle": "-."}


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


def flown_on(summary: dict) -> str:
    """What the run was flown on, for titles: the true state, or the EKF (with its sensor file when not the default)."""
    scenario = summary.get("scenario", {})
    if scenario.get("estimator", "truth") != "ekf":
        return "flown on the true state"
    sensors = scenario.get("sensor_file")
    return f"flown on the EKF ({Path(sensors).name})" if sensors else "flown on the EKF"


def _panels(fig, log, rows, title: str):
    """Stacked time histories: each row (label with unit, [(column, legend words, style)])."""
    axes = fig.subplots(len(rows), 1, sharex=True)
    t = log["t_s"].to_numpy()
    for ax, (label, lines) in zip(axes, rows):
        for column, words, style in lines:
            if column in log:
                ax.plot(t, log[column].to_numpy(), style, label=words, linewidth=1.0)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        if len(lines) > 1:
            ax.legend(**_LEGEND)
    axes[0].set_title(title, fontsize=10)
    axes[-1].set_xlabel("time (s)")
    fig.subplots_adjust(left=0.1, right=0.76, bottom=0.075, top=0.95, hspace=0.3)
    return axes


def _touchdown_line(axes, summary: dict) -> None:
    t_td = summary.get("touchdown_t_s")
    if t_td is None or not math.isfinite(t_td):
        return
    for i, ax in enumerate(axes):
        ax.axvline(t_td, **_REFERENCE, label="touchdown" if i == 0 else None)
    axes[0].legend(**_LEGEND)


def controls_figure(log, summary: dict) -> dict:
    """Surface demands and positions (deg), throttle (0..1)."""
    fig = plt.figure(figsize=(9, 8))
    axes = _panels(fig, log, [
        ("elevator (deg)", [("elevator_cmd_deg", "demanded", "--"), ("elevator_deg", "position", "-")]),
        ("aileron (deg)", [("aileron_cmd_deg", "demanded", "--"), ("aileron_deg", "position", "-")]),
        ("rudder (deg)", [("rudder_cmd_deg", "demanded", "--"), ("rudder_deg", "position", "-")]),
        ("throttle (0..1)", [("throttle_cmd", "demanded (before limits)", "--"), ("throttle", "commanded", "-")])],
        f"controls, {flown_on(summary)}")
    _touchdown_line(axes, summary)
    return {"controls": fig}


def maneuver_figures(log, summary: dict) -> dict:
    """A 3-2-1-1: the commanded angle and the response; longitudinal and lateral states; controls."""
    axis = summary["axis"]
    name, words = {"pitch": ("theta", "pitch"), "heading": ("psi", "heading"), "bank": ("phi", "bank")}[axis]
    fig = plt.figure(figsize=(9, 4))
    ax = fig.subplots(1, 1)
    ax.plot(log["t_s"], log[f"{name}_cmd_deg"], "--", label="command")
    ax.plot(log["t_s"], log[f"{name}_deg"], label="response")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{words} angle {name} (deg)")
    ax.set_title(f"{axis} 3-2-1-1: command and response, {flown_on(summary)}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(**_LEGEND)
    fig.subplots_adjust(left=0.1, right=0.8, bottom=0.13, top=0.9)
    out = {f"{axis}_command": fig}
    cmd, flown = ("command", "--"), ("response", "-")
    fig = plt.figure(figsize=(9, 9))
    _panels(fig, log, [("airspeed (m/s)", [("Vt_mps", "airspeed", "-")]),
                       ("angle of attack (deg)", [("alpha_deg", "alpha", "-")]),
                       ("pitch angle (deg)", [("theta_cmd_deg", *cmd), ("theta_deg", *flown)]),
                       ("pitch rate (deg/s)", [("q_cmd_dps", *cmd), ("q_dps", *flown)]),
                       ("height (m)", [("h_m", "height", "-")])], "longitudinal states")
    out["longitudinal_states"] = fig
    fig = plt.figure(figsize=(9, 9))
    _panels(fig, log, [("sideslip (deg)", [("beta_deg", "beta", "-")]),
                       ("bank angle (deg)", [("phi_cmd_deg", *cmd), ("phi_deg", *flown)]),
                       ("heading (deg)", [("psi_cmd_deg", *cmd), ("psi_deg", *flown)]),
                       ("roll rate (deg/s)", [("p_cmd_dps", *cmd), ("p_dps", *flown)]),
                       ("yaw rate (deg/s)", [("r_cmd_dps", *cmd), ("r_dps", *flown)])], "lateral states")
    out["lateral_states"] = fig
    out.update(controls_figure(log, summary))
    return out


def landing_figures(log, summary: dict) -> dict:
    """Figs. 4.5-4.10: 3-D trajectory, plan and side views beside the commanded path, the flare, states,
    controls; on the EKF also Figs. 5.1-5.7's estimation errors and the wind estimate, each with its 3-sigma band."""
    out = {}
    out.update(_trajectory_3d(log, summary))
    out.update(_paths(log, summary))
    out.update(_flare(log, summary))
    out.update(_states(log, summary))
    out.update(controls_figure(log, summary))
    if "x_est_m" in log:
        out.update(estimation_figures(log, summary))
    return out


def _airborne(log, summary: dict):
    """The rows before the touchdown (all of them without one)."""
    t_td = summary.get("touchdown_t_s")
    return log if t_td is None or not math.isfinite(t_td) else log[log["t_s"] <= t_td]


def _trajectory_3d(log, summary: dict) -> dict:
    fig = plt.figure(figsize=(9, 6))
    ax = fig.add_subplot(projection="3d")
    x, y, h = log["x_m"], log["y_m"], log["h_m"]
    ax.plot(x, y, h, label="flown (CG)")
    if "h_cmd_m" in log:
        ax.plot(x, log["y_cmd_m"], log["h_cmd_m"], "--", label="commanded (CG)")
    half = max(50.0, float(np.nanmax(np.abs(y))) * 1.2)  # a straight approach is drawn straight, not as a drift
    ax.set_ylim(-half, half)
    ax.set_zlim(0.0, max(10.0, float(np.nanmax(h)) * 1.05))
    ax.set_xlabel("along the runway x (m)")
    ax.set_ylabel("right of the centre line y (m)")
    ax.set_zlabel("height h (m)")
    ax.set_title(f"trajectory, {flown_on(summary)}", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    return {"trajectory_3d": fig}


def _path_lines(ax, summary: dict, x_from: float = -math.inf) -> None:
    """The glideslope entry, the flare and the touchdown target as labelled vertical lines at their x (those from
    ``x_from`` on)."""
    p = summary.get("path", {})
    marks = ((p.get("glideslope_entry_x_m"), "glideslope entry", ":", "0.45"),
             (p.get("flare_x_m"), "flare", "-.", "0.45"),
             (summary.get("target_x_m"), "touchdown target", "--", "tab:green"))
    for x, words, style, colour in marks:
        if x is not None and x >= x_from:
            ax.axvline(x, color=colour, linewidth=0.8, linestyle=style, label=words)


def _paths(log, summary: dict) -> dict:
    if summary.get("approach", {}).get("planned") == "from anywhere":
        return {"paths": _route(log, summary)}
    fig = plt.figure(figsize=(10, 7))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    flown = _airborne(log, summary)
    ax1.plot(log["x_m"], log["y_m"], label="flown")
    if "y_cmd_m" in log:
        ax1.plot(flown["x_m"], flown["y_cmd_m"], "--", label="commanded")
    half = max(10.0, float(np.nanmax(np.abs(log["y_m"]))) * 1.2)
    ax1.set_ylim(-half, half)
    ax1.set_ylabel("right of the centre line y (m)")
    ax1.set_title(f"plan view (x-y) and side view (x-h), {flown_on(summary)}", fontsize=10)
    _path_lines(ax1, summary)
    ax1.legend(**_LEGEND)
    ax1.grid(True, alpha=0.3)
    ax2.plot(log["x_m"], log["h_m"], label="flown (CG)")
    if "h_cmd_m" in log:
        ax2.plot(flown["x_m"], flown["h_cmd_m"], "--", label="commanded (CG)")
    _path_lines(ax2, summary)
    ax2.set_xlabel("along the runway x (m)")
    ax2.set_ylabel("height h (m)")
    ax2.set_ylim(bottom=0.0)
    ax2.legend(**_LEGEND)
    ax2.grid(True, alpha=0.3)
    fig.subplots_adjust(left=0.09, right=0.78, bottom=0.08, top=0.94, hspace=0.15)
    return {"paths": fig}


def _route(log, summary: dict):
    """A route from anywhere: plan view to scale (the planned route, the final and the runway; the flown path) and
    the profile against the distance flown over the ground (planned: the commanded CG height)."""
    a = summary["approach"]
    fig = plt.figure(figsize=(10, 9))
    ax1, ax2 = fig.subplots(2, 1, gridspec_kw={"height_ratios": [3, 2]})
    x_td = summary.get("target_x_m", 0.0)
    ax1.plot(log["x_m"], log["y_m"], label="flown")
    ax1.plot(a["route_x_m"] + [a["fix_x_m"], x_td], a["route_y_m"] + [0.0, 0.0], "--",
             label=f"planned ({a['orbits']} orbit{'s' if a['orbits'] != 1 else ''})")
    ax1.plot([a["fix_x_m"]], [0.0], "o", color="tab:orange", label="final approach fix")
    ax1.plot([0.0, max(x_td, 1.0)], [0.0, 0.0], color="k", linewidth=4, alpha=0.5, label="runway")
    ax1.set_aspect("equal", adjustable="datalim")
    ax1.invert_yaxis()  # seen from above with the runway pointing right, its right side (+y) is down
    ax1.set_xlabel("along the runway x (m)")
    ax1.set_ylabel("right of the centre line y (m)")
    ax1.set_title(f"route from anywhere, plan view and profile, {flown_on(summary)}", fontsize=10)
    ax1.legend(**_LEGEND)
    ax1.grid(True, alpha=0.3)
    flown = _airborne(log, summary)
    distance = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(log["x_m"]), np.diff(log["y_m"])))])
    ax2.plot(distance, log["h_m"], label="flown (CG)")
    if "h_cmd_m" in log:
        ax2.plot(distance[: len(flown)], flown["h_cmd_m"], "--", label="commanded (CG)")
    ax2.axvline(a["length_m"], color="tab:orange", linewidth=0.8, label="fix (planned distance)")
    ax2.set_xlabel("distance flown over the ground (m)")
    ax2.set_ylabel("height h (m)")
    ax2.set_ylim(bottom=0.0)
    ax2.legend(**_LEGEND)
    ax2.grid(True, alpha=0.3)
    fig.subplots_adjust(left=0.09, right=0.78, bottom=0.07, top=0.95, hspace=0.25)
    return fig


LANDING_PHASES = ("glideslope", "flare", "decrab", "rollout")


def _last_final(log):
    """The log's rows from the last glideslope on (an approach from anywhere can pass over the flare's x before, in
    the other direction, and a go-around flies it twice); all of it without a ``phase`` column."""
    if "phase" not in log:
        return log
    before = (~log["phase"].isin(LANDING_PHASES)).to_numpy().nonzero()[0]
    return log.iloc[before[-1] + 1:] if len(before) else log


def _flare(log, summary: dict) -> dict:
    p, criteria = summary.get("path", {}), summary.get("criteria", {})
    start = p.get("flare_x_m", float(log["x_m"].iloc[-1]) - 150.0) - 100.0
    near = _last_final(log)
    near = near[near["x_m"] >= start]
    fig = plt.figure(figsize=(10, 7))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(near["x_m"], near["h_m"], label="flown (CG)")
    if "h_cmd_m" in near:
        ax1.plot(near["x_m"], near["h_cmd_m"], "--", label="commanded (CG)")
    _path_lines(ax1, summary, start)
    along = criteria.get("max_along_error_m")
    if along is not None and summary.get("target_x_m") is not None:
        ax1.axvspan(summary["target_x_m"] - along, summary["target_x_m"] + along, color="tab:green", alpha=0.1,
                    label=f"touchdown within +-{along:g} m")
    ax1.set_ylabel("height h (m)")
    ax1.set_ylim(bottom=0.0)
    ax1.set_title(f"flare, {flown_on(summary)}", fontsize=10)
    ax1.legend(**_LEGEND)
    ax1.grid(True, alpha=0.3)
    ax2.plot(near["x_m"], -near["h_dot_mps"], label="sink rate")
    if summary.get("target_sink_mps") is not None:
        ax2.axhline(summary["target_sink_mps"], color="tab:green", linewidth=0.8, linestyle="--",
                    label="planned touchdown sink")
    if criteria.get("max_sink_mps") is not None:
        ax2.axhline(criteria["max_sink_mps"], color="tab:red", linewidth=0.8, label="sink limit")
    _path_lines(ax2, summary, start)
    ax2.set_xlabel("along the runway x (m)")
    ax2.set_ylabel("sink rate (m/s)")
    ax2.legend(**_LEGEND)
    ax2.grid(True, alpha=0.3)
    fig.subplots_adjust(left=0.09, right=0.75, bottom=0.08, top=0.94, hspace=0.15)
    return {"flare": fig}


def _states(log, summary: dict) -> dict:
    cmd, flown = ("command", "--"), ("flown", "-")
    fig = plt.figure(figsize=(9, 12))
    axes = _panels(fig, log, [
        ("speed (m/s)", [("Vt_mps", "airspeed", "-"), ("Vg_mps", "ground speed", "-")]),
        ("wind (m/s)", [("wind_north_mps", "towards north", "-"), ("wind_east_mps", "towards east", "-"),
                        ("wind_up_mps", "up", "-")]),
        ("aerodynamic angles (deg)", [("alpha_deg", "angle of attack", "-"), ("beta_deg", "sideslip", "-")]),
        ("pitch angle (deg)", [("theta_cmd_deg", *cmd), ("theta_deg", *flown)]),
        ("bank angle (deg)", [("phi_cmd_deg", *cmd), ("phi_deg", *flown)]),
        ("heading, track (deg)", [("psi_cmd_deg", "heading command", "--"), ("psi_deg", "heading", "-"),
                                  ("track_deg", "ground track", "-")]),
        ("body rates (deg/s)", [("p_dps", "roll rate p", "-"), ("q_dps", "pitch rate q", "-"),
                                ("r_dps", "yaw rate r", "-")])],
        f"states, {flown_on(summary)}")
    _touchdown_line(axes, summary)
    return {"states": fig}


# (estimate column, truth column, standard deviation column, label with unit)
_ESTIMATION_PANELS = (
    ("x_est_m", "x_m", "x_sd_m", "x (m)"), ("y_est_m", "y_m", "y_sd_m", "y (m)"),
    ("h_est_m", "h_m", "h_sd_m", "h (m)"), ("u_est_mps", "u_mps", "u_sd_mps", "u (m/s)"),
    ("w_est_mps", "w_mps", "w_sd_mps", "w (m/s)"), ("phi_est_deg", "phi_deg", "phi_sd_deg", "bank phi (deg)"),
    ("theta_est_deg", "theta_deg", "theta_sd_deg", "pitch theta (deg)"),
    ("psi_est_deg", "psi_deg", "psi_sd_deg", "heading psi (deg)"),
)


def estimation_figures(log, summary: dict) -> dict:
    """Like the thesis's Figs. 5.1-5.7: each estimate's error with the filter's +-3 sigma band, and the wind
    estimate beside the truth with its band (in the runway frame, where the filter carries it), to the touchdown."""
    flown = _airborne(log, summary)
    t = flown["t_s"].to_numpy()
    fig = plt.figure(figsize=(9, 12))
    axes = fig.subplots(len(_ESTIMATION_PANELS), 1, sharex=True)
    for ax, (est, truth, sd, label) in zip(axes, _ESTIMATION_PANELS):
        error = (flown[est] - flown[truth]).to_numpy()
        if truth == "psi_deg":
            error = wrap_deg(error)
        band = 3.0 * flown[sd].to_numpy()
        ax.fill_between(t, -band, band, color="0.6", alpha=0.35, linewidth=0, label="+-3 sigma (the filter's)")
        ax.plot(t, error, linewidth=0.8, label="estimate - truth")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(**_LEGEND)
    axes[0].set_title(f"estimation errors, {flown_on(summary)}", fontsize=10)
    axes[-1].set_xlabel("time (s)")
    fig.subplots_adjust(left=0.1, right=0.76, bottom=0.06, top=0.95, hspace=0.3)
    out = {"estimation_errors": fig}

    heading = math.radians(summary.get("runway_heading_deg", 0.0))
    ch, sh = math.cos(heading), math.sin(heading)

    def runway_frame(prefix: str, suffix: str):
        north, east = flown[f"{prefix}north{suffix}"].to_numpy(), flown[f"{prefix}east{suffix}"].to_numpy()
        return north * ch + east * sh, -north * sh + east * ch, flown[f"{prefix}up{suffix}"].to_numpy()

    true_wind, estimate = runway_frame("wind_", "_mps"), runway_frame("wind_", "_est_mps")
    sds = (flown["wind_x_sd_mps"], flown["wind_y_sd_mps"], flown["wind_down_sd_mps"])
    fig = plt.figure(figsize=(9, 7))
    axes = fig.subplots(3, 1, sharex=True)
    for ax, truth, est, sd, label in zip(axes, true_wind, estimate, sds, (
            "along the runway (m/s)", "across, towards the right (m/s)", "up (m/s)")):
        band = 3.0 * sd.to_numpy()
        ax.fill_between(t, est - band, est + band, color="tab:orange", alpha=0.2, linewidth=0,
                        label="estimate +-3 sigma")
        ax.plot(t, truth, linewidth=0.8, color="tab:blue", label="true wind")
        ax.plot(t, est, linewidth=1.0, color="tab:orange", label="estimated")
        ax.set_ylabel(f"wind {label}", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(**_LEGEND)
    axes[0].set_title(f"wind (towards), {flown_on(summary)}, to the touchdown", fontsize=10)
    axes[-1].set_xlabel("time (s)")
    fig.subplots_adjust(left=0.1, right=0.78, bottom=0.08, top=0.93, hspace=0.25)
    out["wind_estimate"] = fig
    return out


def save_figures(figures: dict, run_dir: RunDirectory, figure_format: str = "png") -> list[Path]:
    """Write each figure as ``NAME.<figure_format>`` into the run directory (atomically, as every run file) and
    close it; the paths written."""
    if figure_format not in FIGURE_FORMATS:
        raise ValueError(f"figure format {figure_format!r}: expected one of {', '.join(FIGURE_FORMATS)}")
    paths = []
    for name, fig in figures.items():
        if name not in FIGURE_NAMES:  # a run folder clears the figures it knows of: an unlisted one would outlive it
            plt.close(fig)
            raise ValueError(f"figure {name!r} is not in ae2ctl.sim.rundir.FIGURE_NAMES: add it there")
        options = {"pil_kwargs": {"compress_level": 1}} if figure_format == "png" else {}
        try:
            paths.append(run_dir.write_with(f"{name}.{figure_format}", lambda path: fig.savefig(
                path, dpi=90, format=figure_format, **options)))
        finally:
            plt.close(fig)
    return paths


def _frame(log):
    return log.to_dataframe() if hasattr(log, "to_dataframe") else log  # a RunLog, or a DataFrame already


def landing_files(log, summary: dict, figure_format: str, run_dir: RunDirectory) -> list[Path]:
    """:func:`landing_figures` of a log (a :class:`~ae2ctl.sim.log.RunLog` or its DataFrame) written into the run
    directory (the figure worker's entry)."""
    return save_figures(landing_figures(_frame(log), summary), run_dir, figure_format)


def maneuver_files(log, summary: dict, figure_format: str, run_dir: RunDirectory) -> list[Path]:
    """:func:`maneuver_figures` of a log written into the run directory (the figure worker's entry)."""
    return save_figures(maneuver_figures(_frame(log), summary), run_dir, figure_format)
