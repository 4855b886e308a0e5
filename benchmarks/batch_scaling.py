"""Batch throughput: the same landings with 1 and with 2 local workers, in one command.

    python benchmarks/batch_scaling.py [--runs 40] [--config examples/dispersion.toml]

Flies the first --runs runs of the configuration into two fresh temporary folders, one worker then two,
and prints runs per second of each, their ratio and the time 1,000 such landings would take on 2 workers.
Not a test: it takes a minute or more and reports what it measures.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from ae2ctl.batch.config import load_config
from ae2ctl.batch.runner import run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=40)
    parser.add_argument("--config", type=Path, default=Path(__file__).parent.parent / "examples" / "dispersion.toml")
    args = parser.parse_args()
    config = load_config(args.config)
    rates = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            frame = run(config, Path(tmp), workers=workers, limit=args.runs, progress=False)
            elapsed = time.perf_counter() - start
        rates[workers] = len(frame) / elapsed
        print(f"{workers} worker(s): {len(frame)} runs in {elapsed:.1f} s = {rates[workers]:.2f} runs/s "
              f"({int(frame['success'].astype(bool).sum())} within the criteria)", flush=True)
    print(f"2 workers / 1 worker: {rates[2] / rates[1]:.2f}x (target >= 1.8); 1,000 landings on 2 workers: "
          f"{1000 / rates[2] / 60:.1f} min (target < 10)")


if __name__ == "__main__":
    main()
