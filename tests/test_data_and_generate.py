"""The aircraft data file (one source of truth), its errors, and the generated JSBSim files."""

from __future__ import annotations

import csv
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from ae2ctl.airframe.data import load_aircraft_data
from ae2ctl.airframe.polynomials import GROUPS, REQUIRED_COEFFICIENTS
from ae2ctl.core.errors import UserError
from ae2ctl.airframe.generate import generate

pytestmark = [pytest.mark.subprocess]

REFERENCE_TABLE = Path(__file__).parent / "data" / "table_2_4_coefficients.csv"  # a copy of shared/ae2's


def test_committed_files_equal_a_fresh_generation(root):
    changed = generate("ae2", root, check_only=True)
    assert not changed, f"regenerate with `ae2ctl generate`: {changed}"


def test_data_file_holds_the_85_coefficients_of_table_2_4(root):
    data = load_aircraft_data(root / "aircraft" / "ae2" / "ae2.toml", REQUIRED_COEFFICIENTS)
    assert len(data.coefficients) == 85 == len(REQUIRED_COEFFICIENTS)
    with REFERENCE_TABLE.open() as handle:
        table = {row["name"]: float(row["value"]) for row in csv.DictReader(handle)}
    assert table == dict(data.coefficients)


def test_xml_has_a_named_described_function_per_term_group(root):
    tree = ET.parse(root / "aircraft" / "ae2" / "ae2.xml")
    functions = {f.get("name"): f for f in tree.getroot().iter("function")}
    for group in GROUPS:
        fn = functions[f"aero/ae2/{group.name}"]
        assert fn.findtext("description").strip()
    a10 = functions["aero/ae2/alpha10-deg"]
    assert a10.find("max/v").text.strip() == "0" and a10.find("max/difference/v").text.strip() == "10"
    beta = functions["aero/ae2/beta-tunnel-deg"]
    assert beta.find("product/v").text.strip() == "-1"
    axes = {a.get("name") for a in tree.getroot().iter("axis")}
    assert axes == {"AXIAL", "SIDE", "NORMAL", "ROLL", "PITCH", "YAW"}
    numbers = {float(v.text) for v in tree.getroot().iter("v")}
    data = load_aircraft_data(root / "aircraft" / "ae2" / "ae2.toml", REQUIRED_COEFFICIENTS)
    used = {data.coefficients[t.coef] for g in GROUPS for t in g.terms}
    assert used <= numbers  # every coefficient in the XML comes from the data file


@pytest.fixture()
def scratch_root(tmp_path, root):
    (tmp_path / "aircraft").mkdir()
    shutil.copytree(root / "aircraft" / "ae2", tmp_path / "aircraft" / "ae2")
    shutil.copytree(root / "systems", tmp_path / "systems")
    return tmp_path


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


@pytest.mark.parametrize("old, new, words", [
    ("z10 = 0.087138", "z10 = \"abc\"", "entry 'coefficients.z10'"),
    ("z10 = 0.087138\n", "", "lacks z10"),
    ("z10 = 0.087138", "z10 = 0.087138\nzz99 = 1.0", "unknown entries zz99"),
    ("z10 = 0.087138", "z10 = = 1", "not valid TOML"),
    ("mass_kg = 6.0", "mass_kg = -6.0", "entry 'mass.mass_kg'"),
    ("[thrust]", "[thrust_x]", "entry 'thrust'"),
    ("location_m = [-0.45, 0.0, -0.25]", "location_m = [-0.45, 0.0]", "three numbers"),
])
def test_bad_data_file_is_a_clear_error(scratch_root, old, new, words):
    path = scratch_root / "aircraft" / "ae2" / "ae2.toml"
    _edit(path, old, new)
    with pytest.raises(UserError) as err:
        generate("ae2", scratch_root)
    assert str(path) in str(err.value) and words in str(err.value)


def test_cli_bad_data_file_and_unknown_aircraft(ae2ctl_cli, scratch_root):
    path = scratch_root / "aircraft" / "ae2" / "ae2.toml"
    _edit(path, "x10 = -0.0040376", "x10 = oops")
    env = {"AE2CTL_ROOT": str(scratch_root), "PATH": ""}
    out = ae2ctl_cli("trim", "--airspeed-mps", "20", env=env, timeout=60)
    assert out.returncode == 2 and "not valid TOML" in out.stderr and len(out.stderr.strip().splitlines()) == 1
    out = ae2ctl_cli("generate", "--aircraft", "b747", env=env, timeout=60)
    assert out.returncode == 2 and "unknown aircraft 'b747'" in out.stderr


def test_generate_check_reports_a_stale_file(scratch_root):
    _edit(scratch_root / "aircraft" / "ae2" / "ae2.toml", "z10 = 0.087138", "z10 = 0.09")
    changed = generate("ae2", scratch_root, check_only=True)
    assert scratch_root / "aircraft" / "ae2" / "ae2.xml" in changed
