"""Monte Carlo batches: determinism across worker counts and schedulers, resume, refusals, report, bad configs."""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from ae2ctl.batch.config import parse_config
from ae2ctl.batch.report import clopper_pearson
from ae2ctl.core.errors import UserError

# exact: a run's figures do not depend on what its worker flew before (Fdm.initialize gives JSBSim the whole
# initial condition as a file; set property by property it kept 1e-14 of the run before, 5e-9 m at touchdown)

SMALL = """runs = 4
seed = 7
[scenario]
h0_m = 60
[vary]
x0_m = {uniform = [-1650, -1500]}
"wind.speed_mps" = {normal = [2, 1], min = 0}
"wind.from_deg" = {uniform = [0, 360]}
"""


def _batch(tmp_path: Path, out: str, *flags: str, config: str = SMALL, timeout: float = 300, env=None):
    path = tmp_path / "batch.toml"
    path.write_text(config)
    return subprocess.run([sys.executable, "-m", "ae2ctl", "batch", str(path), "--out", str(tmp_path / out), *flags],
                          capture_output=True, text=True, timeout=timeout, env=env)


@contextlib.contextmanager
def _dask_cluster(folder: Path, workers: int, preload: Path | None = None):
    """A real `dask scheduler` and ``workers`` `dask worker` processes on 127.0.0.1; yields the address."""
    scheduler_file = folder / "scheduler.json"
    # one run at a time on a worker (as ae2ctl's local cluster does): a dying worker takes no other run with it
    env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0")
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file", str(scheduler_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        for _ in range(300):
            if scheduler_file.exists() and scheduler_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        extra = ["--preload", str(preload)] if preload else []
        for _ in range(workers):
            procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers",
                                           "1", "--nthreads", "1", "--no-dashboard", *extra],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        yield address
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)


def _results(folder: Path) -> pd.DataFrame:
    """results.csv without ``worker_max_rss_mb`` (a measurement of the worker, not of the run)."""
    frame = pd.read_csv(folder / "results.csv").sort_values("run").reset_index(drop=True)
    return frame.drop(columns=["worker_max_rss_mb"])


@pytest.fixture(scope="module")
def two_workers(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("batch")
    done = _batch(tmp, "two", "--workers", "2")
    assert done.returncode == 0, done.stderr
    return tmp, _results(tmp / "two")


def test_a_batch_lands_its_runs_and_writes_a_report(two_workers):
    tmp, results = two_workers
    assert list(results["run"]) == [0, 1, 2, 3]
    assert results["success"].all(), results["failure_reasons"].tolist()
    assert results["x0_m"].between(-1650, -1500).all() and (results["wind.speed_mps"] >= 0).all()
    memory = pd.read_csv(tmp / "two" / "results.csv")["worker_max_rss_mb"]
    assert memory.between(20, 2000).all()
    report = (tmp / "two" / "report.md").read_text()
    assert "4 flown, 4 within the criteria" in report
    assert (tmp / "two" / "touchdown_scatter.png").exists()


def test_one_worker_gives_the_same_results_as_two(two_workers):
    tmp, results = two_workers
    done = _batch(tmp, "one", "--workers", "1")
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(tmp / "one"), results, check_exact=True)


def test_a_resumed_batch_equals_an_uninterrupted_one_and_a_cut_line_is_dropped(two_workers):
    tmp, results = two_workers
    done = _batch(tmp, "resumed", "--workers", "1", "--limit", "2")
    assert done.returncode == 0, done.stderr
    assert len(_results(tmp / "resumed")) == 2
    with (tmp / "resumed" / "results.csv").open("a") as handle:
        handle.write("3,12345,1.0")  # a line cut off by a kill in mid-write
    done = _batch(tmp, "resumed", "--workers", "2")
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(tmp / "resumed"), results, check_exact=True)


def test_a_single_run_replays_alone_from_its_scenario(two_workers, tmp_path):
    tmp, results = two_workers
    text = subprocess.run([sys.executable, "-m", "ae2ctl", "batch", str(tmp / "batch.toml"), "--scenario-of", "2"],
                          capture_output=True, text=True, check=True).stdout
    (tmp_path / "run2.toml").write_text(text)
    done = subprocess.run([sys.executable, "-m", "ae2ctl", "land", "--scenario", str(tmp_path / "run2.toml"),
                           "--no-figures", "--out", str(tmp_path / "replay")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "replay" / "summary.json").read_text())
    assert summary["touchdown_x_m"] == results.loc[2, "touchdown_x_m"]  # bit for bit


def test_a_folder_of_another_configuration_is_refused(two_workers):
    tmp, _results_ = two_workers
    done = _batch(tmp, "two", "--workers", "1", config=SMALL.replace("seed = 7", "seed = 8"))
    assert done.returncode == 2
    assert "another configuration" in done.stderr and "seed = 7" in done.stderr and "Traceback" not in done.stderr


def test_an_impossible_sampled_scenario_is_a_refused_run(tmp_path):
    config = SMALL.replace("runs = 4", "runs = 2").replace("x0_m = {uniform = [-1650, -1500]}",
                                                          "x0_m = {choice = [-150]}")
    done = _batch(tmp_path, "refused", "--workers", "1", config=config)
    assert done.returncode == 0, done.stderr
    results = _results(tmp_path / "refused")
    assert results["refused"].all() and not results["success"].any()
    assert results["failure_reasons"].str.contains("x0").all()


@pytest.mark.parametrize("edit, message", [
    (lambda c: "colour = 3\n" + c, "unknown key 'colour'"),
    (lambda c: c.replace("{uniform = [-1650, -1500]}", "{triangle = [1, 2]}"), "unknown distribution or option 'triangle'"),
    (lambda c: c.replace("[-1650, -1500]", "[-1500, -1650]"), "bounds reversed"),
    (lambda c: c.replace("{normal = [2, 1], min = 0}", "{normal = [2, -1]}"), "the sd is below zero"),
    (lambda c: c.replace("runs = 4", "runs = 0"), "runs = 0: expected a whole number"),
    (lambda c: c.replace("runs = 4", "runs = 2.5"), "runs = 2.5: expected a whole number"),
    (lambda c: c + "[uncertainty]\nmass_offset_sd = 0.1\n", "mass_offset_sd: unknown key"),
    (lambda c: c + "[uncertainty]\npayload_mass_sd_kg = -1\n", "payload_mass_sd_kg = -1: expected a number in 0..3"),
    (lambda c: c + "[uncertainty]\naero_scale_sd = -0.1\n", "aero_scale_sd = -0.1: expected a number in 0..0.5"),
    (lambda c: c + "[uncertainty]\naero_scale_sd = 0.1\naero_scale_groups = ['CZ_wing']\n", "unknown group 'CZ_wing'"),
    (lambda c: c.replace('"wind.from_deg"', '"wind.colour"'), "not a scenario key"),
    (lambda c: c.replace("x0_m = {", "x_start = {"), "not a scenario key"),
])
def test_a_bad_configuration_is_one_clear_error(edit, message):
    with pytest.raises(UserError) as info:
        parse_config(edit(SMALL))
    assert message in str(info.value)


def test_bad_batch_input_ends_in_one_line_before_any_run(tmp_path):
    (tmp_path / "afile").write_text("")
    done = _batch(tmp_path, "afile", "--workers", "1")
    assert done.returncode == 2 and "is a file" in done.stderr and len(done.stderr.strip().splitlines()) == 1
    start = time.monotonic()
    done = _batch(tmp_path, "nowhere", "--scheduler", "tcp://127.0.0.1:1")
    assert done.returncode == 2 and "no Dask scheduler answered" in done.stderr, done.stderr
    assert time.monotonic() - start < 20  # the 10 s timeout plus starting Python and Dask


def test_clopper_pearson_matches_its_known_values():
    assert clopper_pearson(0, 10) == pytest.approx((0.0, 0.308497), abs=1e-6)
    assert clopper_pearson(10, 10) == pytest.approx((0.691503, 1.0), abs=1e-6)
    low, high = clopper_pearson(50, 100)
    assert low == pytest.approx(0.398321, abs=1e-6) and high == pytest.approx(0.601679, abs=1e-6)


def test_a_remote_scheduler_with_two_workers_gives_the_local_results(two_workers, tmp_path):
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1, reached through --scheduler."""
    tmp, results = two_workers
    with _dask_cluster(tmp_path, 2) as address:
        done = _batch(tmp, "remote", "--scheduler", address)
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(tmp / "remote"), results, check_exact=True)


def test_the_model_scale_reaches_jsbsim_and_survives_its_reset():
    """aero/ae2/scale/<group> multiplies that group in JSBSim's forces; 1 leaves them bit for bit unchanged."""
    from ae2ctl.core.types import InitialState, Inputs
    from ae2ctl.sim.fdm import Fdm

    def normal_force(fdm):
        fdm.initialize(InitialState(x=0.0, h=100.0, Vt=20.0, alpha=0.08), Inputs(0.3))
        fdm.exec.suspend_integration()
        fdm.exec.run()  # the forces at the initial state, nothing integrated
        fdm.exec.resume_integration()
        return fdm["aero/ae2/CZ-total"]

    fdm = Fdm("ae2")
    normal_force(fdm)  # the first initialisation after loading differs in the 13th digit
    base = normal_force(fdm)
    fdm.properties_after_reset = {f"aero/ae2/scale/{g}": 1.0 for g in ("CZ_alpha", "CZ_beta", "CZ_de", "CZ_q")}
    assert normal_force(fdm) == base
    fdm.properties_after_reset = {f"aero/ae2/scale/{g}": 1.2 for g in ("CZ_alpha", "CZ_beta", "CZ_de", "CZ_q")}
    assert normal_force(fdm) == pytest.approx(1.2 * base, rel=1e-12)


def test_model_uncertainty_changes_the_airplane_not_the_scenario():
    config = parse_config(SMALL + "[uncertainty]\naero_scale_sd = 0.1\n")
    plain = parse_config(SMALL)
    assert config.run_scenario(1) == plain.run_scenario(1)  # the scenario's draws are the same
    scales = config.run_model_scale(1)
    from ae2ctl.airframe.polynomials import GROUPS
    assert len(scales) == len(GROUPS) and 0.6 < min(scales.values()) and max(scales.values()) < 1.4
    assert scales == config.run_model_scale(1) and scales != config.run_model_scale(2)


def _one_run_with(tmp_path: Path, uncertainty: str) -> pd.Series:
    """Run 0 of SMALL with an [uncertainty] table, flown alone."""
    done = _batch(tmp_path, "uncertain", "--workers", "1",
                  config=SMALL.replace("runs = 4", "runs = 1") + "[uncertainty]\n" + uncertainty)
    assert done.returncode == 0, done.stderr
    return _results(tmp_path / "uncertain").loc[0]


def test_a_batch_with_model_uncertainty_logs_and_flies_its_scales(two_workers, tmp_path):
    _tmp, nominal = two_workers  # run 0 is the same scenario without the uncertainty
    run = _one_run_with(tmp_path, "aero_scale_sd = 0.05\n")
    assert "scale.CZ_alpha" in run.index and run["x0_m"] == nominal.loc[0, "x0_m"]
    assert abs(run["touchdown_x_m"] - nominal.loc[0, "touchdown_x_m"]) > 0.05


def test_a_batch_killed_with_sigkill_resumes_and_loses_nothing_finished(two_workers, tmp_path):
    """kill -9 of the whole batch (client, scheduler and workers) once two runs are in results.csv: the same
    command flies only the rest, and the results equal an uninterrupted batch's."""
    import os
    import signal
    tmp, results = two_workers
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "ae2ctl", "batch", str(tmp / "batch.toml"), "--out", str(out),
                             "--workers", "1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            path = out / "results.csv"
            if path.exists() and len(path.read_text().splitlines()) >= 3:  # the header and two runs
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    kept = pd.read_csv(out / "results.csv")
    assert 2 <= len(kept) < 4
    done = subprocess.run([sys.executable, "-m", "ae2ctl", "batch", str(tmp / "batch.toml"), "--out", str(out),
                           "--workers", "2"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(out), results, check_exact=True)


def _faulty_batch(two_workers, tmp_path, preload: str, workers: int, bad_run: int) -> str:
    """SMALL on a remote cluster whose workers load ``tests/data/<preload>``: the bad run's failure reason;
    the other runs must match the clean batch."""
    tmp, results = two_workers
    with _dask_cluster(tmp_path, workers, preload=Path(__file__).parent / "data" / preload) as address:
        done = _batch(tmp, preload.removesuffix(".py"), "--scheduler", address, timeout=240)
    assert done.returncode == 0, done.stderr
    got = _results(tmp / preload.removesuffix(".py"))
    assert list(got["run"]) == [0, 1, 2, 3]
    for i in {0, 1, 2, 3} - {bad_run}:
        assert got.loc[i, "touchdown_x_m"] == results.loc[i, "touchdown_x_m"]
    return got.loc[bad_run, "failure_reasons"]


def test_a_run_that_raises_is_retried_then_recorded_and_the_batch_goes_on(two_workers, tmp_path):
    reason = _faulty_batch(two_workers, tmp_path, "batch_faults_preload.py", workers=1, bad_run=1)
    assert "run crashed twice: RuntimeError: injected fault" in reason


def test_a_run_that_kills_its_worker_is_recorded_as_failed_and_the_batch_goes_on(two_workers, tmp_path):
    reason = _faulty_batch(two_workers, tmp_path, "batch_worker_death_preload.py", workers=2, bad_run=2)
    assert "KilledWorker" in reason


def test_an_unknown_payload_moves_jsbsims_mass_and_cg_not_the_models():
    from ae2ctl.core.types import InitialState, Inputs
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm("ae2")
    fdm.initialize(InitialState(x=0.0, h=100.0, Vt=20.0), Inputs(0.3))
    assert fdm["inertia/mass-slugs"] * 14.593903 == pytest.approx(6.0, rel=1e-5)
    fdm.properties_after_reset = {"inertia/pointmass-weight-lbs": 1.0 / 0.45359237,
                       "inertia/pointmass-location-X-inches": 0.1 / 0.0254}
    fdm.initialize(InitialState(x=0.0, h=100.0, Vt=20.0), Inputs(0.3))
    fdm.step()
    assert fdm["inertia/mass-slugs"] * 14.593903 == pytest.approx(7.0, rel=1e-5)
    assert fdm["inertia/cg-x-in"] * 0.0254 == pytest.approx(0.1 / 7.0, rel=1e-6)  # structural x, aft


def test_a_batch_with_a_payload_logs_and_flies_it(two_workers, tmp_path):
    _tmp, nominal = two_workers
    run = _one_run_with(tmp_path, "payload_mass_sd_kg = 1.0\npayload_x_sd_m = 0.05\n")
    assert run["payload_mass_kg"] > 0
    assert abs(run["touchdown_x_m"] - nominal.loc[0, "touchdown_x_m"]) > 0.05


def test_the_progress_bar_shows_runs_successes_and_time_left():
    from ae2ctl.batch.runner import progress_line

    assert progress_line(40, 100, 38, 80.0) == \
        "[#########---------------]  40/100 runs, 38 within the criteria (95 %), 1 min 20 s left"
    assert progress_line(100, 100, 90, 0.0).startswith("[########################] 100/100 runs, 90 within")


def test_a_workers_memory_holds_no_trace_of_the_runs_it_flew():
    """Objects by kind in a worker of the batch's cluster, after 10 runs and after 30 more: Dask's profiler
    and its event log, left as Dask ships them, added ~18 dicts and 3 events a run (~1.3 MB per 100 runs)."""
    import time

    from distributed import Client

    from ae2ctl.batch.config import parse_config
    from ae2ctl.batch.runner import WORKER_CONFIG, fly_run, local_cluster

    def counts():
        import collections
        import gc

        gc.collect()
        return collections.Counter(type(o).__name__ for o in gc.get_objects())

    text = SMALL.replace("runs = 4", "runs = 40")
    parse_config(text)
    with local_cluster(1) as cluster, Client(cluster) as client:
        def fly(lo, hi):
            futures = [client.submit(fly_run, i, text, "ae2", None, pure=False, key=f"t-{i}-{time.time_ns()}")
                       for i in range(lo, hi)]
            for f in futures:
                f.result()
                f.release()
        fly(0, 10)
        before = list(client.run(counts).values())[0]
        fly(10, 40)
        after = list(client.run(counts).values())[0]
    assert after["dict"] - before["dict"] < 100, after["dict"] - before["dict"]
    events = sum(after[k] for k in ("ComputeTaskEvent", "ExecuteSuccessEvent", "FreeKeysEvent"))
    assert events <= WORKER_CONFIG["distributed.admin.low-level-log-length"]  # the log is bounded, not 3 a run


def test_the_python_api_runs_a_configuration_file_without_a_folder(two_workers, tmp_path):
    import ae2ctl.batch

    tmp, results = two_workers
    frame = ae2ctl.batch.run(tmp / "batch.toml", workers=1, progress=False)
    pd.testing.assert_frame_equal(frame.drop(columns=["worker_max_rss_mb"]), results, check_exact=True)
