"""Fuzz target A: the robot-file loader (``cdpr.robot_file.read_robot_file`` /
``parse_robot_dict``, ``cdpr.Robot(spec)``, ``cdpr.load_robot``).

Every input must load into a robot with finite arrays, or be rejected by a one-line
``RobotFileError`` that names the field (the properties are in fuzz_checks.py).

An input's first byte chooses what it is:

- a printable ASCII byte (``#``, a letter, ...): the whole input is a robot file, written to a
  temporary file and loaded by ``load_robot(path)``; the seed corpus is robot files;
- any other byte: the rest drives a structure-aware generator (atheris.FuzzedDataProvider):
  a valid robot (a shipped model or a file of corpus/robot_file/) mutated 1 to 4 times (types
  changed, keys dropped or added, NaN / inf / huge / negative numbers, strings, lists and nested
  mappings in any field, wrong list lengths, other motion patterns, winch sections, YAML alias
  bombs, deep nesting), then loaded from the dict (``parse_robot_dict`` + ``Robot``) or written
  to YAML and loaded from the file; or a shipped model's text with YAML tokens spliced into its
  values; or raw bytes as a file; or a name for ``load_robot(name)``.

Run a campaign (see docs/testing.md)::

    python tests/fuzz/fuzz_robot_file.py -atheris_runs=100000 -max_len=4096 -timeout=60 \\
        /tmp/corpus-a tests/fuzz/corpus/robot_file

With ``FUZZ_FINDINGS=DIR`` in the environment a broken property does not stop the run: each
input that breaks one is counted in DIR/findings.jsonl and the smallest input of each kind is
kept in DIR (the summary at the end of docs/testing.md reads them).
"""

from __future__ import annotations

import atexit
import contextlib
import copy
import datetime
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

try:
    import atheris
except ImportError:  # the test suite's replays need no atheris; the generator does
    atheris = None

_INSTRUMENT = __name__ == "__main__" and atheris is not None and "--check-file" not in sys.argv
with atheris.instrument_imports(include=["yaml"]) if _INSTRUMENT else contextlib.nullcontext():
    import yaml

    import cdpr
    from cdpr.model.patterns import PATTERNS
    from cdpr.model.robot import MODELS_DIR
    from cdpr.model.robot_file import CABLE_KEYS, DEFAULT_KEYS, PLATFORM_KEYS, TOP_KEYS, WINCH_KEYS, _Loader, parse_robot_dict

    import fuzz_checks
    from fuzz_checks import Violation

if _INSTRUMENT:
    fuzz_checks.instrument_package(atheris, "cdpr")

CORPUS = HERE / "corpus" / "robot_file"
ORIGIN = "fuzz.yaml"
# A parsed file whose aliases expand to more nodes than this is loaded in a child process with a
# time limit (printing such a value in an error message takes minutes and gigabytes).
EXPANSION_LIMIT = 2_000_000
CHILD_TIMEOUT_S = 60.0
CHILD_MEMORY_BYTES = 4 << 30

_TMP = Path(tempfile.mkdtemp(prefix="cdpr-fuzz-a-"))
_FILE = _TMP / ORIGIN
atexit.register(shutil.rmtree, _TMP, ignore_errors=True)


def _seed_texts() -> dict[str, str]:
    paths = sorted(MODELS_DIR.glob("*.yaml")) + sorted(CORPUS.glob("*.yaml"))
    return {p.name: p.read_text(encoding="utf-8") for p in paths}


SEED_TEXTS = _seed_texts()
SEED_NAMES = sorted(SEED_TEXTS)
SEED_DATA = {name: yaml.load(text, Loader=_Loader) for name, text in SEED_TEXTS.items()}

NAN, INF = float("nan"), float("inf")
FLOATS = [NAN, INF, -INF, -NAN, 0.0, -0.0, 1.0, -1.0, 0.5, 3.0, 1e-9, -1e-9, 1e-300, 5e-324, -5e-324, 1e154, 1e200,
          1e308, -1e308, 1.7976931348623157e308]
INTS = [0, 1, -1, 2, 3, 5, 6, 8, 9, 2**31, -(2**31) - 1, 2**63, 2**64, 10**309, -(10**309), 10**4000]
OTHERS = [True, False, None, "", "x", "1.0", "nan", ".inf", "a\nb", "\u00e9", "\u2028", "3R3T", "2T", "1R2T", "3T",
          b"\x00\xff", datetime.date(2020, 1, 1), datetime.datetime(2020, 1, 1, 1, 1, 1)]
ALL_KEYS = sorted(TOP_KEYS | DEFAULT_KEYS | PLATFORM_KEYS | CABLE_KEYS | WINCH_KEYS) + ["tmax", "Ea", "x", "mass "]
# YAML fragments spliced into a model's values (mode "splice").
TOKENS = ["1" * 400, "9" * 4400, "-" + "1" * 310, "2001-13-45", "2001-02-29", "2001-01-01 25:00:00", "+-.inf", "-+.5",
          "._", "0x_", "0x", "0b_", "0o_", "1:_", "1_000", "0x10", "0o7", "0b101", "1:30", "1e400", "-1e400", ".nan",
          ".NaN", "-.inf", "!!float nan", "!!int 1.5", "!!float x", "!!int 0x", "!!binary AAAA", "!!set {a}",
          "!!omap [a: 1]", "!!timestamp 2001-01-01", "!!bool maybe", "!!python/name:os.system", "&a [1, 2, 3]", "*a",
          "*undefined", "[" * 600, "{a: [", "'unterminated", '"\\x"', "~", "null", "yes", "on", "=", "<<: {a: 1}",
          "? [1, 2]\n  : 3", "|\n  text", "- 1\n- 2", "[1, 2, 3]", "[.nan, 0, 0]", "[1e308, 1e308, 1e308]",
          "[1, 0, 0, 0, 0, 0]", "{}", "[]", "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "[[1, 2, 3], 4, 5]", "\t1", "1 # c",
          "\ufeff1", "\u00e91", "\x85", "\x00", "\x07", "\U0001F600", "0.0", "-0.0", "1e-320", "3R3T", "2T"]


# --- the structure-aware generator -------------------------------------------------------------

def _locations(obj: Any) -> list[tuple[Any, Any]]:
    """Every (container, key or index) in ``obj``, each shared container visited once."""
    out: list[tuple[Any, Any]] = []
    seen: set[int] = set()
    stack = [obj]
    while stack and len(out) < 5000:
        x = stack.pop()
        if not isinstance(x, (dict, list)) or id(x) in seen:
            continue
        seen.add(id(x))
        keys = list(x.keys()) if isinstance(x, dict) else list(range(len(x)))
        for k in keys:
            out.append((x, k))
            stack.append(x[k])
    return out


def _containers() -> list[Any]:
    return [[], [1], [1, 2], [0, 0, 0], [1, 2, 3], [1, 2, 3, 4], [0.0] * 6, [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            [[1, 2], [3, 4]], [[1, 2, 3]], [[]], {}, {"x": 1}, {"mass": 1.0}, {"t_min": 1.0},
            [{"exit_point": [0, 0, 1]}], ["a", "b", "c"], [None] * 3, [NAN] * 3, [[1, 2, 3], 4, 5], [INF, 0, 0],
            {"drum_radius": 0.0}, [1e308, 1e308, 1e308], [-1e308, 1e308, 0]]


def _bomb(depth: int, width: int) -> list:
    node: list = [1.0] * width
    for _ in range(depth - 1):
        node = [node] * width  # the same list `width` times: YAML aliases
    return node


def _deep(depth: int) -> list:
    node: list = [1.0]
    for _ in range(depth):
        node = [node]
    return node


def _copy(x: Any) -> Any:
    try:
        return copy.deepcopy(x)
    except RecursionError:  # a deeply nested value: share it instead
        return x


def _value(fdp: Any) -> Any:
    kind = fdp.ConsumeIntInRange(0, 5)
    if kind == 0:
        return fdp.PickValueInList(FLOATS)
    if kind == 1:
        return fdp.PickValueInList(INTS)
    if kind == 2:
        return fdp.PickValueInList(OTHERS)
    if kind == 3:
        return copy.deepcopy(fdp.PickValueInList(_containers()))
    if kind == 4:
        return fdp.ConsumeFloat()
    return fdp.ConsumeUnicodeNoSurrogates(fdp.ConsumeIntInRange(0, 24))


# Mutation kinds (see _mutate), numbers more often than the rest.
_OPS = [0, 1, 2, 2, 2, 3, 3, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]


def _mutate(fdp: Any, data: dict) -> dict:
    """One mutation of ``data`` (in place, or a new top level)."""
    locations = _locations(data)
    op = fdp.PickValueInList(_OPS)
    if not locations or op == 7:
        data["motion_pattern"] = fdp.PickValueInList(list(PATTERNS) + ["3r3t", "", 3, None, ["2T"]])
        return data
    parent, key = locations[fdp.ConsumeIntInRange(0, len(locations) - 1)]
    old = parent[key]
    if op in (0, 1, 2):
        parent[key] = _value(fdp)
    elif op == 3:
        if isinstance(old, (int, float)) and not isinstance(old, bool) and abs(old) < 1e300:
            factor = fdp.PickValueInList([-1.0, 0.0, 1e-300, 1e300, 2.0, 0.5, 1.0 + 2.0**-52, 1e154, -1e-12])
            parent[key] = old * factor if fdp.ConsumeBool() else old + fdp.ConsumeRegularFloat()
        else:
            parent[key] = fdp.ConsumeRegularFloat()
    elif op == 4:
        del parent[key]
    elif op == 5:
        target = old if isinstance(old, dict) else (parent if isinstance(parent, dict) else data)
        target[fdp.PickValueInList(ALL_KEYS + [1, None, True, 2.5])] = _value(fdp)
    elif op == 6:
        if isinstance(old, list) and old:
            if fdp.ConsumeBool():
                old.append(_copy(old[fdp.ConsumeIntInRange(0, len(old) - 1)]))
            else:
                del old[fdp.ConsumeIntInRange(0, len(old) - 1):]
        elif isinstance(parent, list):
            parent.append(_copy(old))
    elif op == 8:
        depth = fdp.ConsumeIntInRange(2, 7)
        width = fdp.ConsumeIntInRange(2, 9)
        while width**depth > 1_000_000:  # stays below EXPANSION_LIMIT: checked in this process
            depth -= 1
        parent[key] = _bomb(depth, width)
    elif op == 9:
        parent[key] = _deep(fdp.ConsumeIntInRange(5, 3000))
    elif op == 10:
        loop: list = [1.0, 2.0]
        loop.append(loop)
        parent[key] = loop
    elif op == 11:  # graft a part of another robot
        other = SEED_DATA[fdp.PickValueInList(SEED_NAMES)]
        where = fdp.PickValueInList(sorted(k for k in other if isinstance(k, str)))
        data[where] = copy.deepcopy(other[where])
    elif op == 12:
        winch = {fdp.PickValueInList(sorted(WINCH_KEYS)): _value(fdp) for _ in range(fdp.ConsumeIntInRange(0, 3))}
        if fdp.ConsumeBool():
            data["winch"] = winch
        else:
            data.pop("winch", None)
    else:
        if isinstance(old, str) or fdp.ConsumeBool():
            parent[key] = fdp.ConsumeUnicode(fdp.ConsumeIntInRange(0, 40))
        else:
            parent[key] = [old]
    return data


def _text_size(data: Any) -> int:
    """The size of ``data`` written as YAML (aliases kept): what a message may be proportional to."""
    try:
        return len(yaml.safe_dump(data, allow_unicode=True))
    except Exception:  # noqa: BLE001 - a value YAML cannot write (deep nesting): its repr, if small
        try:
            return len(repr(data)) if fuzz_checks.graph_size(data, 10**5) < 10**5 else 10**6
        except RecursionError:
            return 10**6


def _dump(data: Any, fdp: Any) -> str | None:
    try:
        return yaml.safe_dump(data, allow_unicode=fdp.ConsumeBool(), default_flow_style=fdp.PickValueInList(
            [False, True, None]), sort_keys=fdp.ConsumeBool())
    except Exception:  # noqa: BLE001 - e.g. deep nesting: the dumper recurses; load the dict instead
        return None


# --- running one input ----------------------------------------------------------------------------

def _write(payload: bytes) -> Path:
    _FILE.write_bytes(payload)
    return _FILE


def check_file_bytes(payload: bytes, data: Any = None) -> None:
    """The whole of ``payload`` is a robot file (``data`` parsed, when the harness knows it): load
    it by path."""
    if data is None:
        data = _parsed_for_size(payload)
    if data is not _UNPARSED and fuzz_checks.graph_size(data, EXPANSION_LIMIT + 1) > EXPANSION_LIMIT:
        _check_in_child(payload)
        return
    path = _write(payload)
    fuzz_checks.check_load(lambda: cdpr.load_robot(path), ORIGIN, data=data if isinstance(data, dict) else None,
                           input_size=len(payload))


_UNPARSED = object()


def _parsed_for_size(payload: bytes) -> Any:
    """The file parsed by the harness, only when it may hold aliases (to spot alias bombs)."""
    if b"*" not in payload or b"&" not in payload:
        return _UNPARSED
    try:
        return yaml.load(payload.decode("utf-8"), Loader=_Loader)
    except Exception:  # noqa: BLE001 - the loader under test will say what is wrong
        return _UNPARSED


def _check_in_child(payload: bytes) -> None:
    """Loads the file in a child process with a time and memory limit: a hang is a Violation."""
    path = _write(payload)
    code = ("import resource, sys; resource.setrlimit(resource.RLIMIT_AS, (%d, %d)); sys.argv[1:] = ['--check-file', %r];"
            " import runpy; runpy.run_path(%r, run_name='__main__')" % (CHILD_MEMORY_BYTES, CHILD_MEMORY_BYTES,
                                                                        str(path), __file__))
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=CHILD_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise Violation("hang", f"loading a file whose YAML aliases expand to more than {EXPANSION_LIMIT} nodes "
                        f"({len(payload)} bytes) took more than {CHILD_TIMEOUT_S:g} s",
                        "load_robot of a YAML alias bomb") from None
    lines = done.stdout.strip().splitlines()
    if done.returncode != 0 or not lines:
        raise Violation("child process failed", f"status {done.returncode}: {fuzz_checks.short(done.stderr[-500:])}",
                        "load_robot of a YAML alias bomb")
    answer = json.loads(lines[-1])
    if answer.get("kind"):
        raise Violation(answer["kind"], answer["detail"], answer["where"])


def check_structured(fdp: Any) -> None:
    data = copy.deepcopy(SEED_DATA[fdp.PickValueInList(SEED_NAMES)])
    for _ in range(fdp.PickValueInList([1, 1, 1, 2, 2, 3, 4])):
        try:
            data = _mutate(fdp, data)
        except (ArithmeticError, RecursionError):  # the generator's own arithmetic on odd values: stop mutating
            break
    text = _dump(data, fdp) if fdp.ConsumeBool() else None
    if text is not None:
        check_file_bytes(text.encode("utf-8"), data)
        return
    if fuzz_checks.graph_size(data, EXPANSION_LIMIT + 1) > EXPANSION_LIMIT:
        text = _dump(data, fdp)
        if text is not None:
            _check_in_child(text.encode("utf-8"))
        return
    fuzz_checks.check_load(lambda: cdpr.Robot(parse_robot_dict(data, ORIGIN)), ORIGIN, data=data,
                           input_size=lambda: _text_size(data))


def check_splice(fdp: Any) -> None:
    lines = SEED_TEXTS[fdp.PickValueInList(SEED_NAMES)].splitlines()
    for _ in range(fdp.ConsumeIntInRange(1, 3)):
        k = fdp.ConsumeIntInRange(0, len(lines) - 1)
        head, sep, _ = lines[k].partition(": ")
        token = fdp.PickValueInList(TOKENS) if fdp.ConsumeBool() else fdp.ConsumeUnicode(fdp.ConsumeIntInRange(0, 30))
        lines[k] = head + (sep or ": ") + token
    check_file_bytes(("\n".join(lines) + "\n").encode("utf-8", "surrogatepass"))


def check_name(fdp: Any) -> None:
    """load_robot(name) with a name that is not a file path: only a RobotFileError, naming it."""
    name = fdp.ConsumeUnicodeNoSurrogates(fdp.ConsumeIntInRange(0, 300)).replace("/", "_")
    name += fdp.PickValueInList(["", "", ".yaml", ".yml", ".txt"])
    _FILE.unlink(missing_ok=True)
    here = os.getcwd()
    os.chdir(_TMP)  # relative names resolve in the harness's own folder, now empty
    try:
        # A missing file or a folder is named as the loader sees the path (Path("") is ".").
        fuzz_checks.check_load(lambda: cdpr.load_robot(name), str(Path(name)),
                               input_size=len(name))
    finally:
        os.chdir(here)


def one_input(data: bytes) -> None:
    """The atheris entry point: raises Violation when a property does not hold."""
    if not data:
        return
    if 0x20 <= data[0] < 0x7F:
        check_file_bytes(data)
        return
    fdp = atheris.FuzzedDataProvider(data[1:])
    mode = data[0] % 8
    if mode <= 4:
        check_structured(fdp)
    elif mode == 5:
        check_splice(fdp)
    elif mode == 6:
        check_file_bytes(data[1:])
    else:
        check_name(fdp)


def _child_main(path: str) -> None:
    """--check-file PATH: one file in this process, the answer as a JSON line."""
    try:
        check_file_bytes_in_process(Path(path).read_bytes(), Path(path))
        print(json.dumps({}))
    except Violation as v:
        print(json.dumps({"kind": v.kind, "detail": v.detail, "where": v.where}))


def check_file_bytes_in_process(payload: bytes, path: Path) -> None:
    fuzz_checks.check_load(lambda: cdpr.load_robot(path), path.name, input_size=len(payload))


def main() -> None:
    if "--check-file" in sys.argv:
        _child_main(sys.argv[sys.argv.index("--check-file") + 1])
        return
    fuzz_checks.run_campaign(one_input)


if __name__ == "__main__":
    main()
