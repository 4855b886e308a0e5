"""Nothing lost, mixed or silently wrong: runs that start from the aircraft's XML whatever ran before, run folders
that remove only their own files, processes that die with their run, and hostile input that ends in one line
(exit 2) before anything flies, or in a recorded failure while it flies."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ae2ctl.core.errors import UserError
from ae2ctl.scenarios.landing_scenario import Scenario

from test_cli_errors import _error  # the CLI in this process: exit 2, one line on stderr; that line

pytestmark = [pytest.mark.dask, pytest.mark.jsbsim, pytest.mark.subprocess]



# --- every run starts from the aircraft as its XML defines it -------------------------------------------------

def test_a_reset_puts_back_every_point_mass_a_run_changed():
    from ae2ctl.core.types import InitialState, Inputs
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm("c172p")
    assert fdm.point_mass_count >= 2
    pilot = fdm["inertia/pointmass-weight-lbs[0]"]
    assert pilot > 100.0  # the c172p's pilot
    start = InitialState(x=-3000.0, h=300.0, Vt=40.0)
    fdm.initialize(start, Inputs(0.5))
    weight = fdm["inertia/weight-lbs"]
    fdm["inertia/pointmass-weight-lbs[0]"] = 0.0  # what a run may leave behind
    fdm["inertia/pointmass-location-X-inches[1]"] = 123.0
    fdm.initialize(start, Inputs(0.5))
    fdm.step()
    assert fdm["inertia/pointmass-weight-lbs[0]"] == pilot
    assert fdm["inertia/weight-lbs"] == pytest.approx(weight, abs=1e-9)


@pytest.mark.slow
def test_a_stock_aircraft_batch_is_the_same_on_one_and_two_workers_and_each_run_replays(ae2ctl_cli, tmp_path):
    """Three identical calm c172p runs: the same touchdown each, bit for bit on one worker and on two, and run 1
    replayed alone from its scenario lands where its row says."""
    config = tmp_path / "c172p.toml"
    config.write_text('runs = 3\nseed = 5\naircraft = "c172p"\n[scenario]\nx0_m = -4000\nh0_m = 200\n')
    frames = []
    for workers in ("1", "2"):
        done = ae2ctl_cli("batch", str(config), "--out", str(tmp_path / workers), "--workers", workers)
        assert done.returncode == 0, done.stderr
        frames.append(pd.read_csv(tmp_path / workers / "results.csv").sort_values("run").reset_index(drop=True)
                      .drop(columns=["worker_max_rss_mb", "seed"]))
    pd.testing.assert_frame_equal(frames[0], frames[1], check_exact=True)
    assert frames[0]["touchdown_x_m"].nunique() == 1, frames[0]["touchdown_x_m"].tolist()  # identical runs
    scenario = ae2ctl_cli("batch", str(config), "--scenario-of", "1").stdout
    (tmp_path / "run1.toml").write_text(scenario)
    done = ae2ctl_cli("land", "--aircraft", "c172p", "--scenario", str(tmp_path / "run1.toml"), "--no-figures", "--out",
                str(tmp_path / "replay"))
    replay = json.loads((tmp_path / "replay" / "summary.json").read_text())
    assert replay["touchdown_x_m"] == frames[0].loc[1, "touchdown_x_m"], done.stderr


# --- run folders -------------------------------------------------------------------------------------------------

@pytest.mark.slow
def test_a_run_keeps_the_folders_it_did_not_make(ae2ctl_cli, tmp_path):
    out = tmp_path / "land"
    for name in ("01", "02"):
        (out / name).mkdir(parents=True)
        (out / name / "summary.json").write_text('{"finished": true}')
        (out / name / "log.csv").write_text("t_s\n0\n")
    done = ae2ctl_cli("land", "--no-figures", "--out", str(out))
    assert done.returncode == 0, done.stderr
    for name in ("01", "02"):
        assert json.loads((out / name / "summary.json").read_text()) == {"finished": True}
        assert (out / name / "log.csv").read_text() == "t_s\n0\n"


def test_the_figures_of_an_earlier_ekf_run_are_removed_with_its_other_files(tmp_path):
    from ae2ctl.sim.rundir import FIGURES, RunDirectory
    out = tmp_path / "run"
    out.mkdir()
    for name in ("estimation_errors.png", "wind_estimate.png", "paths.png"):
        (out / name).write_bytes(b"an earlier run's")
    with RunDirectory(out):
        assert sorted(p.name for p in out.glob("*.png")) == []
    assert {"estimation_errors.png", "wind_estimate.png"} <= FIGURES


def test_every_figure_drawn_is_one_a_run_folder_clears(tmp_path):
    """A figure the run folder does not know of would outlive its run: drawing it is refused."""
    from ae2ctl.scenarios import figures
    from ae2ctl.sim.rundir import RunDirectory
    import matplotlib.pyplot as plt
    fig = plt.figure()
    with RunDirectory(tmp_path / "d") as run_dir, pytest.raises(ValueError, match="not in ae2ctl.sim.rundir.FIGURE_NAMES"):
        figures.save_figures({"unlisted": fig}, run_dir)


def test_a_summary_that_is_a_folder_is_refused_before_anything_runs(capsys, tmp_path):
    (tmp_path / "o" / "summary.json").mkdir(parents=True)
    line = _error(capsys, "land", "--no-figures", "--out", str(tmp_path / "o"))
    assert "summary.json there is a folder" in line


@pytest.mark.slow
def test_the_figure_process_dies_with_its_run(tmp_path):
    """SIGKILL of a run while its figure process draws: the kernel ends that process too, and no figure lands in
    the killed run's folder."""
    out = tmp_path / "killed"
    script = ("import os, signal\n"
              "from ae2ctl.scenarios import figure_worker\n"
              "from ae2ctl.scenarios.landing import Scenario, run_landing\n"
              "from ae2ctl.sim.rundir import RunDirectory\n"
              "run = run_landing(Scenario(x0_m=-900.0, h0_m=40.0))\n"
              "w = figure_worker.start()\n"
              f"d = RunDirectory({str(out)!r}).open()\n"
              "w.render('landing_files', (run.result.log, run.summary, 'png'), d)\n"  # write_run's job
              "print(w._process.pid, flush=True)\n"
              "os.kill(os.getpid(), signal.SIGKILL)\n")
    said = tmp_path / "said.txt"  # a file, not a pipe: a pipe closed by the parent's death would end the child too
    with said.open("w") as handle:
        done = subprocess.run([sys.executable, "-c", script], stdout=handle, stderr=subprocess.STDOUT, timeout=120)
    assert done.returncode == -signal.SIGKILL, said.read_text()
    child = int(said.read_text().split()[0])
    # the kernel ends it with its parent (PR_SET_PDEATHSIG): at once, not when it has drawn (about a second, which a
    # surviving process would take before it exits on its own)
    end = time.monotonic() + 0.5
    while time.monotonic() < end and _alive(child):
        time.sleep(0.02)
    assert not _alive(child)
    time.sleep(2.0)  # what a surviving process would have drawn by now (the five figures take about a second)
    assert sorted(p.name for p in out.iterdir() if p.suffix == ".png" or ".png." in p.name) == []


def _alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return False
    return "\nState:\tZ" not in status and "\nState:\tX" not in status


@pytest.mark.slow
def test_files_of_a_landing_are_renamed_into_place_and_its_summary_last(tmp_path, monkeypatch):
    """Through the code that writes a run (run_landing): every file arrives by a rename, summary.json the last."""
    from ae2ctl.scenarios.landing import run_landing
    order = []
    real_replace = os.replace

    def spy(src, dst):
        order.append(Path(dst).name)
        return real_replace(src, dst)
    monkeypatch.setattr(os, "replace", spy)
    run_landing(Scenario(x0_m=-900.0, h0_m=40.0), tmp_path / "run", figures=True)
    assert order[-1] == "summary.json" and order.count("summary.json") == 1
    assert {"scenario.toml", "log.csv"} <= set(order[:-1]) and order.index("scenario.toml") == 0
    files = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "run").iterdir() if not p.name.startswith(".")}
    assert "flare.png" in files  # drawn and renamed by the figure process, before the summary was written
    assert max(files, key=files.get) == "summary.json", files


# --- a rollout the time limit cuts short ----------------------------------------------------------------------

@pytest.mark.slow
def test_a_rollout_cut_short_by_the_time_limit_is_a_failure():
    from ae2ctl.scenarios.landing import run_landing
    from ae2ctl.sim.fdm import Fdm
    fdm = Fdm("ae2")
    base = Scenario(x0_m=-900.0, h0_m=40.0)
    first = run_landing(base, fdm=fdm).summary
    assert first["success"], first["failure_reasons"]
    cut = run_landing(Scenario(x0_m=-900.0, h0_m=40.0, rollout_s=60.0, max_duration_s=first["touchdown_t_s"] + 0.075),
                      fdm=fdm).summary
    assert not cut["success"]
    assert any("ended the rollout" in r and "before its 60 s" in r for r in cut["failure_reasons"]), cut


# --- tracebacks turned into one line, or a recorded failure ------------------------------------------------------

@pytest.mark.parametrize("turbulence", ['["light"]', '{level = "light"}', "3"])
def test_a_turbulence_that_is_not_a_name_is_one_line(capsys, tmp_path, turbulence):
    path = tmp_path / "s.toml"
    path.write_text(f"[wind]\nspeed_mps = 2\nturbulence = {turbulence}\n")
    line = _error(capsys, "land", "--scenario", str(path), "--out", str(tmp_path / "o"))
    assert "turbulence = " in line and "expected one of none, light, moderate, severe" in line


@pytest.mark.parametrize("command", [("land", "--scenario"), ("land", "--estimator", "ekf", "--sensor-file"),
                                     ("batch",)])
@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "fifo"])
def test_an_input_that_is_a_device_or_a_pipe_is_refused_without_reading_it(ae2ctl_cli, tmp_path, command, device):
    path = str(tmp_path / "fifo") if device == "fifo" else device
    if device == "fifo":
        os.mkfifo(path)
    out = ("--out", str(tmp_path / "o"))
    done = ae2ctl_cli(*command, path, *out, timeout=60)
    assert done.returncode == 2, done.stderr
    assert "not a regular file" in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr


def test_a_large_input_file_is_refused_without_reading_it_all(capsys, tmp_path):
    path = tmp_path / "big.toml"
    path.write_text("# " + "x" * (2 << 20) + "\n")
    line = _error(capsys, "land", "--scenario", str(path), "--out", str(tmp_path / "o"))
    assert "larger than the 1,048,576 read" in line


def test_an_estimator_that_raises_mid_flight_ends_as_a_recorded_failure(landing_loop_of):
    fdm, model, loop = landing_loop_of(Scenario(x0_m=-900.0, h0_m=40.0))
    real = loop.estimator.estimate
    calls = []

    def singular_after_a_while(measurements):
        calls.append(1)
        if len(calls) > 240:
            raise np.linalg.LinAlgError("Singular matrix")
        return real(measurements)
    loop.estimator.estimate = singular_after_a_while
    result = loop.fly(fdm, model, 3.0)
    assert not result.success
    assert result.failure_reasons == \
        ["the sensors or the estimator failed at t = 2.00 s (LinAlgError: Singular matrix)"]


def test_a_manoeuvre_that_ends_before_its_sequence_reports_what_was_flown():
    from ae2ctl.scenarios.maneuver import run_maneuver
    run = run_maneuver("bank", None, amplitude_deg=30.0, unit_s=60.0, duration_s=20.0)
    steps = run.tracking["steps"]
    unreached = [step for step in steps if step["start_s"] >= 20.0]
    assert unreached and all(math.isnan(step["settling_time_s"]) for step in unreached)
    assert math.isfinite(steps[0]["settling_time_s"])
    assert run.tracking["worst_settling_time_s"] == steps[0]["settling_time_s"]


@pytest.mark.parametrize("content", ["{}", "null", '{"version": 5}', "[1, 2]"])
@pytest.mark.slow
def test_an_emptied_identification_cache_is_identified_again(tmp_path, monkeypatch, content):
    from ae2ctl.analysis.identify import CACHED_KEYS, cache_path, identified_data
    from ae2ctl.sim.fdm import Fdm
    monkeypatch.setenv("AE2CTL_CACHE", str(tmp_path / "cache"))
    fdm = Fdm("c172p")
    path = cache_path(fdm.source, fdm.root)
    path.parent.mkdir(parents=True)
    path.write_text(content)
    data = identified_data(fdm)
    assert all(k in data for k in CACHED_KEYS) and data["aircraft"] == "c172p"
    assert json.loads(path.read_text())["digest"] == fdm.source.digest()  # rewritten whole


def test_the_identification_cache_key_follows_an_edited_engine_file(tmp_path, monkeypatch):
    """The c172p's engine lives in the jsbsim package's engine/ folder, outside the aircraft's: editing it changes
    the key (a package copied into tmp_path stands for the installed one)."""
    import shutil

    from ae2ctl.airframe import catalog
    real = catalog.jsbsim_package_root()
    package = tmp_path / "jsbsim"
    shutil.copytree(real / "aircraft" / "c172p", package / "aircraft" / "c172p")
    shutil.copytree(real / "engine", package / "engine")
    shutil.copytree(real / "systems", package / "systems")
    monkeypatch.setattr(catalog, "jsbsim_package_root", lambda: package)
    source = catalog.AircraftSource("c172p", package / "aircraft" / "c172p" / "c172p.xml", None, "jsbsim")
    engines = [p.name for p in source.referenced_files()]
    assert "eng_io320.xml" in engines and "prop_75in2f.xml" in engines
    before = source.digest()
    engine = package / "engine" / "eng_io320.xml"
    engine.write_text(engine.read_text().replace("<maxhp>", "<maxhp> 170 </maxhp><!--", 1).replace("</maxhp>", "-->", 2)
                      if False else engine.read_text() + "<!-- edited -->\n")
    assert source.digest() != before


@pytest.mark.slow
def test_a_full_standard_output_is_one_line(ae2ctl_cli, tmp_path):
    with open("/dev/full", "w") as full:
        done = ae2ctl_cli("trim", "--airspeed-mps", "20", "--json", stdout=full,
                              stderr=subprocess.PIPE, timeout=60)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "No space left on device" in lines[0], done.stderr


def test_a_stock_xml_without_its_engine_is_one_line_and_jsbsim_never_aborts(ae2ctl_cli, tmp_path):
    import re

    from ae2ctl.airframe.catalog import jsbsim_package_root
    text = (jsbsim_package_root() / "aircraft" / "c172p" / "c172p.xml").read_text()
    folder = tmp_path / "noengine"
    folder.mkdir()
    (folder / "noengine.xml").write_text(re.sub(r"<engine .*?</engine>", "", text, flags=re.S))
    done = ae2ctl_cli("land", "--aircraft", str(folder), "--out", str(tmp_path / "o"), timeout=60)
    assert done.returncode == 2, (done.returncode, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "has no engine" in lines[0], done.stderr


# --- silent acceptances, refused in one line ---------------------------------------------------------------------

def test_a_turbulence_intensity_without_turbulence_is_refused(capsys, tmp_path):
    line = _error(capsys, "land", "--turbulence-w20-mps", "3", "--out", str(tmp_path / "o"))
    assert "turbulence_w20_mps = 3 without turbulence" in line
    path = tmp_path / "s.toml"
    path.write_text("[wind]\nturbulence_w20_mps = 3\n")
    assert "without turbulence" in _error(capsys, "land", "--scenario", str(path), "--out", str(tmp_path / "o"))


@pytest.mark.parametrize("table, words", [
    ("rangefinder_spike_m = 2.0", "rangefinder_spike_m without rangefinder_spike_t_s"),
    ("rangefinder_spike_t_s = 30.0\nrangefinder_spike_m = 1e308", "rangefinder_spike_m = 1e+308: expected a number in"),
    ("pitot_frozen_from_s = 1e300", "pitot_frozen_from_s = 1e+300: expected a number in 0..7200"),
])
def test_a_sensor_fault_out_of_its_range_is_refused(table, words):
    from ae2ctl.sensors.suite import parse_sensor_faults
    import tomllib
    with pytest.raises(UserError) as info:
        parse_sensor_faults(tomllib.loads(table))
    assert words in str(info.value)


def test_a_touchdown_sink_too_small_to_flare_is_refused(capsys, tmp_path):
    line = _error(capsys, "land", "--touchdown-sink-mps", "1e-9", "--out", str(tmp_path / "o"))
    assert "--touchdown-sink-mps: 1e-9 is out of range; expected 0.05..5 m/s" in line


@pytest.mark.parametrize("argv, words", [
    (("land", "--estimator", "ekf", "--sensor-file", ""), "--sensor-file: an empty value"),
    (("land", "--out", ""), "--out: an empty value"),
    (("landing-table", "--out", ""), "--out: an empty value"),
])
def test_an_empty_path_is_refused(capsys, argv, words):
    assert words in _error(capsys, *argv)


@pytest.mark.parametrize("delay_s", [0.6, 1.0, 1.6])
@pytest.mark.slow
def test_ctrl_c_while_the_local_cluster_starts_is_one_line(tmp_path, delay_s):
    """SIGINT at moments while Dask's LocalCluster starts (and, later, while the runs fly): "ae2ctl: interrupted",
    exit 130, nothing else on stderr (distributed's atexit handler once failed on a half-built cluster)."""
    config = tmp_path / "b.toml"
    config.write_text("runs = 2\n[scenario]\nh0_m = 60\nx0_m = -1600\n")
    proc = subprocess.Popen([sys.executable, "-m", "ae2ctl", "batch", str(config), "--out", str(tmp_path / "o"),
                             "--workers", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(delay_s)
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=120)
    said = [line for line in err.strip().splitlines() if not line.startswith("[")]  # not the progress bar
    assert proc.returncode == 130 and said == ["ae2ctl: interrupted"], err  # two landings take longer than 1.6 s


@pytest.mark.slow
def test_a_full_disk_while_the_figures_are_drawn_is_one_line_and_no_summary(capsys, tmp_path, monkeypatch):
    import errno

    from matplotlib.figure import Figure

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(Figure, "savefig", full)  # in this process and in the figure process forked from it
    out = tmp_path / "o"
    line = _error(capsys, "land", "--x0-m", "-900", "--h0-m", "40", "--out", str(out))
    assert "No space left on device" in line and ".png failed" in line
    assert not (out / "summary.json").exists() and (out / "scenario.toml").exists()
