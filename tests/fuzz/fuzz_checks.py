"""The properties the fuzz targets check, shared by the atheris targets (fuzz_robot_file.py,
fuzz_cli.py) and by tests/test_fuzz.py.

Robot files (issue 11 section 5): loading any input either gives a robot whose arrays are all
finite, or raises ``RobotFileError`` with ONE line that starts with the file name and then names
a field of the file (``platform.mass``, ``cables[3].t_min``, ``winch.drum_radius``, ``home_pose``,
``top level``, ...), or says the file is "not valid YAML" / "cannot read". Only ``RobotWarning``
warnings are allowed. The message's size is bounded by the input's (a YAML alias bomb must not
become a gigabyte message).

The CLI: ``cdpr.cli.main(argv)`` returns 0, 1 or 2 and never raises (argparse's usage errors
exit with status 2); a status-2 error is one line ``cdpr: error: ...`` naming one of the flags,
option keys or winch keys on the command line; no traceback; ``--json`` output is strict JSON.

A broken property raises :class:`Violation`; its ``signature`` (kind, exception type, where in
the product code) groups the many inputs that hit the same bug.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import re
import sys
import types
import traceback
import warnings
from pathlib import Path
from typing import Any, Callable

import numpy as np

import cdpr
from cdpr.model.robot import RobotWarning
from cdpr.model.robot_file import CABLE_KEYS, DEFAULT_KEYS, PLATFORM_KEYS, PULLEY_KEYS, WINCH_KEYS, RobotFileError

# A message may repeat the offending value, so it may be a few times the input's size, but not more.
MESSAGE_BASE = 1000
MESSAGE_PER_INPUT_CHAR = 8

_SRC = str(Path(cdpr.__file__).resolve().parent)


class Violation(Exception):
    """A property of the fuzz targets does not hold for one input."""

    def __init__(self, kind: str, detail: str, where: str = ""):
        super().__init__(f"{kind}: {detail}" + (f" [{where}]" if where else ""))
        self.kind = kind
        self.detail = detail
        self.where = where

    @property
    def signature(self) -> str:
        return f"{self.kind} [{self.where}]" if self.where else self.kind


def where_raised(exc: BaseException) -> str:
    """'ExcType at cdpr/file.py:function (innermost: module:function)' for an exception."""
    frames = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in frames if f.filename.startswith(_SRC)]
    inner = frames[-1] if frames else None
    text = type(exc).__name__
    if ours:
        text += f" at cdpr/{Path(ours[-1].filename).name}:{ours[-1].name}"
    if inner is not None and (not ours or inner is not ours[-1]):
        text += f" (innermost {Path(inner.filename).parent.name}/{Path(inner.filename).name}:{inner.name})"
    return text


def short(value: Any, limit: int = 300) -> str:
    text = value if isinstance(value, str) else repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


# --- robot files ------------------------------------------------------------------------------

_ROOTS = ("top level", "name", "description", "source", "motion_pattern", "gravity", "home_pose", "defaults",
          "platform", "cables", "winch")
_SUBKEYS = {"defaults": DEFAULT_KEYS, "platform": PLATFORM_KEYS, "cables": CABLE_KEYS, "winch": WINCH_KEYS}
_FIELD = re.compile(r"(?P<root>" + "|".join(re.escape(r) for r in _ROOTS) + r")(?P<index>\[\d+\])?"
                    r"(?:\.(?P<key>[A-Za-z_]+))?(?:\.(?P<sub>[A-Za-z_]+))?(?:\[\d+\])*(?=$|[:\s(])")
_FILE_LEVEL = ("not valid YAML", "cannot read the robot file")


def robot_message_problem(message: str, origin: str, n_cables: int | None = None) -> str | None:
    """Why ``message`` (of a RobotFileError for a file or description named ``origin``) does
    not name a field, or None when it does."""
    if len(message.splitlines()) != 1:
        return f"not one line ({len(message.splitlines())} lines)"
    if message.startswith("unknown robot "):  # load_robot(name) with a name that is neither file nor model
        return None
    prefix = f"{origin if origin.isprintable() else repr(origin)}: "  # a name with a newline is printed by repr
    if not message.startswith(prefix):
        return f"does not start with the file name {origin!r}"
    rest = message[len(prefix):]
    if rest.startswith(_FILE_LEVEL):
        return None
    m = _FIELD.match(rest)
    if m is None:
        return "does not name a field of the robot file after the file name"
    root, key = m["root"], m["key"]
    if key is not None and root in _SUBKEYS and key not in _SUBKEYS[root]:
        return f"names {root}.{key}, which is not a field of {root}"
    if m["sub"] is not None and (key != "pulley" or m["sub"] not in PULLEY_KEYS):
        return f"names {root}.{key}.{m['sub']}, which is not a field of {root}.{key}"
    if root == "cables" and m["index"] and n_cables is not None and int(m["index"][1:-1]) >= n_cables:
        return f"names {m['index']} but the file has {n_cables} cables"
    return None


def check_robot(robot: cdpr.Robot, data: Any = None) -> None:
    """A robot that loaded: every array finite, and (when the parsed file ``data`` is known) the
    file's name, pattern and number of cables."""
    arrays = {name: getattr(robot, name) for name in ("exit_points", "anchor_points", "t_min", "t_max", "ES",
                                                      "l_extra", "com", "inertia", "gravity", "home_pose",
                                                      "pulley_radius", "pulley_axis")}
    arrays["mass"] = np.array(robot.mass)
    arrays.update({f"winch.{k}": np.array(v) for k, v in robot.winch.as_dict().items()})
    for name, a in arrays.items():
        if not np.all(np.isfinite(a)):
            raise Violation("robot loaded with a non-finite value", f"{name} = {short(a.tolist())}", name)
    home = robot.home_pose
    lengths = robot.cable_lengths(home)
    if not np.all(np.isfinite(lengths)):
        raise Violation("robot loaded whose cable lengths at the home pose are not finite",
                        f"lengths {short(lengths.tolist())}; largest |coordinate|: exit points "
                        f"{np.abs(robot.exit_points).max():g}, anchor points {np.abs(robot.anchor_points).max():g}, "
                        f"home pose {np.abs(home).max():g}",
                        "cable_lengths(home_pose)")
    if not np.all(np.isfinite(robot.wrench_matrix(home))):
        raise Violation("robot loaded whose wrench matrix at the home pose is not finite", short(robot.name),
                        "wrench_matrix(home_pose)")
    if isinstance(data, dict):
        cables = data.get("cables")
        if robot.name != data.get("name") or robot.motion_pattern != data.get("motion_pattern") or \
                (isinstance(cables, list) and robot.n_cables != len(cables)):
            raise Violation("robot differs from its file",
                            f"{robot.name!r} {robot.motion_pattern} {robot.n_cables} cables", "name/pattern/cables")


def check_load(load: Callable[[], cdpr.Robot], origin: str, *, data: Any = None,
               input_size: Callable[[], int] | int = 0) -> cdpr.Robot | None:
    """Runs ``load`` (which reads or builds a robot) and checks the outcome.

    Returns the robot, or None when it was rejected properly; raises :class:`Violation` otherwise.
    ``data`` is the parsed file when known (for the cable count of messages and the robot check);
    ``input_size`` bounds the message size (a number, or a function computing it when needed).
    """
    n_cables = len(data["cables"]) if isinstance(data, dict) and isinstance(data.get("cables"), list) else None
    robot = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            robot = load()
        except RobotFileError as e:
            message = str(e)
            problem = robot_message_problem(message, origin, n_cables)
            if problem is not None:
                kind = re.split(r" \(|: ", problem)[0]
                raise Violation("RobotFileError message does not name the field", f"{problem}: {short(message)}",
                                f"{kind}: {_message_shape(message, origin)}") from None
            if len(message) > MESSAGE_BASE:
                size = input_size() if callable(input_size) else input_size
                if len(message) > MESSAGE_BASE + MESSAGE_PER_INPUT_CHAR * size:
                    raise Violation("RobotFileError message out of proportion to the input",
                                    f"{len(message)} characters for an input of {size}: {short(message, 120)}",
                                    "the whole offending value is printed") from None
        except Violation:
            raise
        except Exception as e:  # noqa: BLE001 - anything else is the bug we look for
            raise Violation("not a RobotFileError", f"{type(e).__name__}: {short(str(e))}", where_raised(e)) from None
    for w in caught:
        if not issubclass(w.category, RobotWarning):
            raise Violation("unexpected warning", f"{w.category.__name__}: {short(str(w.message))}",
                            f"{w.category.__name__} at {Path(w.filename).name}:{w.lineno}")
    if robot is not None:
        check_robot(robot, data)
    return robot


def _message_shape(message: str, origin: str) -> str:
    """The message without the file name, numbers and quoted values: one signature per kind."""
    for phrase in _FILE_LEVEL + ("unknown robot",):
        if phrase in message:
            return phrase
    rest = message[len(origin) + 2:] if message.startswith(f"{origin}: ") else message
    rest = re.sub(r"'[^'\s]*'|\"[^\"\s]*\"", "'…'", rest)
    rest = re.sub(r"\[.*", "[…", rest) if rest.startswith("expected") else rest
    rest = re.sub(r"\d+(\.\d+)?(e[-+]?\d+)?", "N", rest)
    return short(rest, 90)


def graph_size(obj: Any, cap: int = 10**7) -> int:
    """How many nodes ``obj`` has with its shared parts (YAML aliases) counted every time they
    appear, up to ``cap``: what printing it would cost."""
    memo: dict[int, int] = {}
    active: set[int] = set()

    def size(x: Any, depth: int) -> int:
        if not isinstance(x, (list, dict)) or depth > 200:
            return 1
        key = id(x)
        if key in memo:
            return memo[key]
        if key in active:  # a recursive structure prints as [...]
            return 1
        active.add(key)
        children = list(x.keys()) + list(x.values()) if isinstance(x, dict) else x
        total = 1
        for c in children:
            total = min(cap, total + size(c, depth + 1))
            if total >= cap:
                break
        active.discard(key)
        memo[key] = total
        return total

    return size(obj, 0)


# --- the command line -------------------------------------------------------------------------

class WouldRun(Exception):
    """Raised by the fuzz harness's stand-in for the simulator's loop: the command got past every
    check of its arguments (the long run itself is not fuzzed)."""


def _strict_json(text: str) -> Any:
    def reject(name: str) -> Any:
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, parse_constant=reject)


def names_on_command_line(argv: list[str]) -> set[str]:
    """What an error message may name to name its cause: the flags given (with or without the
    dashes) and the keys of --option and --winch. (Not the robot: "robot rowc cannot follow the
    path" does not say which flag to change.)"""
    names: set[str] = set()
    for k, arg in enumerate(argv):
        flag, eq, value = arg.partition("=")
        if arg.startswith("--"):
            names.update({flag, flag[2:], flag[2:].replace("-", "_")})
            if flag.endswith("s"):
                names.add(flag[:-1] + "(s)")  # --tensions: "--tension(s): not a finite number"
            if flag in ("--option", "--winch"):
                value = value if eq else (argv[k + 1] if k + 1 < len(argv) else "")
                for part in value.split(","):
                    key = part.partition("=")[0].strip()
                    if key:
                        names.add(key)
    names.discard("")
    return names


def check_cli(main: Callable[[list[str]], int], argv: list[str]) -> int | None:
    """Runs ``main(argv)`` with stdout and stderr captured and checks the properties above.

    Returns the exit status (None when the harness stopped a simulation before its loop).
    """
    try:
        return _check_cli(main, argv)
    except Violation as v:
        if "argv [" not in v.detail:
            v.detail += f" (argv {short(argv, 300)})"
            v.args = (f"{v.kind}: {v.detail}" + (f" [{v.where}]" if v.where else ""),)
        raise


def _check_cli(main: Callable[[list[str]], int], argv: list[str]) -> int | None:
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    status: Any
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = main(argv)
    except SystemExit as e:  # argparse: a usage error
        lines = err.getvalue().splitlines()
        if e.code != 2:
            raise Violation("SystemExit with a status other than 2", f"{e.code!r}; stderr {short(err.getvalue())}")
        if not any(re.match(r"cdpr( \w+)?: error: ", line) for line in lines):  # (a value may hold a newline)
            raise Violation("usage error without an error line", short(err.getvalue()))
        return 2
    except WouldRun:
        status = None
    except Exception as e:  # noqa: BLE001
        raise Violation("main raised", f"{type(e).__name__}: {short(str(e))}", where_raised(e)) from None
    text = err.getvalue()
    if "Traceback" in text:
        raise Violation("traceback printed", short(text))
    if status is None:
        return None
    if not isinstance(status, int) or isinstance(status, bool) or status not in (0, 1, 2):
        raise Violation("exit status not 0, 1 or 2", repr(status))
    lines = text.splitlines()
    for line in lines:
        if line.startswith("cdpr: warning:") and " encountered in " in line:
            raise Violation("numpy warning printed", short(line), re.sub(r".* encountered in ", "", line))
    if status == 2:
        errors = [line for line in lines if not line.startswith("cdpr: warning:")]
        if len(errors) != 1 or not errors[0].startswith("cdpr: error: "):
            raise Violation("status 2 without exactly one 'cdpr: error:' line", short(text))
        message = errors[0][len("cdpr: error: "):]
        names = names_on_command_line(argv)
        robot_file = Path(argv[1]).name if len(argv) > 1 else ""
        if robot_file and message.startswith((f"{robot_file}: ", f"unknown robot {argv[1]!r}")):
            return 2  # the robot file's own error (fuzz_robot_file.py checks those)
        if not any(re.search(r"(?<![\w-])" + re.escape(n) + r"(e?s)?(?![\w-])", message) for n in names):
            raise Violation("error does not name a flag, option or field given",
                            short(message), _cli_message_shape(message))
    if status in (0, 1) and "--json" in argv:
        try:
            _strict_json(out.getvalue())
        except ValueError as e:
            raise Violation("--json output is not strict JSON", str(e),
                            f"{argv[0]} {'exit 0' if status == 0 else 'exit 1'}") from None
    return status


def _cli_message_shape(message: str) -> str:
    """The message's kind: values, numbers and the robot's name left out, cut before details."""
    rest = re.sub(r"'[^'\s]*'|\"[^\"\s]*\"", "'…'", message)
    rest = re.sub(r"\brobot \S+", "robot R", rest)
    rest = re.sub(r"[-+]?\d+(\.\d+)?(e[-+]?\d+)?|\bnan\b|\binf\b", "N", rest)
    return short(rest.split(" (")[0], 120)


# --- campaigns: keep going after a broken property, keep the smallest input of each kind ----------

def run_campaign(one_input: Callable[[bytes], None]) -> None:
    """A target's command line: libFuzzer's arguments from sys.argv; with FUZZ_FINDINGS=DIR the
    broken properties are recorded there (see :func:`recording`) instead of stopping the run."""
    import os

    try:
        import atheris
    except ImportError:
        sys.exit("atheris is not installed (pip install atheris; Linux only)")
    folder = os.environ.get("FUZZ_FINDINGS")
    atheris.Setup(sys.argv, recording(one_input, folder) if folder else one_input)
    atheris.Fuzz()


def recording(target: Callable[[bytes], None], folder: str) -> Callable[[bytes], None]:
    """``target`` that records a Violation in ``folder`` (findings.jsonl, and the smallest input of
    each signature as SHA.input with SHA.txt) instead of raising it, so that a campaign goes on."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    smallest: dict[str, int] = {}

    def run(data: bytes) -> None:
        try:
            target(data)
        except Violation as v:
            sig = v.signature
            digest = hashlib.sha1(sig.encode()).hexdigest()[:10]
            with (out / "findings.jsonl").open("a") as f:
                f.write(json.dumps({"signature": sig, "size": len(data), "detail": v.detail[:300]}) + "\n")
            if sig not in smallest:
                print(f"\n*** new finding: {sig}\n    {v.detail[:300]}", file=sys.stderr, flush=True)
            if len(data) < smallest.get(sig, 1 << 62):
                smallest[sig] = len(data)
                (out / f"{digest}.input").write_bytes(data)
                (out / f"{digest}.txt").write_text(f"{sig}\n{v.detail}\n")

    return run


def instrument_package(atheris: Any, prefix: str = "cdpr") -> int:
    """Adds atheris's coverage instrumentation to every Python function of the package ``prefix``
    already imported (``atheris.instrument_imports`` skips modules imported by a custom loader,
    such as the editable install's). Returns the number of functions instrumented."""
    done: set[int] = set()

    def instrument(f: Any) -> None:
        if isinstance(f, (staticmethod, classmethod)):
            f = f.__func__
        if isinstance(f, property):
            for g in (f.fget, f.fset, f.fdel):
                instrument(g)
            return
        if isinstance(f, types.FunctionType) and id(f) not in done and (f.__module__ or "").startswith(prefix):
            done.add(id(f))
            atheris.instrument_func(f)

    for name, module in list(sys.modules.items()):
        if name == prefix or name.startswith(prefix + "."):
            for obj in list(vars(module).values()):
                if inspect.isclass(obj) and obj.__module__ == name:
                    for member in list(vars(obj).values()):
                        instrument(member)
                else:
                    instrument(obj)
    return len(done)
