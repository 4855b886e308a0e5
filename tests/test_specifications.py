"""Specification tests: each checks the code against an independent statement of what it must do
(the DATASHEET's equations written out here, the rigid-body equations solved by numpy, JSBSim's own
accelerations, the kinematic equations), never against the implementation's own earlier output.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from ae2ctl.airframe.data import load_aircraft_data
from ae2ctl.airframe.polynomials import REQUIRED_COEFFICIENTS
from ae2ctl.control.hold import HoldInputs
from ae2ctl.control.ndi import NdiController, NdiGains
from ae2ctl.core.types import InitialState, Inputs, Setpoint, State
from ae2ctl.estimation.truth import FullStatePassThrough
from ae2ctl.guidance.landing_laws import LandingGuidance
from ae2ctl.guidance.path import plan_landing
from ae2ctl.scenarios.landing import LandingCriteria
from ae2ctl.sensors.truth import PerfectStateSensor
from ae2ctl.sim.fdm import Fdm
from ae2ctl.sim.loop import simulate

pytestmark = [pytest.mark.jsbsim]

REFERENCE_TABLE = Path(__file__).parent / "data" / "table_2_4_coefficients.csv"  # copied from shared/ae2


def _reference() -> dict[str, float]:
    with REFERENCE_TABLE.open() as handle:
        return {row["name"]: float(row["value"]) for row in csv.DictReader(handle)}


# --- aerodynamics: the data file and the polynomials against DATASHEET section 2 -------------------

def test_data_file_coefficients_are_table_2_4(root):
    data = load_aircraft_data(root / "aircraft" / "ae2" / "ae2.toml", REQUIRED_COEFFICIENTS)
    reference = _reference()
    assert len(reference) == 85
    differ = {k: (v, data.coefficients.get(k)) for k, v in reference.items() if data.coefficients.get(k) != v}
    assert not differ, f"ae2.toml differs from Table 2.4 (name: table, data file): {differ}"


def _datasheet_coefficients(k: dict[str, float], alpha_deg, beta_body_deg, de, da, dr, pb, qb, rb):
    """DATASHEET section 2, written out term by term (beta terms at the tunnel's beta = -beta)."""
    a, b = alpha_deg, -beta_body_deg
    a10 = max(0.0, a - 10.0)
    CZ = k["CZ0"] + k["z10"] * a + k["z11"] * a10**2 + k["z12"] * a10**3 + k["z20"] * b + k["z30"] * de \
        + (k["z40"] + k["z41"] * a) * qb
    CX = k["CX0"] + k["x10"] * a + k["x11"] * a**2 + k["x12"] * a10**2 + k["x13"] * a10**3 + k["x14"] * a10**4 \
        + (k["x20"] + k["x21"] * a + k["x22"] * a10**2) * de + (k["x30"] + k["x31"] * a) * qb
    Cm = k["Cm0"] + (k["m10"] + k["m11"] * a + k["m12"] * a**2 + k["m13"] * a**3 + k["m14"] * a**4) * a \
        + (k["m20"] + k["m21"] * b + k["m22"] * a * b) * b + (k["m30"] + k["m31"] * a + k["m32"] * a**2) * de \
        + (k["m40"] + k["m41"] * a + k["m42"] * a**2) * qb
    CY = (k["y10"] + k["y11"] * a + k["y12"] * a**2 + k["y13"] * a10**2 + k["y14"] * a10**3) * b \
        + (k["y20"] + k["y21"] * a + k["y22"] * a**2 + k["y23"] * a**3 + k["y24"] * a10**2 + k["y25"] * a10**3
           + k["y26"] * a10**4) * dr \
        + (k["y30"] + k["y31"] * a10**2 + k["y32"] * a10**3) * da + (k["y40"] + k["y41"] * a) * pb \
        + (k["y50"] + k["y51"] * a) * rb
    Cl = (k["l10"] + k["l11"] * a + k["l12"] * a**2 + k["l13"] * a10**2 + k["l14"] * a10**3) * b \
        + (k["l20"] + k["l21"] * a + k["l22"] * a**2 + k["l23"] * a**3 + k["l24"] * a10**2 + k["l25"] * a10**3
           + k["l26"] * a10**4) * da \
        + (k["l30"] + k["l31"] * a + k["l32"] * a**2) * pb + (k["l40"] + k["l41"] * a + k["l42"] * a**2) * rb
    Cn = (k["n10"] + k["n11"] * a + k["n12"] * a**2 + k["n13"] * a10**2) * b \
        + (k["n20"] + k["n21"] * a10**2 + k["n22"] * a10**3) * dr \
        + (k["n30"] + k["n31"] * a + k["n32"] * a**2) * pb + (k["n40"] + k["n41"] * a + k["n42"] * a**2) * rb
    return CX, CY, CZ, Cl, Cm, Cn


def test_model_forces_and_moments_are_the_datasheet_polynomials(model):
    k = _reference()
    rng = np.random.default_rng(7)
    S, b, c = 0.5616, 2.0, 0.3  # DATASHEET section 1
    worst = 0.0
    for _ in range(300):
        V, alpha, beta = rng.uniform(12, 28), math.radians(rng.uniform(-6, 22)), math.radians(rng.uniform(-10, 10))
        p, q, r = rng.uniform(-1.5, 1.5, 3)
        de, da, dr = np.radians(rng.uniform(-15, 15, 3))
        aero = model.aero(V, alpha, beta, p, q, r, de, da, dr, 1.225)
        CX, CY, CZ, Cl, Cm, Cn = _datasheet_coefficients(
            k, math.degrees(alpha), math.degrees(beta), math.degrees(de), math.degrees(da), math.degrees(dr),
            b * p / (2 * V), c * q / (2 * V), b * r / (2 * V))
        qS = 0.5 * 1.225 * V * V * S
        expected = (-qS * CX, qS * CY, -qS * CZ, qS * b * Cl, qS * c * Cm, qS * b * Cn)  # X = -qS CX, Z = -qS CZ
        got = (aero.X, aero.Y, aero.Z, aero.L, aero.M, aero.N)
        for e, g in zip(expected, got):
            worst = max(worst, abs(g - e) / (abs(e) + 1e-3))
    assert worst < 1e-9, worst


# --- rigid body: the inertia constants c1..c9 and the inversion ------------------------------------

def test_inertia_constants_solve_the_rigid_body(model):
    """c1..c9 reproduce omega_dot = J^-1 (M - omega x J omega), J with -Ixz off the diagonal (Ixz = int x z dm)."""
    i = model.inertia
    J = np.array([[i.Ixx, 0.0, -i.Ixz], [0.0, i.Iyy, 0.0], [-i.Ixz, 0.0, i.Izz]])
    c = i.c
    rng = np.random.default_rng(3)
    for _ in range(50):
        w = rng.uniform(-3, 3, 3)
        M = rng.uniform(-2, 2, 3)
        expected = np.linalg.solve(J, M - np.cross(w, J @ w))
        p, q, r = w
        L, Mm, N = M
        got = ((c[1] * r + c[2] * p) * q + c[3] * L + c[4] * N,
               c[5] * p * r - c[6] * (p * p - r * r) + c[7] * Mm,
               (c[8] * p - c[2] * r) * q + c[4] * L + c[9] * N)
        assert np.allclose(got, expected, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("p, q, r, dp", [(0.5, 0.1, -2.5, 0.4), (-0.4, 0.2, 2.2, 0.3), (1.5, -0.2, 0.3, -1.5),
                                         (2.5, 0.0, 0.0, -2.5)])
def test_the_inversion_gives_the_angular_accelerations_jsbsim_computes(model, p, q, r, dp):
    """Surfaces from the inner loop, put on JSBSim's airplane at the same state, give the demanded p, q, r dots.

    Large p and r make the gyroscopic and Ixz terms count: flipping c6's sign moves q_dot by
    2 c6 (p^2 - r^2), 7e-3..2e-2 rad/s^2 here, against a 2e-3 tolerance (JSBSim's Earth-rate terms).
    """
    fdm = Fdm()
    start = InitialState(x=0.0, h=200.0, Vt=20.0, alpha=math.radians(4), beta=math.radians(2), theta=0.07, phi=0.3,
                         p=p, q=q, r=r)
    s = fdm.initialize(start, Inputs(0.4))
    controller = NdiController(model, fdm.dt_s, NdiGains(k_rate_integral=0.0))  # (3.24) as printed
    controller.reset(s, 0.4)
    aero = model.aero(s.Vt, s.alpha, s.beta, s.p, s.q, s.r, s.elevator, s.aileron, s.rudder, s.rho)
    wanted = (p + dp, q - 0.3, r + 0.2)
    demand, failed = controller.inner_loop(s, aero, *wanted, 0.4 * model.max_thrust_N)
    assert not failed
    limits = (model.limits.elevator_rad, model.limits.aileron_rad, model.limits.rudder_rad)
    assert all(lo < d < hi for d, (lo, hi) in zip(demand, limits))  # unclipped, so JSBSim gets these exactly
    s = fdm.initialize(start, Inputs(0.4, *demand))  # the deflections themselves (rad)
    assert (s.elevator, s.aileron, s.rudder) == pytest.approx(demand, abs=1e-12)
    k = NdiGains()
    designed = (-k.k_p * (s.p - wanted[0]), -k.k_q * (s.q - wanted[1]), -k.k_r * (s.r - wanted[2]))
    jsbsim = tuple(fdm[f"accelerations/{a}dot-rad_sec2"] for a in "pqr")
    assert jsbsim == pytest.approx(designed, abs=2e-3)


# --- outer loop: kinematics and the heading-rate limit ---------------------------------------------

def _euler_rates(s: State, p: float, q: float, r: float) -> tuple[float, float, float]:
    """phi, theta, psi dots from body rates (the kinematic equations 2.7-2.9)."""
    sphi, cphi, ttheta, ctheta = math.sin(s.phi), math.cos(s.phi), math.tan(s.theta), math.cos(s.theta)
    return (p + (q * sphi + r * cphi) * ttheta, q * cphi - r * sphi, (q * sphi + r * cphi) / ctheta)


def test_outer_loop_rates_give_the_designed_euler_rates(model):
    """With the commanded p, q, r (and the measured q, r in the cross terms), each Euler angle closes at k = 2/s."""
    rng = np.random.default_rng(11)
    g = NdiGains()
    controller = NdiController(model, 1 / 120)
    for _ in range(100):
        s = State(phi=rng.uniform(-0.6, 0.6), theta=rng.uniform(-0.3, 0.3), psi=rng.uniform(-1, 1),
                  q=rng.uniform(-0.5, 0.5), r=rng.uniform(-0.5, 0.5))
        sp = Setpoint(phi=s.phi + rng.uniform(-0.1, 0.1), theta=s.theta + rng.uniform(-0.1, 0.1),
                      psi=s.psi + rng.uniform(-0.05, 0.05), phi_dot=0.02, theta_dot=-0.01, psi_dot=0.03)
        p_cmd, q_cmd, _ = controller.outer_loop(s, sp)
        phi_dot, _, _ = _euler_rates(s, p_cmd, s.q, s.r)
        _, theta_dot, _ = _euler_rates(s, s.p, q_cmd, s.r)
        _, _, r_cmd = controller.outer_loop(s, sp)
        _, _, psi_dot = _euler_rates(s, s.p, s.q, r_cmd)
        assert phi_dot == pytest.approx(sp.phi_dot - g.k_phi * (s.phi - sp.phi), abs=1e-12)
        assert theta_dot == pytest.approx(sp.theta_dot - g.k_theta * (s.theta - sp.theta), abs=1e-12)
        assert psi_dot == pytest.approx(sp.psi_dot - g.k_psi * (s.psi - sp.psi), abs=1e-12)


@pytest.mark.parametrize("error_deg", [90.0, -90.0, 170.0])
def test_a_large_heading_error_asks_for_at_most_15_deg_per_s(model, error_deg):
    controller = NdiController(model, 1 / 120)
    s = State(phi=0.2, theta=0.05, q=0.01, r=0.02)
    _, _, r_cmd = controller.outer_loop(s, Setpoint(psi=math.radians(error_deg), theta=0.05, phi=0.2))
    _, _, psi_dot = _euler_rates(s, 0.0, s.q, r_cmd)
    assert psi_dot == pytest.approx(math.copysign(math.radians(15.0), error_deg), abs=1e-12)


# --- guidance: (4.19) without the surfaces' side force ---------------------------------------------

def test_the_bank_command_does_not_feed_back_the_surfaces_side_force(model):
    path = plan_landing(-2000.0, 0.0, 100.0, 4.0, 60.0, 100.0, 0.3, 16.0)
    phis = []
    for da, dr in ((0.0, 0.0), (0.2, 0.0), (0.0, 0.2), (-0.2, -0.2)):
        guidance = LandingGuidance(path, model, 20.0, 16.0, 1 / 120)
        s = State(x=-1500.0, h=100.0, u=19.9, v=1.0, w=1.1, p=0.1, r=0.05, theta=0.05, phi=0.1, Vt=20.0,
                  alpha=0.055, beta=0.05, aileron=da, rudder=dr, rho=1.225)
        phis.append(guidance.setpoint(s).phi)
    assert max(phis) - min(phis) == 0.0
    full = model.aero(20.0, 0.055, 0.05, 0.1, 0.0, 0.05, 0.0, 0.2, 0.2, 1.225)
    assert abs(full.Y - full.Y0) > 0.1  # the surfaces do make side force: it is left out on purpose


# --- the loop and the criteria: structure strikes ---------------------------------------------------

def test_a_wing_tip_strike_ends_the_run_as_a_failure(fdm):
    """Banked 40 deg at 0.5 m, sinking: the left wing tip (1 m out) reaches the runway before the wheels."""
    start = InitialState(x=0.0, h=0.75, Vt=15.0, alpha=0.1, phi=math.radians(-40.0), theta=0.0)
    fdm.initialize(start, Inputs(0.0))
    result = simulate(fdm, PerfectStateSensor(), FullStatePassThrough(), None, HoldInputs(Inputs(0.0)), 5.0,
                      landing=True)
    assert not result.success
    assert any("structure contact (LEFT_WING_TIP)" in reason for reason in result.failure_reasons), \
        result.failure_reasons


def test_a_structure_contact_at_touchdown_fails_the_criteria():
    perfect = State(x=100.0, y=0.0, h_dot=-0.3, theta=math.radians(5.0), phi=0.0)
    criteria = LandingCriteria()
    assert criteria.failures(perfect, 100.0, ()) == []
    assert criteria.failures(perfect, 100.0, ("TAIL",)) == ["structure contact at touchdown: TAIL"]


def test_the_below_10_deg_polynomials_are_the_full_ones_bit_for_bit(model):
    from ae2ctl.airframe.polynomials import compile_coefficients
    full = compile_coefficients(dict(model.data.coefficients))
    low = compile_coefficients(dict(model.data.coefficients), below_10_deg=True)
    rng = np.random.default_rng(2)
    for _ in range(500):
        a = rng.uniform(-6.0, 10.0)
        args = (a, 0.0, *rng.uniform(-10, 10, 4), *rng.uniform(-0.1, 0.1, 3))
        assert full(*args) == low(*args)


@pytest.mark.parametrize("wind_xy", [(-4.0, 3.0), (3.0, -2.0), (-5.0, 0.0)])
def test_the_heavier_airplanes_heading_flies_the_track_its_cross_track_law_asks_in_any_wind(model, wind_xy):
    """Off the centre line (so the track wanted is not the runway's) in a wind with an along-runway part: the heading
    commanded, flown at the air speed along the nose, plus the wind, makes good the track of the cross-track law
    sin(track) = (dy/dx x' - k_y (y - y_cmd)) / V."""
    from ae2ctl.core.types import State
    from ae2ctl.guidance.landing_laws import LandingGains, LandingGuidance
    from ae2ctl.guidance.path import plan_landing
    gains = LandingGains(laws="heavy", bank_rate_filter_tau_s=0.5)  # the heavier airplane's laws
    path = plan_landing(-2000.0, 40.0, 100.0, 4.0, 60.0, 100.0, 0.3, 16.0)
    guidance = LandingGuidance(path, model, 20.0, 16.0, 1 / 120, gains)
    wx, wy = wind_xy
    u_air, theta = 19.9, 0.05
    air_speed = u_air * math.cos(theta)
    s = State(x=-1500.0, y=25.0, h=100.0, u=u_air + wx, v=wy, w=0.0, theta=theta, psi=0.0, Vt=u_air, u_air=u_air,
              rho=1.225, x_dot=air_speed + wx, y_dot=wy, wind_x=wx, wind_y=wy)
    sp = guidance.setpoint(s)
    y_cmd, dy_dx, *_ = path.at(s.x)
    track = math.asin((dy_dx * s.x_dot - gains.k_y * (s.y - y_cmd)) / math.hypot(s.x_dot, s.y_dot))
    assert abs(track) > 0.01
    made_good = math.atan2(air_speed * math.sin(sp.psi) + wy, air_speed * math.cos(sp.psi) + wx)
    assert made_good == pytest.approx(track, abs=1e-9)


def test_the_guidance_laws_are_chosen_by_name_not_by_a_time_constant(model):
    """LandingGains.laws picks the heavier airplane's laws; their filter's time constant alone does not, and a name
    that is neither is refused."""
    from ae2ctl.core.errors import UserError
    from ae2ctl.core.types import State
    from ae2ctl.guidance.landing_laws import LandingGains, LandingGuidance
    from ae2ctl.guidance.path import plan_landing
    path = plan_landing(-2000.0, 40.0, 100.0, 4.0, 60.0, 100.0, 0.3, 16.0)
    s = State(x=-1500.0, y=25.0, h=100.0, u=19.9, v=1.0, w=1.0, theta=0.05, psi=0.1, r=0.05, Vt=19.9, u_air=19.9,
              rho=1.225, x_dot=19.8, y_dot=1.0, wind_x=-3.0, wind_y=2.0)

    def heading(**gains):
        return LandingGuidance(path, model, 20.0, 16.0, 1 / 120, LandingGains(**gains)).setpoint(s).psi

    assert heading(bank_rate_filter_tau_s=0.5) == heading()
    assert heading(laws="heavy") != heading()
    with pytest.raises(UserError, match="guidance laws 'light'"):
        heading(laws="light")


@pytest.mark.parametrize("wind_x", [-6.0, 2.0])
def test_the_flare_and_the_decrab_are_timed_with_the_ground_speed_a_headwind_or_tailwind_gives(model, wind_x):
    """With an along-runway wind (MIL-F-8785C's log profile from the airplane's height down to its wheels), the
    flare is solved for the touchdown ground speed V_td + wind at the wheels, and the decrab starts 0.8 s of that
    ground speed before the touchdown point."""
    from ae2ctl.core.types import State
    from ae2ctl.guidance.landing_laws import LandingGains, LandingGuidance
    from ae2ctl.guidance.path import plan_landing, solve_flare
    V_td = 16.0
    path = plan_landing(-2000.0, 0.0, 100.0, 4.0, 60.0, 100.0, 0.3, V_td)
    gains = LandingGains()
    guidance = LandingGuidance(path, model, 20.0, V_td, 1 / 120, gains, 9.81, 0.25, touchdown_airspeed_mps=V_td)
    h = 30.0
    s = State(x=-500.0, h=h, u=19.9 + wind_x, Vt=19.9, u_air=19.9, rho=1.225, x_dot=19.9 + wind_x, wind_x=wind_x)
    for _ in range(int(60.0 * 120)):  # a minute at one point: the wind's 2 s low-pass has settled
        guidance.setpoint(s)
    at_wheels = wind_x * math.log(1.0 / 0.046) / math.log(h / 0.046)  # the profile is held below 1 m (0.25 m here)
    ground_speed = V_td + at_wheels
    assert guidance.flare_ground_speed_mps == pytest.approx(ground_speed, rel=1e-6)
    expected = solve_flare(path.gamma, path.x_aim, path.x_td, path.sink_mps, ground_speed)
    assert guidance.path.flare.xf == pytest.approx(expected.xf, rel=1e-6)
    assert guidance._decrab_x() == pytest.approx(path.x_td - gains.decrab_time_s * ground_speed, rel=1e-9)  # noqa: SLF001
