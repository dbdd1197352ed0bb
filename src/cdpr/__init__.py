"""cdpr: stiffness-oriented tension distribution for cable-driven parallel robots.

>>> import cdpr
>>> robot = cdpr.load_robot("rowc")
"""

import importlib
import sys
from typing import Any

from cdpr.model import patterns
from cdpr.model.pose import pose_from_quaternion, pose_from_rotation, rotation_from_quaternion, rotation_matrix
from cdpr.model.robot import ForwardGeometryResult, Robot, RobotWarning, load_robot, shipped_models
from cdpr.model.robot_file import RobotFileError
from cdpr.model.winch import WinchParameters
from cdpr.tension.feasible import FeasibleSet, feasible_polygon, feasible_set
from cdpr.tension.solve import (METHODS, SOTDA_MODES, PathSolution, SotdaCandidates, SotdaDetails, TdaSolution,
                                TensionDistribution, method_options, solve)
from cdpr.analysis import Boundary, Grid, Workspace, workspace, workspace_boundary
from cdpr.sim import trajectory, tuning
from cdpr.sim.controller import Controller, ControllerOutput, default_gains, drum_loop_ratio
from cdpr.sim.external import ExternalWrench
from cdpr.sim.faults import Fault
from cdpr.sim.path_check import PathCheck, check_path
from cdpr.sim.result import Event, SimulationResult
from cdpr.sim.settings import ControllerSettings, PlantParameters, SimulationSettings
from cdpr.sim.simulate import InfeasiblePathError, SimulationWarning, settle, simulate

# The package's public modules under their short names too (``from cdpr.trajectory import line``).
for _name, _module in (("trajectory", trajectory), ("tuning", tuning), ("patterns", patterns)):
    sys.modules.setdefault(f"cdpr.{_name}", _module)

# The modules that need matplotlib, mujoco, zarr or a server load when first read: `import cdpr`
# stays light, and cdpr.plots.robot_3d or cdpr.mujoco.to_mjcf work after it.
_ON_FIRST_USE = ("plots", "mujoco", "io", "studies", "explore", "reproduce", "bench")


def __getattr__(name: str) -> Any:
    if name in _ON_FIRST_USE:
        return importlib.import_module(f"cdpr.{name}")
    raise AttributeError(f"module 'cdpr' has no attribute {name!r}")

__version__ = "0.2.0"

__all__ = [
    "Robot",
    "RobotWarning",
    "RobotFileError",
    "ForwardGeometryResult",
    "load_robot",
    "shipped_models",
    "pose_from_rotation",
    "pose_from_quaternion",
    "rotation_matrix",
    "rotation_from_quaternion",
    "METHODS",
    "SOTDA_MODES",
    "TdaSolution",
    "SotdaDetails",
    "SotdaCandidates",
    "PathSolution",
    "FeasibleSet",
    "TensionDistribution",
    "solve",
    "method_options",
    "feasible_set",
    "feasible_polygon",
    "trajectory",
    "simulate",
    "settle",
    "SimulationSettings",
    "ControllerSettings",
    "PlantParameters",
    "ExternalWrench",
    "Fault",
    "PathCheck",
    "InfeasiblePathError",
    "SimulationWarning",
    "check_path",
    "Event",
    "patterns",
    "Controller",
    "ControllerOutput",
    "WinchParameters",
    "default_gains",
    "drum_loop_ratio",
    "SimulationResult",
    "tuning",
    "Grid",
    "Workspace",
    "workspace",
    "Boundary",
    "workspace_boundary",
]
