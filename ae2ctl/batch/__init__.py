"""Monte Carlo batches of landings (``ae2ctl batch``): ``run(config[, out_dir])`` -> DataFrame and ``load(out_dir)``."""

from .runner import load, run  # noqa: F401
