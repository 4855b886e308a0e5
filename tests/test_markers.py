"""The markers' check of tests/conftest.py: a test that uses JSBSim or a process without its marker fails, naming it;
with the marker it passes. Run in a pytester sandbox whose conftest is the project's."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest_plugins = ["pytester"]
pytestmark = [pytest.mark.subprocess]

CONFTEST = (Path(__file__).parent / "conftest.py").read_text()
PYPROJECT_MARKERS = """
[pytest]
addopts = --strict-markers
markers =
    slow: slow
    jsbsim: jsbsim
    dask: dask
    subprocess: subprocess
"""


@pytest.mark.slow
@pytest.mark.parametrize("body, marker", [
    ("import jsbsim\n    jsbsim.FGFDMExec(None)", "jsbsim"),
    ("import subprocess, sys\n    subprocess.run([sys.executable, '-c', 'pass'])", "subprocess"),
])
def test_a_test_without_the_marker_of_what_it_used_fails_naming_it_and_with_it_passes(pytester, body, marker):
    pytester.makeconftest(CONFTEST)
    pytester.makeini(PYPROJECT_MARKERS)
    pytester.makepyfile(test_sandbox=f"""
import pytest

def test_unmarked():
    {body}

@pytest.mark.{marker}
def test_marked():
    {body}

def test_plain():
    assert 1 + 1 == 2
""")
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(passed=3, errors=1)
    result.stdout.fnmatch_lines([f"*test_unmarked needs the marker(s) {marker}*"])
