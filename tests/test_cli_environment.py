"""The command line's process settings: BLAS on one thread unless the user chose otherwise."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

pytestmark = [pytest.mark.subprocess]

_PROBE = ("import ae2ctl.cli.main, os, numpy; "
          "print(os.environ['OPENBLAS_NUM_THREADS'], os.environ['OMP_NUM_THREADS'], os.environ['MKL_NUM_THREADS'])")


@pytest.mark.parametrize("exported, expected", [(None, "1 1 1"), ("2", "2 1 1")])
def test_the_command_line_runs_blas_on_one_thread_unless_the_user_set_it(exported, expected):
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                          "MKL_NUM_THREADS")}
    if exported is not None:
        env["OPENBLAS_NUM_THREADS"] = exported
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == expected.split()
