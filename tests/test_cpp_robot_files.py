"""Robot files read from C++ (cdpr::load_robot_file, built where CMake finds yaml-cpp) give the
same robot as Python's loader, for every shipped model, and reject bad files naming the field."""

import json
import shutil
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

import cdpr
from cdpr.model.robot import MODELS_DIR

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build" / "cpp-tests"  # tests/test_cpp_core.py's build, configured the same way


@pytest.fixture(scope="session")
def dump(cpp_tests_build) -> Path:
    if "yaml-cpp not found" in cpp_tests_build.configure_output:  # .ci/run installs it where apt allows
        pytest.skip("yaml-cpp is not installed (e.g. apt install libyaml-cpp-dev): cdpr::load_robot_file is not built")
    return cpp_tests_build.build("cdpr_robot_file_dump") / "cdpr_robot_file_dump"


def _read(dump: Path, path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(dump), str(path)], capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("name", cdpr.shipped_models())
def test_cpp_reads_every_shipped_model_as_python_does(dump, name):
    run = _read(dump, MODELS_DIR / f"{name}.yaml")
    assert run.returncode == 0, run.stderr
    cpp = json.loads(run.stdout)
    robot = cdpr.load_robot(name)
    assert cpp["name"] == robot.name and cpp["motion_pattern"] == robot.motion_pattern
    # The same decimal text parsed by two parsers (yaml-cpp, PyYAML) into doubles: equal bits.
    m = robot.n_cables
    np.testing.assert_array_equal(np.reshape(cpp["exit_points"], (m, 3)), robot.exit_points)
    np.testing.assert_array_equal(np.reshape(cpp["anchor_points"], (m, 3)), robot.anchor_points)
    np.testing.assert_array_equal(cpp["pulley_radius"], robot.pulley_radius)
    np.testing.assert_array_equal(np.reshape(cpp["pulley_axis"], (m, 3)), robot.pulley_axis)
    np.testing.assert_array_equal(cpp["frame_stiffness"], robot.frame_stiffness)
    for key in ("t_min", "t_max", "l_extra", "com", "gravity", "home_pose"):
        np.testing.assert_array_equal(cpp[key], getattr(robot, key), err_msg=key)
    # E S = E x S in both (one multiplication of the same doubles), or EA as written.
    np.testing.assert_array_equal(cpp["ES"], robot.ES)
    assert cpp["mass"] == [robot.mass]
    np.testing.assert_array_equal(np.reshape(cpp["inertia"], (3, 3)), robot.inertia)
    np.testing.assert_array_equal(cpp["winch"], [getattr(robot.winch, k) for k in cdpr._core.WINCH_FIELDS])


def test_every_winch_key_sets_its_own_field_in_both_loaders(dump, tmp_path):
    """A winch section giving each key its own value: C++ and Python set the same fields to the
    same values (one list of keys, kWinchFields in winch.hpp, which Python reads through _core)."""
    keys = [f.name for f in fields(cdpr.WinchParameters)]
    assert keys == list(cdpr._core.WINCH_FIELDS)
    default = cdpr.WinchParameters()
    # distinct values, each valid for its field, with a motor that holds ROWC's t_max
    values = {k: 1.5 * getattr(default, k) + 0.01 * (i + 1) for i, k in enumerate(keys)}
    text = (MODELS_DIR / "rowc.yaml").read_text()
    assert "\nwinch:" not in text
    path = tmp_path / "winch.yaml"
    path.write_text(text + "winch:\n" + "".join(f"  {k}: {v}\n" for k, v in values.items()))
    run = _read(dump, path)
    assert run.returncode == 0, run.stderr
    assert dict(zip(keys, json.loads(run.stdout)["winch"])) == values
    assert cdpr.load_robot(path).winch == cdpr.WinchParameters(**values)


BAD = {
    # a change to rowc.yaml -> the field both loaders name
    "unknown-key": (lambda t: t.replace("platform:", "colour: red\nplatform:", 1), "top level"),
    "mass-missing": (lambda t: t.replace("  mass:", "  weight:", 1), "platform"),
    "negative-t-min": (lambda t: t.replace("t_min: 10.0", "t_min: -1.0", 1), "t_min"),
    "pose-too-short": (lambda t: t.replace("home_pose: [1.5, 0.35, 0.59, 0.0, 0.0, 0.0]", "home_pose: [1.5, 0.35]"),
                       "home_pose"),
    "not-yaml": (lambda t: t + "\n  - : [\n", "not valid YAML"),
    "duplicate-key": (lambda t: t.replace("name: rowc", "name: rowc\nname: other", 1),
                      "not valid YAML at line 2: key 'name' given twice (first at line 1)"),
    "duplicate-cable-key": (lambda t: t.replace("{exit_point: [3.0, 0.14, 1.5],", "{exit_point: [3.0, 0.14, 1.5], "
                                                "exit_point: [3.0, 0.14, 1.4],", 1), "key 'exit_point' given twice"),
    "default-t-max": (lambda t: t.replace("t_max: 200.0", "t_max: .inf", 1), "defaults.t_max: not a finite number (inf)"),
    "default-stiffness": (lambda t: t.replace("E: 80.0e9", "E: .nan", 1), "defaults: E S: not a finite number (nan)"),
    "pulley-radius": (lambda t: t.replace("defaults:\n", "defaults:\n  pulley: {radius: -0.02, axis: [0, 0, 1]}\n", 1),
                      "defaults.pulley.radius: must be >= 0"),
    "pulley-axis": (lambda t: t.replace("anchor_point: [ 0.1,  0.05, -0.15]}",
                                        "anchor_point: [ 0.1,  0.05, -0.15], pulley: {radius: 0.02, axis: [0, 0, 0]}}", 1),
                    "cables[1].pulley.axis: the zero vector gives no swivel axis"),
    "pulley-key": (lambda t: t.replace("defaults:\n", "defaults:\n  pulley: {radius: 0.02, axle: [0, 0, 1]}\n", 1),
                   "defaults.pulley: unknown key"),
    "pulley-no-axis": (lambda t: t.replace("defaults:\n", "defaults:\n  pulley: {radius: 0.02}\n", 1),
                       "cables[0].pulley.axis: required key is missing"),
    "frame-stiffness": (lambda t: t.replace("defaults:\n", "defaults:\n  frame_stiffness: -1.0e6\n", 1),
                        "defaults.frame_stiffness: must be > 0"),
    "pulley-on-axis": (lambda t: t.replace("defaults:\n", "defaults:\n  pulley: {radius: 0.02, axis: [-1.4, 0.16, -1.06]}\n", 1),
                       "at the home pose, singular: a cable's anchor point is on its pulley's swivel axis"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_cpp_rejects_what_python_rejects_naming_the_field(dump, case, tmp_path):
    change, field = BAD[case]
    path = tmp_path / "bad.yaml"
    path.write_text(change((MODELS_DIR / "rowc.yaml").read_text()))
    with pytest.raises(cdpr.RobotFileError) as python:
        cdpr.load_robot(path)
    run = _read(dump, path)
    assert run.returncode == 2 and run.stderr.startswith("bad.yaml: "), run.stderr
    assert field in run.stderr and field in str(python.value), (run.stderr, str(python.value))


def test_an_outside_project_reads_a_robot_file_through_the_installed_package(dump, tmp_path):
    """find_package(cdpr) gives cdpr::robot_files where it was built; its config finds yaml-cpp."""
    cmake = shutil.which("cmake")
    prefix = tmp_path / "prefix"
    subprocess.run([cmake, "--install", str(BUILD), "--prefix", str(prefix)], check=True, capture_output=True)
    project = tmp_path / "app"
    project.mkdir()
    (project / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.18)\nproject(app CXX)\nfind_package(cdpr REQUIRED)\n"
        "add_executable(app main.cpp)\ntarget_link_libraries(app PRIVATE cdpr::robot_files)\n")
    (project / "main.cpp").write_text(
        "#include <cdpr/model/robot_file.hpp>\n#include <cstdio>\n"
        "int main(int, char** argv) {\n  const cdpr::Robot robot = cdpr::load_robot_file(argv[1]);\n"
        "  std::printf(\"%d %.17g\\n\", robot.n_cables(), robot.description().ES(0));\n}\n")
    eigen = [str(Path(p) / "cmeel.prefix") for p in sys.path if (Path(p) / "cmeel.prefix").is_dir()]
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    for args in ([cmake, "-S", str(project), "-B", str(project / "build"), f"-DCMAKE_PREFIX_PATH={';'.join([str(prefix), *eigen])}",
                  *generator], [cmake, "--build", str(project / "build")]):
        run = subprocess.run(args, capture_output=True, text=True)
        assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    out = subprocess.run([str(project / "build" / "app"), str(MODELS_DIR / "rowc.yaml")], capture_output=True,
                         text=True, check=True).stdout.split()
    robot = cdpr.load_robot("rowc")
    assert int(out[0]) == robot.n_cables and float(out[1]) == robot.ES[0]
