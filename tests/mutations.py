"""Break the code on purpose and show that a test that is not a golden file goes red.

    python tests/mutations.py            # every mutation, a line each
    python tests/mutations.py TEXT       # only those whose description contains TEXT

Each mutation edits one file (a data-file change regenerates the JSBSim files), runs the
specification, interface and data tests (the golden files deselected), and restores the file.
A mutation that no test catches is reported as SURVIVED and the script exits 1.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FAST_TESTS = ["tests/test_specifications.py", "tests/test_data_and_generate.py", "tests/test_interfaces.py",
              "tests/test_run_directories.py::test_users_files_are_left_alone"]

# (what, file, text, replacement, regenerate the JSBSim files)
MUTATIONS = [
    ("sign of c6 in the pitch inversion", "ae2ctl/control/ndi.py", "- c6 * (p * p - r * r)", "+ c6 * (p * p - r * r)",
     False),
    ("15 deg/s heading-rate limit removed", "ae2ctl/control/ndi.py", "        if psi_rate > bound:",
     "        if False:", False),
    ("structure-contact check removed from the loop", "ae2ctl/sim/checks.py", "            if struck:",
     "            if False:", False),
    ("structure strike ignored in the landing criteria", "ae2ctl/scenarios/landing_scenario.py", "        if struck:",
     "        if False:", False),
    ("kinematic term of (3.10) dropped", "ae2ctl/control/ndi.py", " - (q * sphi + r * cphi) * ttheta", "", False),
    ("full side force in (4.19)", "ae2ctl/guidance/landing_laws.py", "aero.Y0 / self.model", "aero.Y / self.model",
     False),
    ("l20 30 % larger (data file, regenerated)", "aircraft/ae2/ae2.toml", "l20 = 0.0029091", "l20 = 0.00378183", True),
    ("power of alpha in l23", "ae2ctl/airframe/polynomials.py", '_t("l23", a=3)', '_t("l23", a=2)', False),
    ("20 % error in Iyy's term of c1", "ae2ctl/airframe/model.py", "((Iyy - Izz) * Izz - Ixz * Ixz) / gamma",
     "((1.2 * Iyy - Izz) * Izz - Ixz * Ixz) / gamma", False),
    ("JSBSim given +Ixz again (generator)", "ae2ctl/airframe/generate.py", '("ixz", -data.Ixz_kgm2)',
     '("ixz", data.Ixz_kgm2)', True),
    # issues 9 and 10 (sixth field: the tests that must catch it)
    ("late GNSS fused against the estimate now (no moving back)", "ae2ctl/estimation/filter_equations.py",
     "return x - back if moved else x.copy()", "return x.copy()", False,
     ["tests/test_ekf.py::test_a_late_reading_is_fused_against_the_estimate_moved_back_to_its_time"]),
    ("lift measurement without the accelerometer's bias", "ae2ctl/estimation/kinematics.py",
     "row[14] += 1.0  # baz", "row[14] += 0.0  # baz", False, ["tests/test_ekf.py"]),
    ("gyro noise not scaled by sqrt(rate)", "ae2ctl/sensors/suite.py",
     "imu.gyro_noise_density_rps_rthz * math.sqrt(imu.rate_hz)", "imu.gyro_noise_density_rps_rthz", False,
     ["tests/test_sensors.py"]),
    ("NDI rate integral's sign flipped", "ae2ctl/control/ndi.py", "b2 -= ki * I[1]", "b2 += ki * I[1]", False,
     ["tests/test_ndi_model_plant.py"]),
    ("frozen airspeed not detected", "ae2ctl/estimation/ekf.py",
     "        if self.repeats < self.limit:\n            return False, False",
     "        if True:\n            return False, False", False,
     ["tests/test_sensor_faults.py::test_the_landing_on_the_ekf_survives"]),
    ("a resumed batch flies its finished runs again", "ae2ctl/batch/runner.py",
     "todo = [i for i in range(config.runs) if i not in done]", "todo = list(range(config.runs))", False,
     ["tests/test_batch.py::test_a_resumed_batch_equals_an_uninterrupted_one_and_a_cut_line_is_dropped"]),
    # issue 11
    ("slipstream term dropped from the identified elevator's effectiveness", "ae2ctl/airframe/identified.py",
     "dM = (qSc * (m7 + m8 * T), zero, zero)", "dM = (qSc * m7, zero, zero)", False,
     ["tests/test_any_aircraft.py::test_the_identified_moments_match_jsbsims_at_states_it_was_not_fitted_on"]),
    ("a stock aircraft's engines not started", "ae2ctl/sim/fdm.py", "ex.get_propulsion().init_running(-1)", "pass",
     False, ["tests/test_any_aircraft.py::test_a_stock_aircraft_takes_jsbsims_standard_commands_with_its_engine_running"]),
    ("a falling surface map read forwards", "ae2ctl/airframe/identified.py",
     "    if values[0] > values[-1]:\n        pairs.reverse()", "    if False:\n        pairs.reverse()", False,
     ["tests/test_any_aircraft.py::test_a_surface_at_its_stop_before_the_commands_end_maps_to_the_smallest_command"]),
    ("approach at 1.2 x the stall speed", "ae2ctl/scenarios/profile.py", "APPROACH_STALL_MARGIN = 1.3",
     "APPROACH_STALL_MARGIN = 1.2", False,
     ["tests/test_any_aircraft.py::test_approach_and_touchdown_speeds_come_from_the_stall_speed_found_in_jsbsim"]),
    ("crosswind's sign in the heavier airplane's heading law", "ae2ctl/guidance/landing_laws.py",
     "+ s.wind_y * math.cos(track)) / air_speed", "- s.wind_y * math.cos(track)) / air_speed", False,
     ["tests/test_any_aircraft.py::test_the_c172p_lands_within_its_criteria"]),
    # issue 21: the approach from anywhere
    ("the straight between opposite turns leaves on the wrong tangent", "ae2ctl/guidance/approach.py",
     "course = math.atan2(dy, dx) + math.asin(ratio)", "course = math.atan2(dy, dx) - math.asin(ratio)", False,
     ["tests/test_approach.py::test_a_dubins_path_joins_its_pieces_and_ends_on_the_fix_on_the_runway_heading"]),
    ("one orbit fewer than the height needs", "ae2ctl/guidance/approach.py",
     "orbits = max(0, math.ceil((needed - length) / (TWO_PI * radius_m) - 1e-9))",
     "orbits = max(0, math.ceil((needed - length) / (TWO_PI * radius_m) - 1e-9) - 1)", False,
     ["tests/test_approach.py::test_the_height_changes_no_steeper_than_planned_and_orbits_make_room"]),
    ("the route's cross-track error taken with the wrong sign", "ae2ctl/guidance/approach_laws.py",
     "error = seg.turn * (seg.radius - math.hypot(dx, dy))", "error = -seg.turn * (seg.radius - math.hypot(dx, dy))",
     False, ["tests/test_approach.py::test_the_follower_finds_the_distance_flown_along_the_path_and_the_error_across_it"]),
    ("the gate's glideslope check dropped", "ae2ctl/guidance/approach_laws.py",
     "        if abs(seen) > gains.gate_glideslope_deg:", "        if False:", False,
     ["tests/test_approach.py::test_the_gate_judges_the_glideslope_the_centre_line_and_the_speed"]),
    ("a go-around that never plans the approach again", "ae2ctl/guidance/approach_laws.py",
     "        if s.h >= h_target - 1.0:", "        if False:", False,
     ["tests/test_approach.py::test_an_unstable_approach_goes_around_and_lands_from_anywhere"]),
    ("the barometer without its offset at the start", "ae2ctl/sensors/suite.py",
     'self.baro_drift = c.baro.offset_sd_m * float(', 'self.baro_drift = 0.0 * float(', False,
     ["tests/test_sensors.py::test_the_barometers_offset_at_the_start_is_drawn_with_the_sd_the_filter_assumes"]),
    ("a flare floating past the criteria's window never goes around", "ae2ctl/guidance/approach_laws.py",
     'if sp.phase in ("flare", "decrab") and 0.0 < gains.long_landing_go_around_m < beyond:',
     'if False:', False,
     ["tests/test_approach.py::test_a_long_landing_goes_around_and_lands_from_anywhere"]),
    ("the glideslope not flattened in a tailwind", "ae2ctl/scenarios/landing.py",
     "    if tailwind_mps < TAILWIND_MIN_MPS:\n        return glideslope_deg", "    if True:\n        return glideslope_deg",
     False,
     ["tests/test_landing_in_wind.py::test_a_tailwind_flattens_the_glideslope_so_its_descent_through_the_air_is_the_planned_one",
      "tests/test_landing_in_wind.py::test_a_6_mps_tailwind_lands_within_the_criteria_on_a_flattened_glideslope"]),
    ("the direct approach kept whatever the start's heading", "ae2ctl/scenarios/landing.py",
     "DIRECT_HEADING_LIMIT_DEG = 120.0", "DIRECT_HEADING_LIMIT_DEG = 360.0", False,
     ["tests/test_approach.py::test_starts_the_direct_approach_refuses_land_from_anywhere"]),
    # issue 19: the stock aircraft's ground effect
    ("the on-board model's ground effect not applied", "ae2ctl/airframe/model.py",
     "    if ground_effect is None:\n        return aero", "    if True:\n        return aero", False,
     ["tests/test_any_aircraft.py::test_the_identified_ground_effect_gives_jsbsims_lift_and_drag_near_the_ground"]),
    ("ground effect's drag increment turned with the lift's sign", "ae2ctl/airframe/model.py",
     "aero[2] - dL * ca - dD * sa", "aero[2] - dL * ca + dD * sa", False,
     ["tests/test_any_aircraft.py::test_ground_effect_adds_lift_and_drag_and_nothing_else"]),
    ("ground effect measured at the CG on the ground, not on its wheels", "ae2ctl/analysis/identify.py",
     "    heights = [on_wheels_m + k * span_m for k in GROUND_EFFECT_HEIGHTS_OVER_SPAN]",
     "    heights = [k * span_m for k in GROUND_EFFECT_HEIGHTS_OVER_SPAN]", False,
     ["tests/test_any_aircraft.py::test_the_identified_ground_effect_gives_jsbsims_lift_and_drag_near_the_ground"]),
    ("the elevator's reach left out of the stall speed", "ae2ctl/analysis/identify.py",
     '"stall_speed_mps": max(v_stall, v_held),', '"stall_speed_mps": v_stall,', False,
     ["tests/test_any_aircraft.py::test_the_j3cub_lands_within_its_criteria"]),
    # issue 9, the filter's propagation
    ("EKF attitude moved with the end-of-step rates", "ae2ctl/estimation/kinematics.py",
     "            rates[i] = last[i]\n", "            rates[i] = gyro[i]\n", False,
     ["tests/test_ekf.py::test_the_prediction_integrates_the_imu_as_jsbsim_integrates_the_airplane"]),
    ("EKF velocity by an Euler step (no Adams-Bashforth)", "ae2ctl/estimation/kinematics.py",
     "specific_force[i] = accel[i] + (0.5 * ratio) * (accel[i] - last[3 + i])",
     "specific_force[i] = accel[i]", False,
     ["tests/test_ekf.py::test_the_prediction_integrates_the_imu_as_jsbsim_integrates_the_airplane"]),
    ("the velocity step extrapolates after a gap in the IMU's samples", "ae2ctl/estimation/kinematics.py",
     "        if ratio <= 2.0:", "        if ratio < 1e300:", False,
     ["tests/test_ekf.py::test_after_a_gap_in_the_imu_samples_the_velocity_step_does_not_extrapolate"]),
    ("near-ground wind noise schedule dropped", "ae2ctl/estimation/ekf.py",
     "        if self._w20 > 0.0:\n            self._schedule_wind_noise()", "        if False:\n            pass", False,
     ["tests/test_ekf.py::test_the_wind_noise_grows_near_the_ground_in_turbulence_and_holds_once_the_airspeed_is_lost"]),
    ("covariance not brought up to the state before an update", "ae2ctl/estimation/ekf.py",
     "            f.propagate_covariance()  # the gate", "            pass  # the gate", False,
     ["tests/test_ekf.py::test_every_update_sees_the_covariance_moved_up_to_now_and_it_moves_at_its_period"]),
    ("covariance discretised to first order only", "ae2ctl/estimation/filter_equations.py",
     "return np.eye(len(A)) + A + 0.5 * _times(A, A), Q_dt + 0.5 * (AQ + AQ.T) + _times_transpose(AQ, A) / 3.0",
     "return np.eye(len(A)) + A, Q_dt", False,
     ["tests/test_ekf.py::test_the_second_order_discretisation_matches_van_loan_over_the_covariance_period"]),
    # issue 8, landing in wind
    ("the thesis's 2 deg flare pitch floor back", "ae2ctl/guidance/landing_laws.py",
     "    flare_pitch_min_deg: float = 0.0", "    flare_pitch_min_deg: float = 2.0", False,
     ["tests/test_landing_in_wind.py::test_an_airplane_fast_in_the_flare_still_descends_and_lands_on_target"]),
    ("the thrust-lag lead differentiated through 0.02 s again", "ae2ctl/control/ndi.py",
     "    thrust_cmd_derivative_tau_s: float = 0.2", "    thrust_cmd_derivative_tau_s: float = 0.02", False,
     ["tests/test_landing_in_wind.py::test_the_thrust_lag_lead_does_not_pass_the_turbulences_step_to_step_jitter_to_the_throttle"]),
    # issue 17, nothing lost, mixed or silently wrong
    ("point masses not put back at each initialisation", "ae2ctl/sim/fdm.py",
     "(see generate.py)\n        self.restore_point_masses()", "(see generate.py)", False,
     ["tests/test_nothing_lost.py::test_a_reset_puts_back_every_point_mass_a_run_changed"]),
    ("a batch folder not locked", "ae2ctl/batch/runner.py",
     'return lock_folder(out_dir, lambda problem: UserError(f"--out {out_dir}: {problem}"), "batch")',
     "return os.open(out_dir, os.O_RDONLY)", False,
     ["tests/test_batch.py::test_a_second_batch_into_a_folder_in_use_is_refused_naming_the_first"]),
    ("a resume keeps the rows of runs outside the batch", "ae2ctl/batch/runner.py",
     "if runs is not None and not 0 <= run < runs:", "if False:", False,
     ["tests/test_batch.py::test_a_resume_drops_repeated_runs_and_runs_outside_the_batch"]),
    ("a run whose log cannot be written recorded as a result", "ae2ctl/batch/runner.py",
     "                if OUTPUT_ERROR in row:", "                if False:", False,
     ["tests/test_batch.py::test_a_full_disk_stops_the_batch_keeps_what_finished_and_the_resume_flies_the_rest"]),
    ("a changed referenced file not seen on resume", "ae2ctl/batch/runner.py",
     'if (was or {}).get("sha256") != (now or {}).get("sha256"):', "if False:", False,
     ["tests/test_batch.py::test_a_sensor_file_edited_between_resumes_is_refused_naming_it"]),
    ("[vary] draws not checked against their keys", "ae2ctl/batch/config.py", "    config.check_vary(ranges, where)\n",
     "", False, ["tests/test_batch.py::test_a_vary_entry_that_can_draw_a_bad_value_is_refused_up_front"]),
    ("[uncertainty] accepted on a stock aircraft", "ae2ctl/batch/config.py", "    if found.data_file is None and (",
     "    if False and (", False,
     ["tests/test_batch.py::test_model_uncertainty_on_a_stock_aircraft_is_refused_not_ignored"]),
    ("the EKF's figures not cleared by a run folder", "ae2ctl/sim/rundir.py", '\n                          "estimation_errors", ',
     "\n                          ", False,
     ["tests/test_nothing_lost.py::test_the_figures_of_an_earlier_ekf_run_are_removed_with_its_other_files"]),
    ("the figure process outlives a killed run", "ae2ctl/scenarios/figure_worker.py",
     "        libc.prctl(1, signal.SIGKILL, 0, 0, 0)", "        pass", False,
     ["tests/test_nothing_lost.py::test_the_figure_process_dies_with_its_run"]),
    ("a rollout cut by the time limit called a success", "ae2ctl/sim/loop.py",
     "if touchdown_step is not None and landing:", "if False:", False,
     ["tests/test_nothing_lost.py::test_a_rollout_cut_short_by_the_time_limit_is_a_failure"]),
    ("a device read as an input file", "ae2ctl/core/textfile.py", "    if not stat.S_ISREG(info.st_mode):",
     "    if False:", False,
     ["tests/test_nothing_lost.py::test_an_input_that_is_a_device_or_a_pipe_is_refused_without_reading_it"]),
    ("an intensity without turbulence accepted", "ae2ctl/environment/wind.py",
     'if "turbulence_w20_mps" in values and turbulence == "none":', "if False:", False,
     ["tests/test_nothing_lost.py::test_a_turbulence_intensity_without_turbulence_is_refused"]),
    ("a manoeuvre's unreached steps indexed", "ae2ctl/scenarios/maneuver.py", "        if not tw.size:",
     "        if False:", False,
     ["tests/test_nothing_lost.py::test_a_manoeuvre_that_ends_before_its_sequence_reports_what_was_flown"]),
    ("an emptied identification cache trusted", "ae2ctl/analysis/identify.py", "if _complete(cached, fdm.source):",
     "if cached is not None:", False,
     ["tests/test_nothing_lost.py::test_an_emptied_identification_cache_is_identified_again"]),
    ("the cache key blind to the engine files", "ae2ctl/airframe/catalog.py", "for path in self.referenced_files():",
     "for path in []:", False,
     ["tests/test_nothing_lost.py::test_the_identification_cache_key_follows_an_edited_engine_file"]),
    ("an estimator's exception crashes the run", "ae2ctl/sim/onboard.py",
     "        except (ArithmeticError, ValueError) as exc:\n            return (f\"the sensors or the estimator",
     "        except KeyError as exc:\n            return (f\"the sensors or the estimator", False,
     ["tests/test_nothing_lost.py::test_an_estimator_that_raises_mid_flight_ends_as_a_recorded_failure"]),
    ("sensor values without upper bounds", "ae2ctl/sensors/config.py", "            if not lo <= value <= hi:",
     "            if value < lo:", False,
     ["tests/test_sensors.py::test_a_sensor_value_beyond_any_real_sensor_is_refused_before_it_flies"]),
    # issue 17, the kinds of weak test an audit found
    ("the runway frame's wind turned the wrong way", "ae2ctl/sim/fdm.py",
     "s.wind_x, s.wind_y = wind_n * ch + wind_e * sh, -wind_n * sh + wind_e * ch",
     "s.wind_x, s.wind_y = wind_n * ch - wind_e * sh, wind_n * sh + wind_e * ch", False,
     ["tests/test_wind.py::test_the_wind_in_the_runway_frame_follows_the_runways_heading"]),
    ("the downburst's outflow turned the wrong way", "ae2ctl/environment/wind.py", "n += ux * ch - uy * sh",
     "n += ux * ch + uy * sh", False, ["tests/test_wind.py::test_a_downbursts_outflow_is_placed_and_turned_with_the_runway"]),
    ("gusts started farthest first", "ae2ctl/environment/wind.py", "config.gusts, key=lambda g: g.start_x_m)",
     "config.gusts, key=lambda g: -g.start_x_m)", False,
     ["tests/test_wind.py::test_several_gusts_start_in_the_order_the_airplane_meets_them"]),
    ("the rangefinder's slant range ignores the pitch", "ae2ctl/sensors/suite.py",
     "slant = s.h / (math.cos(s.phi) * math.cos(s.theta))", "slant = s.h / math.cos(s.phi)", False,
     ["tests/test_sensors.py::test_the_rangefinder_measures_the_slant_range_of_a_banked_and_pitched_airplane"]),
    ("the gyro bias walks by dt, not sqrt(dt)", "ae2ctl/sensors/suite.py",
     "self._gyro_walk = imu.gyro_bias_walk_rps_rts * math.sqrt(dt)", "self._gyro_walk = imu.gyro_bias_walk_rps_rts * dt",
     False, ["tests/test_sensors.py::test_the_imu_biases_walk_at_the_data_files_rate"]),
    ("the GNSS error's correlation time 25 % short", "ae2ctl/sensors/suite.py",
     "math.exp(-1.0 / (g.rate_hz * g.position_correlation_time_s))",
     "math.exp(-1.0 / (g.rate_hz * 0.75 * g.position_correlation_time_s))", False,
     ["tests/test_sensors.py::test_gnss_position_error_is_a_gauss_markov_process_of_its_sd_and_correlation_time"]),
    ("a sensor one step late", "ae2ctl/sensors/suite.py",
     "_Schedule(1.0 / getattr(c, name).rate_hz, getattr(c, name).delay_s)",
     "_Schedule(1.0 / getattr(c, name).rate_hz, getattr(c, name).delay_s + 1 / 120)", False,
     ["tests/test_sensors.py::test_rates_and_delays_are_those_of_the_data_file"]),
    ("the gyro noise's velocity block of G with +[v]x", "ae2ctl/estimation/filter_equations.py",
     "G[U, 1], G[U, 2], G[V, 0], G[V, 2], G[W, 0], G[W, 1] = w, -v, -w, u, v, -u",
     "G[U, 1], G[U, 2], G[V, 0], G[V, 2], G[W, 0], G[W, 1] = -w, v, w, -u, -v, u", False,
     ["tests/test_ekf.py::test_the_noise_input_matrix_is_minus_the_process_models_derivative_in_its_imu_inputs"]),
    ("the GNSS error's driving density without its factor 2", "ae2ctl/estimation/ekf.py",
     "[2.0 * gnss.position_sd_horizontal_m ** 2 / tau_g] * 2", "[gnss.position_sd_horizontal_m ** 2 / tau_g] * 2",
     False, ["tests/test_ekf.py::test_the_process_noise_gives_each_error_model_the_variance_the_sensor_file_states"]),
    ("the update's covariance without the Joseph form's K S K^T term", "ae2ctl/estimation/filter_equations.py",
     "value = 0.5 * (P[i, j] + P[j, i]) - kb + 0.5 * ksk", "value = 0.5 * (P[i, j] + P[j, i]) - kb", False,
     ["tests/test_ekf.py::test_the_update_is_filterpys_joseph_update_with_the_readings_stacked"]),
    ("the stacked update's gain from the first row's S alone", "ae2ctl/estimation/filter_equations.py",
     "    if len(S) == 1:\n        return B / S[0, 0]", "    if True:\n        return B / S[0, 0]", False,
     ["tests/test_ekf.py::test_the_update_is_filterpys_joseph_update_with_the_readings_stacked"]),
    ("the vertical wind's tight prior back (0.1 m/s over 2 s)", "ae2ctl/estimation/ekf.py",
     "    wind_vertical_sd_mps: float = 0.5\n    wind_vertical_tau_s: float = 30.0",
     "    wind_vertical_sd_mps: float = 0.1\n    wind_vertical_tau_s: float = 2.0", False,
     ["tests/test_ekf_landing.py::test_a_downburst_on_the_approach_is_estimated_as_vertical_wind_and_landed_on_the_ekf"]),
    ("the vertical wind starting as loose as its prior", "ae2ctl/estimation/ekf.py",
     "    sd[K.WD] = t.p0_wind_vertical_sd_mps", "    sd[K.WD] = t.wind_vertical_sd_mps", False,
     ["tests/test_ekf.py::test_the_vertical_wind_starts_at_its_own_sd_and_settles_at_its_priors"]),
    ("the model-aided measurements keep the last step's model evaluations", "ae2ctl/estimation/kinematics.py",
     "        self._inputs = tuple(values)\n        self.evaluations.clear()", "        self._inputs = tuple(values)",
     False, ["tests/test_ekf.py::test_the_lift_and_side_force_share_the_models_evaluations_and_give_what_each_gives_alone"]),
    ("the gate four times too wide", "ae2ctl/estimation/filter_equations.py", "if not value <= chi2_gate[d]:",
     "if not value <= 4 * chi2_gate[d]:", False,
     ["tests/test_ekf.py::test_the_gate_takes_a_reading_just_inside_its_chi_square_point_and_rejects_one_just_outside"]),
    ("the barometer's R 20 % too large", "ae2ctl/estimation/ekf.py", '"baro": np.array([[c.baro.noise_sd_m ** 2]]),',
     '"baro": np.array([[1.2 * c.baro.noise_sd_m ** 2]]),', False,
     ["tests/test_ekf.py::test_the_real_sensors_innovations_are_white_zero_mean_and_of_unit_variance"]),
    ("the identified lift slope 20 % high", "ae2ctl/airframe/identified.py", "CZ = z0 + z1 * a", "CZ = z0 + 1.2 * z1 * a",
     False, ["tests/test_any_aircraft.py::test_the_identified_moments_match_jsbsims_at_states_it_was_not_fitted_on"]),
    ("the along-runway wind's sign in the heavier airplane's heading law", "ae2ctl/guidance/landing_laws.py",
     "cross_wind = (-s.wind_x * math.sin(track)", "cross_wind = (s.wind_x * math.sin(track)", False,
     ["tests/test_specifications.py::test_the_heavier_airplanes_heading_flies_the_track_its_cross_track_law_asks_in_any_wind"]),
    ("the decrab timed at the touchdown airspeed, not the ground speed", "ae2ctl/guidance/landing_laws.py",
     "return self.path.x_td - self.gains.decrab_time_s * speed", "return self.path.x_td - self.gains.decrab_time_s * "
     "self.u_touchdown", False,
     ["tests/test_specifications.py::test_the_flare_and_the_decrab_are_timed_with_the_ground_speed_a_headwind_or_tailwind_gives"]),
    ("the flare's wind not carried down the shear", "ae2ctl/guidance/landing_laws.py",
     "at_touchdown = wind_x * shear_speed_mps(1.0, self.wheel_height_m) / shear_speed_mps(1.0, s.h)",
     "at_touchdown = wind_x", False,
     ["tests/test_specifications.py::test_the_flare_and_the_decrab_are_timed_with_the_ground_speed_a_headwind_or_tailwind_gives"]),
    # issue 18
    ("the rate integral held while the throttle is clipped", "ae2ctl/control/ndi.py",
     "    integral_held_by_surfaces_only: bool = True", "    integral_held_by_surfaces_only: bool = False", False,
     ["tests/test_ndi_model_plant.py::test_the_rate_integral_is_bounded_and_holds_while_a_demand_is_clipped"]),
    ("the side force's accelerometer bias on the wrong axis", "ae2ctl/estimation/kinematics.py",
     "        row[13] += 1.0  # bay", "        row[12] += 1.0  # bay", False,
     ["tests/test_ekf.py::test_lift_measurement_jacobian_matches_finite_differences"]),
    ("a stuck rangefinder fused", "ae2ctl/estimation/ekf.py",
     "                    if self._rangefinder_stuck(reading.values[0]):\n                        continue",
     "                    if False:\n                        continue", False,
     ["tests/test_sensor_faults.py::test_a_stuck_rangefinder_is_found_and_no_longer_fused"]),
    # the incremental rate loop, the decrab's heading rate, the scenario's airframe
    ("INDI without the measured angular acceleration", "ae2ctl/control/indi.py",
     "dp_f, dq_f, dr_f = f.rates[0], f.rates[1], f.rates[2]", "dp_f, dq_f, dr_f = 0.0, 0.0, 0.0", False,
     ["tests/test_indi.py"]),
    ("INDI's increment added to the demand, not to the measured deflection", "ae2ctl/control/indi.py",
     "de, da, dr = de_f + increment[0], da_f + increment[1], dr_surface_f + increment[2]",
     "de, da, dr = self._delta_cmd[0] + increment[0], self._delta_cmd[1] + increment[1], "
     "self._delta_cmd[2] + increment[2]", False,
     ["tests/test_indi.py"]),
    ("INDI's thrust-moment increment with the wrong sign", "ae2ctl/control/indi.py",
     "+ c7 * self._thrust_arm * (thrust_N - thrust_f)", "- c7 * self._thrust_arm * (thrust_N - thrust_f)", False,
     ["tests/test_indi.py"]),
    ("second-order filter's derivative output from the wrong row", "ae2ctl/control/filters.py",
     "rates[i] = p21 * y + p22 * yd + g2 * u", "rates[i] = p11 * y + p12 * yd + g1 * u", False,
     ["tests/test_indi.py"]),
    ("the decrab asks for a turn's heading rate only", "ae2ctl/guidance/landing_laws.py",
     "sp.max_heading_rate = self._decrab_heading_rate", "sp.max_heading_rate = math.nan", False,
     ["tests/test_landing_in_wind.py"]),
    ("a scenario's [airframe] not set on JSBSim", "ae2ctl/scenarios/airframe_differences.py",
     "fdm.properties_after_reset = {**nominal, **airframe.jsbsim_properties()}",
     "fdm.properties_after_reset = dict(nominal)", False, ["tests/test_airframe_differences.py"]),
    ("a batch run's draws left out of its scenario", "ae2ctl/batch/config.py",
     "scenario = replace(scenario, airframe=AirframeDifferences(tuple(factors.items()), mass, x))", "pass", False,
     ["tests/test_batch.py::test_the_scenario_file_of_an_uncertain_run_flies_the_same_airplane_again"]),
    ("the lift reading's model uncertainty left out of its variance", "ae2ctl/estimation/ekf.py",
     "r_lift += model_sd * model_sd", "r_lift += 0.0", False, ["tests/test_ekf_wrong_model.py"]),
    ("the decrab banks for the coordinated turn of its yaw rate", "ae2ctl/guidance/landing_laws.py",
     "arg = (-self.gains.k_v * across - aero.Y0", "arg = (-self.gains.k_v * s.v + s.r * s.u - aero.Y0", False,
     ["tests/test_landing_in_wind.py::test_the_decrab_banks_into_the_wind_and_yaws_faster_than_a_turn_so_it_holds_a_6_mps_crosswind"]),
    ("an upward import (core from the airframe)", "ae2ctl/core/roles.py",
     "from .types import Aero, Command, Measurements, Setpoint, State",
     "from ..airframe.model import Aero\nfrom .types import Command, Measurements, Setpoint, State", False,
     ["tests/test_layering.py"]),
    ("a lock taken on a replaced lock file kept", "ae2ctl/sim/rundir.py", "        if _same_file(fd, path):\n            break",
     "        if True:\n            break", False, ["tests/test_run_directories.py"]),
    ("the AE-2's inputs written as PWM without the servo's gain", "ae2ctl/sim/fdm.py",
     "elevator(inputs.elevator * k)", "elevator(inputs.elevator)", False, ["tests/test_interfaces.py"]),
    ("a role's exception out of the loop", "ae2ctl/sim/onboard.py",
     "except (ArithmeticError, ValueError) as exc:  # a state the model", "except KeyError as exc:  # a state the model",
     False, ["tests/test_api.py::test_a_users_role_that_raises_on_a_state_ends_as_a_recorded_failure"]),
    ("the roles on board run on every step whatever the autopilot's rate", "ae2ctl/sim/onboard.py",
     "        if step % self.every:\n            return None", "        if False:\n            return None", False,
     ["tests/test_loop_parts.py"]),
    ("a log column filled from another field", "ae2ctl/sim/log.py", '"q_cmd_dps": "q_cmd"', '"q_cmd_dps": "r_cmd"',
     False, ["tests/test_loop_parts.py"]),
    ("the start planned again after the trim", "ae2ctl/scenarios/landing.py",
     "    trim = trim_jsbsim(fdm, scenario.airspeed_mps, scenario.h0_m)\n",
     "    prepare(scenario, model, 1.225, 9.81, guidance_gains)\n    trim = trim_jsbsim(fdm, scenario.airspeed_mps, "
     "scenario.h0_m)\n", False, ["tests/test_loop_parts.py"]),
    ("the markers' check passes a test without its marker", "tests/conftest.py", "    if missing:\n",
     "    if False:\n", False, ["tests/test_markers.py"]),
    # issue 22: the closed forms the touchdown sink is judged against
    ("the heave lag's gain not squared in the held attitude's climb rate", "ae2ctl/analysis/gust_response.py",
     "return heave_rate ** 2 / (omega ** 2 + heave_rate ** 2) * shape(omega)",
     "return heave_rate / math.sqrt(omega ** 2 + heave_rate ** 2) * shape(omega)", False,
     ["tests/test_gust_response.py"]),
    ("the contact sink without the crossing rate's weighting", "ae2ctl/analysis/gust_response.py",
     "    return float(second / first), float(p)", "    return float(mean_descent_mps), float(p)", False,
     ["tests/test_gust_response.py"]),
]


def _generate() -> None:
    subprocess.run([sys.executable, "-m", "ae2ctl", "generate"], cwd=ROOT, check=True, capture_output=True)


def main() -> int:
    survived = 0
    only = sys.argv[1] if len(sys.argv) > 1 else ""
    for what, relative, old, new, regenerate, *tests in MUTATIONS:
        if only not in what:
            continue
        path = ROOT / relative
        original = path.read_text()
        if old not in original:
            print(f"NOT APPLIED  {what}: '{old}' is no longer in {relative}")
            survived += 1
            continue
        try:
            path.write_text(original.replace(old, new))  # every occurrence (a law written in two places)
            if regenerate:
                _generate()
            out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                                  *(tests[0] if tests else FAST_TESTS)],
                                 cwd=ROOT, capture_output=True, text=True)
        finally:
            path.write_text(original)
            if regenerate:
                _generate()
        failed = [line.split(" - ")[0].removeprefix("FAILED ") for line in out.stdout.splitlines()
                  if line.startswith("FAILED")]
        if out.returncode == 0:
            survived += 1
            print(f"SURVIVED     {what}")
        else:
            print(f"caught       {what}: {failed[0] if failed else out.stdout.strip().splitlines()[-1]}")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
