"""Every kind of robot cdpr ships, drawn in 3-D at its home pose with the barycenter tensions
under gravity (cables coloured by tension); the figure goes into $CDPR_FIGURES, or a temporary
folder."""

import os
import tempfile
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import cdpr
from cdpr.plots import robot_3d

names = ["rowc", "planar5", "point5", "spatial9"]
fig = plt.figure(figsize=(13, 9.5))
for k, name in enumerate(names):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        robot = cdpr.load_robot(name)
    sol = cdpr.solve(robot, robot.home_pose, np.zeros(robot.dof), "barycenter")
    print(f"{name}: {sol.status}, tensions {np.round(sol.tensions, 1)} N")
    robot_3d(robot, robot.home_pose, sol.tensions, ax=fig.add_subplot(2, 2, k + 1, projection="3d"),
             title=f"{name} ({robot.n_cables} cables, {robot.motion_pattern}), barycenter under gravity")
out = Path(os.environ.get("CDPR_FIGURES") or tempfile.mkdtemp()) / "robot_view.png"
fig.savefig(out, dpi=90)
print(f"figure: {out}")
