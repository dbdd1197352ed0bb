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


# A path in the repository, as the docs write it: from a top folder, or cdpr/... (the package or
# the C++ headers) and include/cdpr/... (the C++ headers); not inside another path or a URL.
_PATH = re.compile(r"(?<![\w./$~-])((?:src|cpp|tests|docs|examples|benchmarks|\.ci|cdpr|include)/[\w./*{},+-]*)")
_ROOTS = {"cdpr": ["src/cdpr", "cpp/include/cdpr"], "include": ["cpp/include"]}


def _expanded(path: str) -> list[str]:
    """A path with {a,b} alternatives as every path it stands for."""
    m = re.search(r"\{([^{}]*)\}", path)
    if not m:
        return [path]
    return [p for part in m.group(1).split(",") for p in _expanded(path[:m.start()] + part + path[m.end():])]


def _exists(path: str) -> bool:
    top, _, rest = path.partition("/")
    bases = [str(ROOT / b) for b in _ROOTS.get(top, [])] or [str(ROOT / top)]
    return any(list(Path(base).glob(rest)) if ("*" in rest and rest) else Path(base, rest).exists() for base in bases)


def named_paths(text: str) -> list[str]:
    """The repository paths a page names (placeholders such as examples/NAME.py left out)."""
    found = []
    for raw in _PATH.findall(text):
        path = raw.rstrip(".,;:")
        if "..." in path or re.search(r"/[A-Z_]{3,}(\.|/|$)", path):
            continue
        found += _expanded(path)
    return found


@pytest.mark.parametrize("path", DOCS, ids=lambda p: p.name)
def test_every_repository_path_a_doc_names_exists(path):
    paths = named_paths(path.read_text())
    assert [p for p in paths if not _exists(p)] == []


def test_named_paths_are_found_and_checked():
    """The path finder on text whose paths are known (so that the test above can fail)."""
    text = ("see `src/cdpr/models/`, cpp/include/cdpr/{core,nothing}/, `tests/test_docs.py`, "
            "$HOME/.local/cdpr/include/x, https://example.org/docs/x, examples/NAME.py, cdpr/cli.py.")
    paths = named_paths(text)
    assert paths == ["src/cdpr/models/", "cpp/include/cdpr/core/", "cpp/include/cdpr/nothing/",
                     "tests/test_docs.py", "cdpr/cli.py"]
    assert [_exists(p) for p in paths] == [False, True, False, True, True]


def test_the_cpp_doc_lists_every_header_folder():
    """docs/cpp.md's installed tree names the header folders: all of cpp/include/cdpr's."""
    listed = re.search(r"include/cdpr/\{([^}]*)\}/\*\.hpp", (ROOT / "docs" / "cpp.md").read_text())
    assert listed, "docs/cpp.md lists the installed headers as include/cdpr/{...}/*.hpp"
    folders = sorted(p.name for p in (ROOT / "cpp" / "include" / "cdpr").iterdir() if p.is_dir())
    assert sorted(listed.group(1).split(",")) == folders


def test_the_import_doc_says_when_a_wirex_load_warns():
    """docs/import.md's example loads WireX's CoGiRo with a home pose; its comment says whether that
    warns, and the text says what the default home pose does: both as load_wirex behaves."""
    import warnings

    from cdpr.io import load_wirex

    text = (ROOT / "docs" / "import.md").read_text()
    line = next(ln for ln in text.splitlines() if 'load_wirex("tests/data/wirex/CoGiRo.wcrfx", home_pose=' in ln)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_wirex(str(ROOT / "tests/data/wirex/CoGiRo.wcrfx"), home_pose=[0, 0, 2, 0, 0, 0])
    assert ("warns" in line and "no warning" not in line) == any(w.category is cdpr.RobotWarning for w in caught)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_wirex(str(ROOT / "tests/data/wirex/CoGiRo.wcrfx"))
    warned = any(w.category is cdpr.RobotWarning for w in caught)
    assert warned == ("at the default home pose" in text and "a `RobotWarning`" in text)
