"""A batch's report (``DIR/report.md`` and figures), from ``results.csv`` alone (``ae2ctl report DIR``).

Success rate with its 95 % Clopper-Pearson interval, the touchdown x-y scatter with the criteria's box
(thesis Figs. 5.8, 5.11), pitch and sink-rate histograms (5.9-5.10, 5.12-5.13), touchdown-error
statistics (mean, sd, 99th percentile), the failure reasons counted, and the statistics as autoland is certified
(:mod:`~ae2ctl.batch.statistics`).
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import numpy as np

from ..scenarios.landing_scenario import LandingCriteria
from .statistics import judge, markdown as statistics_markdown


def clopper_pearson(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """The exact (Clopper-Pearson) interval of a binomial proportion."""
    from scipy.stats import beta
    if trials == 0:
        return 0.0, 1.0
    a = 1.0 - confidence
    low = 0.0 if successes == 0 else float(beta.ppf(a / 2, successes, trials - successes + 1))
    high = 1.0 if successes == trials else float(beta.ppf(1 - a / 2, successes + 1, trials - successes))
    return low, high


def _reason_kind(reason: str) -> str:
    """A failure reason without its numbers and limits: "touchdown +12.3 m from the target along the runway
    (limit 10 m)" -> "touchdown m from the target along the runway"."""
    text = re.sub(r"\(limit[^)]*\)", "", reason)
    text = re.sub(r"[-+]?\d[\d.]*(e[-+]?\d+)?", "", text)
    text = re.sub(r"at t = s|, x = m", "", text)
    return " ".join(text.split()).strip(" :,") or reason


def touchdown_scatter(touched, criteria: LandingCriteria, target_x_m: float):
    """The touchdowns in the runway frame (x from the target, y from the centre line) with the criteria's box, as a
    matplotlib Figure. The axes span the criteria three times over, or the touchdowns' 99th percentile if wider;
    touchdowns beyond the axes are counted in the title (the farthest named), so one landing a kilometre short
    does not shrink the box to a dot."""
    import matplotlib.pyplot as plt

    dx = touched["touchdown_x_m"].to_numpy(float) - target_x_m
    dy = touched["touchdown_y_m"].to_numpy(float)
    good = touched["success"].astype(bool).to_numpy()
    x_lim = max(3.0 * criteria.max_along_error_m, 1.2 * float(np.percentile(np.abs(dx), 99))) if len(dx) else 1.0
    y_lim = max(3.0 * criteria.max_cross_error_m, 1.2 * float(np.percentile(np.abs(dy), 99))) if len(dy) else 1.0
    beyond = (np.abs(dx) > x_lim) | (np.abs(dy) > y_lim)
    fig = plt.figure(figsize=(8, 5))
    ax = fig.subplots()
    ax.plot(dx[good], dy[good], ".", ms=3, label="within the criteria")
    ax.plot(dx[~good], dy[~good], "x", ms=4, label="outside")
    ax.add_patch(plt.Rectangle((-criteria.max_along_error_m, -criteria.max_cross_error_m), 2 * criteria.max_along_error_m,
                               2 * criteria.max_cross_error_m, fill=False, linestyle="--", label="criteria"))
    ax.set_xlim(-x_lim, x_lim)
    ax.set_ylim(-y_lim, y_lim)
    ax.set_xlabel("touchdown x - target (m)")
    ax.set_ylabel("touchdown y (m)")
    if beyond.any():
        far = int(np.argmax(np.hypot(dx / x_lim, dy / y_lim)))
        ax.set_title(f"{int(beyond.sum())} touchdowns beyond the axes (the farthest at x - target = {dx[far]:.0f} m, "
                     f"y = {dy[far]:.1f} m)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)  # off the criteria box
    fig.subplots_adjust(left=0.1, right=0.78)
    return fig


def write_report(out_dir: Path, criteria: LandingCriteria = LandingCriteria()) -> Path:
    """Write ``report.md`` and its figures into the batch folder; returns the report's path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .runner import load

    out_dir = Path(out_dir)
    frame = load(out_dir)
    refused = frame["refused"].astype(bool)
    flown = frame[~refused]
    touched = flown[np.isfinite(flown["touchdown_x_m"])]
    n, ok = len(flown), int(flown["success"].astype(bool).sum())
    low, high = clopper_pearson(ok, n)
    target = float(touched["target_x_m"].iloc[0]) if len(touched) else 100.0

    fig = touchdown_scatter(touched, criteria, target)
    fig.savefig(out_dir / "touchdown_scatter.png", dpi=90)
    plt.close(fig)

    fig = plt.figure(figsize=(9, 4))
    ax1, ax2 = fig.subplots(1, 2)
    ax1.hist(touched["touchdown_theta_deg"], bins=30)
    for limit in criteria.pitch_range_deg:
        ax1.axvline(limit, linestyle="--", color="k")
    ax1.set_xlabel("touchdown pitch (deg); dashed: the criteria's range")
    ax1.set_ylabel("runs")
    ax2.hist(touched["touchdown_sink_mps"], bins=30)
    ax2.axvline(criteria.max_sink_mps, linestyle="--", color="k")
    ax2.set_xlabel("touchdown sink rate (m/s); dashed: the criterion")
    ax2.set_ylabel("runs")
    fig.tight_layout()
    fig.savefig(out_dir / "touchdown_histograms.png", dpi=90)
    plt.close(fig)

    def stats(values) -> str:
        v = np.asarray(values, dtype=float)
        v = v[np.isfinite(v)]
        if not len(v):
            return "| - | - | - |"
        return f"| {v.mean():.2f} | {v.std():.2f} | {np.percentile(np.abs(v), 99):.2f} |"

    every_reason = [r for rs in flown["failure_reasons"].dropna() for r in str(rs).split("; ") if r]
    reasons = Counter(_reason_kind(r) for r in every_reason)
    example: dict[str, str] = {}
    for r in every_reason:  # the first run's own words for each kind
        example.setdefault(_reason_kind(r), r)
    refusals = Counter(_reason_kind(str(r).split(":")[1] if ":" in str(r) else str(r))
                       for r in frame[refused]["failure_reasons"].dropna())
    lines = [f"# Batch report ({out_dir})", "",
             f"{len(frame)} runs finished; {int(refused.sum())} refused (scenarios that cannot be flown); "
             f"{n} flown, {ok} within the criteria: **{ok / n:.1%}** (95 % Clopper-Pearson interval "
             f"{low:.1%}-{high:.1%}).".replace("nan%", "-") if n else f"{len(frame)} runs finished, none flown.", "",
             "| touchdown | mean | sd | 99th percentile of abs |", "|---|---|---|---|",
             "| along-runway error (m) " + stats(touched["touchdown_x_m"] - target),
             "| cross-track (m) " + stats(touched["touchdown_y_m"]),
             "| sink rate (m/s) " + stats(touched["touchdown_sink_mps"]),
             "| pitch (deg) " + stats(touched["touchdown_theta_deg"]),
             "| bank (deg) " + stats(touched["touchdown_phi_deg"]), ""]
    if "go_arounds" in flown and n:
        went = flown[flown["go_arounds"].fillna(0) > 0]
        lines += [f"Go-arounds: {len(went)} of the {n} flown runs went around ({int(went['success'].sum())} of them "
                  f"then landed within the criteria)." if len(went) else f"Go-arounds: none of the {n} flown runs.", ""]
    lines += ["Failure reasons (a run may have several):", ""]
    lines += [f"- {kind}: {count} (for example: {example[kind]})" for kind, count in reasons.most_common()] or \
        ["- none"]
    if n:
        lines += ["", "Judged as autoland is certified, on the statistics of the flown runs (the turbulence criteria set, "
                  "`ae2ctl.batch.statistics`):", ""]
        lines += statistics_markdown(judge(flown, target))
    if refusals:
        lines += ["", "Refused runs (their sampled scenario cannot be flown), by reason:", ""]
        lines += [f"- {kind}: {count}" for kind, count in refusals.most_common()]
    lines += ["", "![touchdown scatter](touchdown_scatter.png)", "", "![histograms](touchdown_histograms.png)", ""]
    path = out_dir / "report.md"
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines))
    tmp.replace(path)
    return path
