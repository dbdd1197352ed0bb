"""Every shell example of the README and docs/*.md that starts with ``cdpr `` runs, in a folder of
its own for each page (as a reader following that page would), and exits with the status the
docs give it (``# exit N`` in its comment; 0 otherwise). Every path a help line names exists."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from cdpr.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

# Examples that cannot run here, and why (each is tested another way where it can be).
NOT_RUN = {
    "cdpr explore": "serves until Ctrl-C (tests/test_cli.py serves on a free port and stops it)",
    "--scheduler tcp://": "needs a Dask cluster at that address (tests/test_studies.py runs one on this machine)",
}


def _examples(page: Path) -> list[str]:
    lines = []
    for block in re.findall(r"```sh\n(.*?)```", page.read_text(), flags=re.S):
        lines += [line for line in block.splitlines() if line.startswith("cdpr ")]
    return lines


def _files(page: Path) -> dict[str, str]:
    """The files a page writes out for its examples: YAML blocks whose first line names one."""
    blocks = re.findall(r"```yaml\n# (\S+\.yaml)\n(.*?)```", page.read_text(), flags=re.S)
    return {name: text for name, text in blocks}


def _synopsis(line: str) -> bool:
    """A usage line (optional parts in brackets, choices with |), not a command to run."""
    return bool(re.search(r"\[--|\w\|\w", line.split("#")[0]))


def _runnable(line: str) -> bool:
    return not _synopsis(line) and not any(key in line for key in NOT_RUN)


def _expected(line: str) -> int:
    m = re.search(r"#.*\bexit (\d+)", line)
    return int(m.group(1)) if m else 0


def _argv(line: str) -> list[str]:
    argv = shlex.split(line, comments=True)[1:]
    if argv[0] == "reproduce" and "--quick" not in argv:
        argv.append("--quick")  # the full reproduction takes half a minute; its arguments are the same
    return argv


PAGES_WITH_EXAMPLES = [p for p in PAGES if any(_runnable(line) for line in _examples(p))]


@pytest.mark.parametrize("page", PAGES_WITH_EXAMPLES, ids=lambda p: p.name)
def test_shell_examples_run_with_the_exit_status_the_docs_give(page, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    for name, text in _files(page).items():
        Path(name).write_text(text)
    for line in filter(_runnable, _examples(page)):
        try:
            code = main(_argv(line))
        except SystemExit as e:  # --version, --help
            code = e.code
        err = capsys.readouterr().err
        assert code == _expected(line), f"{page.name}: {line}\n{err}"


def test_the_examples_cover_every_command():
    # every command is shown in the docs at least once, and every such example is run above but
    # for those NOT_RUN says why
    commands = set(build_parser()._subparsers._group_actions[0].choices)
    shown = {shlex.split(line, comments=True)[1] for page in PAGES for line in _examples(page)}
    assert commands <= shown, commands - shown
    for page in PAGES:
        for line in _examples(page):
            assert _synopsis(line) or not re.search(r"\[|\|", line.split("#")[0]), line


def _help_texts() -> list[str]:
    parser = build_parser()
    texts = [parser.description or ""]
    for name, sub in parser._subparsers._group_actions[0].choices.items():
        texts += [sub.description or "", *(a.help or "" for a in sub._actions)]
    texts += [a.help or "" for a in parser._subparsers._group_actions[0]._choices_actions]
    import cdpr.cli
    import cdpr.cli_studies

    return texts + [cdpr.cli.__doc__ or "", cdpr.cli_studies.__doc__ or ""]


def test_every_path_a_help_line_names_exists():
    named = {m for text in _help_texts() for m in re.findall(r"\b((?:docs|examples|benchmarks|tests)/[\w./-]+\w)", text)}
    assert named, "no help line names a path: the pattern is wrong"
    missing = sorted(p for p in named if not (ROOT / p).exists())
    assert not missing, missing
