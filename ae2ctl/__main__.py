"""``python -m ae2ctl``."""

from .cli.main import console

console()
