"""Where the JSBSim root directory (aircraft/, systems/, scripts/) is."""

from __future__ import annotations

import os
from pathlib import Path

from .errors import UserError

ROOT_ENV = "AE2CTL_ROOT"


def jsbsim_root() -> Path:
    """The JSBSim root directory: $AE2CTL_ROOT, else the repository that holds this package.

    The package is installed editable (``pip install -e .``, see the README), so the
    repository root is the parent of the package folder.
    """
    env = os.environ.get(ROOT_ENV)
    root = Path(env) if env else Path(__file__).resolve().parents[2]  # ae2ctl/core/paths.py -> the repository
    if not (root / "aircraft").is_dir():
        raise UserError(
            f"no JSBSim root at {root} (it has no aircraft/ folder): install ae2ctl editable "
            f"from its repository (pip install -e .) or set {ROOT_ENV} to the repository root"
        )
    return root


def aircraft_dir(name: str, root: Path | None = None) -> Path:
    """The folder of aircraft ``name`` under the JSBSim root."""
    root = root or jsbsim_root()
    folder = root / "aircraft" / name
    if not folder.is_dir():
        known = sorted(p.name for p in (root / "aircraft").iterdir() if (p / f"{p.name}.toml").is_file())
        raise UserError(f"unknown aircraft {name!r}: expected one of {', '.join(known) or '(none)'}")
    return folder
