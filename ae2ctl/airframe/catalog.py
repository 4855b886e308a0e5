"""Where an aircraft's JSBSim definition is: the project's aircraft/, a folder the user names, or the jsbsim package.

``--aircraft NAME`` is looked up, in this order, in the project's ``aircraft/NAME/NAME.xml`` (the AE-2 family,
generated from a data file ``NAME.toml``), then in the jsbsim package's own ``aircraft/NAME/NAME.xml``
(c172p, pa28, J3Cub, ...). ``--aircraft PATH`` (a value holding a ``/`` or ending ``.xml``) names a user's
aircraft: its XML file, or the folder ``NAME/`` holding ``NAME.xml``; its engines are looked for in that folder
(JSBSim's rules) and then in the jsbsim package's ``engine/``.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ..core.errors import UserError
from ..core.paths import jsbsim_root


@dataclass(frozen=True)
class AircraftSource:
    """One aircraft definition: its name, its XML, the folder JSBSim finds it in, and how ae2ctl models it.

    ``data_file``: the aircraft data file (``NAME.toml``, the polynomial model) when the project has one,
    else None (the on-board model is identified from JSBSim, :mod:`ae2ctl.analysis.identify`).
    """

    name: str
    xml_path: Path
    data_file: Path | None
    where: str  # "project", "jsbsim" or "user": for messages and the sweep's table

    @property
    def aircraft_path(self) -> Path:
        """The folder that holds the aircraft's folder (JSBSim's aircraft path)."""
        return self.xml_path.parent.parent

    @property
    def folder(self) -> Path:
        return self.xml_path.parent

    def digest(self) -> str:
        """SHA-256 of the aircraft's XML, of every XML in its folder, and of the engine, thruster and system files it
        names wherever JSBSim finds them (the jsbsim package's ``engine/`` and ``systems/`` too): a cache key."""
        h = hashlib.sha256()
        for path in sorted(p for p in self.folder.rglob("*") if p.is_file() and p.suffix.lower() == ".xml"):
            h.update(path.relative_to(self.folder).as_posix().encode())
            h.update(path.read_bytes())
        for path in self.referenced_files():
            if not path.is_relative_to(self.folder):
                h.update(path.name.encode())
                h.update(path.read_bytes())
        return h.hexdigest()

    def referenced_files(self) -> list[Path]:
        """The engine, thruster and system files the aircraft's XML names, where JSBSim would read them: the
        aircraft's folder (and its ``Engines/``, ``Systems/``), then the jsbsim package's ``engine/``, ``systems/``."""
        import xml.etree.ElementTree as ET
        try:
            root = ET.parse(self.xml_path).getroot()
        except (ET.ParseError, OSError):
            return []
        package = jsbsim_package_root()
        wanted = [(e.get("file"), ("Engines", "engine")) for e in root.iter("engine")]
        wanted += [(e.get("file"), ("Engines", "engine")) for e in root.iter("thruster")]
        wanted += [(e.get("file"), ("Systems", "systems")) for e in root.iter("system")]
        found = []
        for name, (own, shared) in wanted:
            if not name:
                continue
            for folder in (self.folder, self.folder / own, package / shared):
                path = folder / f"{name}.xml" if not name.endswith(".xml") else folder / name
                if path.is_file():
                    found.append(path)
                    break
        return sorted(set(found))


def jsbsim_package_root() -> Path:
    """The jsbsim package's data folder (its aircraft/, engine/, systems/)."""
    import jsbsim

    return Path(jsbsim.get_default_root_dir())


@lru_cache(maxsize=None)
def _package_names() -> tuple[str, ...]:
    folder = jsbsim_package_root() / "aircraft"
    return tuple(sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").is_file()))


def package_aircraft() -> tuple[str, ...]:
    """The names of the aircraft the jsbsim package ships."""
    return _package_names()


def project_aircraft(root: Path | None = None) -> tuple[str, ...]:
    """The names of the aircraft in the project's aircraft/ folder."""
    folder = (root or jsbsim_root()) / "aircraft"
    return tuple(sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").is_file()
                        or (p / f"{p.name}.toml").is_file()))


def _is_path(name: str) -> bool:
    return os.sep in name or "/" in name or name.endswith(".xml")


def find_aircraft(name: str, root: Path | None = None) -> AircraftSource:
    """The aircraft ``name`` (a name or a path, see the module docstring), or a UserError listing what exists."""
    if not isinstance(name, str) or not name.strip():
        raise UserError(f"--aircraft {name!r}: expected an aircraft name (such as ae2 or c172p) or a folder")
    if _is_path(name):
        return _user_aircraft(Path(name).expanduser())
    root = root or jsbsim_root()
    folder = root / "aircraft" / name
    data_file = folder / f"{name}.toml"
    if data_file.is_file():
        return AircraftSource(name, folder / f"{name}.xml", data_file, "project")
    if (folder / f"{name}.xml").is_file():
        return AircraftSource(name, folder / f"{name}.xml", None, "project")
    package = jsbsim_package_root() / "aircraft" / name / f"{name}.xml"
    if package.is_file():
        return AircraftSource(name, package, None, "jsbsim")
    raise UserError(f"unknown aircraft {name!r}: expected one of the project's ({', '.join(project_aircraft(root))}), "
                    f"one of the jsbsim package's ({', '.join(package_aircraft())}), or a folder NAME/ "
                    f"holding NAME.xml")


def _user_aircraft(path: Path) -> AircraftSource:
    if path.is_dir():
        xml = path / f"{path.name}.xml"
        if not xml.is_file():
            raise UserError(f"--aircraft {path}: the folder holds no {path.name}.xml (JSBSim wants "
                            f"aircraft/NAME/NAME.xml): name the XML file or rename the folder")
    elif path.is_file():
        xml = path
        if xml.stem != xml.parent.name:
            raise UserError(f"--aircraft {path}: JSBSim finds an aircraft as NAME/NAME.xml, and this file is in "
                            f"{xml.parent.name}/: put it in a folder {xml.stem}/")
    else:
        raise UserError(f"--aircraft {path}: no such file or folder")
    return AircraftSource(xml.stem, xml.resolve(), None, "user")
