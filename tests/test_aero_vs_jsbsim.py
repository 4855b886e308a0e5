"""JSBSim's aerodynamics (generated XML) against the Python polynomial model, over the whole envelope."""

from __future__ import annotations

import math

import numpy as np

from ae2ctl.core.types import InitialState, Inputs
import pytest

pytestmark = [pytest.mark.jsbsim]

N_STATES = 500


def sample_states(rng: np.random.Generator, n: int, model):
    lim = model.limits
    return {
        "Vt": rng.uniform(12.0, 28.0, n),
        "alpha": np.radians(rng.uniform(-6.0, 22.0, n)),
        "beta": np.radians(rng.uniform(-10.0, 10.0, n)),
        "p": np.radians(rng.uniform(-90.0, 90.0, n)),
        "q": np.radians(rng.uniform(-60.0, 60.0, n)),
        "r": np.radians(rng.uniform(-60.0, 60.0, n)),
        "de": rng.uniform(*lim.elevator_rad, n),
        "da": rng.uniform(*lim.aileron_rad, n),
        "dr": rng.uniform(*lim.rudder_rad, n),
    }


@pytest.mark.slow
def test_jsbsim_aero_matches_python_model(fdm, model):
    rng = np.random.default_rng(20261213)
    s = sample_states(rng, N_STATES, model)
    jsb = np.empty((N_STATES, 6))
    seen = {k: np.empty(N_STATES) for k in ("Vt", "alpha", "beta", "p", "q", "r", "de", "da", "dr", "rho")}
    for i in range(N_STATES):
        ic = InitialState(x=0.0, h=200.0, Vt=s["Vt"][i], alpha=s["alpha"][i], beta=s["beta"][i],
                          theta=s["alpha"][i], p=s["p"][i], q=s["q"][i], r=s["r"][i])
        inputs = Inputs(0.0, s["de"][i], s["da"][i], s["dr"][i])
        fdm.initialize(ic, inputs)
        jsb[i] = fdm.aero_forces_moments()
        # the model is evaluated at JSBSim's own air-relative state
        seen["Vt"][i] = fdm["velocities/vt-fps"] * 0.3048
        seen["alpha"][i], seen["beta"][i] = fdm["aero/alpha-rad"], fdm["aero/beta-rad"]
        seen["p"][i], seen["q"][i], seen["r"][i] = (fdm["velocities/p-aero-rad_sec"], fdm["velocities/q-aero-rad_sec"],
                                                    fdm["velocities/r-aero-rad_sec"])
        seen["de"][i], seen["da"][i], seen["dr"][i] = (math.radians(fdm[f"fcs/{n}-pos-deg"])
                                                       for n in ("elevator", "aileron", "rudder"))
        seen["rho"][i] = fdm["aero/qbar-psf"] * 47.88025898033584 / (0.5 * seen["Vt"][i] ** 2)
    # the sample covers the envelope it claims
    assert np.degrees(seen["alpha"]).min() < -5.5 and np.degrees(seen["alpha"]).max() > 21.5
    assert np.degrees(np.abs(seen["beta"])).max() > 9.5
    aero = model.aero(seen["Vt"], seen["alpha"], seen["beta"], seen["p"], seen["q"], seen["r"],
                      seen["de"], seen["da"], seen["dr"], seen["rho"])
    ours = np.column_stack([aero.X, aero.Y, aero.Z, aero.L, aero.M, aero.N])
    scale = np.abs(jsb).max(axis=0)
    worst = (np.abs(ours - jsb).max(axis=0) / scale)
    table = "\n".join(f"  {name}: largest |JSBSim - model| = {w:.2e} of max |{name}| = {sc:.3g}"
                      for name, w, sc in zip(("X_N", "Y_N", "Z_N", "L_Nm", "M_Nm", "N_Nm"), worst, scale))
    print("\n" + table)
    assert (worst < 1e-6).all(), "JSBSim and the model disagree:\n" + table
