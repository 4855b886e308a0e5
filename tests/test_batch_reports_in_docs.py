"""The batch reports under docs/: each report's counts are its own results.csv's, and the tables that quote them
(docs/model_uncertainty.md) quote what the reports say. Not a golden file: the reports are the batches' output,
and this checks that the text a user reads agrees with the rows beside it."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parent.parent
REPORTS = sorted(p.parent for p in (ROOT / "docs").glob("batch_*/report.md"))
COUNTS = re.compile(r"(\d+) runs finished; (\d+) refused .*?; (\d+) flown, (\d+) within the criteria: \*\*([\d.]+)%\*\*")


def _counts(folder: Path) -> tuple[int, int, int, int, float]:
    found = COUNTS.search(folder.joinpath("report.md").read_text())
    assert found, f"{folder.name}/report.md: no counts line"
    runs, refused, flown, within, percent = found.groups()
    return int(runs), int(refused), int(flown), int(within), float(percent)


@pytest.mark.parametrize("folder", REPORTS, ids=[p.name for p in REPORTS])
def test_a_reports_counts_are_its_results_files(folder):
    frame = pd.read_csv(folder / "results.csv")
    runs, refused, flown, within, percent = _counts(folder)
    assert (runs, refused, flown) == (len(frame), int(frame["refused"].sum()), int((~frame["refused"]).sum()))
    assert within == int(frame.loc[~frame["refused"], "success"].sum())
    assert percent == pytest.approx(100.0 * within / flown, abs=0.05)


def test_the_model_uncertainty_table_quotes_its_reports():
    text = (ROOT / "docs" / "model_uncertainty.md").read_text()
    rows = re.findall(r"^\| `ae2ctl batch examples/(\S+)\.toml.*?\| (\d+) \| (\d+), \*\*([\d.]+) %\*\* \|.*"
                      r"\((batch_\S+)/report\.md\) \|$", text, flags=re.M)
    assert len(rows) == 7, rows
    for config, flown, within, percent, folder in rows:
        assert folder == f"batch_{config}"
        _runs, _refused, report_flown, report_within, report_percent = _counts(ROOT / "docs" / folder)
        assert (int(flown), int(within), float(percent)) == (report_flown, report_within, report_percent), folder
