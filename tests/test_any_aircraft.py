"""Any JSBSim aircraft (issue 11): found by name or folder, flown through its own FCS with an on-board model
identified from JSBSim, landed with guidance scaled to its speeds; every other stock aircraft swept."""

from __future__ import annotations

import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from ae2ctl.airframe.catalog import find_aircraft, jsbsim_package_root, package_aircraft
from ae2ctl.airframe.identified import IdentifiedAircraft, _increasing
from ae2ctl.analysis.identify import MAX_RELATIVE_RESIDUAL, cache_path
from ae2ctl.analysis.trim import trim_jsbsim
from ae2ctl.airframe.model import AircraftModel, aero_at, in_ground_effect
from ae2ctl.analysis.identify import model_for
from ae2ctl.cli.main import main
from ae2ctl.core.errors import UserError
from ae2ctl.core.types import Aero, State
from ae2ctl.environment.wind import WindConfig
from ae2ctl.scenarios.landing import prepare, run_landing
from ae2ctl.scenarios.maneuver import run_maneuver
from ae2ctl.scenarios.profile import AircraftProfile, profile_for
from ae2ctl.sim.fdm import Fdm

from test_cli_errors import _error  # one line on stderr, exit 2

pytestmark = [pytest.mark.dask, pytest.mark.jsbsim, pytest.mark.subprocess]

FT = 0.3048


@pytest.fixture(scope="module")
def c172p():
    fdm = Fdm("c172p")
    return fdm, model_for(fdm)


@pytest.fixture(scope="module")
def j3cub():
    fdm = Fdm("J3Cub")
    return fdm, model_for(fdm)


# finding an aircraft ------------------------------------------------------------------------------

def test_an_aircraft_is_found_in_the_project_then_in_the_jsbsim_package():
    assert find_aircraft("ae2").where == "project" and find_aircraft("ae2").data_file is not None
    c172 = find_aircraft("c172p")
    assert c172.where == "jsbsim" and c172.data_file is None
    assert c172.xml_path == jsbsim_package_root() / "aircraft" / "c172p" / "c172p.xml"
    assert "c172p" in package_aircraft() and "J3Cub" in package_aircraft()


def test_an_unknown_aircraft_lists_what_exists(capsys, tmp_path):
    line = _error(capsys, "land", "--aircraft", "c173", "--out", str(tmp_path / "o"))
    assert "unknown aircraft 'c173'" in line and "(ae2)" in line and "c172p" in line and "J3Cub" in line
    assert not (tmp_path / "o").exists()


def test_a_users_folder_is_an_aircraft(tmp_path):
    folder = tmp_path / "mycub"
    shutil.copytree(jsbsim_package_root() / "aircraft" / "J3Cub", folder)
    (folder / "J3Cub.xml").rename(folder / "mycub.xml")
    source = find_aircraft(str(folder))
    assert source.name == "mycub" and source.where == "user"
    fdm = Fdm(str(folder))
    assert fdm.standard_controls and fdm.engines == 1


def test_a_folder_without_its_xml_says_what_jsbsim_wants(tmp_path):
    (tmp_path / "plane").mkdir()
    with pytest.raises(UserError, match="holds no plane.xml"):
        find_aircraft(str(tmp_path / "plane"))


# bad aircraft: one line, exit 2, before the flight -------------------------------------------------

def test_an_aircraft_without_an_engine_is_refused(capsys, tmp_path):
    line = _error(capsys, "land", "--aircraft", "SGS", "--out", str(tmp_path / "o"))
    assert "'SGS' has no engine" in line and not (tmp_path / "o").exists()


def test_an_aircraft_without_wheels_is_refused(capsys, tmp_path):
    line = _error(capsys, "land", "--aircraft", "J246", "--out", str(tmp_path / "o"))
    assert "'J246' has no landing gear" in line


def test_an_xml_jsbsim_cannot_load_is_refused(capsys, tmp_path):
    folder = tmp_path / "broken"
    folder.mkdir()
    (folder / "broken.xml").write_text("<fdm_config name='broken'><metrics></fdm_config>")
    line = _error(capsys, "land", "--aircraft", str(folder), "--out", str(tmp_path / "o"))
    assert "JSBSim could not load aircraft" in line and "broken.xml" in line


def test_an_aircraft_whose_fcs_cannot_be_inverted_is_refused(capsys, tmp_path):
    line = _error(capsys, "land", "--aircraft", "f16", "--out", str(tmp_path / "o"))
    assert "'f16'" in line and "not monotonic" in line


def test_a_jsbsim_abort_while_identifying_is_a_one_line_error(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("AE2CTL_CACHE", str(tmp_path / "cache"))
    line = _error(capsys, "land", "--aircraft", "fokker50", "--out", str(tmp_path / "o"))
    assert "'fokker50': JSBSim ended the process" in line and "does not exist" in line


@pytest.mark.slow
def test_an_aircraft_that_does_not_trim_is_refused(capsys, tmp_path):
    line = _error(capsys, "land", "--aircraft", "c182", "--out", str(tmp_path / "o"))
    assert "'c182' does not trim" in line


def test_an_airspeed_below_the_aircrafts_range_is_refused(capsys, tmp_path, c172p):
    lo, hi = profile_for(c172p[1]).ranges["airspeed_mps"]
    line = _error(capsys, "land", "--aircraft", "c172p", "--airspeed-mps", "20", "--out", str(tmp_path / "o"))
    assert line == f"ae2ctl: error: --airspeed-mps 20: expected {lo:g}..{hi:g}"


# the airplane's own controls ----------------------------------------------------------------------

def test_a_stock_aircraft_takes_jsbsims_standard_commands_with_its_engine_running(c172p):
    fdm, model = c172p
    from ae2ctl.analysis.trim import trim_jsbsim
    from ae2ctl.scenarios.common import initial_from_trim, inputs_from_trim

    trim = trim_jsbsim(fdm, 35.0, 300.0)
    inputs = inputs_from_trim(trim)
    fdm.initialize(initial_from_trim(trim), inputs)
    assert fdm["propulsion/engine/set-running"] == 1.0 and fdm["propulsion/engine/engine-rpm"] > 1000.0
    assert fdm["fcs/elevator-cmd-norm"] == pytest.approx(model.command_of(0, trim.elevator))
    assert fdm["fcs/elevator-pos-rad"] == pytest.approx(trim.elevator, abs=1e-9)  # the command of the trim's deflection
    inputs.elevator = model.data["surface_maps_rad"]["elevator"][3]  # the deflection of the command 0.5
    fdm.set_inputs(inputs)
    assert fdm["fcs/elevator-cmd-norm"] == pytest.approx(0.5)
    fdm.step()
    assert fdm["fcs/elevator-pos-rad"] == pytest.approx(model.data["surface_maps_rad"]["elevator"][3], abs=1e-9)


def test_the_command_of_a_deflection_inverts_the_aircrafts_own_map(c172p):
    model = c172p[1]
    for i, surface in enumerate(("elevator", "aileron", "rudder")):
        for cmd, deflection in zip(model.data["command_points"], model.data["surface_maps_rad"][surface]):
            assert model.command_of(i, deflection) == pytest.approx(cmd, abs=1e-12)
    lo, hi = model.limits.elevator_rad
    assert model.command_of(0, lo - 1.0) in (-1.0, 1.0) and model.command_of(0, hi + 1.0) in (-1.0, 1.0)


def test_a_surface_at_its_stop_before_the_commands_end_maps_to_the_smallest_command():
    values, commands = _increasing((-0.12, -0.12, 0.0, 0.12, 0.12), (-1.0, -0.5, 0.0, 0.5, 1.0))
    assert values == (-0.12, 0.0, 0.12) and commands == (-0.5, 0.0, 0.5)
    values, commands = _increasing((0.3, 0.1, 0.0, -0.1, -0.3), (-1.0, -0.5, 0.0, 0.5, 1.0))
    assert values == (-0.3, -0.1, 0.0, 0.1, 0.3) and commands == (1.0, 0.5, 0.0, -0.5, -1.0)


# the on-board model identified from JSBSim ---------------------------------------------------------

def test_the_identified_model_is_an_aircraft_model(c172p):
    assert isinstance(c172p[1], AircraftModel) and isinstance(c172p[1], IdentifiedAircraft)


def test_the_identified_moments_match_jsbsims_at_states_it_was_not_fitted_on(c172p):
    """Held-out states (another seed), with the propeller at three speeds: the model's forces and moments against
    JSBSim's, each within 10 % of JSBSim's spread over those states (RMS)."""
    fdm, model = c172p
    ex = fdm.exec
    rng = np.random.default_rng(7)
    errors = {"X": [], "Y": [], "Z": [], "L": [], "M": [], "N": []}
    spread = {key: [] for key in errors}
    fdm.start_engines()
    for throttle in (0.1, 0.5, 0.9):
        ex["fcs/throttle-cmd-norm[0]"] = throttle
        ex["ic/vt-fps"], ex["ic/alpha-rad"], ex["ic/h-agl-ft"] = 35.0 / FT, 0.05, 1000.0 / FT
        ex.run_ic()
        ex.get_propulsion().get_steady_state()
        for _ in range(60):
            V, a, b = rng.uniform(30.0, 50.0), rng.uniform(-0.05, 0.2), rng.uniform(-0.1, 0.1)
            p, q, r = rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3)
            cmds = rng.uniform(-1.0, 1.0, 3)
            ex["ic/vt-fps"], ex["ic/alpha-rad"], ex["ic/beta-rad"], ex["ic/theta-rad"] = V / FT, a, b, a
            ex["ic/p-rad_sec"], ex["ic/q-rad_sec"], ex["ic/r-rad_sec"] = p, q, r
            for name, c in zip(("elevator", "aileron", "rudder"), cmds):
                ex[f"fcs/{name}-cmd-norm"] = c
            ex.run_ic()
            rho = ex["atmosphere/rho-slugs_ft3"] * 515.378818
            aero = model.aero(ex["velocities/vt-fps"] * FT, ex["aero/alpha-rad"], ex["aero/beta-rad"], p, q, r,
                              ex["fcs/elevator-pos-rad"], ex["fcs/left-aileron-pos-rad"], ex["fcs/rudder-pos-rad"],
                              rho, ex["forces/fbx-prop-lbs"] * 4.4482216152605)
            for key, prop, mine in (("L", "l", aero.L), ("M", "m", aero.M), ("N", "n", aero.N)):
                jsbsim_value = ex[f"moments/{prop}-aero-lbsft"] * 1.3558179483314
                errors[key].append(mine - jsbsim_value)
                spread[key].append(jsbsim_value)
            for key, prop, mine in (("X", "x", aero.X), ("Y", "y", aero.Y), ("Z", "z", aero.Z)):
                jsbsim_value = ex[f"forces/fb{prop}-aero-lbs"] * 4.4482216152605
                errors[key].append(mine - jsbsim_value)
                spread[key].append(jsbsim_value)
    for key in errors:
        relative = float(np.sqrt(np.mean(np.square(errors[key])))) / float(np.std(spread[key]))
        # the axial force is the loosest fit (JSBSim's c172p drag has |de|, flap and sideslip terms the features
        # lack: 0.33 of the spread here), held to the identification's own acceptance limit for CX
        limit = MAX_RELATIVE_RESIDUAL["CX"] if key == "X" else 0.1
        assert relative < limit, (key, relative)


def test_the_identified_ground_effect_gives_jsbsims_lift_and_drag_near_the_ground(c172p):
    """The c172p's lift grows and its drag falls near the ground (JSBSim's tables of the wing's height over the
    span): at CG heights, angles of attack and elevator deflections the identification did not sample, the change
    of the model's lift and drag in ground effect (:func:`aero_at` at the state's height against 300 m up) is
    JSBSim's own change within 10 % of it, where JSBSim's lift grows by over 3 %."""
    fdm, model = c172p
    ex = fdm.exec
    on_wheels = model._ge_heights[0]

    def jsbsim_lift_drag(h_m: float, alpha: float, elevator: float) -> tuple[float, float, State]:
        ex["ic/vt-fps"], ex["ic/alpha-rad"], ex["ic/beta-rad"], ex["ic/theta-rad"] = 33.0 / FT, alpha, 0.0, alpha
        ex["ic/p-rad_sec"] = ex["ic/q-rad_sec"] = ex["ic/r-rad_sec"] = 0.0
        ex["ic/h-agl-ft"] = h_m / FT
        for name, cmd in (("elevator", elevator), ("aileron", 0.0), ("rudder", 0.0)):
            ex[f"fcs/{name}-cmd-norm"] = cmd
        ex.run_ic()
        a = ex["aero/alpha-rad"]
        X, Z = ex["forces/fbx-aero-lbs"] * 4.4482216152605, ex["forces/fbz-aero-lbs"] * 4.4482216152605
        state = State(Vt=ex["velocities/vt-fps"] * FT, alpha=a, h=h_m, rho=ex["atmosphere/rho-slugs_ft3"] * 515.378818,
                      elevator=ex["fcs/elevator-pos-rad"], aileron=ex["fcs/left-aileron-pos-rad"],
                      rudder=ex["fcs/rudder-pos-rad"], thrust_N=ex["forces/fbx-prop-lbs"] * 4.4482216152605)
        return X * math.sin(a) - Z * math.cos(a), -X * math.cos(a) - Z * math.sin(a), state

    def model_lift_drag(state: State) -> tuple[float, float]:
        aero = aero_at(model, state)
        ca, sa = math.cos(state.alpha), math.sin(state.alpha)
        return aero.X * sa - aero.Z * ca, -aero.X * ca - aero.Z * sa

    for h_m in (on_wheels + 0.3, on_wheels + 1.3, on_wheels + 2.9):
        for alpha, elevator in ((0.03, 0.0), (0.08, -0.3), (0.12, -0.5)):
            lift, drag, state = jsbsim_lift_drag(h_m, alpha, elevator)
            lift_free, drag_free, state_free = jsbsim_lift_drag(300.0, alpha, elevator)
            mine, mine_free = model_lift_drag(state), model_lift_drag(state_free)
            for k, jsbsim_change in ((0, lift - lift_free), (1, drag - drag_free)):
                assert mine[k] - mine_free[k] == pytest.approx(jsbsim_change, rel=0.1, abs=0.002 * lift_free), \
                    (h_m, alpha, elevator, k)
            if h_m < on_wheels + 1.5:
                assert lift / lift_free > 1.03, (h_m, alpha)


def test_the_fit_s_alpha_hats_and_the_model_s_spline_are_the_same_function():
    """The identification fits the lift on alpha_hats (arrays) and the model flies alpha_segment (one float): at
    angles between, on and beyond the knots, the weighted hats are the segment's interpolation."""
    from ae2ctl.airframe.identified import alpha_hats, alpha_knots_deg, alpha_segment
    knots = alpha_knots_deg(math.radians(14.6))
    values = np.cos(np.arange(len(knots)) * 0.7)  # any knot values
    angles = np.radians([-7.0, -5.0, -4.3, 0.0, 2.5, 7.0, 13.99, 14.0, 14.6, 17.0])
    for alpha, fitted in zip(angles, alpha_hats(angles, knots) @ values):
        i, f = alpha_segment(float(alpha), len(knots))
        assert fitted == pytest.approx(values[i] + f * (values[i + 1] - values[i]), abs=1e-12), math.degrees(alpha)


def test_the_identified_lift_follows_jsbsims_lift_curve_between_its_knots(c172p):
    """The c172p's lift out of ground effect, at angles of attack between the alpha spline's knots (every degree) and
    over the range the approach and the flare fly (4-11 deg), at elevator deflections and a throttle the identification did not
    sample: the model's lift is JSBSim's within 1 % (a cubic in alpha leaves it 2.6 % low at the glideslope's
    7.3 deg, where JSBSim's CL table bends)."""
    fdm, model = c172p
    ex = fdm.exec
    worst = 0.0
    for alpha_deg in (4.4, 5.5, 6.2, 7.3, 8.6, 9.5, 11.1):
        for elevator in (-0.4, -0.15, 0.1):
            alpha = math.radians(alpha_deg)
            ex["ic/vt-fps"], ex["ic/alpha-rad"], ex["ic/beta-rad"], ex["ic/theta-rad"] = 36.0 / FT, alpha, 0.0, alpha
            ex["ic/p-rad_sec"] = ex["ic/q-rad_sec"] = ex["ic/r-rad_sec"] = 0.0
            ex["ic/h-agl-ft"] = 300.0 / FT
            for name, cmd in (("elevator", elevator), ("aileron", 0.0), ("rudder", 0.0)):
                ex[f"fcs/{name}-cmd-norm"] = cmd
            ex.run_ic()
            a = ex["aero/alpha-rad"]
            X, Z = ex["forces/fbx-aero-lbs"] * 4.4482216152605, ex["forces/fbz-aero-lbs"] * 4.4482216152605
            state = State(Vt=ex["velocities/vt-fps"] * FT, alpha=a, h=300.0,
                          rho=ex["atmosphere/rho-slugs_ft3"] * 515.378818, elevator=ex["fcs/elevator-pos-rad"],
                          aileron=ex["fcs/left-aileron-pos-rad"], rudder=ex["fcs/rudder-pos-rad"],
                          thrust_N=ex["forces/fbx-prop-lbs"] * 4.4482216152605)
            aero = aero_at(model, state)
            lift = X * math.sin(a) - Z * math.cos(a)
            mine = aero.X * math.sin(a) - aero.Z * math.cos(a)
            worst = max(worst, abs(mine - lift) / lift)
    assert worst < 0.01, worst


def test_ground_effect_adds_lift_and_drag_and_nothing_else():
    aero = Aero(-40.0, 5.0, -600.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3)
    alpha, qS = 0.1, 1000.0
    ca, sa = math.cos(alpha), math.sin(alpha)
    out = in_ground_effect(aero, alpha, qS, 0.05, -0.01)
    assert out.X * sa - out.Z * ca == pytest.approx(aero.X * sa - aero.Z * ca + 50.0)
    assert -out.X * ca - out.Z * sa == pytest.approx(-aero.X * ca - aero.Z * sa - 10.0)
    assert tuple(out[i] for i in (1, *range(3, 13))) == tuple(aero[i] for i in (1, *range(3, 13)))
    assert in_ground_effect(aero, alpha, qS, 0.0, 0.0) is aero


@pytest.mark.slow
def test_the_model_is_cached_by_the_xmls_digest_and_identified_again_when_it_changes(tmp_path, monkeypatch):
    monkeypatch.setenv("AE2CTL_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "cub"
    shutil.copytree(jsbsim_package_root() / "aircraft" / "J3Cub", folder)
    (folder / "J3Cub.xml").rename(folder / "cub.xml")
    fdm = Fdm(str(folder))
    first = cache_path(fdm.source, fdm.root)
    assert not first.exists()
    light = model_for(fdm)
    assert first.is_file()
    xml = folder / "cub.xml"
    xml.write_text(xml.read_text().replace("<emptywt unit=\"LBS\" >    765.00 </emptywt>",
                                           "<emptywt unit=\"LBS\" >    865.00 </emptywt>"))
    fdm = Fdm(str(folder))
    second = cache_path(fdm.source, fdm.root)
    assert second != first and not second.exists()
    heavier = model_for(fdm)
    assert second.is_file()
    assert heavier.inertia.mass_kg - light.inertia.mass_kg == pytest.approx(100.0 * 0.45359237, rel=1e-6)  # +100 lb


# scaled guidance -----------------------------------------------------------------------------------

def test_the_ae2_keeps_its_defaults():
    from ae2ctl.airframe.model import load_model
    assert profile_for(load_model("ae2")) == AircraftProfile()


@pytest.mark.slow
def test_approach_and_touchdown_speeds_come_from_the_stall_speed_found_in_jsbsim(c172p):
    fdm, model = c172p
    profile = profile_for(model)
    Vs = model.stall_speed_mps
    assert Vs == max(model.data["wing_stall_speed_mps"], model.data["elevator_limited_speed_mps"])
    assert 20.0 < Vs < 30.0  # a Cessna 172 stalls at 44-48 kt clean
    wing = model.data["wing_stall_speed_mps"]  # JSBSim's own trim brackets it: level flight 2 % above, none 2 % below
    trim_jsbsim(fdm, 1.02 * wing, 300.0)
    with pytest.raises(UserError, match="did not converge"):
        trim_jsbsim(fdm, 0.98 * wing, 300.0)
    assert profile.scenario.airspeed_mps == pytest.approx(1.3 * Vs, abs=0.06)
    _path, V_td = prepare(profile.scenario, model, 1.225, 9.81, profile.guidance)
    assert V_td == pytest.approx(1.1 * Vs, rel=0.05)
    k = (profile.scenario.airspeed_mps / 20.0) ** 2
    assert profile.scenario.x0_m == pytest.approx(-2000.0 * k, abs=1.0)
    assert profile.criteria.max_sink_mps == 1.0 and profile.scenario.touchdown_sink_mps == 0.6


# demonstrated: landings and 3-2-1-1s ---------------------------------------------------------------

def _land(aircraft, wind: WindConfig = WindConfig()) -> dict:
    fdm, model = aircraft
    scenario = replace(profile_for(model).scenario, wind=wind)
    return run_landing(scenario, None, fdm.aircraft, fdm, model, figures=False).summary


@pytest.mark.parametrize("wind", [WindConfig(), WindConfig(speed_mps=5.0, from_deg=90.0),
                                  WindConfig(speed_mps=5.0, from_deg=270.0)], ids=["calm", "from 90", "from 270"])
@pytest.mark.slow
def test_the_c172p_lands_within_its_criteria(c172p, wind):
    s = _land(c172p, wind)
    assert s["success"], s["failure_reasons"]


@pytest.mark.parametrize("wind", [WindConfig(), WindConfig(speed_mps=5.0, from_deg=90.0),
                                  WindConfig(speed_mps=5.0, from_deg=270.0)], ids=["calm", "from 90", "from 270"])
@pytest.mark.slow
def test_the_j3cub_lands_within_its_criteria(j3cub, wind):
    s = _land(j3cub, wind)
    assert s["success"], s["failure_reasons"]


@pytest.mark.parametrize("wind", [WindConfig(), WindConfig(speed_mps=5.0, from_deg=90.0),
                                  WindConfig(speed_mps=5.0, from_deg=270.0)], ids=["calm", "from 90", "from 270"])
@pytest.mark.slow
def test_the_pa28_lands_within_its_criteria(wind):
    fdm = Fdm("pa28")
    s = _land((fdm, model_for(fdm)), wind)
    assert s["success"], s["failure_reasons"]


@pytest.mark.slow
def test_the_j3cub_lands_in_a_6_mps_tailwind_on_a_flattened_glideslope(j3cub):
    """The J3Cub's 3 deg glideslope in 6 m/s from behind asks for 3.7 deg through the air, steeper than its idle
    glide: held at 3 deg over the ground it reached the flare 8 m/s fast and floated 320 m long. Flattened to 2.3 deg
    (its descent through the air the planned 3 deg) it lands within 5 m."""
    fdm, model = j3cub
    scenario = replace(profile_for(model).scenario, x0_m=-6343.0, y0_m=-3308.0, h0_m=247.0, psi0_deg=18.5,
                       airspeed_mps=24.9, wind=WindConfig(speed_mps=6.0, from_deg=175.8))
    s = run_landing(scenario, None, fdm.aircraft, fdm, model, figures=False).summary
    assert s["path"]["glideslope_deg"] == pytest.approx(2.34, abs=0.01)
    assert s["success"], s["failure_reasons"]
    assert abs(s["touchdown_x_m"] - s["target_x_m"]) < 5.0


@pytest.mark.slow
def test_the_pa28_s_flare_floor_starts_at_its_nose_down_glideslope_pitch():
    """The pa28 flies its glideslope 2.6 deg nose-down: a flare floor of 0 deg from the flare's first step held it
    level for 5 s and it landed 3.7 m long; the floor rising from the entry's pitch lands it within 2.5 m."""
    fdm = Fdm("pa28")
    model = model_for(fdm)
    run = run_landing(profile_for(model).scenario, None, fdm.aircraft, fdm, model, figures=False)
    log = run.result.log.to_dataframe()
    flare = log[log["phase"] == "flare"]
    assert flare["theta_cmd_deg"].iloc[0] < -1.0  # the floor did not bind at the flare's entry
    assert run.summary["success"], run.summary["failure_reasons"]
    assert abs(run.summary["touchdown_x_m"] - run.summary["target_x_m"]) < 2.5


def _assert_tracks(aircraft, axis: str, amplitude_deg: float = 5.0) -> None:
    """The AE-2's standard: into +-0.5 deg within 3 s of each step, within 0.5 deg 3 s after it."""
    fdm, model = aircraft
    run = run_maneuver(axis, None, amplitude_deg=amplitude_deg, fdm=fdm, model=model, figures=False)
    assert run.result.success, run.result.failure_reasons
    assert run.tracking["worst_error_after_3s_deg"] < 0.5
    assert run.tracking["worst_settling_time_s"] < 3.0


@pytest.mark.parametrize("axis", ["pitch", "heading", "bank"])
@pytest.mark.slow
def test_the_c172p_tracks_the_3211s(c172p, axis):
    _assert_tracks(c172p, axis)


@pytest.mark.parametrize("axis", ["heading", "bank"])
@pytest.mark.slow
def test_the_j3cub_tracks_the_lateral_3211s(j3cub, axis):
    _assert_tracks(j3cub, axis)


@pytest.mark.slow
def test_the_j3cub_tracks_the_largest_pitch_3211_its_power_holds(j3cub):
    """A 5 deg pitch step at constant speed is a 5 deg climb: the J3Cub's 65 hp hold 2 deg (3 deg and more are
    refused before the flight, naming the throttle they would need)."""
    fdm, model = j3cub
    for amplitude in (5.0, 3.0):
        with pytest.raises(UserError, match="cannot be held"):
            run_maneuver("pitch", None, amplitude_deg=amplitude, fdm=fdm, model=model, figures=False)
    _assert_tracks(j3cub, "pitch", 2.0)


# the sweep -------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def sweep_rows():
    from ae2ctl.studies.sweep import sweep
    return {r.aircraft: r for r in sweep()}


@pytest.mark.slow
def test_every_stock_aircraft_is_swept_and_each_that_does_not_fly_says_why(sweep_rows):
    assert set(sweep_rows) == set(package_aircraft())
    for row in sweep_rows.values():
        if row.ok:
            assert row.stage == "flown" and not row.reason and math.isfinite(row.bank_error_deg)
        else:
            assert row.reason and "Traceback" not in row.reason, row
    for name in ("c172p", "J3Cub", "pa28"):
        assert sweep_rows[name].ok, sweep_rows[name]
    assert "has no engine" in sweep_rows["SGS"].reason and "no landing gear" in sweep_rows["J246"].reason


@pytest.mark.slow
def test_the_user_guides_sweep_table_says_what_the_sweep_finds(sweep_rows):
    """The user guide's claim, row by row: each aircraft it says flies does, each it says stops stops."""
    text = (Path(__file__).resolve().parents[1] / "docs" / "user-guide.md").read_text()
    claimed = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 7 and cells[0] in sweep_rows and (cells[1] == "flies" or cells[1].startswith("stops")):
            claimed[cells[0]] = cells[1] == "flies"
    assert set(claimed) == set(sweep_rows)
    assert {n: r.ok for n, r in sweep_rows.items()} == claimed


@pytest.mark.slow
def test_a_batch_flies_the_aircraft_its_configuration_names(tmp_path):
    import pandas as pd

    from ae2ctl.batch.config import parse_config
    from ae2ctl.batch.runner import run

    config = parse_config('runs = 2\nseed = 4\naircraft = "c172p"\n[vary]\ny0_m = {normal = [0, 30]}\n')
    frame = run(config, tmp_path / "b", workers=1, progress=False)
    assert len(frame) == 2 and frame["success"].all(), frame["failure_reasons"].tolist()
    results = pd.read_csv(tmp_path / "b" / "results.csv")
    assert (results["target_x_m"] == profile_for(model_for(Fdm("c172p"))).scenario.touchdown_x_m).all()
    with pytest.raises(UserError, match="flies 'c172p'"):
        run(config, tmp_path / "b2", workers=1, aircraft="J3Cub", progress=False)


@pytest.mark.parametrize("name", ["c172p", "J3Cub"])
@pytest.mark.slow
def test_the_landing_tables_starts_scaled_to_the_aircraft_all_land(name):
    from ae2ctl.scenarios.landing_table import TABLE_STARTS, landing_table

    fdm = Fdm(name)
    profile = profile_for(model_for(fdm))
    rows = landing_table(base=profile.scenario, aircraft=name)
    assert len(rows) == len(TABLE_STARTS)
    speeds = [r["airspeed_mps"] for r in rows]
    assert min(speeds) == pytest.approx(1.2 * profile.stall_speed_mps, abs=0.06)
    assert max(speeds) == pytest.approx(1.6 * profile.stall_speed_mps, abs=0.06)
    assert min(r["x0_m"] for r in rows) == pytest.approx(-3000.0 * profile.distance_scale, abs=1.0)
    assert all(r["success"] for r in rows), [r["failure_reasons"] for r in rows if not r["success"]]


def test_the_ekf_on_a_stock_aircraft_asks_for_a_sensor_file(capsys, tmp_path):
    line = _error(capsys, "land", "--aircraft", "c172p", "--estimator", "ekf", "--out", str(tmp_path / "o"))
    assert "'c172p' has no sensor data file" in line and "--sensor-file FILE" in line


def test_trim_on_a_stock_aircraft_by_its_identified_model_is_near_jsbsims(capsys):
    """`ae2ctl trim --aircraft c172p`: the identified model's trim against JSBSim's at the same air (measured:
    alpha 4.57 vs 4.77 deg, throttle 0.69 vs 0.59, elevator -0.9 vs -1.6 deg at 35 m/s)."""
    import json

    trims = {}
    for engine in ("model", "jsbsim"):
        assert main(["trim", "--aircraft", "c172p", "--airspeed-mps", "35", "--density-kgpm3", "1.225",
                     "--engine", engine, "--json"]) == 0
        trims[engine] = json.loads(capsys.readouterr().out)
    model, jsbsim_trim = trims["model"], trims["jsbsim"]
    assert abs(model["alpha_deg"] - jsbsim_trim["alpha_deg"]) < 0.5
    assert abs(model["throttle"] - jsbsim_trim["throttle"]) < 0.15
    assert abs(model["elevator_deg"] - jsbsim_trim["elevator_deg"]) < 1.0


def test_an_identification_that_does_not_fit_is_refused(capsys, tmp_path):
    line = _error(capsys, "land", "--aircraft", "DHC6", "--out", str(tmp_path / "o"))
    assert "'DHC6': the identified" in line and "unexplained" in line and not (tmp_path / "o").exists()


def test_zero_dynamics_says_it_is_the_ae2_familys(capsys):
    assert "takes an aircraft with a data file" in _error(capsys, "zero-dynamics", "--aircraft", "c172p")


@pytest.mark.slow
def test_a_start_above_the_pa28_s_ceiling_at_its_speed_begins_descending_and_a_hopeless_one_is_refused():
    """JSBSim's pa28 cannot hold 41.4 m/s level at 1,736 m (its propeller at the coarse stop): the start is not
    refused but trimmed in the shallowest steady descent it holds (start_trim, 0.5 deg steps); below its stall
    speed no descent holds either, and the refusal says so."""
    from ae2ctl.core.errors import NoTrimError
    from ae2ctl.scenarios.landing import START_DESCENT_MAX_DEG, start_trim

    fdm = Fdm("pa28")
    model_for(fdm)
    with pytest.raises(NoTrimError):
        trim_jsbsim(fdm, 41.4, 1736.0)
    trim = start_trim(fdm, 41.4, 1736.0)
    assert -math.radians(START_DESCENT_MAX_DEG) <= trim.gamma < 0.0
    assert 0.0 < trim.throttle <= 1.0
    with pytest.raises(NoTrimError, match="nor in a steady descent"):
        start_trim(fdm, 15.0, 300.0)
    # the box's start there (5.2 km beyond the threshold, 3.9 km to the left) is planned, not refused
    from ae2ctl.scenarios.landing import setup_landing
    profile = profile_for(model_for(fdm))
    setup = setup_landing(replace(profile.scenario, x0_m=5192.9, y0_m=-3891.2, h0_m=1736.0, psi0_deg=134.9,
                                  airspeed_mps=41.4), fdm, model_for(fdm))
    assert setup.trim.gamma < 0.0 and setup.approach is not None


@pytest.mark.slow
def test_a_pa28_floating_at_its_flare_s_pitch_floor_goes_to_idle_and_lands():
    """A start of the box (x0 3,634 m beyond the threshold, 13 km to the left, 1,263 m up, 47 m/s): with the speed
    loop holding the touchdown speed through the flare, the pa28 floated at its pitch floor in ground effect, went
    around and floated 70 m long; at idle while it floats (LandingGains.idle_when_floating, the light airplanes'
    profile) it lands within its along-runway window without a go-around."""
    fdm = Fdm("pa28")
    model = model_for(fdm)
    profile = profile_for(model)
    scenario = replace(profile.scenario, x0_m=3634.487, y0_m=-13331.209, h0_m=1263.465, psi0_deg=-154.151,
                       airspeed_mps=47.091)
    assert profile.guidance.idle_when_floating
    floated = run_landing(scenario, None, fdm.aircraft, fdm, model, figures=False,
                          guidance_gains=replace(profile.guidance, idle_when_floating=False)).summary
    idled = run_landing(scenario, None, fdm.aircraft, fdm, model, figures=False).summary
    assert not floated["success"] and floated["touchdown_x_m"] - floated["target_x_m"] > 45.0, floated
    assert idled["success"] and idled["go_arounds"] == 0, idled["failure_reasons"]


def test_the_gust_answer_of_the_thesis_s_pitch_law_is_refused_for_a_stock_aircraft(c172p):
    """gust_angle_gain belongs to the thesis's pitch law; a stock aircraft's 'heavy' laws would ignore it: refused with
    one line before anything flies."""
    fdm, model = c172p
    scenario = replace(profile_for(model).scenario, gust_angle_gain=1.0)
    with pytest.raises(UserError, match="gust_angle_gain 1: .*set it to 0"):
        run_landing(scenario, None, fdm.aircraft, fdm, model, figures=False)
