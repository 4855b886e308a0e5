"""The AE-2 against the thesis: Table 2.5's trims, the flight modes, the 3-2-1-1s of section 3.6, the zero dynamics.

    python benchmarks/validation_tables.py

Prints Markdown: the trims of Table 2.5 beside the model's (`ae2ctl trim --json`, rho 1.225 kg/m^3, g 9.81 m/s^2)
and JSBSim's (`ae2ctl trim --engine jsbsim --density-kgpm3 1.225 --json`: JSBSim's own gravity at the runway);
the flight modes (the eigenvalues of the model's rigid body, eqs. 2.1-2.9, linearised by central differences about
the model's level trim with the inputs held: `ae2ctl.analysis.model_plant.ModelPlant`); the pitch, heading and bank 3-2-1-1s of 5 deg (`ae2ctl run maneuver --axis A --inner-loop L`) with the NDI and the
INDI; the zero dynamics (`ae2ctl zero-dynamics`). Deterministic: the same figures on every machine.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np

import ae2ctl
from ae2ctl.analysis.identify import model_for
from ae2ctl.analysis.model_plant import ModelPlant
from ae2ctl.analysis.trim import trim_model
from ae2ctl.core.types import Inputs
from ae2ctl.sim.fdm import Fdm

TABLE_2_5 = {15.0: (7.21, -9.81, 0.28), 20.0: (3.15, -3.29, 0.36), 25.0: (1.29, -1.17, 0.548)}  # alpha, de, throttle


def _trim_json(*args: str) -> dict:
    done = subprocess.run([sys.executable, "-m", "ae2ctl", "trim", *args, "--json"], capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout)


def trims() -> None:
    print("| V m/s | Table 2.5 alpha / de / throttle | model (rho 1.225, g 9.81) | JSBSim trim (rho 1.225) |")
    print("|---|---|---|---|")
    for speed, (alpha, de, throttle) in TABLE_2_5.items():
        cells = []
        for extra in ((), ("--engine", "jsbsim", "--density-kgpm3", "1.225")):
            t = _trim_json("--airspeed-mps", f"{speed:g}", *extra)
            cells.append(f"{t['alpha_deg']:.3f} / {t['elevator_deg']:.3f} / {t['throttle']:.3f}")
        print(f"| {speed:g} | {alpha:.2f} / {de:.2f} / {throttle:g} | {cells[0]} | {cells[1]} |")
    print("\nTable 2.5 prints 0.36 for the throttle at 25 m/s; 0.548 is the DATASHEET's reading.")


def _mode_name(eigenvalue: complex, vector: np.ndarray) -> str:
    """The classical name of a mode from where its eigenvector lives (u, w, q, theta or v, p, r, phi) and its kind."""
    longitudinal = float(np.sum(np.abs(vector[[0, 2, 4, 7]]) ** 2)) > float(np.sum(np.abs(vector[[1, 3, 5, 6]]) ** 2))
    oscillatory = abs(eigenvalue.imag) > 1e-9
    if longitudinal:
        return ("short period" if abs(eigenvalue) > 2.0 else "phugoid") if oscillatory else "longitudinal, real"
    if oscillatory:
        return "Dutch roll"
    return "roll" if abs(eigenvalue) > 1.0 else "spiral"


def flight_modes() -> None:
    model = model_for(Fdm("ae2"))
    print("\nFlight modes of the model's rigid body about its level trim (rho 1.225, g 9.81; inputs held):\n")
    print("| V m/s | mode | eigenvalue 1/s | natural frequency rad/s | damping ratio | time constant (negative: divergent) or period s |")
    print("|---|---|---|---|---|---|")
    for speed in TABLE_2_5:
        trim = trim_model(model, speed)
        plant = ModelPlant(model, 1.0 / 120.0, ideal_servos=True)
        x0 = np.array([speed * math.cos(trim.alpha), 0.0, speed * math.sin(trim.alpha), 0.0, 0.0, 0.0, 0.0,
                       trim.theta, 0.0, 0.0, 0.0, 100.0, trim.elevator, 0.0, 0.0, trim.throttle * model.max_thrust_N])
        inputs = Inputs(throttle=trim.throttle, elevator=trim.elevator)
        A = np.zeros((8, 8))
        for j in range(8):
            step = np.zeros(16)
            step[j] = 1e-5
            A[:, j] = (plant.derivative(x0 + step, inputs)[:8] - plant.derivative(x0 - step, inputs)[:8]) / 2e-5
        values, vectors = np.linalg.eig(A)
        rows = []
        for k, value in enumerate(values):
            if value.imag < -1e-9 or abs(value) < 1e-6:  # one of each conjugate pair; the heading's zero is not a mode
                continue
            scale = np.abs(vectors[:, k]) / np.array([speed, speed, speed, 1, 1, 1, 1, 1])
            rows.append((_mode_name(value, scale), value))
        for name, value in sorted(rows, key=lambda row: -abs(row[1])):
            wn = abs(value)
            if abs(value.imag) > 1e-9:
                cells = f"{value.real:.3f} +- {value.imag:.3f}j | {wn:.3f} | {-value.real / wn:.3f} | {2 * math.pi / value.imag:.2f}"
            else:
                cells = f"{value.real:.3f} | | | {-1.0 / value.real:.2f}"
            print(f"| {speed:g} | {name} | {cells} |")


def maneuvers() -> None:
    for loop in ("ndi", "indi"):
        print(f"\n3-2-1-1s of 5 deg from the trim at 20 m/s, rate loop `{loop}`:\n")
        print("| axis | ok | worst settling into 0.5 deg | worst error after 3 s | airspeed from trim | held axes |")
        print("|---|---|---|---|---|---|")
        for axis in ("pitch", "heading", "bank"):
            run = ae2ctl.fly_maneuver(axis, airspeed_mps=20.0, inner_loop=loop)
            tr = run.tracking
            held = ", ".join(f"{k.split('_')[0]} {v:.3f} deg" for k, v in tr["held_axes"].items())
            print(f"| {axis} | {'yes' if run.success else 'no'} | {tr['worst_settling_time_s']:.2f} s | "
                  f"{tr['worst_error_after_3s_deg']:.3f} deg | {tr['airspeed_max_abs_deviation_mps']:.3f} m/s | "
                  f"{held} |")


def zero_dynamics() -> None:
    done = subprocess.run([sys.executable, "-m", "ae2ctl", "zero-dynamics"], capture_output=True, text=True,
                          check=True)
    print("\nZero dynamics (`ae2ctl zero-dynamics`):\n")
    print("```text")
    print(done.stdout.rstrip())
    print("```")


def main() -> None:
    trims()
    flight_modes()
    maneuvers()
    zero_dynamics()


if __name__ == "__main__":
    main()
