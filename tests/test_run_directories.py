"""Run directories never mix two runs, never claim a run that did not finish, and refuse a second live run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ae2ctl.core.errors import UserError
from ae2ctl.sim.rundir import RunDirectory

pytestmark = [pytest.mark.jsbsim, pytest.mark.subprocess]

LONG = ("--x0-m", "-12000", "--no-figures")  # a landing long enough (~4 s of computing) to act on while it flies


def _start(out: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "ae2ctl", "land", *args, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for(path: Path, proc: subprocess.Popen, timeout_s: float = 60.0) -> None:
    """Until the long run has locked its folder and written its scenario (it flies from then on)."""
    end = time.monotonic() + timeout_s
    while not ("x0_m = -12000.0" in _text_or_empty(path)):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < end, f"{path} never appeared"
        time.sleep(0.02)


def _text_or_empty(path: Path) -> str:
    """The file's text, or "" while it is absent (the new run deletes the earlier run's files as it starts)."""
    try:
        return path.read_text()
    except FileNotFoundError:
        return ""


def _land(ae2ctl_cli, out: Path, *args: str) -> subprocess.CompletedProcess:
    return ae2ctl_cli("land", *args, "--out", str(out), timeout=300)


@pytest.mark.slow
def test_a_second_run_into_a_live_directory_is_refused(ae2ctl_cli, tmp_path):
    out = tmp_path / "run"
    first = _start(out, *LONG)
    try:
        _wait_for(out / "scenario.toml", first)
        second = _land(ae2ctl_cli, out, "--no-figures")
        assert second.returncode == 2, second.stdout + second.stderr
        assert f"another ae2ctl run (pid {first.pid}) is writing there" in second.stderr
        assert len(second.stderr.strip().splitlines()) == 1
    finally:
        stdout, stderr = first.communicate(timeout=300)
    assert first.returncode == 0, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"]["x0_m"] == -12000.0  # the first run's files, whole
    log_lines = (out / "log.csv").read_text().splitlines()
    assert len({len(line.split(",")) for line in log_lines}) == 1  # no torn row


@pytest.mark.slow
def test_a_killed_run_leaves_no_file_of_the_earlier_run(ae2ctl_cli, tmp_path):
    out = tmp_path / "run"
    done = _land(ae2ctl_cli, out)  # a finished run with figures
    assert done.returncode == 0 and (out / "summary.json").exists() and list(out.glob("*.png"))
    proc = _start(out, *LONG)
    _wait_for(out / "scenario.toml", proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    names = {p.name for p in out.iterdir()}
    assert "summary.json" not in names  # no summary: the run did not finish
    assert not list(out.glob("*.png")) and "log.csv" not in names
    assert "x0_m = -12000.0" in (out / "scenario.toml").read_text()  # the killed run's own scenario
    assert not [n for n in names if ".tmp-" in n]


@pytest.mark.slow
def test_a_rerun_without_figures_leaves_no_old_figures(ae2ctl_cli, tmp_path):
    out = tmp_path / "run"
    assert _land(ae2ctl_cli, out).returncode == 0 and len(list(out.glob("*.png"))) == 5
    assert _land(ae2ctl_cli, out, "--no-figures").returncode == 0
    assert not list(out.glob("*.png"))
    summary = json.loads((out / "summary.json").read_text())
    assert "figures" not in summary


def test_sigterm_says_terminated_and_writes_no_summary(tmp_path):
    out = tmp_path / "run"
    proc = _start(out, *LONG)
    _wait_for(out / "scenario.toml", proc)
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM
    assert stderr.strip() == "ae2ctl: terminated"
    assert not (out / "summary.json").exists()
    RunDirectory(out).open().close()  # the lock was released


def test_users_files_are_left_alone(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "summary.json").write_text("{}")
    (out / "paths.png").write_bytes(b"old")
    with RunDirectory(out):
        names = {p.name for p in out.iterdir()}
    assert names == {"notes.txt", ".ae2ctl-lock"}
    assert {p.name for p in out.iterdir()} == {"notes.txt"}  # the lock file gone with the run


def test_a_write_that_fails_half_way_leaves_neither_the_file_nor_its_temporary(tmp_path):
    """Atomic writes: the earlier log.csv stays whole when the new one fails part-written, and no temporary is left.
    (That summary.json is the last file of a run is tested through run_landing in test_nothing_lost.py.)"""
    import errno

    from ae2ctl.core.errors import OutputError
    with RunDirectory(tmp_path / "d") as run_dir:
        run_dir.write_text("log.csv", "t_s\n0\n")

        def half(path):
            path.write_text("t_s\n0\n1")
            raise OSError(errno.ENOSPC, "No space left on device")
        with pytest.raises(OutputError, match="writing log.csv failed"):
            run_dir.write_with("log.csv", half)
        assert (tmp_path / "d" / "log.csv").read_text() == "t_s\n0\n"
        assert sorted(p.name for p in (tmp_path / "d").iterdir()) == [".ae2ctl-lock", "log.csv"]


@pytest.mark.parametrize("make, words", [
    (lambda d: (d / "f").write_text("x") and d / "f", "exists and is not a folder"),
    (lambda d: Path("/dev/null"), "exists and is not a folder"),
    (lambda d: (d / "f").write_text("x") and d / "f" / "sub", "is not a folder"),
])
def test_out_that_is_not_a_folder_is_refused_before_anything_runs(ae2ctl_cli, tmp_path, make, words):
    target = make(tmp_path)
    out = ae2ctl_cli("land", "--out", str(target), timeout=60)
    assert out.returncode == 2 and words in out.stderr and "--out" in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr


@pytest.mark.slow
def test_unwritable_out_is_refused_before_anything_runs(ae2ctl_cli, tmp_path):
    if os.geteuid() == 0:  # root writes anywhere but on a read-only file system
        target = Path("/sys/ae2ctl-test/run")
    else:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        target = locked / "run"
    for command in (("land",), ("run", "maneuver", "--axis", "pitch"), ("run", "open-loop"), ("landing-table",)):
        out = ae2ctl_cli(*command, "--out", str(target), timeout=60)
        assert out.returncode == 2 and "cannot write" in out.stderr, (command, out.stderr)
        assert len(out.stderr.strip().splitlines()) == 1


def test_run_directory_check_creates_nothing(tmp_path):
    RunDirectory(tmp_path / "a" / "b").check()
    assert not (tmp_path / "a").exists()
    with pytest.raises(UserError, match="exists and is not a folder"):
        (tmp_path / "file").write_text("x")
        RunDirectory(tmp_path / "file").check()


@pytest.mark.slow
def test_figures_are_drawn_even_when_the_figure_process_dies(tmp_path, monkeypatch):
    from ae2ctl.scenarios import figure_worker
    from ae2ctl.scenarios.landing import Scenario, run_landing
    started = []
    real_start = figure_worker.start

    def start_then_kill():
        worker = real_start()
        worker._process.kill()  # noqa: SLF001 - the failure under test
        worker._process.join()  # noqa: SLF001
        started.append(worker)
        return worker
    monkeypatch.setattr(figure_worker, "start", start_then_kill)
    run = run_landing(Scenario(), tmp_path / "run")
    assert started and run.summary["success"]
    assert sorted(p.name for p in (tmp_path / "run").glob("*.png")) == \
        ["controls.png", "flare.png", "paths.png", "states.png", "trajectory_3d.png"]
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["figures"]


@pytest.mark.slow
def test_no_process_outlives_a_killed_run(tmp_path):
    out = tmp_path / "orphan-check"
    proc = _start(out, "--x0-m", "-12000")  # with figures: a figure process is forked
    _wait_for(out / "scenario.toml", proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    end = time.monotonic() + 10.0
    while time.monotonic() < end:
        left = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True).stdout.split()
        if not left:
            break
        time.sleep(0.1)
    assert not left, f"processes still running for {out}: {left}"
    RunDirectory(out).open().close()  # and nothing holds the folder's lock


def test_the_lock_file_goes_with_the_lock_and_a_replaced_one_is_locked_again(tmp_path, monkeypatch):
    """A run's lock file is removed when its lock is released; a lock taken on a file that was removed and made
    anew between the open and the lock (its holder finished, a third run started) is let go and taken again on
    the file the name is now, so that two runs never both believe they hold the folder."""
    import fcntl
    import os

    from ae2ctl.core.errors import UserError
    from ae2ctl.sim import rundir

    folder = tmp_path / "f"
    folder.mkdir()
    (folder / rundir.LOCK).write_text("12345\n")  # left by a killed run: unlocked, reused
    fd = rundir.lock_folder(folder, UserError)
    assert (folder / rundir.LOCK).read_text() == f"{os.getpid()}\n"
    rundir.unlock_folder(fd)
    assert not (folder / rundir.LOCK).exists()

    real_flock, replaced = fcntl.flock, []

    def flock_after_a_replacement(fd, operation):
        if not replaced:  # between this open and this lock, the file is removed and made anew
            (folder / rundir.LOCK).unlink()
            (folder / rundir.LOCK).write_text("")
            replaced.append(os.fstat(fd).st_ino)
        return real_flock(fd, operation)

    monkeypatch.setattr(rundir.fcntl, "flock", flock_after_a_replacement)
    fd = rundir.lock_folder(folder, UserError)
    assert os.fstat(fd).st_ino == os.stat(folder / rundir.LOCK).st_ino != replaced[0]
    rundir.unlock_folder(fd)
    assert list(folder.iterdir()) == []
