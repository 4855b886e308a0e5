"""Instructions per step, raw JSBSim and the landing loop on the true state, counted by valgrind's callgrind.

    python benchmarks/instructions_per_step.py [--steps 1200]

``ae2ctl bench`` times steps; on a busy machine its ratio moves by +-20 % from run to run. Callgrind counts
the instructions a process executes, which do not depend on what else the machine does; with the string hashes
fixed and the address randomisation off (``setarch -R``) they repeat within about two percent, so two
versions of the code can be compared run against run. Each figure is the difference between two runs of the
same process that differ only in their number of steps (``--steps`` more in the second): the start-up (imports,
loading the aircraft, the trim) cancels. Raw: ``FGFDMExec.run()`` with the trim inputs held. Landing loop: the
default landing (``ae2ctl.land``) cut by ``max_duration_s``, on the approach. Needs valgrind (Debian's package);
takes about five minutes (four processes under callgrind, two at a time).
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

START_S = 4.0  # the shorter run's flight, s (the longer one flies --steps more)


def _child(kind: str, steps: int) -> None:
    """The process callgrind counts: ``steps`` JSBSim steps raw, or a landing cut after START_S plus ``steps``."""
    if kind == "raw":
        from ae2ctl.analysis.trim import trim_jsbsim
        from ae2ctl.scenarios.common import initial_from_trim, inputs_from_trim
        from ae2ctl.sim.fdm import Fdm
        fdm = Fdm("ae2")
        trim = trim_jsbsim(fdm, 20.0, 100.0)
        fdm.initialize(initial_from_trim(trim), inputs_from_trim(trim))
        run = fdm.exec.run
        for _ in range(steps):
            run()
    else:
        import ae2ctl
        ae2ctl.land(max_duration_s=START_S + steps / 120.0)


def _count(kind: str, steps: int) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        # setarch -R: the same addresses each run (object hashes, so set and dict layouts, follow them)
        done = subprocess.run(["setarch", platform.machine(), "-R",
                               "valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable,
                               __file__, "--child", kind, str(steps)], capture_output=True, text=True,
                              env=dict(os.environ, PYTHONHASHSEED="0"))  # str hashes, so dicts, the same each run
        found = re.search(r"Collected : (\d+)", done.stderr)
        if done.returncode != 0 or not found:
            raise SystemExit(f"callgrind failed for {kind}: {done.stderr.strip().splitlines()[-1:]}")
        return int(found.group(1))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=1200, help="the steps the second run adds (default 1200)")
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        _child(args.child[0], int(args.child[1]))
        return 0
    if not 120 <= args.steps <= 12000:
        print(f"--steps {args.steps}: expected 120..12000", file=sys.stderr)
        return 2
    base = int(START_S * 120)
    jobs = [("raw", base), ("raw", base + args.steps), ("loop", 0), ("loop", args.steps)]
    with ThreadPoolExecutor(2) as pool:
        raw0, raw1, loop0, loop1 = pool.map(lambda job: _count(*job), jobs)
    raw, loop = (raw1 - raw0) / args.steps, (loop1 - loop0) / args.steps
    print(f"  raw JSBSim                {raw:12,.0f} instructions per step")
    print(f"  landing loop (truth)      {loop:12,.0f} instructions per step")
    print(f"  ratio                     {raw / loop:12.3f}   (raw / loop: bench's steps-per-second ratio, "
          f"counted)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
