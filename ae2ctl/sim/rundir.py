"""Run directories (``--out DIR``) that never mix two runs' files and never claim a run that did not finish.

- Checked before anything is simulated: DIR must be a folder (created if missing) that this
  process can write to; anything else is a :class:`~ae2ctl.core.errors.UserError`.
- Locked while a run lives (an ``flock`` on ``DIR/.ae2ctl-lock``, released by the kernel when the
  process dies, however it dies): a second run into the same DIR is refused, naming the first's pid. The lock
  file is removed when the run ends (a killed run's stays, unlocked, and is reused by the next).
- The earlier run's files are removed before the new run writes anything, ``summary.json`` first,
  so a run killed at any point leaves only its own files, and never a summary.
- Every file is written to a temporary name in DIR and renamed into place (atomic on POSIX), and
  ``summary.json`` is written last: its presence means the run finished.

Only files that ae2ctl writes are ever removed (:data:`RUN_FILES`, :data:`FIGURES`, the temporaries of an
interrupted write), never a folder: a landing table's rows (``DIR/01``...) are run directories of their own,
each cleared when its row is flown again. A failure to write is an :class:`OutputError`.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import re
from pathlib import Path
from typing import Callable

from ..core.errors import OutputError, UserError

SUMMARY = "summary.json"
RUN_FILES = frozenset({SUMMARY, "log.csv", "scenario.toml", "table.csv"})
# the figures a run may draw (ae2ctl.scenarios.figures), each in one of the formats
FIGURE_NAMES = frozenset({"pitch_command", "heading_command", "bank_command", "longitudinal_states",
                          "lateral_states", "controls", "trajectory_3d", "paths", "flare", "states",
                          "estimation_errors", "wind_estimate"})
FIGURE_FORMATS = ("png", "pdf", "svg")
FIGURES = frozenset(f"{name}.{fmt}" for name in FIGURE_NAMES for fmt in FIGURE_FORMATS)
LOCK = ".ae2ctl-lock"
_TEMPORARY = re.compile(r"^\..+\.tmp-\d+$")


def _ours(name: str) -> bool:
    return name in RUN_FILES or name in FIGURES or bool(_TEMPORARY.match(name))


def json_text(payload: object) -> str:
    """JSON with NaN written as null (JSON has no NaN); infinities are refused upstream, never written."""
    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            if math.isinf(v):
                raise ValueError(f"an infinite value cannot be written to JSON: {v}")
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v
    return json.dumps(clean(payload), indent=2) + "\n"


class RunDirectory:
    """The output folder of one run; use as a context manager (or :meth:`open` / :meth:`close`)."""

    def __init__(self, path: Path | str, flag: str = "--out") -> None:
        self.path = Path(path)
        self.flag = flag
        self._lock_fd: int | None = None

    def _error(self, problem: str) -> OutputError:
        return OutputError(f"{self.flag} {self.path}: {problem}")

    def check(self) -> None:
        """Prove that DIR is, or can be created as, a folder this process can write to (creates nothing).

        A UserError names the problem and the fix.
        """
        p = self.path
        if p.exists() and not p.is_dir():
            raise self._error("exists and is not a folder: name a folder (it is created if missing)")
        for name in sorted(RUN_FILES | FIGURES):
            if (p / name).is_dir():
                raise self._error(f"{name} there is a folder, and a run writes a file of that name: move it away "
                                  f"or choose another folder")
        existing = p
        while not existing.exists():
            if existing.parent == existing:
                break
            existing = existing.parent
        if not existing.is_dir():
            raise self._error(f"cannot be created: {existing} is not a folder")
        probe = existing / f".ae2ctl-probe.tmp-{os.getpid()}"
        try:
            probe.write_bytes(b"")
            probe.unlink()
        except OSError as exc:
            where = "there" if existing == p else f"in {existing}"
            raise self._error(f"cannot write {where} ({exc.strerror}): choose a folder you can write to") from None

    def open(self) -> "RunDirectory":
        """Check DIR, take its lock (refused while another run holds it), remove the earlier run's files."""
        self.check()
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise self._error(f"cannot create the folder ({exc.strerror}): choose a folder you can write to") from None
        fd = lock_folder(self.path, self._error, "run")
        self._lock_fd = fd
        self.clear()
        return self

    def clear(self) -> None:
        """Remove the earlier run's files: ``summary.json`` first, then the rest (ae2ctl's own files only)."""
        _remove_run_files(self.path)

    def close(self) -> None:
        """Release the lock and remove its lock file."""
        if self._lock_fd is not None:
            unlock_folder(self._lock_fd)
            self._lock_fd = None

    def __enter__(self) -> "RunDirectory":
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def write_with(self, name: str, write: Callable[[Path], object]) -> Path:
        """Let ``write(temporary_path)`` write the file, then rename it into place as DIR/name."""
        final = self.path / name
        temporary = self.path / f".{name}.tmp-{os.getpid()}"
        try:
            write(temporary)
            os.replace(temporary, final)
        except OSError as exc:
            temporary.unlink(missing_ok=True)
            raise self._error(f"writing {name} failed ({exc.strerror})") from None
        except BaseException:
            temporary.unlink(missing_ok=True)
            raise
        return final

    def write_text(self, name: str, text: str) -> Path:
        """Write a text file atomically."""
        return self.write_with(name, lambda path: path.write_text(text))

    def write_json(self, name: str, payload: object) -> Path:
        """Write a JSON file atomically (NaN as null)."""
        return self.write_text(name, json_text(payload))

    def write_summary(self, payload: object) -> Path:
        """Write ``summary.json``: the last file of a run, the mark that it finished."""
        return self.write_json(SUMMARY, payload)


def lock_folder(folder: Path, error: Callable[[str], UserError], what: str = "run") -> int:
    """Take ``folder``'s lock (an ``flock`` on ``folder/.ae2ctl-lock``, released by the kernel when the process
    dies) and write this process's pid into it; the open descriptor, for :func:`unlock_folder`. Held by another
    process: ``error`` of a sentence naming its pid.

    The lock file is removed when the lock is released (:func:`unlock_folder`), so a lock taken on a file that
    its holder removed meanwhile (its name now another file's, or none) is let go and taken again on the file
    the name is now."""
    path = folder / LOCK
    for _attempt in range(100):
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise error(f"cannot create its lock file ({exc.strerror})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise error(f"another ae2ctl {what} (pid {holder}) is writing there: wait for it to end or "
                        f"choose another folder") from None
        if _same_file(fd, path):
            break
        os.close(fd)  # its holder removed it between our open and our lock: lock the file the name is now
    else:
        raise error("its lock file keeps being replaced by another process: choose another folder")
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    _LOCK_PATHS[fd] = path
    return fd


_LOCK_PATHS: dict[int, Path] = {}  # descriptor of a lock held -> its file


def _same_file(fd: int, path: Path) -> bool:
    try:
        named = os.stat(path)
    except FileNotFoundError:
        return False
    held = os.fstat(fd)
    return (held.st_dev, held.st_ino) == (named.st_dev, named.st_ino)


def unlock_folder(fd: int) -> None:
    """Release a lock of :func:`lock_folder` and remove its lock file (while still holding it: a run that opened
    the file meanwhile finds it removed once it has the lock, and takes a new one)."""
    path = _LOCK_PATHS.pop(fd, None)
    if path is not None and _same_file(fd, path):
        path.unlink(missing_ok=True)
    fcntl.flock(fd, fcntl.LOCK_UN)
    os.close(fd)


def _remove_run_files(folder: Path) -> None:
    (folder / SUMMARY).unlink(missing_ok=True)
    for entry in sorted(folder.iterdir()):
        if _ours(entry.name) and entry.is_file() and not entry.is_symlink():
            entry.unlink(missing_ok=True)
