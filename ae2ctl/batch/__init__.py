"""Monte Carlo batches of landings (``ae2ctl batch``): :func:`run` -> DataFrame, :func:`load` (a batch folder's
``results.csv``)."""

from __future__ import annotations

from pathlib import Path

from .runner import load  # noqa: F401


def run(config, out_dir: str | Path | None = None, workers: int | None = None, report: bool = True, **options):
    """Fly a batch and return its results, one row per run (a pandas DataFrame with ``results.csv``'s columns).

    ``config``: a batch file's path, its tables as a dict (``{"runs": 20, "seed": 1, "vary": {...}}``) or a
    :class:`~ae2ctl.batch.config.BatchConfig`. ``out_dir``: the batch's folder (``results.csv``, resumed from;
    None: a temporary folder, removed after). ``workers``: local Dask workers (None: one per core). ``report``:
    write ``report.md`` and its figures into ``out_dir`` at the end, as ``ae2ctl batch`` does. ``options``: those of
    :func:`ae2ctl.batch.runner.run` (``scheduler``, ``limit``, ``aircraft``, ``keep_logs``, ``progress``).
    """
    from . import runner
    config = runner.batch_config(config)
    frame = runner.run(config, Path(out_dir) if out_dir is not None else None, workers, **options)
    if report and out_dir is not None:
        from .report import write_report
        write_report(Path(out_dir), config.criteria_object(runner.criteria_defaults(config.aircraft)))
    return frame
