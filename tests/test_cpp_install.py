"""The C++ core as a CMake package: `cmake --install` of cpp/ into a fresh prefix, then an outside
project (tests/data/cpp_consumer, the one docs/cpp.md shows) configured with find_package(cdpr)
against that prefix only, built and run; its tensions must be cdpr.solve's for the same robot."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cdpr

ROOT = Path(__file__).resolve().parents[1]
CONSUMER = ROOT / "tests" / "data" / "cpp_consumer"
# The build directory of every C++ test module (conftest.py cpp_tests_build): after tests/test_cpp_core.py
# has built it, the library is up to date and nothing is compiled again here.
BUILD = ROOT / "build" / "cpp-tests"


def _run(args: list, **kwargs) -> subprocess.CompletedProcess:
    run = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kwargs)
    assert run.returncode == 0, f"{' '.join(map(str, args))}\n{run.stdout[-4000:]}\n{run.stderr[-4000:]}"
    return run


def _generator(build: Path) -> list:
    return ["-G", "Ninja"] if shutil.which("ninja") and not (build / "Makefile").exists() else []


def _cmeel_prefixes() -> list[str]:
    # Where the cmeel-eigen wheel puts Eigen's CMake package (as cpp/CMakeLists.txt looks for it).
    return [str(Path(p) / "cmeel.prefix") for p in sys.path if (Path(p) / "cmeel.prefix").is_dir()]


@pytest.fixture(scope="session")
def cmake() -> str:
    cmake = shutil.which("cmake")
    assert cmake, "cmake not found: install the test extras (pip install .[test])"
    return cmake


@pytest.fixture(scope="session")
def installed_core(cmake, cpp_tests_build, tmp_path_factory) -> Path:
    cpp_tests_build.build("cdpr_core")
    prefix = tmp_path_factory.mktemp("cdpr-prefix")
    _run([cmake, "--install", BUILD, "--prefix", prefix])
    return prefix


@pytest.fixture(scope="session")
def consumer(cmake, installed_core, tmp_path_factory) -> Path:
    build = tmp_path_factory.mktemp("cpp-consumer")
    # The installed prefix and Eigen's, nothing of the source or build tree.
    prefix_path = ";".join([str(installed_core), *_cmeel_prefixes()])
    _run([cmake, "-S", CONSUMER, "-B", build, "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix_path}",
          *_generator(build)])
    _run([cmake, "--build", build])
    return build


def test_install_tree(installed_core):
    headers = {p.relative_to(ROOT / "cpp" / "include") for p in (ROOT / "cpp" / "include").rglob("*.hpp")}
    installed = {p.relative_to(installed_core / "include") for p in (installed_core / "include").rglob("*")
                 if p.is_file()}
    assert installed == headers
    config_dir = next(installed_core.glob("lib*/cmake/cdpr"))
    assert {"cdprConfig.cmake", "cdprConfigVersion.cmake", "cdprTargets.cmake"} <= {p.name for p in config_dir.iterdir()}
    assert list(config_dir.parent.parent.glob("*cdpr_core*")), "the static library is not installed"
    # Relocatable: no path of the source or build tree in the installed package files.
    for f in config_dir.iterdir():
        text = f.read_text()
        assert str(ROOT) not in text and str(BUILD) not in text, f.name
    # The package's version is the Python package's.
    version = re.search(r'^version = "([^"]+)"', (ROOT / "pyproject.toml").read_text(), flags=re.M).group(1)
    assert f'set(PACKAGE_VERSION "{version}")' in (config_dir / "cdprConfigVersion.cmake").read_text()


def test_consumer_found_the_installed_package_and_eigen(consumer, installed_core):
    cache = (consumer / "CMakeCache.txt").read_text()
    cdpr_dir = Path(re.search(r"^cdpr_DIR:PATH=(.*)$", cache, flags=re.M).group(1))
    assert cdpr_dir.resolve().is_relative_to(installed_core.resolve())
    # Eigen came through cdprConfig.cmake's find_dependency (the consumer does not look for it).
    assert "Eigen3" not in (CONSUMER / "CMakeLists.txt").read_text()
    eigen_dir = re.search(r"^Eigen3_DIR:PATH=(.*)$", cache, flags=re.M).group(1)
    assert "NOTFOUND" not in eigen_dir


def test_consumer_tensions_match_python(consumer):
    run = _run([consumer / "tensions"], timeout=60)
    printed = {line.split(":")[0]: np.array(line.split(":")[1].split(), dtype=float)
               for line in run.stdout.splitlines()}
    # The robot main.cpp builds in code: a 1 kg point mass in a 2 m cube, five cables.
    exit_points = [[0, 0, 2], [2, 0, 2], [2, 2, 2], [0, 2, 2], [1, 1, 0]]
    robot = cdpr.Robot.from_arrays(exit_points, None, t_min=5.0, t_max=100.0, ES=5e4, mass=1.0,
                                   motion_pattern="3T", home_pose=[1.0, 1.0, 1.0])
    wrench = [0.0, 2.0, 0.0]
    expected = {
        "barycenter": cdpr.solve(robot, robot.home_pose, wrench, method="barycenter"),
        "sotda": cdpr.solve(robot, robot.home_pose, wrench, method="sotda", nu=0.9, small_wrench=[0.0, 1.0, 0.0]),
    }
    assert set(printed) == set(expected)
    for method, solution in expected.items():
        assert solution.status == "ok"
        # The same code on both sides, compiled twice (the extension by the wheel build, the
        # library here, the inline headers into main.cpp) under possibly different flags: only
        # the rounding of the arithmetic may differ. W here is well conditioned (cond 1.3) and
        # both methods are a few small linear solves plus a polygon centroid, so a few hundred
        # ulps of the tension scale (100 N, ulp 1.4e-14 N) bound it: 1e-11 N. %.17g prints exactly.
        np.testing.assert_allclose(printed[method], solution.tensions, rtol=0, atol=1e-11, err_msg=method)


def test_docs_show_the_consumer_files():
    # docs/cpp.md shows the consumer's CMakeLists.txt and main.cpp: the files built above.
    text = (ROOT / "docs" / "cpp.md").read_text()
    assert f"```cmake\n{(CONSUMER / 'CMakeLists.txt').read_text()}```" in text
    assert f"```cpp\n{(CONSUMER / 'main.cpp').read_text()}```" in text
