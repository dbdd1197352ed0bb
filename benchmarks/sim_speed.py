"""The ROWC straight-line experiment as a speed benchmark: 10 s of closed loop (1 kHz control
with SOTDA, nu = 0.9, every tick; RK4 at 0.25 ms; encoder feedback; 30 N along y; t_max 150 N).
Prints the wall time and the real-time factor (figures, not assertions).

    python benchmarks/sim_speed.py [--repeat N]
"""

import argparse
import time

import numpy as np

import cdpr
from cdpr.sim import trajectory
parser = argparse.ArgumentParser()
parser.add_argument("--repeat", type=int, default=5)
args = parser.parse_args()

base = cdpr.load_robot("rowc")
robot = cdpr.Robot.from_arrays(base.exit_points, base.anchor_points, t_min=10.0, t_max=150.0, ES=base.ES,
                               mass=base.mass, inertia=base.inertia, home_pose=base.home_pose, name="rowc_150N")
line = trajectory.line([0.9, 0.35, 0.59, 0, 0, 0], [2.1, 0.35, 0.59, 0, 0, 0], 10.0)
times = []
for _ in range(args.repeat):
    t0 = time.perf_counter()
    res = cdpr.simulate(robot, line, wrench=[0, 30, 0, 0, 0, 0], method="sotda", nu=0.9)
    times.append(time.perf_counter() - t0)
best, median = min(times), float(np.median(times))
print(f"ROWC line, 10 s simulated, 10000 SOTDA ticks, 40000 RK4 steps: median {median * 1e3:.1f} ms, "
      f"best {best * 1e3:.1f} ms -> {10.0 / median:.0f}x real time (median), {10.0 / best:.0f}x (best)")
print(f"events: {res.events}")
