"""The feasible set of tensions at a pose: {lam : t_min <= t0 + N lam <= t_max}, t = t0 + N lam
(conventions.md), from the C++ core: the polygon for redundancy 2, a segment for 1, a polytope
for 3 and 4."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.patterns import pattern_wrench
from cdpr.model.robot import Robot, checked_robot
from cdpr.tension.results import FeasibleSet

__all__ = ["FeasibleSet", "feasible_set", "feasible_polygon"]


def feasible_set(robot: Robot, pose: ArrayLike, wrench: ArrayLike) -> FeasibleSet:
    """The feasible set of tensions at ``pose`` under the external wrench ``wrench`` (n values in
    the pattern's coordinates, or 6 in F_b: see :mod:`cdpr.patterns`).

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (n,)
        The pose in the pattern's coordinates (m, rad).
    wrench : array_like, shape (n,) or (6,)
        The external wrench w_e (N, N m); gravity is added from the robot.

    Returns
    -------
    FeasibleSet
        Its status is "ok", "infeasible" (empty) or "singular".

    Raises
    ------
    ValueError
        For a wrong shape or non-finite numbers (a singular pose is the status "singular").

    Examples
    --------
    >>> import cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> fs = cdpr.feasible_set(robot, robot.home_pose, [0, 50, 0, 0, 0, 0])
    >>> fs.shape, len(fs.vertices)
    ('polygon', 6)
    """
    robot = checked_robot(robot)
    q = vector(pose, "pose", robot.dof)
    w = pattern_wrench(robot.motion_pattern, wrench)
    fs = FeasibleSet(_core.feasible_set(robot.core, q, w))
    if fs.status == "invalid_input":
        raise ValueError(f"feasible set: {fs.message}")
    return fs


def feasible_polygon(robot: Robot, pose: ArrayLike, wrench: ArrayLike) -> FeasibleSet:
    """The feasible polygon (redundancy 2) at ``pose``; see :func:`feasible_set`.

    Parameters
    ----------
    robot : Robot
        A robot of redundancy 2 (m = n + 2).
    pose : array_like, shape (n,)
        The pose in the pattern's coordinates (m, rad).
    wrench : array_like, shape (n,) or (6,)
        The external wrench w_e (N, N m); gravity is added from the robot.

    Returns
    -------
    FeasibleSet
        The polygon: ``vertices`` (k, 2), ``area``, ``shape`` ("empty", "point", "segment" or
        "polygon").

    Raises
    ------
    ValueError
        If the robot's redundancy is not 2, or as :func:`feasible_set` (a wrong shape or
        non-finite numbers).

    Examples
    --------
    >>> import cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> fp = cdpr.feasible_polygon(robot, robot.home_pose, [0, 50, 0, 0, 0, 0])
    >>> fp.shape, fp.vertices.shape
    ('polygon', (6, 2))
    >>> spatial7 = cdpr.load_robot("spatial7")
    >>> cdpr.feasible_polygon(spatial7, spatial7.home_pose, [0, 0, 0, 0, 0, 0])
    Traceback (most recent call last):
    ...
    ValueError: feasible polygon: robot 'spatial7' has 7 cables for 6 degrees of freedom (redundancy 1); a polygon needs redundancy 2
    """
    if robot.redundancy != 2:
        raise ValueError(f"feasible polygon: robot '{robot.name}' has {robot.n_cables} cables for {robot.dof} "
                         f"degrees of freedom (redundancy {robot.redundancy}); a polygon needs redundancy 2")
    return feasible_set(robot, pose, wrench)
