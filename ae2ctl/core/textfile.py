"""Reading a user's input file (a scenario, a sensor data file, a batch configuration) with one-line errors.

Only regular files are read (a FIFO would block, a device such as ``/dev/zero`` never ends), at most
:data:`MAX_INPUT_BYTES`, as UTF-8 text; every problem is a :class:`~ae2ctl.core.errors.UserError` naming the
file, the problem and what is expected.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import UserError

MAX_INPUT_BYTES = 1 << 20  # 1 MiB: the largest input file read (a scenario or configuration is a few kB)


def read_text_file(path: Path | str, where: str, expected: str, limit: int = MAX_INPUT_BYTES) -> str:
    """The text of ``path``; ``where`` starts every error (``--scenario FILE``), ``expected`` names what it should
    be (``a scenario file (TOML)``)."""
    path = Path(path)
    if str(path) == "":
        raise UserError(f"{where}: an empty path: name {expected}")
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise UserError(f"{where}: no such file: expected {expected}") from None
    except OSError as exc:
        raise UserError(f"{where}: cannot be read ({exc.strerror or exc}): expected {expected}") from None
    if stat.S_ISDIR(info.st_mode):
        raise UserError(f"{where}: is a folder, not a file: name {expected}")
    if not stat.S_ISREG(info.st_mode):
        raise UserError(f"{where}: not a regular file (a device, a pipe or a socket): name {expected}")
    if info.st_size > limit:
        raise UserError(f"{where}: {info.st_size:,} bytes, larger than the {limit:,} read: expected {expected}")
    try:
        with path.open("rb") as handle:
            data = handle.read(limit + 1)
    except PermissionError:
        raise UserError(f"{where}: cannot be read (permission denied): fix its permissions") from None
    except OSError as exc:
        raise UserError(f"{where}: cannot be read ({exc.strerror or exc}): expected {expected}") from None
    if len(data) > limit:
        raise UserError(f"{where}: larger than the {limit:,} bytes read: expected {expected}")
    if b"\0" in data:
        raise UserError(f"{where}: not a text file (it holds NUL bytes): expected {expected}")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise UserError(f"{where}: not a text file (not UTF-8): expected {expected}") from None
