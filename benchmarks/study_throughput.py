"""Workspace and study throughput on ROWC: cases per second per core for the feasibility check
(the margin LP), the SOTDA quantities and the closed loop, from 1 and 2 threads and from a local
Dask cluster of 1 and 2 workers. Prints a Markdown table (figures, not assertions); with
--write, puts it into docs/benchmarks.md between its study-throughput markers.

    python benchmarks/study_throughput.py [--repeat N] [--write]
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import time
from pathlib import Path

import numpy as np

import cdpr
from cdpr.studies import Study, run_study

JET = [0, 12.5, 0, 0, 0, 0]


def best_rate(run, cases: int, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return cases / float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--write", action="store_true", help="update docs/benchmarks.md")
    args = parser.parse_args()
    rowc = cdpr.load_robot("rowc")
    grid = cdpr.Grid.over_frame(rowc, (50, 8, 50))
    n = grid.positions.shape[0]
    rows = []
    for label, quantities in (("feasibility + margin (1 wrench)", ()), ("SOTDA gain (vertices mode)", ("so_gain",))):
        rates = [best_rate(lambda t=t: cdpr.workspace(rowc, grid, wrenches=JET, quantities=quantities, threads=t),
                           n, args.repeat) for t in (1, 2)]
        rows.append((f"cdpr.workspace: {label}", n, rates[0], rates[1]))
    study = Study(rowc, grid, wrenches=JET, quantities=["so_gain"], chunk_cases=5000)
    rates = [best_rate(lambda t=t: run_study(study, threads=t), n, args.repeat) for t in (1, 2)]
    rows.append(("run_study, threads: SOTDA gain", n, rates[0], rates[1]))
    try:
        import distributed

        dask_rates = []
        for workers in (1, 2):
            with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                          dashboard_address=None) as cluster, distributed.Client(cluster) as client:
                run_study(study, scheduler=client)  # warm-up: the workers import cdpr
                dask_rates.append(best_rate(lambda: run_study(study, scheduler=client), n, args.repeat))
        rows.append(("run_study, Dask local cluster: SOTDA gain", n, dask_rates[0], dask_rates[1]))
    except ImportError:
        pass
    closed = Study(rowc, [[1.5, 0.35, 0.59]], axes={"ES_scale": [0.5, 0.75, 1.0, 1.5]}, wrenches=[0, 30, 0, 0, 0, 0],
                   load=[0] * 6, quantities=["closed_loop"], options={"nu": 0.9}, chunk_cases=1)
    rates = [best_rate(lambda t=t: run_study(closed, threads=t), 4, max(1, args.repeat // 2)) for t in (1, 2)]
    rows.append(("run_study, closed loop (2 runs of 2.5 s per case)", 4, rates[0], rates[1]))
    lines = [f"Machine: {platform.machine()}, {os.cpu_count()} cores, {platform.python_implementation()} "
             f"{platform.python_version()}, load average {os.getloadavg()[0]:.1f} at the end; median of {args.repeat} runs; "
             "`python benchmarks/study_throughput.py` reruns it.", "",
             "| what | cases | cases/s, 1 thread | cases/s, 2 threads (or workers) | scaling |", "|---|---|---|---|---|"]
    for what, cases, one, two in rows:
        lines.append(f"| {what} | {cases} | {one:,.0f} | {two:,.0f} | {two / one:.2f}x |")
    table = "\n".join(lines)
    print(table)
    if args.write:
        path = Path(__file__).resolve().parents[1] / "docs" / "benchmarks.md"
        text = path.read_text(encoding="utf-8")
        new = re.sub(r"(<!-- study-throughput -->\n).*?(\n<!-- /study-throughput -->)", lambda m: m.group(1) + table + m.group(2),
                     text, flags=re.S)
        path.write_text(new, encoding="utf-8")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
