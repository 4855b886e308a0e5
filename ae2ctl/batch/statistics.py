"""Landings judged as autoland is certified: statistics of a batch's touchdowns against limits, not each landing.

AC 20-57A demonstrates touchdown dispersion as 2-sigma windows; AC 120-28D states limits as probabilities of exceeding
them (1e-6 for a structural one). :class:`StatisticalCriteria` is the turbulence criteria set (its defaults):

- no structure strike and no run without a touchdown, in any run;
- touchdown sink: mean <= 0.4 m/s, 95th percentile <= 0.8 m/s, maximum <= 1.5 m/s (the gear's limit: the generated
  gear is JSBSim's spring-damper contacts, which never fail, so 1.5 m/s is a structural limit assumed here, three times
  the per-landing criterion);
- along-runway error: mean +- 2 sd within +-10 m of the target; cross-track: mean +- 2 sd within +-1 m;
- the bank's absolute value at touchdown: 95th percentile <= 5 deg;

and, for information, the 1e-6 extrapolation of each (mean + 4.75 sd of a normal fit, z of a one-sided 1e-6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Z_1E6 = 4.753424  # scipy.stats.norm.isf(1e-6)


@dataclass(frozen=True)
class StatisticalCriteria:
    """Limits on a batch's touchdown statistics (SI, degrees)."""

    max_sink_mean_mps: float = 0.4
    max_sink_p95_mps: float = 0.8
    max_sink_mps: float = 1.5
    along_window_m: float = 10.0  # mean +- 2 sd of the along-runway error within +-this of the target
    cross_window_m: float = 1.0  # mean +- 2 sd of the cross-track position within +-this
    max_bank_p95_deg: float = 5.0


@dataclass(frozen=True)
class Statistic:
    """One line of the judgement: what, its value, its limit, whether it holds, and its 1e-6 extrapolation."""

    name: str
    value: str
    limit: str
    holds: bool
    extrapolated_1e6: str = "-"


def _window(values: np.ndarray) -> tuple[float, float]:
    mean, sd = float(np.mean(values)), float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
    return mean - 2.0 * sd, mean + 2.0 * sd


def judge(flown, target_x_m: float, criteria: StatisticalCriteria = StatisticalCriteria()) -> list[Statistic]:
    """The statistics of the flown runs (a results.csv frame without the refused ones) against ``criteria``."""
    reasons = flown["failure_reasons"].fillna("").astype(str)
    struck = int(reasons.str.contains("structure contact").sum())
    touchdown_x = flown["touchdown_x_m"].to_numpy(float)
    no_touchdown = int((~np.isfinite(touchdown_x)).sum())
    touched = flown[np.isfinite(touchdown_x)]
    sink = touched["touchdown_sink_mps"].to_numpy(float)
    along = touched["touchdown_x_m"].to_numpy(float) - target_x_m
    cross = touched["touchdown_y_m"].to_numpy(float)
    bank = np.abs(touched["touchdown_phi_deg"].to_numpy(float))
    c = criteria
    out = [Statistic("structure strikes", f"{struck} of {len(flown)}", "0", struck == 0),
           Statistic("runs without a touchdown", f"{no_touchdown} of {len(flown)}", "0", no_touchdown == 0)]
    if not len(touched):
        return out

    def tail(values: np.ndarray, unit: str) -> str:
        sd = float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
        return f"{float(np.mean(values)) + Z_1E6 * sd:.2f} {unit}"

    mean_sink, p95_sink, max_sink = float(np.mean(sink)), float(np.percentile(sink, 95)), float(np.max(sink))
    out += [Statistic("sink mean", f"{mean_sink:.2f} m/s", f"<= {c.max_sink_mean_mps:g} m/s",
                      mean_sink <= c.max_sink_mean_mps, tail(sink, "m/s")),
            Statistic("sink 95th percentile", f"{p95_sink:.2f} m/s", f"<= {c.max_sink_p95_mps:g} m/s",
                      p95_sink <= c.max_sink_p95_mps),
            Statistic("sink maximum", f"{max_sink:.2f} m/s", f"<= {c.max_sink_mps:g} m/s", max_sink <= c.max_sink_mps)]
    for name, values, window in (("along-runway error", along, c.along_window_m), ("cross-track", cross,
                                                                                      c.cross_window_m)):
        lo, hi = _window(values)
        mean, sd = float(np.mean(values)), float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
        out.append(Statistic(f"{name}, mean +- 2 sd", f"{lo:+.2f}..{hi:+.2f} m", f"within +-{window:g} m",
                             -window <= lo and hi <= window, f"{mean - Z_1E6 * sd:+.2f}..{mean + Z_1E6 * sd:+.2f} m"))
    p95_bank = float(np.percentile(bank, 95))
    out.append(Statistic("bank (absolute) 95th percentile", f"{p95_bank:.1f} deg", f"<= {c.max_bank_p95_deg:g} deg",
                         p95_bank <= c.max_bank_p95_deg, tail(bank, "deg")))
    return out


def markdown(statistics: list[Statistic]) -> list[str]:
    """The judgement as a Markdown table, and its verdict."""
    lines = ["| statistic | value | limit | holds | 1e-6 extrapolation (mean +- 4.75 sd) |", "|---|---|---|---|---|"]
    lines += [f"| {s.name} | {s.value} | {s.limit} | {'yes' if s.holds else '**no**'} | {s.extrapolated_1e6} |"
              for s in statistics]
    verdict = all(s.holds for s in statistics)
    return lines + ["", f"Statistical criteria (AC 20-57A / AC 120-28D style): **{'met' if verdict else 'not met'}**."]
