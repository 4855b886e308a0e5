"""docs/results/: every page is one command's output, written by benchmarks/results.py, and says which command."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _results_module():
    spec = importlib.util.spec_from_file_location("results_pages", ROOT / "benchmarks" / "results.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


results = _results_module()


def test_every_page_is_in_the_registry_and_every_registered_page_exists():
    on_disk = {path.stem for path in (ROOT / "docs" / "results").glob("*.md")}
    assert on_disk == set(results.BY_NAME), (on_disk ^ set(results.BY_NAME))


@pytest.mark.parametrize("name", sorted(results.BY_NAME))
def test_each_page_names_the_command_the_registry_runs_for_it(name):
    page = results.BY_NAME[name]
    text = page.path.read_text()
    assert results.command_of(text) == page.command
    assert text.startswith(f"# {page.title}\n")
    assert results.output_of(text).strip(), f"{page.path} holds no output"


@pytest.mark.parametrize("output", ["| a | b |\n|---|---|\n| 1 | 2 |\n", "  plain text\n  on two lines\n"])
def test_a_page_holds_the_output_unchanged(output):
    page = results.RESULTS[0]
    assert results.output_of(results.render(page, output)) == output.strip("\n")


def test_the_index_lists_every_page_as_the_registry_does():
    """docs/results.md is written from the registry with the pages: it links each page with its command."""
    index = (ROOT / "docs" / "results.md").read_text()
    assert index == results.index()
    for name in results.BY_NAME:
        assert f"(results/{name}.md)" in index, name


@pytest.mark.slow
@pytest.mark.jsbsim
@pytest.mark.subprocess
def test_the_validation_page_is_what_its_command_prints_now():
    """The deterministic page (trims, 3-2-1-1s, zero dynamics) against its command run now: a change to the model
    or the laws that moves one of its figures fails here until the page is regenerated. (A freshness check of the
    page, which pins the implementation's output: a golden file in that sense.)"""
    page = results.BY_NAME["validation"]
    done = subprocess.run([sys.executable, "benchmarks/validation_tables.py"], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert results.output_of(page.path.read_text()) == done.stdout.strip("\n")
