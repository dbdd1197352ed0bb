"""The seed study's displacement map on ROWC: the feasible polygon at X0 under 50 N along y, the
stiffness-oriented solution against the barycenter, and the figure (into $CDPR_FIGURES, or a
temporary folder)."""

import os
import tempfile
from pathlib import Path

import numpy as np

import cdpr
from cdpr.plots import plot_polygon

robot = cdpr.load_robot("rowc")
x0, w_e = robot.home_pose, np.array([0, 50, 0, 0, 0, 0.0])
fp = cdpr.feasible_polygon(robot, x0, w_e)
print(f"feasible polygon: {len(fp.vertices)} vertices, area {fp.area:.0f} N^2")
for nu in (0.0, 0.5, 0.9, 1.0):
    sol = cdpr.solve(robot, x0, w_e, "sotda", nu=nu)
    print(f"nu = {nu:.1f}: dp_y = {sol.sotda.directional_displacement_is * 1e3:.3f} mm, tensions {np.round(sol.tensions, 1)} N")
rule = cdpr.solve(robot, x0, w_e, "sotda", mode="vertices")
opt = cdpr.solve(robot, x0, w_e, "sotda", mode="optimal")
print(f"SO solution: real-time rule {rule.sotda.directional_displacement_so * 1e3:.4f} mm, optimal {opt.sotda.directional_displacement_so * 1e3:.4f} mm")
out = Path(os.environ.get("CDPR_FIGURES") or tempfile.mkdtemp()) / "sotda_rowc.png"
plot_polygon(robot, x0, w_e, nu=np.arange(0, 1.0, 0.1), grid=60).savefig(out, dpi=100)
print(f"figure: {out}")
