"""Each turbulence batch's success rate and its statistics as autoland is certified, one row per batch folder (each
written by `ae2ctl batch examples/turbulence_<condition>.toml --out DIR`): docs/results/turbulence_batches.md.

    python benchmarks/turbulence_batches.py DIR [DIR ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ae2ctl.batch.report import clopper_pearson
from ae2ctl.batch.runner import load
from ae2ctl.batch.statistics import judge


def row(folder: Path) -> str:
    frame = load(folder)
    flown = frame[~frame["refused"].astype(bool)]
    ok = int(flown["success"].astype(bool).sum())
    low, high = clopper_pearson(ok, len(flown))
    target = float(np.nanmedian(flown["target_x_m"])) if len(flown) else 100.0
    stats = {s.name: s for s in judge(flown, target)}
    cell = lambda name: f"{stats[name].value}{'' if stats[name].holds else ' (no)'}"  # noqa: E731
    met = all(s.holds for s in stats.values())
    return (f"| {folder.name} | {len(flown)} | {ok} ({ok / len(flown):.0%}, {low:.0%}-{high:.0%}) | "
            f"{cell('structure strikes')} | {cell('runs without a touchdown')} | {cell('sink mean')} | {cell('sink 95th percentile')} | "
            f"{cell('sink maximum')} | {cell('along-runway error, mean +- 2 sd')} | "
            f"{cell('cross-track, mean +- 2 sd')} | {cell('bank (absolute) 95th percentile')} | "
            f"{'met' if met else 'not met'} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path)
    args = parser.parse_args()
    print("| batch | flown | within the criteria (95 % CP) | structure strikes | no touchdown | sink mean | sink 95th pct | sink max | "
          "along-runway mean +- 2 sd | cross-track mean +- 2 sd | abs(bank) 95th pct | statistical criteria |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for folder in args.folders:
        print(row(folder))


if __name__ == "__main__":
    main()
