"""What a run writes, key by key: ``log.csv``'s columns, ``summary.json``'s keys, a batch's ``results.csv`` columns.

The tables here are the reference (``docs/outputs.md`` is written from them: ``python -m ae2ctl.scenarios.outputs >
docs/outputs.md``), and the tests hold them to what a run writes: a key added or removed without its line here
fails them.
"""

from __future__ import annotations

# summary.json of a landing (ae2ctl land, ae2ctl.land().summary): key -> meaning, unit
LANDING_SUMMARY: dict[str, str] = {
    "kind": '"landing"',
    "touchdown_x_m": "where the wheels first touched, along the runway from the threshold, m (NaN: no touchdown)",
    "touchdown_y_m": "where they touched, right of the centre line, m",
    "touchdown_sink_mps": "sink rate at the touchdown (positive down), m/s",
    "touchdown_theta_deg": "pitch angle at the touchdown, deg",
    "touchdown_phi_deg": "bank angle at the touchdown, deg",
    "touchdown_Vt_mps": "true airspeed at the touchdown, m/s",
    "touchdown_psi_deg": "heading at the touchdown, relative to the runway, deg",
    "touchdown_drift_mps": "ground velocity along the body's y axis at the touchdown (what loads the gear sideways), "
                           "m/s",
    "touchdown_crab_deg": "heading minus ground track at the touchdown (positive: the nose right of the track), deg",
    "target_x_m": "the planned touchdown point, m past the threshold (the scenario's touchdown_x_m)",
    "target_sink_mps": "the planned touchdown sink rate, m/s (the scenario's touchdown_sink_mps)",
    "success": "true when the touchdown met every criterion and nothing failed on the way",
    "failure_reasons": "why not, one sentence each (empty on a success)",
    "touchdown_t_s": "time of the touchdown since the start, s (NaN: none)",
    "end_t_s": "time the run ended (the rollout's end, or the failure), s",
    "duration_limit_s": "the run's time limit (the scenario's max_duration_s, or sized from the path), s",
    "scenario": "the scenario flown, every key (as scenario.toml)",
    "criteria": "the success criteria it was judged by (as the scenario file's [criteria])",
    "path": "the planned path (the keys below)",
    "trim": "the start's trim (the keys of ae2ctl trim --json)",
    "touchdown_state": "the true state at the touchdown: t_s, x_m, y_m, h_m, Vt_mps, alpha_deg, beta_deg, p_dps, "
                       "q_dps, r_dps, phi_deg, theta_deg, psi_deg, u_mps, v_mps, w_mps (null: no touchdown)",
    "aircraft": "the aircraft flown (ae2, or a JSBSim aircraft's name)",
    "runway_heading_deg": "the runway's heading, deg true (the runway frame's x axis)",
    "approach": "how the start was brought to the landing path (the keys below; after a go-around, the route "
                "flown since)",
    "go_arounds": "go-arounds flown (the stabilised-approach gate found the approach unstable, or the flare was "
                  "still airborne past the criteria's window: LandingGains.long_landing_go_around_m)",
    "go_around_reasons": "why, one sentence each with its time",
    "estimator": "(flown on the EKF only) what the filter found wrong with its sensors: the keys below",
    "figures": "(when figures were drawn) the figure files written",
}

LANDING_SUMMARY_PATH: dict[str, str] = {
    "glideslope_deg": ("the glideslope flown over the ground, deg: the scenario's, flattened in a tailwind so that "
                       "its descent through the air is the scenario's (never below 3)"),
    "glideslope_entry_x_m": "where the glideslope begins, m along the runway",
    "glideslope_entry_h_m": "its height, m",
    "flare_x_m": "where the flare begins (as last solved), m",
    "flare_h_m": "the flare's height above the asymptote, h_f of eq. 4.4, m",
    "flare_hc_m": "the flare's asymptote below the runway, h_c of eq. 4.4, m",
    "flare_kx_per_m": "the flare's exponential rate in x, k_x of eq. 4.4, 1/m",
    "aim_point_x_m": "the glideslope's ground intercept, m",
    "touchdown_speed_mps": "the planned touchdown airspeed (the trim speed at the touchdown pitch), m/s",
    "flare_ground_speed_mps": "the ground speed the flare was last solved for, m/s",
    "flare_replan_problem": "why the last re-solve of the flare found none (null when it did)",
}

LANDING_SUMMARY_APPROACH: dict[str, str] = {
    "planned": '"direct" (a line to the glideslope, thesis 4.1) or "from anywhere" (turns, lines and orbits to a '
               'final approach fix, ae2ctl.guidance.approach)',
    "fix_x_m": "where the landing path begins (the fix from anywhere; the start when direct), m along the runway",
    "fix_h_m": "the landing path's height there (the wheels'), m",
    "length_m": "the route from the start to the fix, m (0: direct)",
    "orbits": "whole orbits in it, flown to lose or gain height",
    "turn_radius_m": "its turns' radius, m (null: direct)",
    "route_distance_m": "the route sampled every ~20 m: the distance along it, m (empty: direct)",
    "route_x_m": "x there, m",
    "route_y_m": "y there, m",
    "route_h_m": "the planned height of the CG there, m",
}

LANDING_SUMMARY_ESTIMATOR: dict[str, str] = {
    "airspeed_failed_at_s": "when the pitot was found frozen, s (null: never)",
    "rangefinder_failed_at_s": "when the rangefinder was found stuck, s (null: never)",
    "rejected_readings": "readings the filter's chi-square gate rejected, by kind",
}

# summary.json of a 3-2-1-1 (ae2ctl run maneuver, ae2ctl.fly_maneuver().summary)
MANEUVER_SUMMARY: dict[str, str] = {
    "kind": '"maneuver"',
    "aircraft": "the aircraft flown",
    "axis": "pitch, heading or bank",
    "success": "true when the run flew to its end without a failure",
    "failure_reasons": "why not",
    "amplitude_deg": "the sequence's amplitude, deg",
    "unit_s": "the sequence's time unit (the 3 of 3-2-1-1 lasts 3 units), s",
    "switch_times_s": "the times the command steps, s",
    "trim": "the start's trim",
    "tracking": "per step: settling time and final error (axis, band_deg, steps, the worst figures)",
    "figures": "(when figures were drawn) the figure files written",
}

# results.csv of a batch (ae2ctl batch, ae2ctl.batch.run): its columns in order, a varied key's and the
# uncertainty's only when the batch has them
RESULTS_COLUMNS: dict[str, str] = {
    "run": "the run's number, 0..runs-1",
    "seed": "the run's seed, drawn from the batch's master seed (the same run, the same seed, whatever the workers)",
    "<each [vary] key>": "the value drawn for the run, in the key's unit (wind.speed_mps, x0_m, ...)",
    "scale.<group>": "([uncertainty] aero_scale_sd) the factor the aerodynamic term group was scaled by",
    "payload_mass_kg": "([uncertainty] payload) the unknown payload's mass, kg",
    "payload_x_m": "([uncertainty] payload) its position aft of the CG, m",
    "touchdown_x_m ... target_sink_mps": "the summary's touchdown_x_m, touchdown_y_m, touchdown_sink_mps, "
                                         "touchdown_theta_deg, touchdown_phi_deg, touchdown_Vt_mps, touchdown_psi_deg, "
                                         "touchdown_drift_mps, touchdown_crab_deg, touchdown_t_s, target_x_m, "
                                         "target_sink_mps",
    "go_arounds": "the summary's go_arounds (a landing after a go-around that meets every criterion is a success)",
    "success": "the landing met every criterion",
    "refused": "the start was refused before it flew (its reason in failure_reasons)",
    "failure_reasons": "why not, the summary's reasons joined by '; '",
    "worker_max_rss_mb": "the worker's peak memory when the run ended, MB",
}


def markdown() -> str:
    """docs/outputs.md."""
    from ..estimation.ekf import LOG_COLUMNS as EKF_COLUMNS
    from ..sim.log import CONTROL_COLUMNS, ENVIRONMENT_COLUMNS, GUIDANCE_COLUMNS, STATE_COLUMNS

    def table(rows, head=("name", "meaning, unit")) -> list[str]:
        out = [f"| {head[0]} | {head[1]} |", "|---|---|"]
        out += [f"| `{name}` | {text.replace('|', '/')} |" for name, text in rows]
        return out + [""]

    lines = ["# Outputs: what a run writes", "",
             "Generated from the code's own tables (`python -m ae2ctl.scenarios.outputs > docs/outputs.md`); the",
             "tests fail when a run writes a key this page does not name. SI units and degrees as each name says;",
             "the runway frame: x along the runway from the threshold, y right of the centre line, h up.", "",
             "## log.csv", "",
             "One row per JSBSim step (or per `log_rate_hz`). The state columns are the truth, always:", ""]
    lines += table(STATE_COLUMNS)
    lines += ["The autopilot's columns (a landing and a 3-2-1-1):", ""]
    lines += table(CONTROL_COLUMNS + GUIDANCE_COLUMNS)
    lines += ["The turbulence alone (a landing and a 3-2-1-1; zeros in calm air):", ""]
    lines += table(ENVIRONMENT_COLUMNS)
    lines += ["Flown on the EKF (`estimator = \"ekf\"`), its estimate and standard deviations:", ""]
    lines += table(EKF_COLUMNS)
    lines += ["## summary.json of a landing", ""]
    lines += table(LANDING_SUMMARY.items(), ("key", "meaning, unit"))
    lines += ["`path`:", ""] + table(LANDING_SUMMARY_PATH.items(), ("key", "meaning, unit"))
    lines += ["`approach`:", ""] + table(LANDING_SUMMARY_APPROACH.items(), ("key", "meaning, unit"))
    lines += ["`estimator`:", ""] + table(LANDING_SUMMARY_ESTIMATOR.items(), ("key", "meaning, unit"))
    lines += ["## summary.json of a 3-2-1-1", ""] + table(MANEUVER_SUMMARY.items(), ("key", "meaning, unit"))
    lines += ["## results.csv of a batch", ""] + table(RESULTS_COLUMNS.items(), ("column", "meaning, unit"))
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown(), end="")
