"""Fuzzing in the test suite (issue 11, section 5): the robot-file loader and the CLI's numbers.

- the inputs the fuzz campaigns found (tests/fuzz/corpus/robot_file_crashes/*.yaml and
  tests/fuzz/corpus/cli_crashes.json), replayed as plain regression tests;
- the seed corpus (tests/fuzz/corpus/robot_file/*.yaml) loads cleanly;
- the property checks themselves fail on planted bugs (so a green run means something);
- a short, deterministic run of each fuzz target (a fixed-seed stream of inputs through the
  same code the atheris campaigns run), skipped when atheris is not installed.

The long campaigns are in docs/testing.md.
"""

import json
import random
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

FUZZ = Path(__file__).resolve().parent / "fuzz"
sys.path.insert(0, str(FUZZ))

import fuzz_checks  # noqa: E402
import fuzz_cli  # noqa: E402
import fuzz_robot_file  # noqa: E402
from fuzz_checks import Violation  # noqa: E402

import cdpr  # noqa: E402
from cdpr.model.robot_file import RobotFileError, parse_robot_dict  # noqa: E402

try:
    import atheris
except ImportError:
    atheris = None

needs_atheris = pytest.mark.skipif(atheris is None, reason="atheris is not installed (pip install atheris; Linux "
                                   "only): the short fuzz runs draw their inputs with atheris.FuzzedDataProvider")

SEEDS = sorted((FUZZ / "corpus" / "robot_file").glob("*.yaml"))
CRASHES = sorted((FUZZ / "corpus" / "robot_file_crashes").glob("*.yaml"))
CLI_CRASHES = json.loads((FUZZ / "corpus" / "cli_crashes.json").read_text())


def _out_argv(argv, tmp_path):
    return [a.replace("{out}", str(tmp_path / "out")) for a in argv]


# --- regressions: every input the campaigns found -------------------------------------------------

@pytest.mark.parametrize("path", CRASHES, ids=lambda p: p.stem)
def test_robot_file_found_by_fuzzing(path):
    """Each file loads, or gives a one-line RobotFileError naming the file and the field."""
    fuzz_robot_file.check_file_bytes(path.read_bytes())


def _deep(depth):
    node = [1.0]
    for _ in range(depth):
        node = [node]
    return node


def _dict_with(**changes):
    import yaml

    data = yaml.safe_load((FUZZ / "corpus" / "robot_file" / "tri3_2t.yaml").read_text())
    data.update(changes)
    return data


API_CASES = {
    # parse_robot_dict on a dict (Python callers): a deeply nested value is printed by repr -> RecursionError
    "dict-deep-nesting": (lambda: cdpr.Robot(parse_robot_dict(_dict_with(home_pose=_deep(5000)), "fuzz.yaml")),
                          "fuzz.yaml"),
    # load_robot(name): a long name without a suffix -> OSError (File name too long) from Path.exists
    "name-too-long": (lambda: cdpr.load_robot("r" * 300), "r" * 300),
    # load_robot(path): a NUL in a path with a suffix -> ValueError (embedded null byte) from open
    "path-with-nul": (lambda: cdpr.load_robot("rowc\x00.yaml"), "rowc\x00.yaml"),
    # a missing file whose name holds a newline: the message prints the path raw, on two lines
    "path-with-newline": (lambda: cdpr.load_robot("missing\nrobot.yaml"), "missing\nrobot.yaml"),
}


@pytest.mark.parametrize("case", sorted(API_CASES))
def test_loader_api_found_by_fuzzing(case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    load, origin = API_CASES[case]
    fuzz_checks.check_load(load, origin, input_size=10_000)


@pytest.mark.parametrize("case", CLI_CRASHES, ids=lambda c: c["id"])
def test_cli_found_by_fuzzing(case, tmp_path):
    """Each command returns 0/1/2 without a traceback; an error is one line naming a flag; --json is JSON."""
    fuzz_cli.check_argv(_out_argv(case["argv"], tmp_path))


# --- the seed corpus and the harness on good input ---------------------------------------------------

@pytest.mark.parametrize("path", SEEDS, ids=lambda p: p.stem)
def test_seed_robot_files_are_valid_robots(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a seed is a robot that works at its home pose
        robot = cdpr.load_robot(path)
    fuzz_checks.check_robot(robot)
    assert cdpr.feasible_set(robot, robot.home_pose, np.zeros(robot.dof)).status == "ok"


GOOD_COMMANDS = [
    ["show", "rowc", "--json"],
    ["show", "planar5", "--pose", "1.0,0.7,0.05", "--tensions", "10 20 30 40 50"],
    ["solve", "rowc", "--wrench", "0,50,0,0,0,0", "--nu", "0.5", "--json"],
    ["solve", "point5", "--force", "1,2,3", "--method", "qp", "--option", "max_iterations=50"],
    ["solve", "planar5", "--mode", "grid", "--option", "grid=5", "--direction", "1,0,0"],
    ["polygon", "spatial7", "--json"],
    ["polygon", "planar5", "--wrench=-1,0,0", "--json"],
    ["simulate", "rowc", "--duration", "0.01", "--out", "{out}"],
    ["simulate", "planar5", "--water-jet", "1", "--winch", "torque_limit=10", "--duration", "0.02", "--out", "{out}"],
]


@pytest.mark.parametrize("argv", GOOD_COMMANDS, ids=lambda a: " ".join(a[:2] + a[2:3]))
def test_cli_harness_accepts_good_commands(argv, tmp_path):
    status = fuzz_cli.check_argv(_out_argv(argv, tmp_path))
    assert status == 0 or (status is None and argv[0] == "simulate")  # None: stopped before the loop


def test_cli_harness_never_runs_a_long_simulation(tmp_path):
    # (a duration the command line takes: 1e9 s is refused before it runs, as too large for memory)
    assert fuzz_cli.check_argv(["simulate", "rowc", "--duration", "600", "--out", str(tmp_path)]) is None


# --- the property checks catch planted bugs ----------------------------------------------------------

def _raise(exc):
    def load():
        raise exc
    return load


@pytest.mark.parametrize("planted, kind", [
    (_raise(KeyError("mass")), "not a RobotFileError"),
    (_raise(ValueError("platform.mass: bad")), "not a RobotFileError"),
    (_raise(RecursionError()), "not a RobotFileError"),
    (_raise(RobotFileError("fuzz.yaml: something is wrong")), "does not name the field"),
    (_raise(RobotFileError("other.yaml: platform.mass: bad")), "does not name the field"),
    (_raise(RobotFileError("fuzz.yaml: platform.mass: two\nlines")), "does not name the field"),
    (_raise(RobotFileError("fuzz.yaml: platform.t_min: not a platform key")), "does not name the field"),
    (_raise(RobotFileError("fuzz.yaml: cables[7].t_min: there are 3 cables")), "does not name the field"),
    (_raise(RobotFileError("fuzz.yaml: name: " + "x" * 50_000)), "out of proportion"),
])
def test_robot_file_check_catches_planted_bugs(planted, kind):
    data = {"cables": [{}, {}, {}]}
    with pytest.raises(Violation, match=kind):
        fuzz_checks.check_load(planted, "fuzz.yaml", data=data, input_size=100)


def test_robot_file_check_passes_good_messages_and_catches_bad_warnings_and_robots(monkeypatch):
    for message in ("fuzz.yaml: cables[2].t_min: must be >= 0", "fuzz.yaml: home_pose (3R3T coordinates): x",
                    "fuzz.yaml: not valid YAML at line 3", "fuzz.yaml: top level: unknown key 'x'",
                    "fuzz.yaml: winch.drum_radius: must be > 0", "fuzz.yaml: cables: 2 cables cannot ..."):
        assert fuzz_checks.check_load(_raise(RobotFileError(message)), "fuzz.yaml", data={"cables": [{}] * 3}) is None

    def warns():
        warnings.warn("overflow", RuntimeWarning)
        return None

    with pytest.raises(Violation, match="unexpected warning"):
        fuzz_checks.check_load(warns, "fuzz.yaml")
    robot = cdpr.load_robot("planar5")
    monkeypatch.setattr(cdpr.Robot, "t_max", property(lambda self: np.full(self.n_cables, np.nan)))
    with pytest.raises(Violation, match="non-finite value"):
        fuzz_checks.check_load(lambda: robot, "fuzz.yaml")


def _fake_main(status=0, err="", out="", exc=None):
    def main(argv):
        sys.stdout.write(out)
        sys.stderr.write(err)
        if exc is not None:
            raise exc
        return status
    return main


@pytest.mark.parametrize("main, kind", [
    (_fake_main(exc=KeyError("x")), "main raised"),
    (_fake_main(exc=SystemExit(1)), "SystemExit"),
    (_fake_main(status=3), "exit status"),
    (_fake_main(status=2, err="cdpr: error: could not convert string to float: 'x'\n"), "does not name"),
    (_fake_main(status=2, err="cdpr: error: --pose: bad\nmore\n"), "exactly one"),
    (_fake_main(status=2, err="Traceback (most recent call last):\ncdpr: error: --pose: bad\n"), "traceback"),
    (_fake_main(status=0, out='{"t": NaN}'), "not strict JSON"),
    (_fake_main(status=0, err="cdpr: warning: overflow encountered in dot\n", out="{}"), "numpy warning"),
])
def test_cli_check_catches_planted_bugs(main, kind):
    with pytest.raises(Violation, match=kind):
        fuzz_checks.check_cli(main, ["solve", "rowc", "--pose=1,2", "--json"])


def test_cli_check_passes_good_errors():
    for err in ("cdpr: error: --pose: motion pattern 3R3T takes 6 coordinates\n",
                "cdpr: warning: something\ncdpr: error: pose: value 1 of 6 is not a finite number\n"):
        assert fuzz_checks.check_cli(_fake_main(status=2, err=err), ["solve", "rowc", "--pose=1,2"]) == 2
    assert fuzz_checks.check_cli(_fake_main(status=1, out='{"x": [1.0]}'), ["polygon", "rowc", "--json"]) == 1


# --- short deterministic runs of the fuzz targets ------------------------------------------------------

def _run(target, inputs):
    """Every input through ``target``; the broken properties grouped by signature."""
    found = {}
    for data in inputs:
        try:
            target(data)
        except Violation as v:
            count, first, smallest = found.get(v.signature, (0, v.detail, data))
            found[v.signature] = (count + 1, first, min(smallest, data, key=len))
    return found


def _report(found):
    return "\n".join(f"{count} input(s): {sig}\n    {first[:300]}\n    smallest input: {smallest[:200]!r}"
                     for sig, (count, first, smallest) in sorted(found.items(), key=lambda kv: -kv[1][0]))


def _robot_file_inputs(n, seed):
    rng = random.Random(seed)
    texts = [t.encode("utf-8") for t in fuzz_robot_file.SEED_TEXTS.values()]
    for k in range(n):
        if k % 4 == 3:  # a seed file with a few bytes changed, as libFuzzer would
            data = bytearray(rng.choice(texts))
            for _ in range(rng.randint(1, 4)):
                at = rng.randrange(len(data))
                data[at:at + rng.randint(0, 3)] = rng.randbytes(rng.randint(0, 3))
            yield b"#\n" + bytes(data)
        else:  # the structure-aware generator (first byte: not printable)
            yield bytes([rng.choice([0, 1, 2, 3, 4, 5, 6, 7, 0x85, 0xFF])]) + rng.randbytes(rng.randint(8, 160))


@needs_atheris
def test_short_fuzz_run_robot_file():
    found = _run(fuzz_robot_file.one_input, _robot_file_inputs(400, seed=20261216))
    if found:
        pytest.fail("robot-file properties broken:\n" + _report(found), pytrace=False)


@needs_atheris
def test_short_fuzz_run_cli():
    rng = random.Random(20261217)
    found = _run(fuzz_cli.one_input, (rng.randbytes(rng.randint(4, 160)) for _ in range(200)))
    if found:
        pytest.fail("CLI properties broken:\n" + _report(found), pytrace=False)
