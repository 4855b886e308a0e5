"""The results pages of docs/results/: each one command's output, written unchanged under a header that names it.

    python benchmarks/results.py --list          # the pages, their commands and how long each takes
    python benchmarks/results.py NAME [NAME ...]  # run those commands and rewrite their pages
    python benchmarks/results.py --all

A page is never edited by hand: to change it, change the code and run this. Output without a Markdown table or
heading (a command's plain text) goes in a text block. A command that fails leaves its page as it was and makes this
script exit 1.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGES = ROOT / "docs" / "results"
RTK = "aircraft/ae2/sensors_rtk.toml"


@dataclass(frozen=True)
class ResultsPage:
    """One page: its file name (without .md), title, what it shows, the command, its running time on 2 cores."""

    name: str
    title: str
    what: str
    command: str
    minutes: float

    @property
    def path(self) -> Path:
        return PAGES / f"{self.name}.md"


RESULTS = [
    ResultsPage("validation", "The AE-2 against the thesis: trims, 3-2-1-1s, zero dynamics",
                "Table 2.5 beside the model's and JSBSim's trims; the 3-2-1-1s of section 3.6 with the NDI and the INDI; "
                "the zero dynamics beside the thesis's.", "python benchmarks/validation_tables.py", 1),
    ResultsPage("landing_table", "The landing table (true state)",
                "The twelve starts of the landing table, calm air, flown on the true state.", "ae2ctl landing-table", 1),
    ResultsPage("landing_table_ekf", "The landing table on the EKF with RTK",
                "The same twelve starts flown on the EKF with the RTK sensor file.",
                f"ae2ctl landing-table --estimator ekf --sensor-file {RTK}", 3),
    ResultsPage("landing_table_ekf_gnss", "The landing table on the EKF with the plain GNSS",
                "The same twelve starts flown on the EKF with the default sensors (GNSS 1.5 m, correlated over 30 s).",
                "ae2ctl landing-table --estimator ekf", 3),
    ResultsPage("wind_table", "The wind table (true state)",
                "The twelve starts in each wind (steady, shear, crosswind, gust, downburst, turbulence), true state.",
                "python benchmarks/wind_table.py", 8),
    ResultsPage("wind_table_ekf", "The wind table on the EKF with RTK",
                "The same winds flown on the EKF with the RTK sensor file.",
                f"python benchmarks/wind_table.py --estimator ekf --sensor-file {RTK}", 30),
    ResultsPage("wind_table_ekf_gnss", "The wind table on the EKF with the plain GNSS",
                "The same winds flown on the EKF with the default sensors (GNSS 1.5 m, correlated over 30 s): a common "
                "position error no filter removes, so cross-track may miss its 1 m limit (within 3.5 m, 2 sigma).",
                "python benchmarks/wind_table.py --estimator ekf", 30),
    ResultsPage("ekf_consistency", "The EKF's consistency in light turbulence",
                "NEES, NIS and RMS errors over 30 seeded default landings in light turbulence, flown on the EKF.",
                "python benchmarks/ekf_consistency.py", 5),
    ResultsPage("ekf_consistency_winds", "The EKF's consistency in the wind table's non-turbulent winds",
                "NEES by height band, NIS and RMS errors over 30 seeded default landings in each of calm air, a steady "
                "5 m/s quartering wind, the glideslope gust and the downburst, flown on the EKF (the default sensors).",
                "python benchmarks/ekf_consistency.py --wind all", 15),
    ResultsPage("turbulence_limit", "The turbulence the default landing takes",
                "The default landing at rising turbulence intensities, and the flare's climb-rate scatter beside the "
                "vertical gust's.", "python benchmarks/turbulence_limit.py", 3),
    ResultsPage("turbulence_components", "Which turbulence component moves the touchdown",
                "The default landing in light turbulence with some of the six Dryden components left out, same seeds.",
                "python benchmarks/turbulence_components.py", 2),
    ResultsPage("turbulence_sink_limit", "The touchdown sink in light turbulence against the heave mode's limit",
                "The climb-rate scatter near the ground and the contact sink it gives (Rice's crossing-rate "
                "weighting): what the turbulence criteria allow, what the airplane with its attitude held follows of "
                "the vertical gust, and what the default laws fly.",
                "python benchmarks/turbulence_sink_limit.py", 1),
    ResultsPage("turbulence_batches", "Landing in turbulence: 200 landings per condition",
                "The committed turbulence batch reports (docs/batch_turbulence_*), judged as autoland is certified.",
                "python benchmarks/turbulence_batches.py docs/batch_turbulence_calm docs/batch_turbulence_calm_ndi docs/batch_turbulence_calm_ekf "
                "docs/batch_turbulence_crosswind docs/batch_turbulence_headwind docs/batch_turbulence_moderate "
                "docs/batch_turbulence_calm_gust docs/batch_turbulence_crosswind_gust docs/batch_turbulence_headwind_gust "
                "docs/batch_turbulence_moderate_gust", 0.1),
    ResultsPage("aircraft", "Stock JSBSim aircraft: landings and 3-2-1-1s",
                "The c172p, J3Cub and pa28 with their default scenarios: identified stall speed, the landing in calm air "
                "and 5 m/s crosswinds, the 3-2-1-1 on each axis.", "python benchmarks/any_aircraft.py c172p J3Cub pa28", 3),
    ResultsPage("speed", "Speed: the landing loop beside raw JSBSim",
                "`ae2ctl bench`'s raw JSBSim and closed-loop steps per second for the main configurations (the true "
                "state, the NDI, 60 Hz, the EKF, light turbulence with either model), taken in one run: the ratios "
                "compare, the absolute figures depend on the machine.", "python benchmarks/speed.py", 3),
]
BY_NAME = {page.name: page for page in RESULTS}


def render(page: ResultsPage, output: str) -> str:
    """The page's text for the command's ``output``."""
    body = output.strip("\n")
    if not any(line.startswith(("|", "#")) for line in body.splitlines()):  # plain text: kept as printed
        body = f"```text\n{body}\n```"
    return (f"# {page.title}\n\n{page.what}\n\nPrinted by `{page.command}`; this page is that command's output, "
            f"written by `python benchmarks/results.py {page.name}`.\n\n{body}\n")


def command_of(text: str) -> str | None:
    """The command a page says printed it (None: not a results page)."""
    marker = "Printed by `"
    start = text.find(marker)
    if start < 0:
        return None
    start += len(marker)
    return text[start:text.index("`", start)]


def output_of(text: str) -> str:
    """The command's output a page holds (the inverse of :func:`render`'s wrapping)."""
    body = text.split("`.\n\n", 1)[1].strip("\n")
    if body.startswith("```text\n") and body.endswith("\n```"):
        body = body[len("```text\n"):-len("\n```")]
    return body


def regenerate(page: ResultsPage) -> bool:
    """Run the page's command in the repository root and write the page; False when the command failed."""
    argv = shlex.split(page.command)
    if argv[0] == "python":
        argv[0] = sys.executable
    elif argv[0] == "ae2ctl":
        argv[:1] = [sys.executable, "-m", "ae2ctl"]
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    if done.returncode not in (0, 1):  # 1: the command ran and some run missed its criteria (reported, not hidden)
        print(f"{page.name}: `{page.command}` failed (exit {done.returncode}): {done.stderr.strip()[-400:]}",
              file=sys.stderr)
        return False
    PAGES.mkdir(parents=True, exist_ok=True)
    page.path.write_text(render(page, done.stdout))
    print(f"wrote {page.path.relative_to(ROOT)}")
    return True


def index() -> str:
    """docs/results.md: every page, what it shows and its command, from the registry."""
    lines = ["# Results", "", "The validation and benchmark tables. Each page is one command's output, written by",
             "`python benchmarks/results.py NAME` (`--list` gives the commands and their running times on 2 cores,",
             "`--all` rewrites every page); none is edited by hand. The batch reports are their own pages",
             "(`docs/batch_*/report.md`, written by `ae2ctl batch`), and three studies have theirs, each naming the",
             "command that prints it: [the approach box](approach_box.md) (`benchmarks/approach_box.py`),",
             "[what a wrong model breaks](model_sensitivity.md) (`benchmarks/model_sensitivity.py`) and",
             "[the parameter-uncertainty study](model_uncertainty.md) (its batches).", "",
             "| page | what it shows | command |", "|---|---|---|"]
    for page in RESULTS:
        lines.append(f"| [{page.title}](results/{page.name}.md) | {page.what} | `{page.command}` |")
    return "\n".join(lines) + "\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help=f"pages: {', '.join(BY_NAME)}")
    parser.add_argument("--all", action="store_true", help="every page")
    parser.add_argument("--list", action="store_true", help="list the pages and their commands")
    args = parser.parse_args()
    if args.list or not (args.names or args.all):
        for page in RESULTS:
            print(f"{page.name:20s} ~{page.minutes:g} min  {page.command}")
        return 0
    unknown = [name for name in args.names if name not in BY_NAME]
    if unknown:
        print(f"results.py: no page {', '.join(unknown)}: expected one of {', '.join(BY_NAME)}", file=sys.stderr)
        return 2
    pages = RESULTS if args.all else [BY_NAME[name] for name in args.names]
    ok = all([regenerate(page) for page in pages])
    (ROOT / "docs" / "results.md").write_text(index())
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
