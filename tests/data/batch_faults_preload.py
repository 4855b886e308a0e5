"""Dask worker preload for tests/test_batch.py: run 1's scenario raises, each time it is asked for."""

from ae2ctl.batch.config import BatchConfig

# Dask may load a preload more than once in a process: patch the original only
_original = BatchConfig.__dict__.get("_unpatched_run_scenario", BatchConfig.run_scenario)
BatchConfig._unpatched_run_scenario = _original


def run_scenario(self, index, *args, **kwargs):
    if index == 1:
        raise RuntimeError("injected fault")
    return _original(self, index, *args, **kwargs)


BatchConfig.run_scenario = run_scenario
