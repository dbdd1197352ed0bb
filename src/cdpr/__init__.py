"""cdpr: stiffness-oriented tension distribution for cable-driven parallel robots.

>>> import cdpr
>>> robot = cdpr.load_robot("rowc")
"""

from cdpr.pose import pose_from_quaternion, pose_from_rotation, rotation_matrix
from cdpr.robot import ForwardGeometryResult, Robot, RobotWarning, load_robot, shipped_models
from cdpr.robot_file import RobotFileError
from cdpr import trajectory
from cdpr import patterns
from cdpr.sim_result import Event, SimulationResult
from cdpr.simulate import (ExternalWrench, Fault, InfeasiblePathError, PathCheck, SimulationWarning, check_path,
                           default_gains, settle, simulate)
from cdpr.winch import WinchParameters
from cdpr import tuning
from cdpr.controller import Controller, ControllerOutput
from cdpr.solve import (METHODS, SOTDA_MODES, FeasibleSet, SotdaCandidates, TdaSolution, TensionDistribution,
                        feasible_polygon, feasible_set, method_options, solve)

__version__ = "0.1.0"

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
    "METHODS",
    "SOTDA_MODES",
    "TdaSolution",
    "SotdaCandidates",
    "FeasibleSet",
    "TensionDistribution",
    "solve",
    "method_options",
    "feasible_set",
    "feasible_polygon",
    "trajectory",
    "simulate",
    "settle",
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
    "SimulationResult",
    "tuning",
]
