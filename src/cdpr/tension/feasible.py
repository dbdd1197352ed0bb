"""The feasible set of tensions at a pose: {lam : t_min <= t0 + N lam <= t_max}, t = t0 + N lam
(conventions.md), from the C++ core: the polygon for redundancy 2, a segment for 1, a polytope
for 3 and 4."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.patterns import pattern_wrench
from cdpr.model.robot import Robot, checked_robot

__all__ = ["FeasibleSet", "feasible_set", "feasible_polygon"]


@dataclass(frozen=True)
class FeasibleSet:
    """The feasible set {lam : t_min <= t0 + N lam <= t_max} at a pose (conventions.md).

    For redundancy 2 it is the feasible polygon: ``vertices`` (k, 2) counter-clockwise, starting
    at the lowest lam_2 (then lowest lam_1); ``active`` (k, 2) the two cables (0-based) meeting at
    each vertex and ``bounds`` (k, 2) their bounds ("min"/"max"); ``area``; ``barycenter`` the
    area centroid. For r = 1 the two segment ends, for r = 3 and 4 the polytope's vertices, its
    ``dimension``, its ``volume`` (N^dimension) and its volume centroid (a flat set's: in its own
    affine hull). An empty set has ``is_empty`` true and status "infeasible"; its
    ``barycenter_tensions`` are then the least-violating tensions. At a singular pose (a cable
    of zero length, or W rank deficient) the status is "singular", with no vertices and zero
    tensions; ``message`` says why.
    """

    status: str
    t0: np.ndarray
    N: np.ndarray
    f: np.ndarray
    vertices: np.ndarray
    tensions: np.ndarray
    barycenter: np.ndarray
    barycenter_tensions: np.ndarray
    message: str = ""  # why the status is not "ok"
    shape: str = ""  # r = 2: "empty", "point", "segment" or "polygon"
    area: float = float("nan")
    volume: float = float("nan")  # r = 3, 4: the set's volume in its own hull (N^dimension)
    dimension: int = -1  # r = 3, 4: the dimension of that hull (r unless the set is flat)
    active: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=int))
    bounds: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype="<U3"))

    @property
    def is_empty(self) -> bool:
        return len(self.vertices) == 0

    def tensions_at(self, lam: ArrayLike) -> np.ndarray:
        """t = t0 + N lam for one lam (r,) or many (k, r)."""
        return self.t0 + np.asarray(lam, dtype=float) @ self.N.T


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
    d = _core.feasible_set(robot.core, q, w)
    if d["status"] == "invalid_input":
        raise ValueError(f"feasible set: {d['message']}")
    m, r = robot.n_cables, max(robot.redundancy, 0)
    if "t0" not in d:  # no geometry at this pose
        zeros = np.zeros(m)
        return FeasibleSet(status=d["status"], message=d["message"], t0=zeros, N=np.zeros((m, r)),
                           f=d["f_only"], vertices=np.zeros((0, r)), tensions=np.zeros((0, m)),
                           barycenter=np.full(r, np.nan), barycenter_tensions=zeros)
    names = np.array(["min", "max"])
    extra: dict[str, Any] = {}
    if "volume" in d:
        extra = {"volume": float(d["volume"]), "dimension": int(d["dimension"])}
    if "shape" in d:
        extra = {"shape": d["shape"], "area": float(d["area"]), "active": np.asarray(d["cables"]),
                 "bounds": names[np.asarray(d["bounds"])]}
    return FeasibleSet(status=d["status"], message=d["message"], t0=d["t0"], N=d["N"], f=d["f"],
                       vertices=d["vertices"], tensions=d["tensions"], barycenter=d["barycenter"],
                       barycenter_tensions=d["barycenter_tensions"], **extra)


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
