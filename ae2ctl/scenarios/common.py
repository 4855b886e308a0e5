"""What every run shares: the start from a trim, the trim's inputs, states as unit-suffixed JSON."""

from __future__ import annotations

from pathlib import Path

from ..analysis.trim import Trim
from ..core.errors import UserError
from ..core.types import InitialState, Inputs, State
from ..core.units import R2D
from ..sim.log import RunLog
from ..sim.rundir import RunDirectory


def initial_from_trim(trim: Trim, x: float = -1200.0, y: float = 0.0, psi: float = 0.0) -> InitialState:
    """The trimmed flight as an initial state at runway position (x, y), heading psi."""
    return InitialState(x=x, y=y, h=trim.altitude_m, Vt=trim.airspeed_mps, alpha=trim.alpha, beta=trim.beta,
                        theta=trim.theta, psi=psi)


def inputs_from_trim(trim: Trim) -> Inputs:
    """The inputs that hold a trim: its throttle (0..1) and deflections (rad)."""
    return Inputs(trim.throttle, trim.elevator, trim.aileron, trim.rudder)


def state_json(s: State) -> dict[str, float]:
    """A state with unit-suffixed keys."""
    return {"t_s": s.t, "x_m": s.x, "y_m": s.y, "h_m": s.h, "Vt_mps": s.Vt, "alpha_deg": s.alpha * R2D,
            "beta_deg": s.beta * R2D, "p_dps": s.p * R2D, "q_dps": s.q * R2D, "r_dps": s.r * R2D,
            "phi_deg": s.phi * R2D, "theta_deg": s.theta * R2D, "psi_deg": s.psi * R2D,
            "u_mps": s.u, "v_mps": s.v, "w_mps": s.w}


def open_run_directory(out_dir: Path | str | None) -> RunDirectory | None:
    """The checked, locked and cleared run directory of ``--out`` (None: the run writes no files)."""
    return RunDirectory(out_dir).open() if out_dir is not None else None


def figure_format(figures: bool | str) -> str:
    """The figures' file format of a run's ``figures`` argument: True is PNG, a string names its format."""
    from ..sim.rundir import FIGURE_FORMATS
    fmt = "png" if figures is True else figures
    if fmt not in FIGURE_FORMATS:
        raise UserError(f"--figure-format {fmt}: expected one of {', '.join(FIGURE_FORMATS)}")
    return fmt


def write_run(run_dir: RunDirectory, log: RunLog, summary: dict, figures: str | None = None,
              figure_format: str = "png", worker=None) -> None:
    """log.csv, the figures (listed in the summary), then summary.json: the last file, the mark of a finished run.

    ``figures``: "landing" or "maneuver" (:func:`~ae2ctl.scenarios.figures.landing_figures`,
    :func:`~ae2ctl.scenarios.figures.maneuver_figures`), drawn from the log and the summary as
    ``NAME.<figure_format>`` by ``worker`` (:mod:`~ae2ctl.scenarios.figure_worker`) while the CSV is written;
    None: no figures.
    """
    def write_log() -> None:
        run_dir.write_with("log.csv", log.write_csv)

    if figures is None:
        write_log()
    else:
        from .figure_worker import draw
        drawn = draw(worker, f"{figures}_files", (log, dict(summary), figure_format), run_dir, meanwhile=write_log)
        summary["figures"] = [str(p) for p in drawn]
    run_dir.write_summary(summary)
