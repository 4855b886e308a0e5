"""Dask worker preload for tests/test_batch.py: run 2 kills its worker process, each time it is tried."""

import os

from ae2ctl.batch.config import BatchConfig

_original = BatchConfig.__dict__.get("_unpatched_run_scenario_death", BatchConfig.run_scenario)
BatchConfig._unpatched_run_scenario_death = _original


def run_scenario(self, index, *args, **kwargs):
    if index == 2:
        os._exit(3)
    return _original(self, index, *args, **kwargs)


BatchConfig.run_scenario = run_scenario
