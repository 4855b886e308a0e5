"""Peak memory of batch runs flown in one process without Dask (is the run loop itself flat?).

    python benchmarks/run_memory.py [--runs 160]

Flies the runs of examples/dispersion.toml with ae2ctl.batch.runner.fly_run in this process (one FDM reused)
and prints the peak RSS (MB) after each quarter. Not a test: it takes about a minute.
"""

import argparse
import resource
from pathlib import Path

from ae2ctl.core.progress import Progress
from ae2ctl.batch import runner
from ae2ctl.batch.config import load_config


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=160)
    args = parser.parse_args()
    config = load_config(Path(__file__).parent.parent / "examples" / "dispersion.toml")
    peaks, progress = [], Progress(args.runs, "runs", counted_as=None)
    for i in range(args.runs):
        runner.fly_run(i, config.text, "ae2")
        progress.advance()
        if (i + 1) % max(1, args.runs // 4) == 0:
            peaks.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)
    print("peak RSS by quarter (MB):", ", ".join(f"{p:.1f}" for p in peaks))


if __name__ == "__main__":
    main()
