"""Fuzz target B: the ``cdpr`` command line's parsing of numbers and options.

``cdpr.cli.main(argv)`` on the cheap commands (``show``, ``solve``, ``polygon --json``, never
``--plot``) and on ``simulate``, whose every check runs but whose loop never starts: the harness
replaces the C++ simulator (and the MuJoCo plant) by a stand-in that raises ``WouldRun``, and a
``--duration`` over ``MAX_CHECKED_DURATION`` stops before the path check. The argv is built by an
atheris.FuzzedDataProvider: a command, a robot (the shipped models and the seed files of
corpus/robot_file/), then 0 to 7 flags among --pose, --wrench, --force, --tension(s), --nu, --mode,
--method, --direction, --option KEY=VALUE, --winch KEY=VALUE,..., --duration, --path, --hold,
--water-jet, --jet-axis, --out, --json ... with number lists written in many ways (nan, inf,
1e400, 1_0, unicode digits, empty, wrong counts, odd separators).

Properties (fuzz_checks.check_cli): main returns 0, 1 or 2 or exits 2 (argparse), never raises,
prints no traceback; a status-2 error is one ``cdpr: error:`` line naming a flag, option key,
winch key or the robot given; ``--json`` output is strict JSON.

Run a campaign (see docs/testing.md)::

    python tests/fuzz/fuzz_cli.py -atheris_runs=100000 -max_len=512 -timeout=60 /tmp/corpus-b
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import os
import shutil
import sys
import tempfile
import warnings
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

try:
    import atheris
except ImportError:
    atheris = None

import cdpr
import cdpr.sim.simulate  # noqa: F401 - the module (cdpr.simulate is also the function)
from cdpr import cli
from cdpr.model.robot import shipped_models
from cdpr.tension.solve import METHODS, SOTDA_MODES
from cdpr.model.winch import WinchParameters

import fuzz_checks
from fuzz_checks import WouldRun

if __name__ == "__main__" and atheris is not None:
    fuzz_checks.instrument_package(atheris, "cdpr")

_simulate_module = sys.modules["cdpr.sim.simulate"]

MAX_CHECKED_DURATION = 0.05  # s: longer simulations stop before the path check (50 control ticks)
CORPUS = HERE / "corpus" / "robot_file"
_TMP = Path(tempfile.mkdtemp(prefix="cdpr-fuzz-b-"))
(_TMP / "a-file").write_text("in the way\n")
atexit.register(shutil.rmtree, _TMP, ignore_errors=True)

ROBOTS = shipped_models() + [str(p) for p in sorted(CORPUS.glob("*.yaml"))]
OPTION_KEYS = sorted({k for m in METHODS for k in cdpr.method_options(m)}) + ["", "x", "nu ", "Nu", "max-iterations"]
WINCH_KEYS = list(WinchParameters().as_dict()) + ["", "x", "drum radius", "max_tension"]
WORDS = ["true", "false", "True", "FALSE", "yes", "vertices", "all_vertices", "grid", "optimal", "none", "x", "=", "",
         " ", "a=b", "1=2", "--json", "-h"]
NUMBERS = ["0", "1", "-1", "0.5", "-0.5", "2", "3", "1e3", "-1e3", "50", "1e154", "1e200", "1e308", "-1e308", "1e309",
           "-1e309", "1e400", "1e-320", "5e-324", "nan", "NaN", "-nan", "inf", "-inf", "+inf", "Infinity", "-Infinity",
           "1_0", "0x1", "1e", ".", "-", "+", "", "\u0661\u0662", "\uff11", "\u00bd", "1.5.5", "\u221e", "00", "-0",
           "1" * 400, "9" * 5000, "0.0", "1.5", "0.35", "0.59", "1e-9", "1.0e+2", "  7  ", "1,", ",1", "1 ,2", "0b1"]
SEPARATORS = [",", " ", ", ", "\t", ",,", " ,", "\n", ";", ",\u00a0", ""]
COMMON = ["--pose", "--json"]
FLAGS = {
    "show": COMMON + ["--tension", "--tensions"],
    "solve": COMMON + ["--wrench", "--force", "--method", "--nu", "--mode", "--direction", "--option"],
    "polygon": COMMON + ["--wrench", "--force", "--direction", "--nu"],
    "simulate": ["--path", "--hold", "--duration", "--law", "--wrench", "--force", "--water-jet", "--jet-axis",
                 "--method", "--nu", "--mode", "--direction", "--option", "--feedback", "--plant", "--winch",
                 "--run-anyway", "--out", "--duration"],
}
SINGLE_NUMBER = {"--tension", "--nu", "--duration", "--water-jet"}  # type=float (but polygon's --nu is a list)
NO_VALUE = {"--json", "--run-anyway"}


def _numbers(fdp: Any, count: int) -> str:
    parts = []
    for _ in range(count):
        kind = fdp.ConsumeIntInRange(0, 4)
        if kind <= 1:
            parts.append(fdp.PickValueInList(NUMBERS))
        elif kind == 2:
            parts.append(repr(fdp.ConsumeFloat()))
        elif kind == 3:
            parts.append(f"{fdp.ConsumeRegularFloat():g}")
        else:
            parts.append(fdp.ConsumeUnicodeNoSurrogates(fdp.ConsumeIntInRange(0, 6)))
    sep = fdp.PickValueInList(SEPARATORS)
    return sep.join(parts)


def _count(fdp: Any, dof: int, m: int) -> int:
    return fdp.PickValueInList([dof, dof, 6, 3, 2, m, 0, 1, fdp.ConsumeIntInRange(0, 12)])


def _option_value(fdp: Any, dof: int, m: int) -> str:
    return fdp.PickValueInList(WORDS) if fdp.ConsumeIntInRange(0, 3) == 0 else _numbers(fdp, _count(fdp, 1, 3))


def _value(fdp: Any, command: str, flag: str, dof: int, m: int) -> list[str]:
    """The words that follow ``flag`` on the command line."""
    if flag in NO_VALUE:
        return []
    if flag == "--nu" and command == "polygon":  # a list of nu
        return [_numbers(fdp, fdp.ConsumeIntInRange(0, 4))]
    if flag in SINGLE_NUMBER:
        return [_numbers(fdp, 1 if fdp.ConsumeIntInRange(0, 7) else 2)]
    if flag in ("--pose", "--hold"):
        return [_numbers(fdp, _count(fdp, dof, m))]
    if flag == "--path":
        return [_numbers(fdp, _count(fdp, dof, m)), _numbers(fdp, _count(fdp, dof, m))]
    if flag in ("--wrench",):
        return [_numbers(fdp, fdp.PickValueInList([dof, 6, _count(fdp, dof, m)]))]
    if flag in ("--force", "--direction", "--jet-axis"):
        return [_numbers(fdp, fdp.PickValueInList([3, 3, _count(fdp, dof, m)]))]
    if flag == "--tensions":
        return [_numbers(fdp, fdp.PickValueInList([m, m, _count(fdp, dof, m)]))]
    if flag == "--option":
        key = fdp.PickValueInList(OPTION_KEYS)
        return [f"{key}={_option_value(fdp, dof, m)}" if fdp.ConsumeIntInRange(0, 7) else fdp.PickValueInList(WORDS)]
    if flag == "--winch":
        pairs = [f"{fdp.PickValueInList(WINCH_KEYS)}={_numbers(fdp, 1) if fdp.ConsumeIntInRange(0, 5) else ''}"
                 for _ in range(fdp.ConsumeIntInRange(1, 3))]
        return [",".join(pairs)]
    if flag == "--method":
        return [fdp.PickValueInList(list(METHODS) + ["", "SOTDA", "x"])]
    if flag == "--mode":
        return [fdp.PickValueInList(list(SOTDA_MODES) + ["", "x"])]
    if flag == "--law":
        return [fdp.PickValueInList(["quintic", "trapezoidal", "x"])]
    if flag == "--feedback":
        return [fdp.PickValueInList(["encoders", "true_pose", "x"])]
    if flag == "--plant":
        return [fdp.PickValueInList(["builtin", "mujoco", "x"])]
    if flag == "--out":
        return [fdp.PickValueInList([str(_TMP / "out"), str(_TMP / "a-file"), str(_TMP / "a-file" / "below"),
                                     str(_TMP / "new" / "deeper"), ""])]
    return [_numbers(fdp, 1)]


def build_argv(fdp: Any) -> list[str]:
    command = fdp.PickValueInList(["show", "solve", "solve", "polygon", "polygon", "simulate"])
    robot = fdp.PickValueInList(ROBOTS)
    dof, m = _shape(robot)
    argv = [command, robot]
    if command == "polygon" or fdp.ConsumeIntInRange(0, 3) == 0:
        argv.append("--json")
    if command == "simulate":
        argv += [f"--out={_TMP / 'out'}", f"--duration={fdp.PickValueInList(['0.01', '0.02', '0.05'])}"]
    flags = FLAGS[command]
    for _ in range(fdp.ConsumeIntInRange(0, 7)):
        flag = fdp.PickValueInList(flags) if fdp.ConsumeIntInRange(0, 15) else fdp.PickValueInList(FLAGS["simulate"])
        words = _value(fdp, command, flag, dof, m)
        if len(words) == 1 and fdp.ConsumeIntInRange(0, 3):
            argv.append(f"{flag}={words[0]}")  # so that a value starting with '-' stays a value
        else:
            argv += [flag, *words]
    return argv


@functools.lru_cache(maxsize=None)
def _shape(robot: str) -> tuple[int, int]:
    """(dof, number of cables) of a robot: the counts the generator aims at."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = cdpr.load_robot(robot)
    return r.dof, r.n_cables


# --- simulate: every check, no loop ---------------------------------------------------------------

class _NoLoop:
    """cdpr._core with ``simulate`` replaced (everything else is the real core)."""

    def __init__(self, core: Any):
        self._core = core

    def __getattr__(self, name: str) -> Any:
        if name == "simulate":
            return _would_run
        return getattr(self._core, name)


def _would_run(*args: Any, **kwargs: Any) -> Any:
    raise WouldRun("the simulation would start here")


_real_simulate = _simulate_module.simulate


def _checked_simulate(robot: Any, trajectory: Any, *args: Any, **kwargs: Any) -> Any:
    if not trajectory.duration <= MAX_CHECKED_DURATION:
        raise WouldRun("long simulation: not run by the fuzzer")
    return _real_simulate(robot, trajectory, *args, **kwargs)


@contextlib.contextmanager
def no_simulation_loop():
    """While active, ``cdpr simulate`` checks everything and raises WouldRun instead of running."""
    saved = (_simulate_module.simulate, _simulate_module._core, _simulate_module.mujoco_plant.run)
    _simulate_module.simulate = _checked_simulate
    _simulate_module._core = _NoLoop(saved[1])
    _simulate_module.mujoco_plant.run = _would_run
    here = os.getcwd()
    os.chdir(_TMP)
    try:
        yield
    finally:
        os.chdir(here)
        _simulate_module.simulate, _simulate_module._core, _simulate_module.mujoco_plant.run = saved


def check_argv(argv: list[str]) -> int | None:
    with no_simulation_loop():
        return fuzz_checks.check_cli(cli.main, argv)


def one_input(data: bytes) -> None:
    check_argv(build_argv(atheris.FuzzedDataProvider(data)))


if __name__ == "__main__":
    fuzz_checks.run_campaign(one_input)
