"""Wall time of the main job, as a user waits for it: `ae2ctl land` with and without figures.

    python benchmarks/land_wall_time.py [--repeats N]

Each command runs N times in a fresh process (imports, JSBSim load, trim, flight, files); the
best and the median are printed. A benchmark, not a test: this machine is noisy.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ae2ctl.core.progress import Progress


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    exe = shutil.which("ae2ctl", path=str(Path(sys.executable).parent)) or "ae2ctl"
    scratch = Path(tempfile.mkdtemp())
    progress = Progress(2 * args.repeats, "runs of ae2ctl land", counted_as=None)
    for label, extra in (("ae2ctl land", []), ("ae2ctl land --no-figures", ["--no-figures"])):
        times = []
        for i in range(args.repeats):
            t0 = time.perf_counter()
            subprocess.run([exe, "land", *extra, "--out", str(scratch / f"run{i}")], check=True,
                           stdout=subprocess.DEVNULL)
            times.append(time.perf_counter() - t0)
            progress.advance()
        print(f"{label:28s} best {min(times):.2f} s, median {statistics.median(times):.2f} s ({args.repeats} runs)")
    shutil.rmtree(scratch)


if __name__ == "__main__":
    main()
