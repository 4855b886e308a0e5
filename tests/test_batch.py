"""Monte Carlo batches: determinism across worker counts and schedulers, resume, refusals, report, bad configs."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from ae2ctl.batch.config import parse_config
from ae2ctl.batch.report import clopper_pearson
from ae2ctl.core.errors import UserError

pytestmark = [pytest.mark.dask, pytest.mark.jsbsim, pytest.mark.subprocess]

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


def _batch(ae2ctl_cli, tmp_path: Path, out: str, *flags: str, config: str = SMALL, timeout: float = 300, env=None):
    path = tmp_path / "batch.toml"
    path.write_text(config)
    return ae2ctl_cli("batch", str(path), "--out", str(tmp_path / out), *flags, timeout=timeout, env=env)


@contextlib.contextmanager
def _dask_cluster(folder: Path, workers: int, preload: Path | None = None, env: dict | None = None,
                  protocol: str = "tcp"):
    """A real `dask scheduler` and ``workers`` `dask worker` processes on 127.0.0.1; yields the address.
    ``env``: more environment for all of them (Dask's configuration); ``protocol``: the scheduler's."""
    scheduler_file = folder / "scheduler.json"
    # one run at a time on a worker (as ae2ctl's local cluster does): a dying worker takes no other run with it
    env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0", **(env or {}))
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--protocol", protocol, "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(scheduler_file)],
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
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env))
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
def two_workers(ae2ctl_cli, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("batch")
    done = _batch(ae2ctl_cli, tmp, "two", "--workers", "2")
    assert done.returncode == 0, done.stderr
    return tmp, _results(tmp / "two")


@pytest.mark.slow
def test_a_batch_lands_its_runs_and_writes_a_report(two_workers):
    tmp, results = two_workers
    assert list(results["run"]) == [0, 1, 2, 3]
    assert results["success"].all(), results["failure_reasons"].tolist()
    for column in ("seed", "x0_m", "wind.speed_mps", "touchdown_x_m", "touchdown_y_m", "touchdown_t_s"):
        assert results[column].nunique() == 4, column  # four runs, not one run four times
    assert results["x0_m"].between(-1650, -1500).all() and (results["wind.speed_mps"] >= 0).all()
    memory = pd.read_csv(tmp / "two" / "results.csv")["worker_max_rss_mb"]
    assert memory.between(20, 2000).all()
    report = (tmp / "two" / "report.md").read_text()
    assert "4 flown, 4 within the criteria" in report
    assert (tmp / "two" / "touchdown_scatter.png").exists()


@pytest.mark.slow
def test_one_worker_gives_the_same_results_as_two(ae2ctl_cli, two_workers):
    tmp, results = two_workers
    done = _batch(ae2ctl_cli, tmp, "one", "--workers", "1")
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(tmp / "one"), results, check_exact=True)


@pytest.mark.slow
def test_a_resumed_batch_equals_an_uninterrupted_one_and_a_cut_line_is_dropped(ae2ctl_cli, two_workers):
    tmp, results = two_workers
    done = _batch(ae2ctl_cli, tmp, "resumed", "--workers", "1", "--limit", "2")
    assert done.returncode == 0, done.stderr
    assert len(_results(tmp / "resumed")) == 2
    with (tmp / "resumed" / "results.csv").open("a") as handle:
        handle.write("3,12345,1.0")  # a line cut off by a kill in mid-write
    done = _batch(ae2ctl_cli, tmp, "resumed", "--workers", "2")
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(tmp / "resumed"), results, check_exact=True)


@pytest.mark.slow
def test_a_single_run_replays_alone_from_its_scenario(ae2ctl_cli, two_workers, tmp_path):
    tmp, results = two_workers
    text = ae2ctl_cli("batch", str(tmp / "batch.toml"), "--scenario-of", "2", check=True).stdout
    (tmp_path / "run2.toml").write_text(text)
    done = ae2ctl_cli("land", "--scenario", str(tmp_path / "run2.toml"),
                           "--no-figures", "--out", str(tmp_path / "replay"))
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "replay" / "summary.json").read_text())
    assert summary["touchdown_x_m"] == results.loc[2, "touchdown_x_m"]  # bit for bit


@pytest.mark.slow
def test_a_folder_of_another_configuration_is_refused(ae2ctl_cli, two_workers, tmp_path):
    tmp, _results_ = two_workers
    other = tmp_path / "other.toml"  # not the module's batch.toml, which the tests sharing two_workers read
    other.write_text(SMALL.replace("seed = 7", "seed = 8"))
    done = ae2ctl_cli("batch", str(other), "--out", str(tmp / "two"), "--workers", "1", timeout=300)
    assert done.returncode == 2
    assert "another configuration" in done.stderr and "seed = 7" in done.stderr and "Traceback" not in done.stderr


@pytest.mark.slow
def test_an_impossible_sampled_scenario_is_a_refused_run(ae2ctl_cli, tmp_path):
    config = SMALL.replace("runs = 4", "runs = 2").replace("x0_m = {uniform = [-1650, -1500]}",
                                                          "x0_m = {choice = [-150]}").replace("h0_m = 60", "h0_m = 10")
    done = _batch(ae2ctl_cli, tmp_path, "refused", "--workers", "1", config=config)
    assert done.returncode == 0, done.stderr
    results = _results(tmp_path / "refused")
    assert results["refused"].all() and not results["success"].any()
    assert results["failure_reasons"].str.contains("--h0-m 10: below the safe height").all()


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


@pytest.mark.slow
def test_bad_batch_input_ends_in_one_line_before_any_run(ae2ctl_cli, tmp_path):
    (tmp_path / "afile").write_text("")
    done = _batch(ae2ctl_cli, tmp_path, "afile", "--workers", "1")
    assert done.returncode == 2 and "is a file" in done.stderr and len(done.stderr.strip().splitlines()) == 1
    start = time.monotonic()
    done = _batch(ae2ctl_cli, tmp_path, "nowhere", "--scheduler", "tcp://127.0.0.1:1")
    assert done.returncode == 2 and "no Dask scheduler answered" in done.stderr, done.stderr
    assert time.monotonic() - start < 20  # the 10 s timeout plus starting Python and Dask


def test_clopper_pearson_matches_its_known_values():
    assert clopper_pearson(0, 10) == pytest.approx((0.0, 0.308497), abs=1e-6)
    assert clopper_pearson(10, 10) == pytest.approx((0.691503, 1.0), abs=1e-6)
    low, high = clopper_pearson(50, 100)
    assert low == pytest.approx(0.398321, abs=1e-6) and high == pytest.approx(0.601679, abs=1e-6)


@pytest.mark.slow
def test_a_remote_scheduler_with_two_workers_gives_the_local_results(ae2ctl_cli, two_workers, tmp_path):
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1, reached through --scheduler."""
    tmp, results = two_workers
    with _dask_cluster(tmp_path, 2) as address:
        done = _batch(ae2ctl_cli, tmp, "remote", "--scheduler", address)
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
    (uncertain, drawn), (nominal, drawn_plain) = config.run_scenario(1), plain.run_scenario(1)
    assert drawn == drawn_plain  # the scenario's draws are the same
    assert dataclasses.replace(uncertain, airframe=nominal.airframe) == nominal  # and so is all but the airplane
    assert dict(uncertain.airframe.aero_scale) == config.run_model_scale(1)  # which carries the run's factors
    scales = config.run_model_scale(1)
    from ae2ctl.airframe.polynomials import GROUPS
    assert len(scales) == len(GROUPS) and 0.6 < min(scales.values()) and max(scales.values()) < 1.4
    assert scales == config.run_model_scale(1) and scales != config.run_model_scale(2)


def _one_run_with(ae2ctl_cli, tmp_path: Path, uncertainty: str) -> pd.Series:
    """Run 0 of SMALL with an [uncertainty] table, flown alone."""
    done = _batch(ae2ctl_cli, tmp_path, "uncertain", "--workers", "1",
                  config=SMALL.replace("runs = 4", "runs = 1") + "[uncertainty]\n" + uncertainty)
    assert done.returncode == 0, done.stderr
    return _results(tmp_path / "uncertain").loc[0]


@pytest.mark.slow
def test_a_batch_with_model_uncertainty_logs_and_flies_its_scales(ae2ctl_cli, two_workers, tmp_path):
    _tmp, nominal = two_workers  # run 0 is the same scenario without the uncertainty
    run = _one_run_with(ae2ctl_cli, tmp_path, "aero_scale_sd = 0.05\n")
    assert "scale.CZ_alpha" in run.index and run["x0_m"] == nominal.loc[0, "x0_m"]
    # the touchdown pitch is what the lift needs: a normal force the model does not know moves it, whatever the law
    assert abs(run["touchdown_theta_deg"] - nominal.loc[0, "touchdown_theta_deg"]) > 0.05, \
        (run["scale.CZ_alpha"], run["touchdown_theta_deg"], nominal.loc[0, "touchdown_theta_deg"])


@pytest.mark.slow
def test_the_scenario_file_of_an_uncertain_run_flies_the_same_airplane_again(ae2ctl_cli, tmp_path):
    """--scenario-of N prints the run's [airframe] (its scales and payload): `ae2ctl land --scenario` replays the
    batch's touchdown bit for bit."""
    run = _one_run_with(ae2ctl_cli, tmp_path, "aero_scale_sd = 0.1\npayload_mass_sd_kg = 0.3\npayload_x_sd_m = 0.03\n")
    printed = ae2ctl_cli("batch", str(tmp_path / "batch.toml"), "--scenario-of",
                              "0", timeout=120)
    assert printed.returncode == 0, printed.stderr
    assert "[airframe]" in printed.stdout and f"payload_mass_kg = {float(run['payload_mass_kg'])!r}" in printed.stdout
    (tmp_path / "run0.toml").write_text(printed.stdout)
    again = ae2ctl_cli("land", "--scenario", str(tmp_path / "run0.toml"),
                            "--no-figures", "--out", str(tmp_path / "again"),
                           timeout=120)
    assert again.returncode in (0, 1), again.stderr
    summary = json.loads((tmp_path / "again" / "summary.json").read_text())
    for key in ("touchdown_x_m", "touchdown_sink_mps", "touchdown_theta_deg", "touchdown_t_s"):
        assert summary[key] == run[key], key


@pytest.mark.slow
def test_a_batch_killed_with_sigkill_resumes_and_loses_nothing_finished(ae2ctl_cli, two_workers, tmp_path):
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
    done = ae2ctl_cli("batch", str(tmp / "batch.toml"), "--out", str(out),
                           "--workers", "2", timeout=300)
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(out), results, check_exact=True)


def _faulty_batch(ae2ctl_cli, two_workers, tmp_path, preload: str, workers: int, bad_run: int) -> str:
    """SMALL on a remote cluster whose workers load ``tests/data/<preload>``: the bad run's failure reason;
    the other runs must match the clean batch."""
    tmp, results = two_workers
    with _dask_cluster(tmp_path, workers, preload=Path(__file__).parent / "data" / preload) as address:
        done = _batch(ae2ctl_cli, tmp, preload.removesuffix(".py"), "--scheduler", address, timeout=240)
    assert done.returncode == 0, done.stderr
    got = _results(tmp / preload.removesuffix(".py"))
    assert list(got["run"]) == [0, 1, 2, 3]
    for i in {0, 1, 2, 3} - {bad_run}:
        assert got.loc[i, "touchdown_x_m"] == results.loc[i, "touchdown_x_m"]
    return got.loc[bad_run, "failure_reasons"]


@pytest.mark.slow
def test_a_run_that_raises_is_retried_then_recorded_and_the_batch_goes_on(ae2ctl_cli, two_workers, tmp_path):
    reason = _faulty_batch(ae2ctl_cli, two_workers, tmp_path, "batch_faults_preload.py", workers=1, bad_run=1)
    assert "run crashed twice: RuntimeError: injected fault" in reason


@pytest.mark.slow
def test_a_run_that_kills_its_worker_is_recorded_as_failed_and_the_batch_goes_on(ae2ctl_cli, two_workers, tmp_path):
    reason = _faulty_batch(ae2ctl_cli, two_workers, tmp_path, "batch_worker_death_preload.py", workers=2, bad_run=2)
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


@pytest.mark.slow
def test_a_batch_with_a_payload_logs_and_flies_it(ae2ctl_cli, two_workers, tmp_path):
    _tmp, nominal = two_workers
    run = _one_run_with(ae2ctl_cli, tmp_path, "payload_mass_sd_kg = 1.0\npayload_x_sd_m = 0.05\n")
    assert run["payload_mass_kg"] > 0
    # runs are bit for bit reproducible, so any difference is the payload's: the autopilot (its rate integral
    # works through the glide at idle) now holds the touchdown within 1 cm of the nominal one
    for key in ("touchdown_x_m", "touchdown_t_s", "touchdown_theta_deg"):
        assert run[key] != nominal.loc[0, key], key


def test_the_progress_bar_shows_runs_successes_and_time_left():
    from ae2ctl.batch.runner import progress_line

    assert progress_line(40, 100, 38, 80.0) == \
        "[#########---------------]  40/100 runs, 38 within the criteria (95 %), 1 min 20 s left"
    assert progress_line(100, 100, 90, 0.0).startswith("[########################] 100/100 runs, 90 within")


@pytest.mark.slow
def test_a_workers_memory_holds_no_trace_of_the_runs_it_flew():
    """Objects by kind in a worker of the batch's cluster, after 10 runs and after 30 more: Dask's profiler
    and its event log, left as Dask ships them, added ~18 dicts and 3 events a run (~1.3 MB per 100 runs). The runs
    are cut at 2 s of flight (each a recorded failure): what a run leaves in a worker is Dask's bookkeeping of its
    task and result, whatever the flight's length."""
    import time

    from distributed import Client

    from ae2ctl.batch.config import parse_config
    from ae2ctl.batch.runner import WORKER_CONFIG, fly_run, local_cluster

    def counts():
        import collections
        import gc

        gc.collect()
        return collections.Counter(type(o).__name__ for o in gc.get_objects())

    text = SMALL.replace("runs = 4", "runs = 40").replace("h0_m = 60", "h0_m = 60\nmax_duration_s = 2")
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
    assert events <= WORKER_CONFIG["distributed.admin.low-level-log-length"] < 100  # bounded: not 3 events a run (120)


@pytest.mark.slow
def test_the_python_api_runs_a_configuration_file_without_a_folder(two_workers, tmp_path):
    import ae2ctl.batch

    tmp, results = two_workers
    frame = ae2ctl.batch.run(tmp / "batch.toml", workers=1, progress=False)
    pd.testing.assert_frame_equal(frame.drop(columns=["worker_max_rss_mb"]), results, check_exact=True)


# --- nothing lost, mixed or silently wrong (a batch folder's identity, concurrent batches, damaged files, I/O) ---

def _write_config(tmp_path: Path, text: str = SMALL, name: str = "batch.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_second_batch_into_a_folder_in_use_is_refused_naming_the_first(tmp_path, capsys):
    from ae2ctl.batch.runner import open_folder
    from ae2ctl.cli.main import main
    from ae2ctl.sim.rundir import unlock_folder
    out = tmp_path / "busy"
    lock = open_folder(out)  # as a batch flying there holds it
    try:
        assert main(["batch", str(_write_config(tmp_path)), "--out", str(out), "--workers", "1"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and f"another ae2ctl batch (pid {os.getpid()}) is writing there" in err[0]
        assert not (out / "results.csv").exists()
    finally:
        unlock_folder(lock)


@pytest.mark.slow
def test_two_batches_started_together_into_one_folder_fly_each_run_once(two_workers, tmp_path):
    tmp, results = two_workers
    out = tmp_path / "both"
    args = [sys.executable, "-m", "ae2ctl", "batch", str(tmp / "batch.toml"), "--out", str(out), "--workers", "1"]
    procs = [subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outcomes = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    assert sorted(code for code, _ in outcomes) == [0, 2], outcomes
    assert "another ae2ctl batch" in next(err for code, err in outcomes if code == 2)
    pd.testing.assert_frame_equal(_results(out), results, check_exact=True)


@pytest.mark.slow
def test_a_resume_drops_repeated_runs_and_runs_outside_the_batch(ae2ctl_cli, two_workers, tmp_path):
    tmp, results = two_workers
    out = tmp_path / "repeats"
    done = _batch(ae2ctl_cli, tmp, "x", "--workers", "1", "--limit", "2")  # noqa: F841 - a folder of SMALL with runs 0, 1
    import shutil
    shutil.copytree(tmp / "x", out)
    lines = (out / "results.csv").read_text().splitlines(keepends=True)
    foreign = [lines[1].replace("0,", "999,", 1), lines[1].replace("0,", "-3,", 1)]
    (out / "results.csv").write_text("".join(lines + [lines[1]] + foreign))  # run 0 twice, runs 999 and -3
    done = ae2ctl_cli("batch", str(tmp / "batch.toml"), "--out", str(out),
                           "--workers", "1", timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.splitlines()[0])["runs"] == 4
    pd.testing.assert_frame_equal(_results(out), results, check_exact=True)


@pytest.mark.slow
def test_a_folder_that_lost_its_configuration_is_refused_and_an_empty_results_file_gets_its_header(ae2ctl_cli, two_workers,
                                                                                                    tmp_path):
    import shutil
    tmp, results = two_workers
    out = tmp_path / "lost"
    shutil.copytree(tmp / "two", out)
    (out / "batch.toml").unlink()
    edited = _write_config(tmp_path, SMALL.replace('"wind.from_deg"', "psi0_deg").replace("[0, 360]", "[-30, 30]"),
                           "edited.toml")
    done = ae2ctl_cli("batch", str(edited), "--out", str(out), "--workers", "1", timeout=120)
    assert done.returncode == 2 and "holds results.csv but no batch.toml" in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "results.csv").write_text("")
    done = _batch(ae2ctl_cli, tmp_path, "empty", "--workers", "1", "--limit", "1")
    assert done.returncode == 0, done.stderr
    frame = pd.read_csv(empty / "results.csv")  # a header, then the row
    assert list(frame["run"]) == [0] and frame.loc[0, "touchdown_x_m"] == results.loc[0, "touchdown_x_m"]


def test_a_sensor_file_edited_between_resumes_is_refused_naming_it(tmp_path, root):
    from ae2ctl.batch.runner import prepare_folder
    sensors = tmp_path / "sensors.toml"
    sensors.write_text((root / "aircraft" / "ae2" / "sensors.toml").read_text())
    config = parse_config(SMALL.replace("h0_m = 60", f"h0_m = 60\nestimator = 'ekf'\nsensor_file = '{sensors}'"))
    out = tmp_path / "ekf"
    out.mkdir()
    results = prepare_folder(config, out)
    results.write_text("run\n0\n")  # a finished run (the columns do not matter to this check)
    assert prepare_folder(config, out) == results  # unchanged: resumable
    sensors.write_text(sensors.read_text().replace("noise_sd_mps = 0.7", "noise_sd_mps = 0.9"))
    with pytest.raises(UserError, match=r"sensor_file .*sensors.toml changed since its runs were flown"):
        prepare_folder(config, out)
    (out / "inputs.json").unlink()
    with pytest.raises(UserError, match="has no inputs.json"):
        prepare_folder(config, out)


def test_a_local_batch_on_the_ekf_compiles_the_filters_core_before_its_workers_start(monkeypatch, tmp_path):
    """Design note N26: the client compiles (or loads) the core, so that the local workers load it; a batch on the
    true state, or on a remote scheduler (other machines), does not."""
    import ae2ctl.batch.runner as runner
    import ae2ctl.estimation.ekf as ekf
    calls = []

    class Stop(Exception):
        pass

    def no_cluster(*_args):
        raise Stop

    monkeypatch.setattr(ekf, "compile_core", lambda: calls.append("compiled"))
    monkeypatch.setattr(runner, "_client", no_cluster)
    on_ekf = parse_config(SMALL.replace("h0_m = 60", "h0_m = 60\nestimator = 'ekf'"))
    for config, scheduler, expected in ((on_ekf, None, ["compiled"]), (parse_config(SMALL), None, []),
                                        (on_ekf, "tcp://10.0.0.1:8786", [])):
        calls.clear()
        with pytest.raises(Stop):
            runner._fly(config, tmp_path, [0], 0, [], tmp_path / "results.csv", scheduler, 1, False, False)
        assert calls == expected, (scheduler, config.scenario.get("estimator"))


def test_a_batch_whose_sensor_file_is_missing_is_refused_before_any_run(tmp_path):
    from ae2ctl.batch.runner import referenced_files
    config = parse_config(SMALL.replace("h0_m = 60", f"h0_m = 60\nestimator = 'ekf'\nsensor_file = "
                                                     f"'{tmp_path / 'none.toml'}'"))
    with pytest.raises(UserError, match="none.toml: no such file"):
        referenced_files(config)


@pytest.mark.slow
def test_a_full_disk_stops_the_batch_keeps_what_finished_and_the_resume_flies_the_rest(ae2ctl_cli, two_workers, tmp_path):
    """--keep-logs on a disk that fills up at run 2's log (a real LocalCluster whose workers load the fault):
    one line, exit 2, runs 0 and 1 kept, run 2 never recorded as refused; the same command flies the rest."""
    tmp, results = two_workers
    preload = Path(__file__).parent / "data" / "batch_full_disk_preload.py"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__PRELOAD=json.dumps([str(preload)]))
    done = _batch(ae2ctl_cli, tmp, "full", "--workers", "1", "--keep-logs", env=env)
    assert done.returncode == 2, done.stderr
    said = [line for line in done.stderr.strip().splitlines() if not line.startswith("[")]  # not the progress bar
    assert len(said) == 1 and "No space left on device" in said[0] and "run the same command" in said[0], done.stderr
    kept = pd.read_csv(tmp / "full" / "results.csv")
    assert 2 not in set(kept["run"]) and not kept["refused"].any()
    assert {0, 1} <= set(kept["run"])
    done = _batch(ae2ctl_cli, tmp, "full", "--workers", "1", "--keep-logs")
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(tmp / "full"), results, check_exact=True)
    assert (tmp / "full" / "runs" / "00002" / "summary.json").exists()


def test_a_row_that_cannot_be_appended_is_cut_back_and_stops_the_batch(tmp_path):
    import errno

    from ae2ctl.batch.runner import _append
    from ae2ctl.core.errors import OutputError
    path = tmp_path / "results.csv"
    path.write_text("run,x\n0,1.5\n")

    class FillingFile:
        """A file that takes half a line, then reports a full disk."""
        def __init__(self):
            self.real = path.open("a")

        def tell(self):
            return self.real.tell()

        def write(self, text):
            self.real.write(text[:3])
            self.real.flush()
            raise OSError(errno.ENOSPC, "No space left on device")

        def fileno(self):
            return self.real.fileno()

    handle = FillingFile()
    with pytest.raises(OutputError, match="No space left on device.*1 runs kept"):
        _append(handle, "1,2.5\n", path, 1)
    handle.real.close()
    assert path.read_text() == "run,x\n0,1.5\n"


@pytest.mark.parametrize("content, words", [
    ("run,seed\nzero,3\n", "line 2: run 'zero' is not a whole number"),
    ("run,seed\n0,3\n%%% garbage %%%\n", "line 3 has 1 fields"),
    ("0,3\n1,4\n", "no header"),
    (b"\x00\x01\x02binary\n", "binary content"),
    ("run,seed\n", "holds no finished run yet"),
    ("", "holds no finished run yet"),
    (None, "is not a regular file"),
])
def test_a_damaged_results_file_is_one_line_in_report_and_resume(tmp_path, capsys, content, words):
    from ae2ctl.batch.runner import prepare_folder
    from ae2ctl.cli.main import main
    folder = tmp_path / "damaged"
    folder.mkdir()
    config = _write_config(tmp_path)
    prepare_folder(parse_config(config.read_text()), folder)  # batch.toml and inputs.json, as a batch leaves them
    if content is None:
        (folder / "results.csv").mkdir()
    elif isinstance(content, bytes):
        (folder / "results.csv").write_bytes(content)
    else:
        (folder / "results.csv").write_text(content)
    assert main(["report", str(folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    if "no finished run" in words:
        return  # an empty or header-only file is resumed (its header written or checked)
    assert main(["batch", str(config), "--out", str(folder), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and (words in err[0] or "its header is not this configuration's" in err[0]), err


@pytest.mark.parametrize("address", ["bogus", "http://127.0.0.1:8786", "tcp://", "inproc://x", ":::", "tcp://h:99999"])
def test_a_scheduler_address_that_is_not_one_is_one_line(tmp_path, capsys, address):
    from ae2ctl.cli.main import main
    assert main(["batch", str(_write_config(tmp_path)), "--out", str(tmp_path / "o"), "--scheduler", address]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a Dask scheduler address: expected tcp://HOST:PORT" in err[0], err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_a_scheduler_that_is_an_http_server_is_refused_within_seconds(tmp_path, capsys):
    import http.server
    import threading

    from ae2ctl.cli.main import main
    server = http.server.HTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        start = time.monotonic()
        code = main(["batch", str(_write_config(tmp_path)), "--out", str(tmp_path / "o"), "--scheduler",
                     f"tcp://127.0.0.1:{server.server_port}"])
        assert time.monotonic() - start < 20
    finally:
        server.shutdown()
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "not a Dask scheduler" in err[0], err


@pytest.mark.slow
def test_a_scheduler_without_workers_is_refused_with_a_word(tmp_path, capsys, monkeypatch):
    from ae2ctl.batch import runner
    from ae2ctl.cli.main import main
    monkeypatch.setattr(runner, "WORKERS_TIMEOUT_S", 3.0)
    with _dask_cluster(tmp_path, 0) as address:
        start = time.monotonic()
        code = main(["batch", str(_write_config(tmp_path)), "--out", str(tmp_path / "o"), "--scheduler", address])
        assert time.monotonic() - start < 30
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "has no worker (waited 3 s)" in err[0], err


def test_workers_with_a_scheduler_and_empty_flags_are_refused(tmp_path, capsys):
    from ae2ctl.cli.main import main
    config = str(_write_config(tmp_path))
    for argv, words in ((["--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], "leave out --workers"),
                        (["--scheduler", ""], "an empty value"), ):
        assert main(["batch", config, "--out", str(tmp_path / "o"), *argv]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and words in err[0], err
    assert main(["batch", config, "--out", ""]) == 2
    assert "an empty value" in capsys.readouterr().err


def test_more_workers_than_cores_is_said(monkeypatch, capsys):
    from ae2ctl.batch import runner
    monkeypatch.setattr(runner.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(runner, "local_cluster", lambda n: ("cluster", n))
    import distributed
    monkeypatch.setattr(distributed, "Client", lambda cluster: ("client", cluster))
    assert runner._client(None, 3) == (("client", ("cluster", 3)), ("cluster", 3))
    assert "--workers 3 on 2 cores" in capsys.readouterr().err
    runner._client(None, 2)
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("vary, words", [
    ('"x0_m.foo" = {uniform = [-1700, -1600]}', "x0_m is a value, not a table"),
    ('"wind.gusts.0.speed_mps" = {uniform = [1, 2]}', "reaches into a list"),
    ('"wind.downburst.radius_m" = {uniform = [100, 200]}', "[scenario] has no table wind.downburst"),
    ('x0_m = {choice = ["a"]}', "the value 'a' it can draw is refused"),
    ('x0_m = {choice = [nan]}', "the value nan it can draw is refused"),
    ('x0_m = {normal = [-1600, 10], min = -1.7e308, max = -1500}', "the value -1.7e+308 it can draw is refused"),
    ('x0_m = {uniform = [-1700, 1e308]}', "the value 1e+308 it can draw is refused"),
    ('seed = {uniform = [1, 9]}', "[vary] seed: each run's seed is drawn from the master seed"),
    ('x0_m = {choice = [-1600, -1700], min = -1650}', "min and max bound a uniform or normal draw, not a choice"),
    ('"wind.turbulence" = {choice = ["light", "gale"]}', "the value 'gale' it can draw is refused"),
])
def test_a_vary_entry_that_can_draw_a_bad_value_is_refused_up_front(vary, words):
    with pytest.raises(UserError) as info:
        parse_config("runs = 3\n[scenario]\nh0_m = 60\n[vary]\n" + vary + "\n")
    assert words in str(info.value)


@pytest.mark.parametrize("table, words", [
    ("aero_scale_sd = 1e300", "aero_scale_sd = 1e+300: expected a number in 0..0.5"),
    ("payload_mass_sd_kg = 1e12", "payload_mass_sd_kg = 1000000000000.0: expected a number in 0..3"),
    ("payload_x_sd_m = 2.0", "payload_x_sd_m = 2.0: expected a number in 0..0.5"),
    ("aero_scale_groups = ['CZ_alpha']", "aero_scale_groups without aero_scale_sd > 0 scales nothing"),
    ("aero_scale_sd = 0.1\naero_scale_groups = []", "aero_scale_groups = []: aero_scale_sd 0.1 scales no group"),
])
def test_an_uncertainty_outside_its_range_is_refused(table, words):
    with pytest.raises(UserError) as info:
        parse_config(SMALL + "[uncertainty]\n" + table + "\n")
    assert words in str(info.value)


@pytest.mark.parametrize("table", ["aero_scale_sd = 0.1", "payload_mass_sd_kg = 0.3", "payload_x_sd_m = 0.03"])
def test_model_uncertainty_on_a_stock_aircraft_is_refused_not_ignored(table):
    with pytest.raises(UserError, match="aircraft 'c172p' flies its own XML, which has no aerodynamic scale"):
        parse_config('runs = 2\naircraft = "c172p"\n[uncertainty]\n' + table + "\n")


def test_a_row_is_one_line_whatever_its_failure_reason_holds():
    import csv

    from ae2ctl.batch.runner import _line
    line = _line(["run", "failure_reasons"], {"run": 3, "failure_reasons": 'run crashed: KilledWorker:\n  "x", y\n'})
    assert line.count("\n") == 1 and line.endswith("\n")
    assert next(csv.reader([line])) == ["3", 'run crashed: KilledWorker: "x", y']


@pytest.mark.slow
def test_the_report_counts_failures_by_kind_and_quotes_one_in_full(tmp_path):
    from ae2ctl.batch.report import write_report
    from ae2ctl.scenarios.landing_scenario import LandingCriteria
    rows = [dict(run=i, success=ok, refused=False, failure_reasons=why, touchdown_x_m=x, touchdown_y_m=0.1,
                 touchdown_sink_mps=sink, touchdown_theta_deg=5.0, touchdown_phi_deg=0.0, target_x_m=100.0)
            for i, (ok, why, x, sink) in enumerate([
                (True, "", 100.5, 0.3),
                (False, "sink rate 0.62 m/s (limit 0.5 m/s)", 99.0, 0.62),
                (False, "sink rate 0.71 m/s (limit 0.5 m/s); touchdown +12.3 m from the target along the runway "
                        "(limit 10 m)", 112.3, 0.71)])]
    pd.DataFrame(rows).to_csv(tmp_path / "results.csv", index=False)
    text = write_report(tmp_path, LandingCriteria()).read_text()
    assert "- sink rate m/s: 2 (for example: sink rate 0.62 m/s (limit 0.5 m/s))" in text
    assert ("- touchdown m from the target along the runway: 1 (for example: touchdown +12.3 m from the target "
            "along the runway (limit 10 m))") in text


def test_the_report_counts_the_go_arounds_and_how_many_then_landed(tmp_path):
    from ae2ctl.batch.report import write_report
    from ae2ctl.scenarios.landing_scenario import LandingCriteria
    rows = [dict(run=i, success=ok, refused=False, failure_reasons="" if ok else "sink rate 0.62 m/s (limit 0.5 m/s)",
                 touchdown_x_m=100.2, touchdown_y_m=0.1, touchdown_sink_mps=0.3, touchdown_theta_deg=5.0,
                 touchdown_phi_deg=0.0, target_x_m=100.0, go_arounds=went)
            for i, (ok, went) in enumerate([(True, 0), (True, 1), (False, 1), (True, 0)])]
    pd.DataFrame(rows).to_csv(tmp_path / "results.csv", index=False)
    text = write_report(tmp_path, LandingCriteria()).read_text()
    assert "Go-arounds: 2 of the 4 flown runs went around (1 of them then landed within the criteria)." in text
    pd.DataFrame(rows).assign(go_arounds=0).to_csv(tmp_path / "results.csv", index=False)
    assert "Go-arounds: none of the 4 flown runs." in write_report(tmp_path, LandingCriteria()).read_text()


@pytest.mark.slow
def test_the_local_cluster_listens_on_the_loopback_interface_only():
    """Whoever reaches a Dask scheduler runs code on its workers: every socket the local cluster's processes
    listen on (scheduler and dashboard in this process, each worker and its nanny in theirs) is bound to
    127.0.0.1, never to a wildcard address or another interface."""
    import psutil

    from ae2ctl.batch.runner import local_cluster

    def listening(process: psutil.Process) -> set[str]:
        return {c.laddr.ip for c in process.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}

    me = psutil.Process()
    before = listening(me)
    with local_cluster(1) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        assert all(w.startswith("tcp://127.0.0.1:") for w in cluster.scheduler_info["workers"])
        ours = listening(me) - before
        children = me.children(recursive=True)
        theirs = set().union(*(listening(child) for child in children))
    assert children, "the local cluster's worker runs in its own process"
    assert ours and theirs, (ours, theirs)
    assert ours | theirs == {"127.0.0.1"}, ours | theirs


def _tls_environment(folder: Path) -> dict:
    """Dask's configuration, as environment variables, for TLS with a self-signed certificate made by openssl
    (one certificate for the scheduler, the workers and the client; encryption required)."""
    cert, key = folder / "cert.pem", folder / "key.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=ae2ctl",
                    "-addext", "subjectAltName=IP:127.0.0.1", "-keyout", str(key), "-out", str(cert)],
                   check=True, capture_output=True)
    env = {"DASK_DISTRIBUTED__COMM__TLS__CA_FILE": str(cert), "DASK_DISTRIBUTED__COMM__REQUIRE_ENCRYPTION": "True"}
    for role in ("SCHEDULER", "WORKER", "CLIENT"):
        env[f"DASK_DISTRIBUTED__COMM__TLS__{role}__CERT"] = str(cert)
        env[f"DASK_DISTRIBUTED__COMM__TLS__{role}__KEY"] = str(key)
    return env


@pytest.mark.skipif(not shutil.which("openssl"), reason="needs the openssl command to make a certificate")
@pytest.mark.slow
def test_a_batch_on_a_tls_scheduler_equals_the_local_one_and_a_client_without_the_certificate_is_refused(
        ae2ctl_cli, two_workers, tmp_path):
    """docs/cluster.md's recipe: a scheduler and workers that speak TLS only, with the certificates given to Dask's
    configuration by environment variables; ae2ctl's client, given the same, flies the batch bit for bit as the
    local cluster does. Without them the batch stops with one line, exit 2, before any run."""
    tmp, results = two_workers
    env = _tls_environment(tmp_path)
    with _dask_cluster(tmp_path, 1, env=env, protocol="tls") as address:
        assert address.startswith("tls://127.0.0.1:")
        bare = _batch(ae2ctl_cli, tmp_path, "bare", "--scheduler", address, timeout=120)
        done = _batch(ae2ctl_cli, tmp_path, "tls", "--scheduler", address, env=dict(os.environ, **env))
    assert bare.returncode == 2 and len(bare.stderr.strip().splitlines()) == 1, bare.stderr
    assert "--scheduler" in bare.stderr and "Traceback" not in bare.stderr
    assert not (tmp_path / "bare" / "results.csv").exists() or len(_results(tmp_path / "bare")) == 0
    assert done.returncode == 0, done.stderr
    pd.testing.assert_frame_equal(_results(tmp_path / "tls"), results)


@pytest.mark.slow
def test_a_run_whose_log_is_not_kept_gives_the_result_of_one_whose_log_is(tmp_path):
    """Without --keep-logs a run records one log row a second (``UNKEPT_LOG_RATE_HZ``), not one per step: its row
    of results.csv is the same, bit for bit, as the run's whose log.csv is kept (every step), on the EKF, whose log
    row reads the filter's covariance."""
    from ae2ctl.batch.runner import fly_run

    config = """runs = 1
seed = 3
[scenario]
x0_m = -1500
h0_m = 60
estimator = "ekf"
sensor_file = "aircraft/ae2/sensors_rtk.toml"
wind = {speed_mps = 3.0, from_deg = 30.0}
"""
    unkept = fly_run(0, config, "ae2")
    kept = fly_run(0, config, "ae2", str(tmp_path))
    assert unkept["success"] and kept["success"], (unkept, kept)
    for key in unkept:
        if key != "worker_max_rss_mb":
            assert unkept[key] == kept[key], key
    log = pd.read_csv(tmp_path / "00000" / "log.csv")
    assert log["t_s"].diff().median() == pytest.approx(1.0 / 120.0, abs=1e-5)  # every step (t_s to 9 digits)
