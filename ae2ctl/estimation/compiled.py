"""The EKF's numerical core compiled to machine code with numba (``@jit``), so that the filter's per-step path costs
a few microseconds instead of Python's hundreds.

``jit`` is ``numba.njit`` with the compiled code cached beside the sources (``__pycache__``): the first run on a
machine compiles it (about 50 s of one core), later runs load it. Functions decorated with it stay callable from Python with the
same arguments and results (numpy float64 arrays and floats); the tests call them so, against finite differences
and filterpy's statements of the equations. Setting ``NUMBA_DISABLE_JIT=1`` runs the same functions as plain
Python (slow; for a debugger).
"""

from __future__ import annotations

from numba import njit

jit = njit(cache=True, nogil=True)
