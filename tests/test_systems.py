"""Each JSBSim system file in isolation, in a minimal rig aircraft, against its analytic step response.

The rig has no aerodynamics and no ground: only a mass, the 0 W engine (so that
fcs/throttle-cmd-norm exists) and the system under test, loaded from the repository's
systems/ folder.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from ae2ctl.airframe.data import data_file, load_aircraft_data

pytestmark = [pytest.mark.jsbsim]

DT = 1.0 / 120.0

RIG = """<?xml version="1.0"?>
<fdm_config name="rig" version="2.0" release="ALPHA">
  <metrics>
    <wingarea unit="M2"> 1 </wingarea> <wingspan unit="M"> 1 </wingspan> <chord unit="M"> 1 </chord>
    <location name="AERORP" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
    <location name="EYEPOINT" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
    <location name="VRP" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
  </metrics>
  <mass_balance>
    <ixx unit="KG*M2"> 1 </ixx> <iyy unit="KG*M2"> 1 </iyy> <izz unit="KG*M2"> 1 </izz>
    <emptywt unit="KG"> 1 </emptywt>
    <location name="CG" unit="M"> <x>0</x> <y>0</y> <z>0</z> </location>
  </mass_balance>
  <ground_reactions>
    <contact type="BOGEY" name="FAR">
      <location unit="M"> <x>0</x> <y>0</y> <z>-1</z> </location>
      <static_friction>0.8</static_friction> <dynamic_friction>0.5</dynamic_friction>
      <rolling_friction>0.02</rolling_friction>
      <spring_coeff unit="N/M">1000</spring_coeff> <damping_coeff unit="N/M/SEC">100</damping_coeff>
    </contact>
  </ground_reactions>
  <propulsion>
    <engine file="ae2ctl_dummy_electric"> <feed>0</feed>
      <thruster file="ae2ctl_direct"> <location unit="M"> <x>0</x> <y>0</y> <z>0</z> </location> </thruster>
    </engine>
  </propulsion>
  <system file="{system}"/>
  <aerodynamics/>
</fdm_config>
"""


@pytest.fixture(scope="module")
def data(root):
    return load_aircraft_data(data_file("ae2", root))


def make_rig(tmp_path, root, system: str):
    import jsbsim
    (tmp_path / "aircraft" / "rig").mkdir(parents=True)
    (tmp_path / "aircraft" / "rig" / "rig.xml").write_text(RIG.format(system=system))
    shutil.copytree(root / "aircraft" / "ae2" / "Engines", tmp_path / "aircraft" / "rig" / "Engines")
    shutil.copytree(root / "systems", tmp_path / "systems")
    fdm = jsbsim.FGFDMExec(str(tmp_path))
    fdm.set_debug_level(0)
    fdm.set_dt(DT)
    assert fdm.load_model("rig")
    fdm["ic/h-agl-ft"] = 30000.0  # free fall far above the ground for the few seconds of the test
    fdm.run_ic()
    return fdm


def step_response(fdm, input_property: str, output_property: str, value: float, seconds: float):
    fdm[input_property] = value
    times, outputs = [], []
    for _ in range(int(round(seconds / DT))):
        fdm.run()
        times.append(fdm["simulation/sim-time-sec"])
        outputs.append(fdm[output_property])
    return np.array(times), np.array(outputs)


def tustin_bound(rate: float) -> float:
    """Largest error of JSBSim's Tustin first-order lag on a step, relative to the steady value.

    Tustin's rule sees the step as a ramp over the first interval, i.e. a step half a step
    late (hence ``t - DT/2`` below), and warps the time constant by about (dt rate)^2/12;
    (dt rate)^2/8 bounds the resulting error of the step response.
    """
    return (DT * rate) ** 2 / 8.0


@pytest.mark.parametrize("surface", ["elevator", "aileron", "rudder"])
def test_servo_step_matches_eq_2_46(tmp_path, root, data, surface):
    fdm = make_rig(tmp_path, root, "ae2_servos")
    a, b = data.servo_a_per_s, data.servo_b_per_s
    u = 2.0  # PWM units: steady 2 * 6.7/9.5 = 1.41 deg, inside every surface's range
    t, delta = step_response(fdm, f"fcs/{surface}-pwm-cmd", f"fcs/{surface}-pos-deg", u, 1.5)
    # eq. 2.46 from rest: delta(t) = (a/-b) u (1 - exp(b t)), the step seen half a step late (Tustin)
    analytic = (-a / b) * u * (1.0 - np.exp(b * (t - DT / 2)))
    steady = (-a / b) * u
    err = np.max(np.abs(delta - analytic)) / steady
    assert err < tustin_bound(-b), f"servo {surface}: largest error {err:.2e} of the steady value"
    assert delta[-1] == pytest.approx(steady, rel=1e-3)
    # Fig. 2.35: 1 deg of PWM settles at 0.7011 deg at 0.54 s (the DC gain 6.7/9.5 = 0.7053)
    assert -a / b == pytest.approx(0.7053, abs=1e-4)


@pytest.mark.parametrize("surface", ["elevator", "aileron", "rudder"])
def test_servo_clips_to_table_2_2(tmp_path, root, data, surface):
    fdm = make_rig(tmp_path, root, "ae2_servos")
    limits = data.surfaces[surface]
    _, up = step_response(fdm, f"fcs/{surface}-pwm-cmd", f"fcs/{surface}-pos-deg", 1000.0, 1.0)
    _, down = step_response(fdm, f"fcs/{surface}-pwm-cmd", f"fcs/{surface}-pos-deg", -1000.0, 1.0)
    assert up.max() == pytest.approx(limits.max_deg)
    assert down.min() == pytest.approx(limits.min_deg)


def test_thrust_lag_step_is_first_order(tmp_path, root, data):
    fdm = make_rig(tmp_path, root, "ae2_thrust_lag")
    tau = data.thrust_lag_s
    t, thrust = step_response(fdm, "fcs/throttle-cmd-norm", "propulsion/thrust-N", 0.6, 1.0)
    analytic = 0.6 * data.max_thrust_N * (1.0 - np.exp(-(t - DT / 2) / tau))
    err = np.max(np.abs(thrust - analytic)) / (0.6 * data.max_thrust_N)
    # a first-order lag reaches 63.2 % at t = tau
    at_tau = np.interp(tau + DT / 2, t, thrust) / (0.6 * data.max_thrust_N)
    assert at_tau == pytest.approx(1 - math.exp(-1), abs=2e-3)
    assert err < tustin_bound(1 / tau), f"thrust lag: largest error {err:.2e} of the steady value"
    assert thrust[-1] == pytest.approx(0.6 * data.max_thrust_N, rel=1e-3)


def test_thrust_lag_clips_throttle(tmp_path, root, data):
    fdm = make_rig(tmp_path, root, "ae2_thrust_lag")
    _, thrust = step_response(fdm, "fcs/throttle-cmd-norm", "propulsion/thrust-N", 1.7, 2.0)
    assert thrust.max() == pytest.approx(data.max_thrust_N, rel=1e-6)
