"""Builds the C++ core on its own (cpp/CMakeLists.txt, no Python in it) and runs its C++ tests."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build" / "cpp-tests"


@pytest.fixture(scope="session")
def cpp_build() -> Path:
    cmake = shutil.which("cmake")
    assert cmake, "cmake not found: install the test extras (pip install .[test])"
    generator = ["-G", "Ninja"] if shutil.which("ninja") and not (BUILD / "Makefile").exists() else []
    subprocess.run([cmake, "-S", str(ROOT / "cpp"), "-B", str(BUILD), "-DCMAKE_BUILD_TYPE=Release",
                    f"-DPython3_EXECUTABLE={sys.executable}", *generator], check=True, capture_output=True, text=True)
    build = subprocess.run([cmake, "--build", str(BUILD), "--parallel", str(os.cpu_count() or 2)],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stdout[-4000:] + build.stderr[-4000:]
    return BUILD


def test_cpp_core_tests(cpp_build):
    run = subprocess.run([str(cpp_build / "cdpr_core_tests")], capture_output=True, text=True, timeout=600)
    print(run.stdout)
    assert run.returncode == 0, run.stdout[-6000:]
    assert " 0 failed" in run.stdout.splitlines()[-1]


def test_cpp_benchmark_builds_and_runs(cpp_build):
    run = subprocess.run([str(cpp_build / "cdpr_bench"), "--quick"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "us/call" in run.stdout


def test_cpp_simulator_benchmark_runs(cpp_build):
    run = subprocess.run([str(cpp_build / "cdpr_bench_sim"), "--quick"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "real time" in run.stdout and "status" not in run.stdout  # a run that fails prints its status


def test_cpp_controller_loop_example_matches_simulate(cpp_build):
    # cpp/examples/controller_loop.cpp drives the core's plant with cdpr::Controller by hand;
    # cdpr.simulate runs the same set-up in the core's own loop: the same 1 s, the same pose.
    import re

    import numpy as np

    import cdpr
    from cdpr import trajectory

    run = subprocess.run([str(cpp_build / "cdpr_example_controller_loop")], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    shown = float(re.search(r"y displaced ([-0-9.]+) mm", run.stdout).group(1))
    base = cdpr.load_robot("rowc")
    robot = cdpr.Robot.from_arrays(base.exit_points, base.anchor_points, t_min=10.0, t_max=150.0, ES=base.ES,
                                   mass=base.mass, inertia=base.inertia, home_pose=base.home_pose)
    push = cdpr.ExternalWrench.step([0, 30, 0, 0, 0, 0], 0.2)
    res = cdpr.simulate(robot, trajectory.hold(robot.home_pose, 1.001), external_wrench=push, method="sotda", nu=0.9,
                        dwe=[0, 1, 0, 0, 0, 0])
    expected = 1e3 * (res.pose[1000, 1] - robot.home_pose[1])
    assert abs(shown - expected) < 1e-5, (shown, expected)
    assert "0 infeasible" in run.stdout
