"""Workspace analysis: the wrench-feasible workspace, its boundary along rays and per-pose
quantities over many poses (evaluated in C++, on all cores)."""

from cdpr.analysis.grid import Grid, translation_names
from cdpr.analysis.wrench_sets import wrench_set
from cdpr.analysis.workspace import QUANTITIES, Workspace, workspace
from cdpr.analysis.boundary import Boundary, ray_directions, workspace_boundary

__all__ = ["Boundary", "Grid", "ray_directions", "workspace_boundary", "QUANTITIES", "Workspace", "translation_names", "workspace", "wrench_set"]
