"""The README's and docs' Python examples, the examples/ scripts and the docstring examples run,
and CI runs the README's test command verbatim."""

import doctest
import importlib
import pkgutil
import re
import runpy
from pathlib import Path

import pytest

import cdpr
from figure_checks import checked_saves

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def python_blocks(path: Path) -> list[str]:
    """The page's Python blocks, but for those that include an examples/ script (`--8<--`, the
    site's snippets), which test_examples_run runs."""
    blocks = re.findall(r"```python\n(.*?)```", path.read_text(), flags=re.S)
    return [b for b in blocks if not b.lstrip().startswith("--8<--")]


@pytest.mark.parametrize("path", DOCS, ids=lambda p: p.name)
def test_markdown_python_blocks_run(path):
    for block in python_blocks(path):
        exec(compile(block, str(path), "exec"), {"__name__": "__docs__"})


@pytest.mark.parametrize("script", sorted((ROOT / "examples").glob("*.py")), ids=lambda p: p.name)
def test_examples_run(script, tmp_path, monkeypatch):
    """Each script runs and its figures are drawn whole (tests/figure_checks.py)."""
    monkeypatch.setenv("CDPR_FIGURES", str(tmp_path))
    with checked_saves() as figures:
        runpy.run_path(str(script), run_name="__main__")
    assert {name: problems for name, problems in figures.items() if problems} == {}


def test_docstring_examples():
    modules = [cdpr] + [importlib.import_module(m.name) for m in pkgutil.walk_packages(cdpr.__path__, "cdpr.")
                        if not m.name.endswith("__main__")]
    failed = attempted = 0
    for module in modules:
        result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
        failed += result.failed
        attempted += result.attempted
    assert attempted > 5 and failed == 0


def test_ci_runs_the_readme_test_command_verbatim():
    readme = (ROOT / "README.md").read_text()
    command = 'pip install ".[test]" && python -m pytest'
    assert f"```sh\n{command}\n```" in readme
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert ci[-1] == command
