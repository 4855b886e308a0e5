"""Dask worker preload for tests/test_batch.py: writing run 2's log.csv fails as on a full disk (ENOSPC)."""

import errno

from ae2ctl.sim.log import RunLog

_original = RunLog.__dict__.get("_unpatched_write_csv", RunLog.write_csv)
RunLog._unpatched_write_csv = _original


def write_csv(self, path, *args, **kwargs):
    if path.parent.name == "00002":
        raise OSError(errno.ENOSPC, "No space left on device", str(path))
    return _original(self, path, *args, **kwargs)


RunLog.write_csv = write_csv
