"""Builds the C++ core on its own (cpp/CMakeLists.txt, no Python in it) and runs its C++ tests, in
Release and with AddressSanitizer + UBSan (CDPR_SANITIZE), and the real-time contract
(cdpr_rt_contract) in both; see docs/testing.md."""

import os
import re
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build" / "cpp-tests"
SANITIZE_BUILD = ROOT / "build" / "cpp-sanitize"

# Calls per entry point of cdpr_rt_contract in CI (a few seconds; docs/testing.md has the full run).
RT_CONTRACT_SOLVES = 2000
RT_CONTRACT_SOLVES_SANITIZED = 100

# Any sanitizer report ends the run with this exit code (ASan, LeakSanitizer and, through
# -fno-sanitize-recover, UBSan), so that it cannot be mistaken for a failed test (exit 1).
SANITIZER_EXIT = 86
SANITIZER_ENV = {
    "ASAN_OPTIONS": f"halt_on_error=1:exitcode={SANITIZER_EXIT}:detect_leaks=1:detect_stack_use_after_return=1:"
                    "check_initialization_order=1:strict_init_order=1",
    "UBSAN_OPTIONS": f"halt_on_error=1:exitcode={SANITIZER_EXIT}:print_stacktrace=1",
}
SANITIZER_REPORTS = ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:", "SUMMARY: UndefinedBehavior")
# What LeakSanitizer prints when it cannot stop the process's threads (it needs ptrace, which some
# containers forbid): the run is then repeated without leak detection, and the test says so.
LSAN_UNAVAILABLE = ("LeakSanitizer has encountered a fatal error", "LeakSanitizer does not work under ptrace")


@pytest.fixture(scope="session")
def cpp_build(cpp_tests_build) -> Path:
    return cpp_tests_build.build()


def test_cpp_core_tests(cpp_build):
    run = subprocess.run([str(cpp_build / "cdpr_core_tests")], capture_output=True, text=True, timeout=600)
    print(run.stdout)
    assert run.returncode == 0, run.stdout[-6000:]
    assert " 0 failed" in run.stdout.splitlines()[-1]


_MEASURED = re.compile(r"^(.+?)\s+([0-9.]+) us/call \(median\)\s+([0-9.]+) \(best\)\s+(\d+) allocations$")


def _measured_lines(stdout: str) -> dict[str, tuple[float, float, int]]:
    """name -> (median us, best us, allocations) of every measured line a benchmark printed."""
    lines = {}
    for line in stdout.splitlines():
        if m := _MEASURED.match(line):
            lines[" ".join(m.group(1).split())] = (float(m.group(2)), float(m.group(3)), int(m.group(4)))
    return lines


def test_cpp_benchmark_measures_every_method_and_the_walk_finds_every_vertex(cpp_build):
    """cdpr_bench times every TDA method the package offers, each call allocation-free, and its
    polytope lines time the same set both ways: the edge walk's vertex count is the one every
    combination of active bounds finds (ROWC with a ninth and tenth cable, at home and off centre)."""
    from cdpr.tension.solve import METHODS

    run = subprocess.run([str(cpp_build / "cdpr_bench"), "--quick"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    lines = _measured_lines(run.stdout)
    assert {f"tda {method} (pose -> tensions)" for method in METHODS} <= set(lines), sorted(lines)
    assert all(0 < best <= median and allocations == 0 for median, best, allocations in lines.values()), lines
    polytopes = {}
    for name in lines:
        if m := re.match(r"(rowc\d+) (home|offset) polytope \((\d+) vertices\), (edge walk|every combination)$", name):
            polytopes.setdefault((m.group(1), m.group(2)), {})[m.group(4)] = int(m.group(3))
    assert set(polytopes) == {(r, p) for r in ("rowc9", "rowc10") for p in ("home", "offset")}, polytopes
    for case, counts in polytopes.items():
        assert counts["edge walk"] == counts["every combination"], (case, counts)


def test_cpp_simulator_benchmark_runs_the_documented_experiment(cpp_build):
    """cdpr_bench_sim times the experiment docs/benchmarks.md names (ROWC at t_max 150 N along the 10 s
    line, 30 N along y, SOTDA nu = 0.9, encoder feedback, its own gains): the pose and tensions it
    reaches at 5 s, mid-line at full speed, are cdpr.simulate's for the same set-up, and so are its
    event counts; its real-time factor is 10 s over the time it printed."""
    import numpy as np

    import cdpr
    from cdpr.sim import trajectory

    run = subprocess.run([str(cpp_build / "cdpr_bench_sim"), "--quick"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "status" not in run.stdout  # a run that fails prints its status
    assert all(allocations == 0 for _, _, allocations in _measured_lines(run.stdout).values())
    pose = np.array(re.search(r"^pose at 5\.000 s: (.+)$", run.stdout, re.M).group(1).split(), dtype=float)
    tensions = np.array(re.search(r"^tensions at 5\.000 s: (.+)$", run.stdout, re.M).group(1).split(), dtype=float)
    events = re.search(r"^ticks: (\d+), infeasible (\d+), slack (\d+), saturated (\d+)$", run.stdout, re.M)
    ms, factor = re.search(r"([0-9.]+) ms \(median\).* -> (\d+)x real time", run.stdout).groups()
    assert abs(int(factor) - 10.0 / (float(ms) * 1e-3)) <= 0.5 + 1e-3 * int(factor)

    base = cdpr.load_robot("rowc")
    robot = cdpr.Robot.from_arrays(base.exit_points, base.anchor_points, t_min=10.0, t_max=150.0, ES=base.ES,
                                   mass=base.mass, inertia=base.inertia, home_pose=base.home_pose)
    inertia = np.diag(robot.inertia)  # the benchmark's gains: 25 rad/s in translation, 75 in rotation
    kp = np.r_[np.full(3, robot.mass * 25.0**2), inertia * 75.0**2]
    kd = np.r_[np.full(3, 2 * robot.mass * 25.0), 2 * inertia * 75.0]
    line = trajectory.line([0.9, 0.35, 0.59, 0, 0, 0], [2.1, 0.35, 0.59, 0, 0, 0], 10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.SimulationWarning)  # tensions above t_max at the start, briefly
        gains = cdpr.SimulationSettings(controller=cdpr.ControllerSettings(kp=kp, kd=kd))
        res = cdpr.simulate(robot, line, gains, wrench=[0, 30, 0, 0, 0, 0], method="sotda", nu=0.9)
    assert res.time[5000] == pytest.approx(5.0, abs=1e-12)
    np.testing.assert_allclose(pose, res.pose[5000], rtol=0, atol=1e-9)
    np.testing.assert_allclose(tensions, res.tensions[5000], rtol=0, atol=1e-6)
    assert int(events.group(1)) == 10001
    assert [int(events.group(k)) for k in (2, 3, 4)] == [res.events[k] for k in ("tda_infeasible", "slack_ticks",
                                                                                   "saturated_ticks")]


def test_cpp_controller_loop_example_matches_simulate(cpp_build):
    # cpp/examples/controller_loop.cpp drives the core's plant with cdpr::Controller by hand;
    # cdpr.simulate runs the same set-up in the core's own loop: the same 1 s, the same pose.
    import cdpr
    from cdpr.sim import trajectory
    run = subprocess.run([str(cpp_build / "cdpr_example_controller_loop")], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    shown = float(re.search(r"y displaced ([-0-9.]+) mm", run.stdout).group(1))
    base = cdpr.load_robot("rowc")
    robot = cdpr.Robot.from_arrays(base.exit_points, base.anchor_points, t_min=10.0, t_max=150.0, ES=base.ES,
                                   mass=base.mass, inertia=base.inertia, home_pose=base.home_pose)
    push = cdpr.ExternalWrench.step([0, 30, 0, 0, 0, 0], 0.2)
    res = cdpr.simulate(robot, trajectory.hold(robot.home_pose, 1.001),
                        cdpr.SimulationSettings(tda={"small_wrench": [0, 1, 0, 0, 0, 0]}), wrench=push, method="sotda",
                        nu=0.9)
    expected = 1e3 * (res.pose[1000, 1] - robot.home_pose[1])
    assert abs(shown - expected) < 1e-5, (shown, expected)
    assert "0 infeasible" in run.stdout


def _run_sanitized(args: list, timeout: float) -> subprocess.CompletedProcess:
    """Runs a program of the sanitizer build, repeating it without leak detection if
    LeakSanitizer cannot work here (and warning that leaks were not checked)."""
    env = {**os.environ, **SANITIZER_ENV}
    run = subprocess.run(args, capture_output=True, text=True, timeout=timeout, env=env)
    if any(m in run.stderr for m in LSAN_UNAVAILABLE):
        import warnings

        warnings.warn("LeakSanitizer is unavailable here (no ptrace): leaks not checked, ASan and UBSan still on")
        env["ASAN_OPTIONS"] = env["ASAN_OPTIONS"].replace("detect_leaks=1", "detect_leaks=0")
        run = subprocess.run(args, capture_output=True, text=True, timeout=timeout, env=env)
    return run


def _assert_no_sanitizer_report(run: subprocess.CompletedProcess) -> None:
    output = run.stderr + run.stdout
    starts = [output.find(m) for m in SANITIZER_REPORTS if m in output]
    # The report from its first line (ASan's shadow-memory legend at the end says little).
    excerpt = output[max(0, min(starts) - 200):][:6000] if starts else run.stderr[-6000:]
    assert run.returncode != SANITIZER_EXIT and not starts, f"sanitizer report (exit {run.returncode}):\n{excerpt}"


@pytest.fixture(scope="session")
def sanitize_build() -> Path:
    # The second build type: the core and its C++ tests with AddressSanitizer and
    # UndefinedBehaviorSanitizer (CDPR_SANITIZE, cpp/CMakeLists.txt). Debug, so that Eigen's own
    # range and size assertions are on as well (they see out-of-range accesses inside fixed-size
    # storage, which ASan cannot); only the two programs run below are built.
    cmake = shutil.which("cmake")
    assert cmake, "cmake not found: install the test extras (pip install .[test])"
    generator = ["-G", "Ninja"] if shutil.which("ninja") and not (SANITIZE_BUILD / "Makefile").exists() else []
    # A unity build (six sources per translation unit) compiles Eigen's templates once per batch:
    # about 40 % less time for this instrumented build, which is the slowest part of the suite.
    configure = subprocess.run([cmake, "-S", str(ROOT / "cpp"), "-B", str(SANITIZE_BUILD), "-DCMAKE_BUILD_TYPE=Debug",
                                "-DCDPR_SANITIZE=ON", "-DCDPR_BUILD_BENCHMARKS=OFF", "-DCMAKE_UNITY_BUILD=ON",
                                "-DCMAKE_UNITY_BUILD_BATCH_SIZE=6",
                                f"-DPython3_EXECUTABLE={sys.executable}", *generator], capture_output=True, text=True)
    if configure.returncode != 0 and "CDPR_SANITIZE: the compiler cannot link" in configure.stdout + configure.stderr:
        pytest.skip("the C++ compiler has no AddressSanitizer/UBSan runtime (libasan, libubsan): "
                    "sanitizer build not possible here")
    assert configure.returncode == 0, configure.stdout[-4000:] + configure.stderr[-4000:]
    build = subprocess.run([cmake, "--build", str(SANITIZE_BUILD), "--parallel", str(os.cpu_count() or 2),
                            "--target", "cdpr_core_tests", "cdpr_rt_contract"], capture_output=True, text=True)
    assert build.returncode == 0, build.stdout[-4000:] + build.stderr[-4000:]
    return SANITIZE_BUILD


def test_cpp_core_tests_under_sanitizers(sanitize_build):
    run = _run_sanitized([str(sanitize_build / "cdpr_core_tests")], timeout=900)
    print(run.stdout[-3000:])
    _assert_no_sanitizer_report(run)
    assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-3000:]
    assert " 0 failed" in run.stdout.splitlines()[-1]


def test_rt_contract(cpp_build):
    # Every real-time entry point on random, infeasible, singular, non-finite and out-of-range
    # inputs: no allocation, no exception, and what each result promises (cpp/tests/rt_contract.cpp).
    run = subprocess.run([str(cpp_build / "cdpr_rt_contract"), "--solves", str(RT_CONTRACT_SOLVES)],
                         capture_output=True, text=True, timeout=600)
    print(run.stdout)
    assert run.returncode == 0, run.stdout[-8000:] + run.stderr[-2000:]
    assert "contract held: 0 allocations, 0 exceptions, 0 breaches" in run.stdout


@pytest.mark.parametrize("inject, shown", [
    ("allocation", ["1 allocation(s)"]),
    ("exception", ["1 exception(s) thrown, 1 created"]),
    ("message", ['Ok with a message: "injected', " with an empty message"]),
])
def test_rt_contract_detects_a_breach(cpp_build, inject, shown):
    # The counters and checks can fail: a deliberate allocation, caught throw or a message that
    # contradicts the status, inside measured calls of the first entry point (tagged [injected]),
    # must be reported and fail the run.
    run = subprocess.run([str(cpp_build / "cdpr_rt_contract"), "--solves", "200", "--inject", inject],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 1, run.stdout[-4000:] + run.stderr[-2000:]
    injected = [line for line in run.stdout.splitlines() if line.startswith("BREACH sotda/vertices")
                and "[injected]" in line]
    assert any(any(s in line for s in shown) for line in injected), run.stdout[-4000:]
    assert "CONTRACT BROKEN" in run.stdout


def test_rt_contract_under_sanitizers(sanitize_build):
    # The same calls with ASan and UBSan: no memory error or undefined behaviour on any of those
    # inputs (contract breaches themselves are test_rt_contract's to report).
    run = _run_sanitized([str(sanitize_build / "cdpr_rt_contract"), "--solves", str(RT_CONTRACT_SOLVES_SANITIZED)],
                         timeout=600)
    print(run.stdout)
    _assert_no_sanitizer_report(run)
    assert run.returncode in (0, 1), run.stdout[-4000:] + run.stderr[-4000:]
    assert "entry points x" in run.stdout.splitlines()[-1]  # it ran to the end
