"""Monte Carlo batches of landings on Dask distributed: deterministic, resumable, nothing finished lost.

:func:`run` maps the runs of a :class:`~ae2ctl.batch.config.BatchConfig` onto a Dask cluster (a
``LocalCluster`` of processes with one thread each, or an existing scheduler). Each worker process builds
its JSBSim FDM once (JSBSim objects cannot be pickled) and reuses it for every run it gets. Tasks are
submitted with ``pure=False`` (Dask would otherwise merge identical calls); a run that raises is flown once
more in its worker, then recorded as crashed; a run whose worker dies is rescheduled by Dask once (a local
cluster's ``distributed.scheduler.allowed-failures`` is set to 1; a remote scheduler's own setting applies),
then recorded as failed with the reason; ``worker_max_rss_mb`` records each run's worker's peak memory, so a
batch shows whether it stays flat. Each finished run is appended to
``DIR/results.csv`` as one line in one ``write`` of a file opened for appending, flushed at once: an
interrupted batch (Ctrl-C, a kill of the client or a worker) loses only the runs in flight, and the same
command on the same folder flies only the runs not yet there.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
import resource
import time
from pathlib import Path

from ..core.errors import UserError
from .config import BatchConfig

RESULT_KEYS = ("touchdown_x_m", "touchdown_y_m", "touchdown_sink_mps", "touchdown_theta_deg", "touchdown_phi_deg",
               "touchdown_Vt_mps", "touchdown_psi_deg", "touchdown_drift_mps", "touchdown_crab_deg",
               "touchdown_t_s", "target_x_m", "target_sink_mps")

_WORKER_FDMS: dict = {}
KG_TO_LB, M_TO_IN = 1.0 / 0.45359237, 1.0 / 0.0254  # one FDM and model per aircraft in each worker process


def fly_run(index: int, config_text: str, aircraft: str, keep_logs_dir: str | None = None) -> dict:
    """One run of a batch, in a worker; a run that raises is flown once more, then recorded as crashed.

    (Catching here rather than letting Dask retry an erred task: a task error's traceback travels to the
    client, and a test that injected one hung the client in distributed's error handling.)
    """
    first = None
    for _attempt in range(2):
        try:
            return _fly_run(index, config_text, aircraft, keep_logs_dir)
        except Exception as exc:  # noqa: BLE001 - any failure of one run is that run's, not the batch's
            first = first or exc
            _WORKER_FDMS.clear()  # the next attempt starts from a fresh FDM
    return {"run": index, "success": False, "refused": False,
            "failure_reasons": f"run crashed twice: {first.__class__.__name__}: {first}"}


def _fly_run(index: int, config_text: str, aircraft: str, keep_logs_dir: str | None = None) -> dict:
    """One run: its scenario from the config and its index, flown on this process's FDM.

    A scenario that cannot be flown (a UserError: e.g. a start too close to the glideslope) is a refused
    run with its reason, not an error.
    """
    from ..airframe.generate import scale_property
    from ..airframe.model import model_for
    from ..scenarios.landing import run_landing
    from ..sim.fdm import Fdm
    from .config import parse_config

    config = parse_config(config_text)
    row: dict = {"run": index}
    if aircraft not in _WORKER_FDMS:
        fdm = Fdm(aircraft)
        _WORKER_FDMS[aircraft] = (fdm, model_for(fdm))
    fdm, model = _WORKER_FDMS[aircraft]
    from ..scenarios.profile import profile_for
    profile = profile_for(model)
    try:
        scenario, drawn = config.run_scenario(index, profile.scenario)
    except UserError as exc:
        row.update(success=False, refused=True, failure_reasons=str(exc))
        return row
    row.update(drawn)
    scales = config.run_model_scale(index)
    row.update({f"scale.{g}": v for g, v in scales.items()})
    out = Path(keep_logs_dir) / f"{index:05d}" if keep_logs_dir else None
    # the airplane JSBSim flies differs from the model the autopilot inverts (which stays nominal)
    fdm.properties_after_reset = {scale_property(g): v for g, v in scales.items()}
    payload = config.run_payload(index)
    if payload is not None:
        row["payload_mass_kg"], row["payload_x_m"] = payload
        fdm.properties_after_reset["inertia/pointmass-weight-lbs"] = payload[0] * KG_TO_LB
        fdm.properties_after_reset["inertia/pointmass-location-X-inches"] = payload[1] * M_TO_IN
    try:
        landing = run_landing(scenario, out, aircraft, fdm=fdm, model=model,
                              criteria=config.criteria_object(profile.criteria), figures=False)
    except UserError as exc:
        row.update(success=False, refused=True, failure_reasons=str(exc))
        return row
    finally:
        fdm.properties_after_reset = {}
        fdm["inertia/pointmass-weight-lbs"] = 0.0  # a reset may not take the payload off: the next run flies nominal
        fdm["inertia/pointmass-location-X-inches"] = 0.0
    s = landing.summary
    row.update({k: s.get(k, math.nan) for k in RESULT_KEYS})
    row.update(success=bool(s["success"]), refused=False, failure_reasons="; ".join(s["failure_reasons"]))
    row["worker_max_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kB
    return row


def _columns(config: BatchConfig) -> list[str]:
    scales = [f"scale.{g}" for g in config.aero_scale_groups] if config.aero_scale_sd else []
    if config.payload_mass_sd_kg or config.payload_x_sd_m:
        scales += ["payload_mass_kg", "payload_x_m"]
    return (["run", "seed"] + [d.key for d in config.vary] + scales + list(RESULT_KEYS)
            + ["success", "refused", "failure_reasons", "worker_max_rss_mb"])


def _line(columns: list[str], row: dict) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(["" if row.get(c) is None else row.get(c, "") for c in columns])
    return buffer.getvalue()


def finished_runs(results: Path) -> set[int]:
    """The run indices already in ``results.csv`` (a last line cut off by a kill is ignored)."""
    if not results.exists():
        return set()
    text = results.read_text()
    if text and not text.endswith("\n"):
        text = text[:text.rfind("\n") + 1]  # the line being written when the batch was killed
        results.write_text(text)
    rows = list(csv.DictReader(io.StringIO(text)))
    return {int(r["run"]) for r in rows}


def prepare_folder(config: BatchConfig, out_dir: Path) -> Path:
    """Make or check DIR: a folder of another configuration is refused, naming the first difference."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"--out {out_dir}: is a file, not a folder: name a folder for the batch")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / ".ae2ctl-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise UserError(f"--out {out_dir}: cannot be written ({exc.strerror or exc}): choose another folder") from None
    saved = out_dir / "batch.toml"
    if saved.exists():
        if saved.read_text() != config.text:
            old, new = saved.read_text().splitlines(), config.text.splitlines()
            first = next((f"line {i + 1}: {a!r} -> {b!r}" for i, (a, b) in enumerate(zip(old, new)) if a != b),
                         f"{len(old)} lines -> {len(new)} lines")
            raise UserError(f"--out {out_dir}: holds a batch of another configuration ({first}): use another "
                            f"folder, or the same configuration to resume")
    else:
        tmp = saved.with_suffix(".toml.tmp")
        tmp.write_text(config.text)
        os.replace(tmp, saved)
    return out_dir / "results.csv"


# a dead worker's run is tried twice; a worker holds one run at a time, so its death takes no other run. What grew a
# worker ~1.3 MB per 100 runs (counted in a worker, objects by kind): Dask's statistical profiler, a call tree
# sampled every 10 ms and kept, and its debugging log of each task's events (with the task's arguments: the
# configuration's text, 1,000 kept). The profiler off and the log short, a worker's memory is flat.
WORKER_CONFIG = {"distributed.scheduler.allowed-failures": 1, "distributed.scheduler.worker-saturation": 1.0,
                 "distributed.worker.profile.enabled": False, "distributed.admin.low-level-log-length": 50}


def local_cluster(workers: int):
    """A Dask LocalCluster of ``workers`` processes of one thread each, with :data:`WORKER_CONFIG`."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(WORKER_CONFIG):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)


def run(config: "BatchConfig | str | Path", out_dir: Path | None = None, workers: int | None = None,
        scheduler: str | None = None, limit: int | None = None, aircraft: str | None = None, keep_logs: bool = False,
        progress: bool = True):
    """Fly the batch's runs not yet in ``out_dir/results.csv``; returns every finished row (pandas DataFrame).

    ``config``: a :class:`BatchConfig` or the path of a configuration file. ``out_dir`` None: the batch is flown in
    a temporary folder, removed after its rows are read (nothing to resume from; for scripts that only want the
    frame). The aircraft is the configuration's (``aircraft = ...``, the AE-2 by default): the folder's copy of
    the configuration then says what its runs flew. ``aircraft``, when given, must be the same.
    """
    if not isinstance(config, BatchConfig):
        from .config import load_config
        config = load_config(Path(config))
    if out_dir is None:
        import tempfile
        with tempfile.TemporaryDirectory(prefix="ae2ctl-batch-") as folder:
            return run(config, Path(folder) / "batch", workers, scheduler, limit, aircraft, keep_logs, progress)
    if aircraft is not None and aircraft != config.aircraft:
        raise UserError(f"--aircraft {aircraft}: the configuration flies {config.aircraft!r}; set aircraft = "
                        f"{aircraft!r} in it (its folder keeps the configuration with the runs)")
    aircraft = config.aircraft
    from distributed import Client, as_completed

    results = prepare_folder(config, out_dir)
    columns = _columns(config)
    done = finished_runs(results)
    todo = [i for i in range(config.runs) if i not in done]
    if limit is not None:
        todo = todo[:limit]
    if not results.exists():
        results.write_text(",".join(columns) + "\n")
    cluster = None
    if todo:
        if scheduler:
            try:
                client = Client(scheduler, timeout="10s")
            except OSError as exc:
                raise UserError(f"--scheduler {scheduler}: no Dask scheduler answered within 10 s ({exc}): start "
                                f"one (`dask scheduler`) or leave the flag out for a local cluster") from None
        else:
            cluster = local_cluster(workers or os.cpu_count() or 1)
            client = Client(cluster)
        try:
            logs = str(Path(out_dir) / "runs") if keep_logs else None
            futures = [client.submit(fly_run, i, config.text, aircraft, logs, pure=False, retries=1,
                                     key=f"ae2ctl-run-{i}-{time.time_ns()}") for i in todo]
            index_of = {f.key: i for f, i in zip(futures, todo)}
            start, successes, finished = time.monotonic(), 0, 0
            with results.open("a") as handle:
                for future in as_completed(futures):
                    try:
                        row = future.result()
                    except Exception as exc:  # its workers died (Dask's KilledWorker)
                        row = {"run": index_of[future.key], "success": False, "refused": False,
                               "failure_reasons": f"run crashed: {exc.__class__.__name__}: {exc}"}
                    handle.write(_line(columns, row))  # one line, one write: appended whole
                    handle.flush()
                    os.fsync(handle.fileno())
                    future.release()  # the worker may forget the result: memory stays flat over a batch
                    finished += 1
                    successes += bool(row.get("success"))
                    if progress:
                        elapsed = time.monotonic() - start
                        left = elapsed / finished * (len(todo) - finished)
                        _show_progress(finished, len(todo), successes, left)
            if progress and sys.stderr.isatty():
                print(file=sys.stderr)  # the line after the bar redrawn in place
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return load(out_dir)


def load(out_dir: Path):
    """``results.csv`` of a batch folder as a DataFrame, one row per finished run, sorted by run."""
    import pandas as pd
    path = Path(out_dir) / "results.csv"
    if not path.exists():
        raise UserError(f"{out_dir}: no results.csv: not a batch folder (run `ae2ctl batch CONFIG --out {out_dir}`)")
    finished_runs(path)  # drops a line cut off by a kill
    frame = pd.read_csv(path)
    return frame.sort_values("run").reset_index(drop=True)


def progress_line(finished: int, total: int, successes: int, left_s: float, width: int = 24) -> str:
    """``[#########---------------]  40/100 runs, 38 within the criteria (95 %), 1 min 20 s left``."""
    filled = int(width * finished / total) if total else width
    left = f"{int(left_s // 60)} min {int(left_s % 60)} s" if left_s >= 60 else f"{left_s:.0f} s"
    share = f" ({100.0 * successes / finished:.0f} %)" if finished else ""
    return (f"[{'#' * filled}{'-' * (width - filled)}] {finished:>{len(str(total))}}/{total} runs, {successes} "
            f"within the criteria{share}, {left} left")


def _show_progress(finished: int, total: int, successes: int, left_s: float) -> None:
    """The progress bar on stderr (stdout stays the batch's JSON): redrawn in place on a terminal; elsewhere (a log,
    a CI job) a line at each tenth of the runs."""
    line = progress_line(finished, total, successes, left_s)
    if sys.stderr.isatty():
        print(f"\r{line}", end="", file=sys.stderr, flush=True)
    elif finished == total or finished % max(1, total // 10) == 0:
        print(line, file=sys.stderr, flush=True)


def summary_json(frame) -> str:
    """A short JSON of a batch's results (for the CLI)."""
    flown = frame[~frame["refused"].astype(bool)]
    return json.dumps({"runs": int(len(frame)), "refused": int(frame["refused"].astype(bool).sum()),
                       "within_criteria": int(flown["success"].astype(bool).sum())})
