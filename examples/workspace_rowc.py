"""ROWC's wrench-feasible workspace for the water jet (12.5 N along y) on a grid over the frame,
its volume, and the stiffness-oriented gain over it; the figure (into $CDPR_FIGURES, or a
temporary folder) shows three slices across y."""

import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import cdpr
from cdpr.plots import workspace_slices

robot = cdpr.load_robot("rowc")
grid = cdpr.Grid.over_frame(robot, (31, 7, 16))
ws = cdpr.workspace(robot, grid, wrenches=[0, 12.5, 0, 0, 0, 0], quantities=["so_gain", "static"])
print(f"wrench-feasible: {ws.volume:.3f} m^3 ({100 * ws.frame_fraction:.0f} % of the frame's box); "
      f"gravity alone: {ws.quantities['static_feasible'].sum() * grid.cell_volume:.3f} m^3")
print(f"largest SO gain over the barycenter: {ws.dataset.so_gain.max().item():.1f} %")
b = cdpr.workspace_boundary(robot, [1.5, 0.35, 0.59], 16, wrenches=[0, 12.5, 0, 0, 0, 0])
print(f"from X0 the boundary is {b.distance.min():.3f} to {b.distance.max():.3f} m away")
out = Path(os.environ.get("CDPR_FIGURES") or tempfile.mkdtemp()) / "workspace_rowc.png"
workspace_slices(ws, "so_gain", axis="y").savefig(out, dpi=100)
print(f"figure: {out}")
