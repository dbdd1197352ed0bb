import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cdpr

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[1]


class CppBuild:
    """build/cpp-tests: cpp/ configured once (Release) for every C++ test module; ``build(target)``
    builds one target (everything by default) and fails the test with the compiler's output."""

    def __init__(self) -> None:
        self.cmake = shutil.which("cmake")
        assert self.cmake, "cmake not found: install the test extras (pip install .[test])"
        self.path = ROOT / "build" / "cpp-tests"
        generator = ["-G", "Ninja"] if shutil.which("ninja") and not (self.path / "Makefile").exists() else []
        run = subprocess.run([self.cmake, "-S", str(ROOT / "cpp"), "-B", str(self.path), "-DCMAKE_BUILD_TYPE=Release",
                              f"-DPython3_EXECUTABLE={sys.executable}", *generator], capture_output=True, text=True)
        assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
        self.configure_output = run.stdout

    def build(self, target: str | None = None) -> Path:
        run = subprocess.run([self.cmake, "--build", str(self.path), "--parallel", str(os.cpu_count() or 2),
                              *(["--target", target] if target else [])], capture_output=True, text=True)
        assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-4000:]
        return self.path


@pytest.fixture(scope="session")
def cpp_tests_build() -> CppBuild:
    return CppBuild()


@pytest.fixture(scope="session")
def rowc_ref() -> dict:
    """Independent reference numbers for ROWC at X0 (see tests/data/README.md)."""
    return json.loads((DATA / "rowc_x0.json").read_text())


@pytest.fixture(scope="session")
def rowc() -> cdpr.Robot:
    return cdpr.load_robot("rowc")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)
