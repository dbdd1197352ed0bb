"""Builds the C++ core's benchmark programs (cpp/bench) with CMake and runs them: per-call figures
of geometry, stiffness, tension space and every TDA on ROWC at X0 (cdpr_bench), then the
simulator's parts and the 10 s ROWC line of issue 4 (cdpr_bench_sim). Figures, not assertions.

    python benchmarks/run_cpp.py [--quick]
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build" / "cpp-bench"

cmake = shutil.which("cmake") or sys.exit("cmake not found (pip install cmake ninja cmeel-eigen)")
subprocess.run([cmake, "-S", ROOT / "cpp", "-B", BUILD, "-DCMAKE_BUILD_TYPE=Release", "-DCDPR_BUILD_TESTS=OFF",
                f"-DPython3_EXECUTABLE={sys.executable}"], check=True, stdout=subprocess.DEVNULL)
subprocess.run([cmake, "--build", BUILD, "--parallel", str(os.cpu_count() or 2)], check=True, stdout=subprocess.DEVNULL)
subprocess.run([BUILD / "cdpr_bench", *sys.argv[1:]], check=True)
subprocess.run([BUILD / "cdpr_bench_sim", *sys.argv[1:]], check=True)
