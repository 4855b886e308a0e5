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

import contextlib
import csv
import io
import json
import math
import os
import sys
import resource
import signal
import threading
import time
from dataclasses import replace
from pathlib import Path

from ..core.errors import OutputError, UserError
from ..core.progress import Progress, progress_line  # noqa: F401 - progress_line: the batch's line, for its tests
from .config import BatchConfig

RESULT_KEYS = ("touchdown_x_m", "touchdown_y_m", "touchdown_sink_mps", "touchdown_theta_deg", "touchdown_phi_deg",
               "touchdown_Vt_mps", "touchdown_psi_deg", "touchdown_drift_mps", "touchdown_crab_deg",
               "touchdown_t_s", "target_x_m", "target_sink_mps", "go_arounds")

# the log rate (Hz) of a run whose log is not kept (no --keep-logs): a row a second instead of every step, as
# nothing reads it (the row of results.csv comes from the touchdown and the run's result, never from its log)
UNKEPT_LOG_RATE_HZ = 1.0

OUTPUT_ERROR = "output_error"  # a worker's row key: the run's files could not be written (the row is no result)
_WORKER_FDMS: dict = {}  # one FDM and model per aircraft in each worker process


def fly_run(index: int, config_text: str, aircraft: str, keep_logs_dir: str | None = None) -> dict:
    """One run of a batch, in a worker; a run that raises is flown once more, then recorded as crashed.

    (Catching here rather than letting Dask retry an erred task: a task error's traceback travels to the
    client, and a test that injected one hung the client in distributed's error handling.)
    """
    first = None
    for _attempt in range(2):
        try:
            return _fly_run(index, config_text, aircraft, keep_logs_dir)
        except OutputError as exc:  # its log could not be written (a full disk): not a result; the batch stops
            return {"run": index, OUTPUT_ERROR: str(exc)}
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
    from ..analysis.identify import model_for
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
    payload = config.run_payload(index)
    if payload is not None:
        row["payload_mass_kg"], row["payload_x_m"] = payload
    out = Path(keep_logs_dir) / f"{index:05d}" if keep_logs_dir else None
    if out is None:  # no log is kept: one row a second is recorded (the results do not depend on the log's rate)
        scenario = replace(scenario, log_rate_hz=UNKEPT_LOG_RATE_HZ)
    try:
        landing = run_landing(scenario, out, aircraft, fdm=fdm, model=model,
                              criteria=config.criteria_object(profile.criteria), figures=False)
    except OutputError:
        raise
    except UserError as exc:
        row.update(success=False, refused=True, failure_reasons=str(exc))
        return row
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
    """One row of ``results.csv`` on one line (a value's line breaks, as in a multi-line exception, become spaces)."""
    buffer = io.StringIO()
    cells = ["" if row.get(c) is None else row.get(c, "") for c in columns]
    csv.writer(buffer, lineterminator="\n").writerow([" ".join(c.split()) if isinstance(c, str) else c for c in cells])
    return buffer.getvalue()


INPUTS = "inputs.json"  # the digests of the files a batch's configuration references (beside batch.toml)


def _damaged(path: Path, problem: str) -> UserError:
    return UserError(f"{path}: {problem}: the file is damaged; move it away to start the batch afresh (or restore "
                     f"it) and run the same command")


def read_results(path: Path, columns: list[str] | None = None, runs: int | None = None) -> tuple[list[str], dict[int, str]]:
    """The header and the rows (run -> its line) of a ``results.csv``, checked.

    A last line cut off by a kill is dropped. With ``columns``, the header must be exactly those; with ``runs``, a
    row whose run is repeated (the first is kept) or outside 0..runs-1 is dropped. A file that is not a regular
    file, is binary, has no ``run`` column, or holds a line that is not a row, is a UserError.
    """
    if path.is_dir() or (path.exists() and not path.is_file()):
        raise UserError(f"{path}: is not a regular file: move it away to start the batch afresh")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise UserError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if b"\0" in data:
        raise _damaged(path, "binary content (NUL bytes)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise _damaged(path, "not UTF-8 text") from None
    if text and not text.endswith("\n"):
        text = text[:text.rfind("\n") + 1]  # the line being written when the batch was killed
    lines = text.splitlines(keepends=True)
    if not lines:
        return [], {}
    header = next(csv.reader([lines[0]]))
    if columns is not None and header != columns:
        missing = [c for c in columns if c not in header]
        extra = [c for c in header if c not in columns]
        what = (f"column {missing[0]!r} is missing" if missing else f"column {extra[0]!r} is not this "
                f"configuration's" if extra else "its columns are in another order")
        raise UserError(f"{path}: its header is not this configuration's ({what}): it holds the runs of another "
                        f"configuration; use another folder")
    if "run" not in header:
        raise _damaged(path, "no header (no column named run on its first line)")
    at = header.index("run")
    rows: dict[int, str] = {}
    for number, line in enumerate(lines[1:], start=2):
        fields = next(csv.reader([line]), [])
        if len(fields) != len(header):
            raise _damaged(path, f"line {number} has {len(fields)} fields, not the header's {len(header)}")
        try:
            run = int(fields[at])
        except ValueError:
            raise _damaged(path, f"line {number}: run {fields[at]!r} is not a whole number") from None
        if runs is not None and not 0 <= run < runs:
            continue  # not a run of this batch
        rows.setdefault(run, line)
    return header, rows


def finished_runs(results: Path, columns: list[str] | None = None, runs: int | None = None) -> set[int]:
    """The run indices already in ``results.csv``; the file is rewritten without a cut-off last line, repeated
    runs and runs outside 0..runs-1 (see :func:`read_results`)."""
    if not results.exists():
        return set()
    header, rows = read_results(results, columns, runs)
    text = (",".join(header) + "\n" if header else "") + "".join(rows[r] for r in sorted(rows))
    if text.encode() != results.read_bytes():
        tmp = results.with_name(f".{results.name}.tmp-{os.getpid()}")
        tmp.write_text(text)
        os.replace(tmp, results)
    return set(rows)


def _sha256(path: Path) -> str:
    import hashlib
    return hashlib.sha256(path.read_bytes()).hexdigest()


def flies_the_ekf(config: BatchConfig) -> bool:
    """Whether some run of the batch flies on the EKF (its scenario's or a varied ``estimator``)."""
    varied = {d.key: d for d in config.vary}
    estimators = (list(varied["estimator"].args) if "estimator" in varied
                  else [config.scenario.get("estimator", "truth")])
    return "ekf" in estimators


def referenced_files(config: BatchConfig) -> dict[str, Path]:
    """The files a batch's runs read beyond its configuration: the aircraft's data file (the AE-2 family) or XML,
    and the sensor data files of EKF runs (each checked here: a missing or broken one is a UserError)."""
    from ..airframe.catalog import find_aircraft
    from ..scenarios.landing import scenario_sensor_file
    from ..scenarios.landing_scenario import scenario_from_table
    from ..sensors.config import load_sensor_config
    source = find_aircraft(config.aircraft)
    files = {"aircraft": source.data_file or source.xml_path}
    varied = {d.key: d for d in config.vary}
    if not flies_the_ekf(config):
        return files
    sensor_files = (list(varied["sensor_file"].args) if "sensor_file" in varied
                    else [config.scenario.get("sensor_file", "")])
    rates = (list(varied["control_rate_hz"].args) if "control_rate_hz" in varied and
             varied["control_rate_hz"].kind == "choice" else [config.scenario.get("control_rate_hz", 120.0)])
    for i, name in enumerate(sensor_files):
        scenario = scenario_from_table({"estimator": "ekf", "sensor_file": name})
        path = scenario_sensor_file(scenario, config.aircraft, None)
        for rate in rates:
            try:
                load_sensor_config(path, float(rate))
            except UserError as exc:
                raise UserError(f"{config.source or 'the configuration'}: sensor_file: {exc}") from None
        files[f"sensor_file[{i}]" if len(sensor_files) > 1 else "sensor_file"] = path
    return files


def prepare_folder(config: BatchConfig, out_dir: Path) -> Path:
    """Make or check DIR (the caller holds its lock): a folder of another configuration is refused, naming the
    first difference; so is one whose configuration or referenced files (:func:`referenced_files`, by SHA-256)
    are missing or changed. Returns ``DIR/results.csv``."""
    out_dir = Path(out_dir)
    saved, inputs, results = out_dir / "batch.toml", out_dir / INPUTS, out_dir / "results.csv"
    digests = {label: {"path": str(path), "sha256": _sha256(path)} for label, path in referenced_files(config).items()}
    has_rows = results.exists() and (results.is_dir() or results.stat().st_size > 0)
    if saved.exists():
        if saved.read_text() != config.text:
            old, new = saved.read_text().splitlines(), config.text.splitlines()
            first = next((f"line {i + 1}: {a!r} -> {b!r}" for i, (a, b) in enumerate(zip(old, new)) if a != b),
                         f"{len(old)} lines -> {len(new)} lines")
            raise UserError(f"--out {out_dir}: holds a batch of another configuration ({first}): use another "
                            f"folder, or the same configuration to resume")
        if not inputs.exists() and has_rows:
            raise UserError(f"--out {out_dir}: has no {INPUTS} (the digests of the files its runs read): it cannot "
                            f"tell which aircraft and sensor files its runs flew; use another folder")
        if inputs.exists():
            try:
                before = json.loads(inputs.read_text())["files"]
            except (ValueError, KeyError, TypeError, OSError):
                raise UserError(f"--out {out_dir}: its {INPUTS} is damaged: use another folder") from None
            for label in sorted(set(before) | set(digests)):
                was, now = before.get(label), digests.get(label)
                if (was or {}).get("sha256") != (now or {}).get("sha256"):  # the path may move with the folder
                    name = (now or was or {}).get("path", label)
                    raise UserError(f"--out {out_dir}: {label} {name} changed since its runs were flown (its "
                                    f"SHA-256 differs): a resume would mix two {label.split('[')[0]}s; restore "
                                    f"it or use another folder")
    elif has_rows:
        raise UserError(f"--out {out_dir}: holds results.csv but no batch.toml: it cannot tell which configuration "
                        f"its runs flew; put its batch.toml back, or use another folder")
    if not saved.exists():
        _write_atomically(saved, config.text)
    if not inputs.exists():
        _write_atomically(inputs, json.dumps({"files": digests}, indent=2) + "\n")
    return results


def _write_atomically(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"writing {path} failed ({exc.strerror or exc}): free space or choose another folder") from None


def open_folder(out_dir: Path) -> int:
    """Check and create the batch folder and take its lock (a second batch into it is refused, naming the first's
    pid); returns the lock's descriptor (:func:`~ae2ctl.sim.rundir.unlock_folder`)."""
    from ..sim.rundir import lock_folder
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"--out {out_dir}: is a file, not a folder: name a folder for the batch")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / f".ae2ctl-write-test.tmp-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise UserError(f"--out {out_dir}: cannot be written ({exc.strerror or exc}): choose another folder") from None
    return lock_folder(out_dir, lambda problem: UserError(f"--out {out_dir}: {problem}"), "batch")


# a dead worker's run is tried twice; a worker holds one run at a time, so its death takes no other run. Dask's
# statistical profiler (a call tree sampled every 10 ms and kept) and its debugging log of each task's events (with
# the task's arguments) grow a worker's memory with every run: the profiler off and the log short, it stays flat.
WORKER_CONFIG = {"distributed.scheduler.allowed-failures": 1, "distributed.scheduler.worker-saturation": 1.0,
                 "distributed.worker.profile.enabled": False, "distributed.admin.low-level-log-length": 50}


LOOPBACK = "127.0.0.1"  # the only interface a local cluster listens on


def local_cluster(workers: int):
    """A Dask LocalCluster of ``workers`` processes of one thread each, with :data:`WORKER_CONFIG`, listening on
    127.0.0.1 only (scheduler, workers, nannies and dashboard)."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(WORKER_CONFIG), _signals_deferred() as arrived:
        # the workers' own log (tasks cancelled by a Ctrl-C, ...) stays out of the user's terminal. The scheduler,
        # the workers and the dashboard listen on the loopback interface only: whoever reaches a scheduler runs
        # code on its workers. The dashboard takes a free port (the default 8787 warns when a second batch runs)
        os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "error")
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host=LOOPBACK,
                               dashboard_address=f"{LOOPBACK}:0")
    if arrived:  # Ctrl-C or SIGTERM while it started: closed whole (stopped half-built, distributed fails at exit)
        close_cluster(cluster)
        signal.raise_signal(arrived[0])
    return cluster


def close_cluster(cluster) -> None:
    """Close a local cluster without its nannies' warnings in the user's terminal (a worker still busy with a run
    when the batch stops takes longer than the nanny's 4 s to exit on a loaded machine: it is killed, as meant)."""
    import logging

    logging.getLogger("distributed.nanny").setLevel(logging.ERROR)
    cluster.close()


@contextlib.contextmanager
def _signals_deferred():
    """Hold SIGINT and SIGTERM back (in the main thread) for the duration; yields the list of those that arrived."""
    arrived: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield arrived
        return
    previous = {sig: signal.signal(sig, lambda number, frame: arrived.append(number))
                for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield arrived
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def run(config: "BatchConfig | dict | str | Path", out_dir: Path | None = None, workers: int | None = None, *,
        scheduler: str | None = None, limit: int | None = None, aircraft: str | None = None,
        keep_logs: bool = False, progress: bool = True):
    """Fly the batch's runs not yet in ``out_dir/results.csv``; returns every finished row (pandas DataFrame).

    ``config``: a :class:`BatchConfig`, the path of a configuration file, or its tables as a dict
    (``{"runs": 20, "seed": 1, "vary": {"x0_m": {"uniform": [-3000, -1500]}}}``). ``out_dir`` None: the batch is flown in
    a temporary folder, removed after its rows are read (nothing to resume from, no report; for scripts that only
    want the frame). ``workers``: local Dask workers (None: one per core); ``scheduler``: a running Dask scheduler's
    address instead. ``limit``: fly at most this many of the runs left. ``keep_logs``: keep each run's ``log.csv`` under
    ``out_dir/runs/``. ``progress``: the progress line on stderr. The aircraft is the configuration's (``aircraft = ...``, the AE-2 by default): the folder's copy of
    the configuration then says what its runs flew. ``aircraft``, when given, must be the same. The folder is
    locked while the batch runs. A run's files that cannot be written, or a ``results.csv`` that cannot be
    appended to (a full disk), stop the batch with an :class:`~ae2ctl.core.errors.OutputError`: every run
    finished before stays, and the same call flies the rest.
    """
    config = batch_config(config)
    if out_dir is None:
        import tempfile
        with tempfile.TemporaryDirectory(prefix="ae2ctl-batch-") as folder:
            return run(config, Path(folder) / "batch", workers, scheduler=scheduler, limit=limit,
                       aircraft=aircraft, keep_logs=keep_logs, progress=progress)
    if aircraft is not None and aircraft != config.aircraft:
        raise UserError(f"--aircraft {aircraft}: the configuration flies {config.aircraft!r}; set aircraft = "
                        f"{aircraft!r} in it (its folder keeps the configuration with the runs)")
    if scheduler is not None and workers is not None:
        raise UserError(f"--workers {workers} with --scheduler {scheduler}: the scheduler's workers fly the runs; "
                        f"leave out --workers (start more `dask worker`s instead)")
    if scheduler is not None:
        check_tls_configuration(scheduler)
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 1):
        raise UserError(f"--workers {workers!r}: expected a whole number >= 1")
    check_against_aircraft(config)
    from ..sim.rundir import unlock_folder
    lock = open_folder(out_dir)
    try:
        return _run_locked(config, Path(out_dir), workers, scheduler, limit, keep_logs, progress)
    finally:
        unlock_folder(lock)


def batch_config(config: "BatchConfig | dict | str | Path") -> BatchConfig:
    """A batch's configuration from a :class:`BatchConfig`, its tables as a dict (a script's) or its file's path."""
    if isinstance(config, dict):  # the configuration file's tables, from a script
        from ..core.toml_text import toml_text
        from .config import parse_config
        return parse_config(toml_text(config))
    if not isinstance(config, BatchConfig):
        from .config import load_config
        return load_config(Path(config))
    return config


def criteria_defaults(aircraft: str):
    """The aircraft's own landing criteria (a batch's ``[criteria]`` is read over them): the AE-2 family's, or a
    stock aircraft's from its stall speed (:func:`~ae2ctl.scenarios.profile.profile_for`)."""
    from ..airframe.catalog import find_aircraft
    from ..scenarios.profile import AircraftProfile, profile_for
    if find_aircraft(aircraft).data_file is not None:
        return AircraftProfile().criteria
    from ..analysis.identify import model_for
    from ..sim.fdm import Fdm
    return profile_for(model_for(Fdm(aircraft))).criteria


def check_against_aircraft(config: BatchConfig) -> None:
    """A UserError for a ``[vary]`` key whose draws leave the aircraft's own range (a stock aircraft's speeds and
    pitches come from its stall speed, :func:`~ae2ctl.scenarios.profile.profile_for`)."""
    from ..airframe.catalog import find_aircraft
    if find_aircraft(config.aircraft).data_file is not None:
        return  # checked by parse_config against the AE-2's ranges
    from ..analysis.identify import model_for
    from ..scenarios.profile import profile_for
    from ..sim.fdm import Fdm
    profile = profile_for(model_for(Fdm(config.aircraft)))
    config.check_vary(profile.ranges, f"{config.source}: " if config.source else "", profile.scenario)


def _import_distributed() -> None:
    """Import Dask distributed with Ctrl-C held back until it is whole (interrupted half-way, its exit handlers
    ended the process with SIGINT instead of our exit status 130)."""
    with _signals_deferred() as arrived:
        import distributed  # noqa: F401
    if arrived:
        signal.raise_signal(arrived[0])


def _run_locked(config: BatchConfig, out_dir: Path, workers: int | None, scheduler: str | None, limit: int | None,
                keep_logs: bool, progress: bool):
    _import_distributed()

    results = prepare_folder(config, out_dir)
    columns = _columns(config)
    done = finished_runs(results, columns, config.runs)
    todo = [i for i in range(config.runs) if i not in done]
    if limit is not None:
        todo = todo[:limit]
    if not results.exists() or results.stat().st_size == 0:
        _write_atomically(results, ",".join(columns) + "\n")
    if todo:
        with _main_script_hidden():
            _fly(config, out_dir, todo, len(done), columns, results, scheduler, workers, keep_logs, progress)
    return load(out_dir)


@contextlib.contextmanager
def _main_script_hidden():
    """While the batch's local workers live, the main module is not named to the processes multiprocessing spawns
    (its ``__file__`` and ``__spec__`` hidden): a spawned worker then does not run the user's script again, so a
    script that calls :func:`run` at its top level, without ``if __name__ == "__main__":``, works. The workers
    need nothing of it: they fly :func:`fly_run` from the configuration's text."""
    main = sys.modules.get("__main__")
    saved = {name: main.__dict__[name] for name in ("__file__", "__spec__") if main is not None and name in main.__dict__}
    for name in saved:
        if name == "__file__":
            del main.__dict__[name]
        else:
            main.__dict__[name] = None
    try:
        yield
    finally:
        if main is not None:
            main.__dict__.update(saved)


def _fly(config: BatchConfig, out_dir: Path, todo: list[int], n_done: int, columns: list[str], results: Path,
         scheduler: str | None, workers: int | None, keep_logs: bool, progress: bool) -> None:
    """Fly the runs ``todo`` on a Dask cluster (``n_done`` runs are in ``results`` already), appending each finished
    row to ``results`` as it arrives."""
    from distributed import as_completed

    if scheduler is None and flies_the_ekf(config):  # local workers then load the filter's core, none compiles it
        from ..estimation.ekf import compile_core
        compile_core()
    client, cluster = _client(scheduler, workers)
    try:
        logs = str(out_dir / "runs") if keep_logs else None
        futures = [client.submit(fly_run, i, config.text, config.aircraft, logs, pure=False, retries=1,
                                 key=f"ae2ctl-run-{i}-{time.time_ns()}") for i in todo]
        index_of = {f.key: i for f, i in zip(futures, todo)}
        finished, shown = 0, Progress(len(todo), "runs", enabled=progress)
        with results.open("a") as handle:
            for future in as_completed(futures):
                try:
                    row = future.result()
                except Exception as exc:  # its workers died (Dask's KilledWorker)
                    row = {"run": index_of[future.key], "success": False, "refused": False,
                           "failure_reasons": f"run crashed: {exc.__class__.__name__}: {exc}"}
                if OUTPUT_ERROR in row:
                    raise OutputError(f"run {row['run']}: {row[OUTPUT_ERROR]}; the batch stopped with "
                                      f"{n_done + finished} runs in {results}: free space and run the same "
                                      f"command to fly the rest")
                _append(handle, _line(columns, row), results, n_done + finished)
                future.release()  # the worker may forget the result: memory stays flat over a batch
                finished += 1
                shown.advance(bool(row.get("success")))
    finally:
        client.close()
        if cluster is not None:
            close_cluster(cluster)


def _append(handle, line: str, results: Path, kept: int) -> None:
    """Append one row in one write, flushed to the disk; on failure the file is cut back to its last whole row and
    the batch stops with an OutputError (nothing finished is lost; the run is flown again on resume)."""
    end = handle.tell()
    try:
        handle.write(line)  # one line, one write: appended whole
        handle.flush()
        os.fsync(handle.fileno())
    except OSError as exc:
        try:
            os.ftruncate(handle.fileno(), end)
        except OSError:
            pass  # a torn last line is dropped by the next read in any case
        raise OutputError(f"appending to {results} failed ({exc.strerror or exc}): the batch stopped with {kept} "
                          f"runs kept; free space and run the same command to fly the rest") from None


SCHEDULER_TIMEOUT_S = 10.0  # to reach a scheduler and hear its handshake
WORKERS_TIMEOUT_S = 30.0  # for a scheduler's first worker


def check_scheduler_address(address: str) -> tuple[str, str, int]:
    """(protocol, host, port) of ``tcp://HOST:PORT`` or ``tls://HOST:PORT`` (``HOST:PORT`` is tcp); anything else is
    a UserError naming the form expected."""
    import re
    match = re.fullmatch(r"(?:(tcp|tls)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})", address.strip())
    if not match or not 0 < int(match.group(3)) < 65536:
        raise UserError(f"--scheduler {address}: not a Dask scheduler address: expected tcp://HOST:PORT (as `dask "
                        f"scheduler` prints it) or tls://HOST:PORT")
    return match.group(1) or "tcp", match.group(2).strip("[]"), int(match.group(3))


TLS_KEYS = ("distributed.comm.tls.ca-file", "distributed.comm.tls.client.cert")


def check_tls_configuration(address: str) -> None:
    """:func:`check_scheduler_address`, and for ``tls://`` a UserError unless Dask's configuration names the
    certificate authority and the client's certificate (the environment variables of docs/cluster.md)."""
    protocol, _, _ = check_scheduler_address(address)
    if protocol != "tls":
        return
    import dask
    missing = [key for key in TLS_KEYS if not dask.config.get(key, None)]
    if missing:
        names = ", ".join("DASK_" + key.upper().replace(".", "__").replace("-", "_") for key in missing)
        raise UserError(f"--scheduler {address}: a TLS scheduler needs the client's certificates in Dask's "
                        f"configuration: set {names} (and ..._CLIENT__KEY unless the certificate holds the key; "
                        f"see docs/cluster.md)")


def probe_scheduler(address: str, timeout_s: float = SCHEDULER_TIMEOUT_S) -> None:
    """A UserError unless a Dask scheduler answers at ``address`` within ``timeout_s``: a Dask peer sends its
    handshake as soon as it accepts a connection, so a server that sends nothing (an HTTP server waits for a
    request) or something else is refused in seconds rather than waited on. tls:// is not probed."""
    import socket
    protocol, host, port = check_scheduler_address(address)
    if protocol != "tcp":
        return
    try:
        with socket.create_connection((host, port), timeout=timeout_s) as sock:
            sock.settimeout(timeout_s)
            data = b""
            while len(data) < 256 and b"compression" not in data:
                chunk = sock.recv(256)
                if not chunk:
                    break
                data += chunk
    except socket.timeout:
        raise UserError(f"--scheduler {address}: something answers there but sends no Dask handshake within "
                        f"{timeout_s:g} s: not a Dask scheduler; start one (`dask scheduler`) or leave the flag out "
                        f"for a local cluster") from None
    except OSError as exc:
        raise UserError(f"--scheduler {address}: no Dask scheduler answered ({exc.strerror or exc}): start one "
                        f"(`dask scheduler`) or leave the flag out for a local cluster") from None
    if b"compression" not in data:
        raise UserError(f"--scheduler {address}: the server there is not a Dask scheduler (its first bytes are "
                        f"{data[:24]!r}): name a `dask scheduler`'s address")


def _client(scheduler: str | None, workers: int | None):
    """(a Dask client, the local cluster or None): the scheduler's, checked to have a worker, or a local cluster."""
    from distributed import Client
    if scheduler:
        probe_scheduler(scheduler)
        try:
            client = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S:g}s")
        except (OSError, TimeoutError) as exc:
            raise UserError(f"--scheduler {scheduler}: no Dask scheduler answered within {SCHEDULER_TIMEOUT_S:g} s "
                            f"({exc}): start one (`dask scheduler`) or leave the flag out for a local cluster") from None
        try:
            client.wait_for_workers(1, timeout=WORKERS_TIMEOUT_S)
        except (TimeoutError, OSError):
            client.close()
            raise UserError(f"--scheduler {scheduler}: the scheduler has no worker (waited {WORKERS_TIMEOUT_S:g} s): "
                            f"start some (`dask worker {scheduler}`)") from None
        return client, None
    cores = os.cpu_count() or 1
    if workers is not None and workers > cores:
        print(f"ae2ctl: note: --workers {workers} on {cores} cores: the runs share the cores (the results are "
              f"the same; the batch is not faster)", file=sys.stderr)
    cluster = local_cluster(workers or cores)
    try:
        return Client(cluster), cluster
    except BaseException:
        close_cluster(cluster)
        raise


def load(out_dir: Path):
    """``results.csv`` of a batch folder as a DataFrame, one row per finished run, sorted by run (checked as by
    :func:`read_results`; a folder without a finished run is a UserError)."""
    import pandas as pd
    path = Path(out_dir) / "results.csv"
    if not path.exists():
        raise UserError(f"{out_dir}: no results.csv: not a batch folder (run `ae2ctl batch CONFIG --out {out_dir}`)")
    header, rows = read_results(path)
    if not rows:
        raise UserError(f"{path}: holds no finished run yet: run `ae2ctl batch CONFIG --out {out_dir}`")
    frame = pd.read_csv(io.StringIO(",".join(header) + "\n" + "".join(rows[r] for r in sorted(rows))))
    return frame.sort_values("run").reset_index(drop=True)


def summary_json(frame) -> str:
    """A short JSON of a batch's results (for the CLI)."""
    flown = frame[~frame["refused"].astype(bool)]
    return json.dumps({"runs": int(len(frame)), "refused": int(frame["refused"].astype(bool).sum()),
                       "within_criteria": int(flown["success"].astype(bool).sum())})
