"""Figures drawn in a second process, so that a user waits for the flight, not for matplotlib.

:func:`start` forks a worker before the run flies; it imports matplotlib and loads its fonts
(about half a second, cold) while JSBSim flies on the other core. After the run, :meth:`render`
hands it the log and the plan; it draws into the run directory (temporary names renamed into
place, like every file of a run) while the run writes its CSV, and :meth:`wait` returns the
figures' paths. Where ``fork`` is not available the figures are drawn in this process.
"""

from __future__ import annotations

import multiprocessing
import os
import traceback
from pathlib import Path
from typing import Any

from ..core.errors import OutputError, UserError
from ..sim.rundir import RunDirectory


def _die_with(parent_pid: int) -> None:
    """Have the kernel kill this process when its parent dies (Linux's PR_SET_PDEATHSIG), so that a killed run's
    figures are never written into its folder; where that is not available, the pipe's EOF ends the wait."""
    try:
        import ctypes
        import signal
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent_pid:  # the parent died before the request took effect
        os._exit(0)


def _serve(conn, parent_end, parent_pid: int) -> None:
    _die_with(parent_pid)
    parent_end.close()  # else the pipe never reports the parent's death and an orphan would wait forever
    try:
        from . import figures
        figures.warm_up()
        job = conn.recv()
    except BaseException:  # the parent went away (EOF), or was interrupted: nothing to draw for
        return
    try:
        name, args, folder = job
        paths = getattr(figures, name)(*args, RunDirectory(folder))
        conn.send(("ok", [str(p) for p in paths]))
    except UserError as exc:  # a figure that could not be written (a full disk): the parent raises it as it is
        conn.send(("user_error", str(exc), ""))
    except BaseException as exc:  # reported to the parent, which decides
        conn.send(("error", f"{exc.__class__.__name__}: {exc}", traceback.format_exc()))
    conn.close()
    os._exit(0)  # nothing left to clean up: the files are renamed into place (skips exit handlers of forked libraries)


class FigureWorker:
    """A forked process that draws one run's figures (see the module docstring)."""

    def __init__(self) -> None:
        ctx = multiprocessing.get_context("fork")
        self._conn, child_end = ctx.Pipe()
        self._process = ctx.Process(target=_serve, args=(child_end, self._conn, os.getpid()), daemon=True,
                                    name="ae2ctl-figures")
        self._process.start()
        child_end.close()

    def render(self, name: str, args: tuple[Any, ...], run_dir: RunDirectory) -> None:
        """Ask for ``figures.<name>(*args, run_dir)``; returns at once."""
        self._conn.send((name, args, str(run_dir.path)))

    def wait(self, timeout_s: float = 120.0) -> list[Path] | None:
        """The figures' paths once drawn; None when the worker died or hung (the caller draws them itself)."""
        try:
            reply = self._conn.recv() if self._conn.poll(timeout_s) else None
        except EOFError:
            reply = None
        finally:
            self._process.join(timeout=2)
            self.close()
        if reply is None:
            return None
        if reply[0] == "user_error":
            raise OutputError(reply[1])
        if reply[0] != "ok":
            raise RuntimeError(f"drawing the figures failed: {reply[1]}\n{reply[2]}")
        return [Path(p) for p in reply[1]]

    def close(self) -> None:
        """Stop the worker if it still runs (an interrupted or failed run)."""
        if self._process.is_alive():
            self._process.terminate()
            self._process.join(timeout=5)
        self._conn.close()


def start() -> FigureWorker | None:
    """A figure worker, or None where processes cannot be forked (the caller draws in-process)."""
    if "fork" not in multiprocessing.get_all_start_methods():
        return None
    return FigureWorker()


def draw(worker: FigureWorker | None, name: str, args: tuple[Any, ...], run_dir: RunDirectory,
         meanwhile=None) -> list[Path]:
    """Draw ``figures.<name>`` with the worker (running ``meanwhile()`` in this process as it draws), or here."""
    if worker is None:
        if meanwhile is not None:
            meanwhile()
        from . import figures
        return getattr(figures, name)(*args, run_dir)
    try:
        worker.render(name, args, run_dir)
    except OSError:  # the worker is already gone
        worker.close()
        worker = None
    if meanwhile is not None:
        meanwhile()
    paths = worker.wait() if worker is not None else None
    if paths is None:  # the worker is gone: draw here rather than lose the figures
        from . import figures
        return getattr(figures, name)(*args, run_dir)
    return paths
