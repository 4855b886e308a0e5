"""The progress line of a long job on stderr (stdout stays the job's output): a batch's runs, a landing table's
landings, the aircraft sweep, a benchmark's landings.

    [#########---------------]  40/100 runs, 38 within the criteria (95 %), 1 min 20 s left

Redrawn in place on a terminal; elsewhere (a log file, a CI job) one line at each tenth of the job.
"""

from __future__ import annotations

import sys
import time


def progress_line(finished: int, total: int, successes: int | None, left_s: float, width: int = 24,
                  noun: str = "runs", counted_as: str = "within the criteria") -> str:
    """``[#########---------------]  40/100 runs, 38 within the criteria (95 %), 1 min 20 s left`` (``successes``
    None: not counted, the part after the count left out)."""
    filled = int(width * finished / total) if total else width
    left = f"{int(left_s // 60)} min {int(left_s % 60)} s" if left_s >= 60 else f"{left_s:.0f} s"
    counted = ""
    if successes is not None:
        share = f" ({100.0 * successes / finished:.0f} %)" if finished else ""
        counted = f", {successes} {counted_as}{share}"
    return f"[{'#' * filled}{'-' * (width - filled)}] {finished:>{len(str(total))}}/{total} {noun}{counted}, {left} left"


class Progress:
    """The progress of ``total`` items (``noun``: what they are, plural) on stderr; :meth:`advance` after each.
    ``counted_as``: what a success is called ("within the criteria"; None: successes not counted)."""

    def __init__(self, total: int, noun: str = "runs", counted_as: str | None = "within the criteria",
                 enabled: bool = True) -> None:
        self.total, self.noun, self.counted_as, self.enabled = total, noun, counted_as, enabled and total > 0
        self.finished = self.successes = 0
        self._start = time.monotonic()

    def advance(self, success: bool = False) -> None:
        """One more item done (``success``: it met its criteria, when the job counts them)."""
        self.finished += 1
        self.successes += bool(success)
        if not self.enabled:
            return
        elapsed = time.monotonic() - self._start
        left = elapsed / self.finished * (self.total - self.finished)
        line = progress_line(self.finished, self.total, None if self.counted_as is None else self.successes, left,
                             noun=self.noun, counted_as=self.counted_as or "")
        if sys.stderr.isatty():
            end = "\n" if self.finished == self.total else ""
            print(f"\r{line}", end=end, file=sys.stderr, flush=True)
        elif self.finished == self.total or self.finished % max(1, self.total // 10) == 0:
            print(line, file=sys.stderr, flush=True)
