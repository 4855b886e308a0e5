"""Errors that reach the user as one line, never as a traceback."""


class UserError(Exception):
    """Bad input (a file, a flag, a scenario): the message names the problem and the fix.

    The CLI prints ``ae2ctl: error: <message>`` and exits with status 2.
    """


class OutputError(UserError):
    """A file could not be written (a full disk, a folder that went away): not a result of the run, and never
    recorded as one; the message names the file and the cause."""


class NoTrimError(UserError):
    """No trimmed level flight exists for the requested condition."""


class EstimationFailed(RuntimeError):
    """The estimator diverged (a covariance not positive definite, a NaN): the run ends as a recorded failure."""
