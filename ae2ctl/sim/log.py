"""The run log: ``log.csv`` with one row per logged step, unit-suffixed columns, read as is by pandas.

Rows are kept in a preallocated numpy block and written at the end of the run (also when
the run fails, so that a failed run keeps its log).
"""

from __future__ import annotations

from array import array
from operator import attrgetter
from pathlib import Path
from typing import Sequence

import numpy as np

from ..core.units import R2D
from ..environment.wind import TURBULENCE_LOG_COLUMNS

STATE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("t_s", "time since the start of the run, s"),
    ("x_m", "position along the runway from the threshold, m (runway frame)"),
    ("y_m", "position right of the runway centre line, m"),
    ("h_m", "height above the runway, m"),
    ("Vt_mps", "true airspeed, m/s"),
    ("alpha_deg", "angle of attack, deg"),
    ("beta_deg", "sideslip angle (body convention, positive wind from the right), deg"),
    ("p_dps", "body roll rate, deg/s"),
    ("q_dps", "body pitch rate, deg/s"),
    ("r_dps", "body yaw rate, deg/s"),
    ("phi_deg", "bank angle, deg"),
    ("theta_deg", "pitch angle, deg"),
    ("psi_deg", "heading relative to the runway axis, deg"),
    ("u_mps", "body x velocity over the ground, m/s"),
    ("v_mps", "body y velocity over the ground, m/s"),
    ("w_mps", "body z velocity over the ground, m/s"),
    ("throttle", "throttle command, 0..1"),
    ("thrust_N", "thrust after the thrust lag, N"),
    ("elevator_deg", "elevator position (servo output), deg"),
    ("aileron_deg", "aileron position, deg"),
    ("rudder_deg", "rudder position, deg"),
    ("h_dot_mps", "climb rate over the ground (negative: sinking), m/s"),
    ("wind_north_mps", "total wind at the airplane (mean, shear, downburst, gusts, turbulence), towards north, m/s"),
    ("wind_east_mps", "total wind at the airplane, towards east, m/s"),
    ("wind_up_mps", "total wind at the airplane, upwards, m/s"),
    ("Vg_mps", "ground speed (horizontal), m/s"),
    ("track_deg", "ground track relative to the runway axis, deg"),
)

CONTROL_COLUMNS: tuple[tuple[str, str], ...] = (
    ("phi_cmd_deg", "commanded bank angle (guidance -> outer loop), deg"),
    ("theta_cmd_deg", "commanded pitch angle, deg"),
    ("psi_cmd_deg", "commanded heading relative to the runway, deg (continuous: past +-180 on an orbit)"),
    ("p_cmd_dps", "commanded roll rate (outer loop, eq. 3.10), deg/s"),
    ("q_cmd_dps", "commanded pitch rate (eq. 3.14), deg/s"),
    ("r_cmd_dps", "commanded yaw rate (eq. 3.18), deg/s"),
    ("u_cmd_mps", "commanded body x speed (velocity loop), m/s"),
    ("elevator_cmd_deg", "elevator demanded by the inner loop (eq. 3.25), before limits, deg"),
    ("aileron_cmd_deg", "aileron demanded by the inner loop, before limits, deg"),
    ("rudder_cmd_deg", "rudder demanded by the inner loop, before limits, deg"),
    ("throttle_cmd", "throttle demanded by the velocity loop (eq. 3.30), before limits"),
    ("saturated", "1 when any surface or throttle demand was clipped at this step, else 0"),
)

GUIDANCE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("h_cmd_m", "commanded CG height at this x: the planned wheel path (approach, glideslope, flare) plus the "
                "CG's height above the wheels at the touchdown pitch, m"),
    ("y_cmd_m", "planned cross-track position at this x (on a route from anywhere: the y of its point abeam), m"),
    ("phase", "guidance phase: approach, orbit (a lap to lose or gain height), final (from the fix to the "
              "glideslope; the direct approach calls it approach), glideslope, flare, decrab, go-around (climbing away "
              "on the runway heading), rollout"),
)


# the environment's columns (ae2ctl.environment.wind: the turbulence alone)
ENVIRONMENT_COLUMNS = TURBULENCE_LOG_COLUMNS

# Where each loop column's value comes from: an attribute of the controller's Command or of the guidance's Setpoint
# (SI, rad; the log converts to each column's unit)
COMMAND_FIELDS = {"throttle": "inputs.throttle", "p_cmd_dps": "p_cmd", "q_cmd_dps": "q_cmd", "r_cmd_dps": "r_cmd",
                  "elevator_cmd_deg": "elevator_cmd", "aileron_cmd_deg": "aileron_cmd",
                  "rudder_cmd_deg": "rudder_cmd", "throttle_cmd": "throttle_cmd", "saturated": "saturated"}
SETPOINT_FIELDS = {"phi_cmd_deg": "phi", "theta_cmd_deg": "theta", "psi_cmd_deg": "psi", "u_cmd_mps": "u",
                   "h_cmd_m": "h_cmd", "y_cmd_m": "y_cmd"}
SETPOINT_TEXT_FIELDS = {"phase": "phase"}


def _scale(column: str) -> float:
    """Factor from the stored SI value to the column's unit (rad -> deg for _deg and _dps columns)."""
    return R2D if column.endswith(("_deg", "_dps")) else 1.0


class RunLog:
    """Numeric columns in a flat growing buffer (``array('d')``), plus text columns.

    Rows are appended in SI (angles rad, rates rad/s): the per-step path converts nothing.
    Everything that reads the log (:meth:`array`, :meth:`column`, :meth:`last`, the CSV) sees
    each column in the unit its name carries.
    """

    def __init__(self, columns: Sequence[str], text_columns: Sequence[str] = (),
                 stored_order: Sequence[str] | None = None) -> None:
        """``stored_order``: the order in which rows are appended (default: ``columns``')."""
        self.columns = tuple(columns)
        self.text_columns = tuple(text_columns)
        self._width = len(self.columns)
        stored = tuple(stored_order) if stored_order is not None else self.columns
        if sorted(stored) != sorted(self.columns):
            raise ValueError("stored_order must name the same columns")
        self._index = [stored.index(c) for c in self.columns]  # where each column sits in a stored row
        self._scales = np.array([_scale(c) for c in self.columns])
        self._flat = array("d")
        self._text: list[tuple[str, ...]] = []

    @property
    def rows(self) -> int:
        """Rows logged so far."""
        return len(self._flat) // self._width

    def append(self, values: Sequence[float], text: tuple[str, ...] = ()) -> None:
        """Add one row (numeric values in column order, then the text columns)."""
        if len(values) != self._width:
            raise ValueError(f"log row has {len(values)} values for {self._width} columns")
        self._flat.extend(values)
        if self.text_columns:
            self._text.append(text)

    def writers(self):
        """(extend, append_text) for the per-step path: ``extend(values)`` adds numbers in the stored order
        (a row may come in several calls; every row must be complete), ``append_text(tuple)`` a row's text."""
        return self._flat.extend, self._text.append

    def array(self) -> np.ndarray:
        """The numeric rows so far, rows x columns, in the columns' units (a new array)."""
        return np.frombuffer(self._flat, dtype=float).reshape(-1, self._width)[:, self._index] * self._scales

    def column(self, name: str) -> np.ndarray:
        """One numeric column in its unit."""
        i = self.columns.index(name)
        return np.frombuffer(self._flat, dtype=float)[self._index[i]::self._width] * self._scales[i]

    def last(self, name: str) -> float:
        """The latest value of a numeric column, in its unit."""
        i = self.columns.index(name)
        return float(self._flat[len(self._flat) - self._width + self._index[i]] * self._scales[i])

    def text(self, name: str) -> list[str]:
        """One text column."""
        i = self.text_columns.index(name)
        return [row[i] for row in self._text]

    def to_dataframe(self):
        """The log as a pandas DataFrame: log.csv's columns, numeric ones in their units, then the text ones."""
        import pandas as pd
        frame = pd.DataFrame(self.array(), columns=list(self.columns))
        for name in self.text_columns:
            frame[name] = self.text(name)
        return frame

    def write_csv(self, path: Path) -> None:
        """Write ``log.csv``: a header row, then one row per logged step ('%.9g' numbers, text unquoted).

        Text columns hold phase names (no commas), so no quoting is needed: one format per row.
        """
        path.parent.mkdir(parents=True, exist_ok=True)
        numeric = ",".join(["%.9g"] * self._width)
        with path.open("w", newline="") as handle:
            handle.write(",".join(self.columns + self.text_columns) + "\n")
            rows = self.array().tolist()
            if self.text_columns:
                fmt = numeric + "," + ",".join(["%s"] * len(self.text_columns)) + "\n"
                handle.writelines(fmt % (*row, *text) for row, text in zip(rows, self._text))
            else:
                fmt = numeric + "\n"
                handle.writelines(fmt % tuple(row) for row in rows)


def _getter(attributes: Sequence[str]):
    """A function returning the tuple of these (dotted) attributes of an object."""
    get = attrgetter(*attributes)
    return get if len(attributes) > 1 else (lambda obj: (get(obj),))


class LoopLog:
    """The log of one loop, each value taken by its column's name from where it comes from.

    A row: the true state as ``Fdm.state`` read it (``state_row_columns`` name ``Fdm.row``'s
    values), the command (:data:`COMMAND_FIELDS`; only the throttle when ``closed_loop`` is False),
    the setpoint (:data:`SETPOINT_FIELDS`, the phase) in a closed loop, then the estimator's own
    ``log_columns`` (``(name, description)`` pairs) from its ``log_row()``. :attr:`log` hands
    the columns out in the declared order (:data:`STATE_COLUMNS`, :data:`CONTROL_COLUMNS`,
    :data:`GUIDANCE_COLUMNS`, the estimator's).
    """

    def __init__(self, state_row_columns: Sequence[str], closed_loop: bool, estimator: object,
                 environment: object = None) -> None:
        command_columns = tuple(COMMAND_FIELDS) if closed_loop else ("throttle",)
        setpoint_columns = tuple(SETPOINT_FIELDS) if closed_loop else ()
        estimator_columns = tuple(c for c, _ in getattr(estimator, "log_columns", ()))
        declared = [c for c, _ in STATE_COLUMNS]
        if closed_loop:
            declared += [c for c, _ in CONTROL_COLUMNS + GUIDANCE_COLUMNS if c not in SETPOINT_TEXT_FIELDS]
        # the environment's own columns (the turbulence alone), zeros without one (calm air), in every closed loop
        environment_columns = tuple(c for c, _ in ENVIRONMENT_COLUMNS) if closed_loop else ()
        declared += environment_columns
        declared += estimator_columns
        stored = (tuple(state_row_columns) + command_columns + setpoint_columns + environment_columns
                  + estimator_columns)
        self.log = RunLog(declared, tuple(SETPOINT_TEXT_FIELDS) if closed_loop else (), stored_order=stored)
        self._extend, self._append_text = self.log.writers()
        self._command_values = _getter([COMMAND_FIELDS[c] for c in command_columns])
        self._setpoint_values = _getter(list(SETPOINT_FIELDS.values())) if closed_loop else None
        self._setpoint_text = _getter(list(SETPOINT_TEXT_FIELDS.values())) if closed_loop else None
        self._estimator_row = getattr(estimator, "log_row") if estimator_columns else None
        self._environment_row = None
        self._no_environment = ()
        if environment_columns:
            if environment is not None and getattr(environment, "log_columns", None) == ENVIRONMENT_COLUMNS:
                self._environment_row = environment.log_row
            else:
                self._no_environment = (0.0,) * len(environment_columns)

    def record(self, state_row: Sequence[float], setpoint, command) -> None:
        """Add one row: the state's values (in ``state_row_columns``' order), the setpoint's and the command's."""
        extend = self._extend
        extend(state_row)
        extend(self._command_values(command))
        if self._setpoint_values is not None:
            extend(self._setpoint_values(setpoint))
            self._append_text(self._setpoint_text(setpoint))
        if self._environment_row is not None:
            extend(self._environment_row())
        elif self._no_environment:
            extend(self._no_environment)
        if self._estimator_row is not None:
            extend(self._estimator_row())
