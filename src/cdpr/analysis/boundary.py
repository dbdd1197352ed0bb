"""The workspace boundary along rays from a point (the ray-based approach of the workspace
literature): the first exit of the wrench-feasible set along each ray, by sampling then
bisection."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr.analysis.wrench_sets import wrench_set
from cdpr.analysis.workspace import evaluate_poses, poses_from_positions
from cdpr.model.robot import Robot, checked_robot

__all__ = ["Boundary", "workspace_boundary", "ray_directions"]


def ray_directions(dimension: int, count: int) -> np.ndarray:
    """``count`` unit directions spread evenly: on the circle (dimension 2, equal angles) or the
    sphere (dimension 3, a Fibonacci lattice); dimension 1 gives -1 and +1.

    Parameters
    ----------
    dimension : int
        1, 2 or 3: the number of translations (any other value gives the sphere's directions).
    count : int
        The number of directions (ignored for dimension 1).

    Returns
    -------
    ndarray, shape (count, dimension)
        Unit vectors; (2, 1) for dimension 1. On the circle the first is +x, then
        counter-clockwise.

    Raises
    ------
    ValueError
        If ``count`` is less than 1 (dimension 2 or 3).

    Examples
    --------
    >>> from cdpr.analysis import ray_directions
    >>> (ray_directions(2, 4).round(12) + 0.0).tolist()
    [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]
    >>> ray_directions(3, 10).shape, ray_directions(1, 10).ravel().tolist()
    ((10, 3), [-1.0, 1.0])
    """
    if dimension == 1:
        return np.array([[-1.0], [1.0]])
    if count < 1:
        raise ValueError(f"count: expected at least one ray, got {count}")
    k = np.arange(count)
    if dimension == 2:
        a = 2 * np.pi * k / count
        return np.stack([np.cos(a), np.sin(a)], axis=1)
    z = 1 - 2 * (k + 0.5) / count
    phi = k * np.pi * (3 - np.sqrt(5))
    rho = np.sqrt(1 - z * z)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)


@dataclass(frozen=True)
class Boundary:
    """Boundary points along rays from ``centre``.

    Attributes
    ----------
    centre : (k,) array
    directions : (R, k) array of unit vectors
    distance : (R,) array
        Distance from the centre to the first exit along each ray, within ``tolerance`` (m);
        ``max_distance`` where the ray stays feasible that far (``reached`` False).
    points : (R, k) array
        centre + distance * direction.
    reached : (R,) bool array
        Whether an exit was found within ``max_distance``.
    tolerance : float
    """

    centre: np.ndarray
    directions: np.ndarray
    distance: np.ndarray
    points: np.ndarray
    reached: np.ndarray
    tolerance: float


def workspace_boundary(robot: Robot, centre: ArrayLike, directions: ArrayLike | int = 64, *, wrenches: Any = None,
                       orientation: ArrayLike | None = None, max_distance: float | None = None,
                       samples: int = 32, tolerance: float = 1e-4, threads: int | None = None) -> Boundary:
    """The first exit of the wrench-feasible workspace along rays from ``centre``.

    Each ray is sampled at ``samples`` equal steps up to ``max_distance``; the first infeasible
    sample and the feasible one before it bracket the exit, which bisection then locates to
    ``tolerance``. An exit between two feasible samples (a thin infeasible sliver) is missed:
    raise ``samples`` for such workspaces.

    Parameters
    ----------
    robot : Robot
    centre : array_like
        The rays' origin (the pattern's translations, m); it must be feasible.
    directions : int or (R, k) array_like
        A number of evenly spread rays (:func:`ray_directions`) or the directions themselves
        (normalised here).
    wrenches, orientation
        As for :func:`cdpr.workspace`.
    max_distance : float, optional
        How far to look (m); default: the diagonal of the frame's bounding box.
    samples : int
        Samples per ray before the bisection.
    tolerance : float
        The bisection's tolerance on the distance (m).
    threads : int, optional
        As for :func:`cdpr.workspace`.

    Returns
    -------
    Boundary

    Raises
    ------
    ValueError
        For a centre that is not feasible, zero or non-finite directions, bad sizes, a
        ``max_distance`` or ``tolerance`` that is not a positive number, or ``samples`` below 1.

    Examples
    --------
    >>> import cdpr
    >>> rowc = cdpr.load_robot("rowc")
    >>> b = cdpr.workspace_boundary(rowc, [1.5, 0.35, 0.59], [[1, 0, 0], [0, 0, 1]], tolerance=1e-3)
    >>> b.reached.tolist(), b.distance.round(2).tolist()
    ([True, True], [1.35, 0.95])
    """
    robot = checked_robot(robot)
    c = np.atleast_1d(np.asarray(centre, dtype=float))
    k = c.size
    dirs = ray_directions(k, directions) if isinstance(directions, (int, np.integer)) else np.asarray(directions, dtype=float)
    if dirs.ndim != 2 or dirs.shape[1] != k or dirs.shape[0] < 1:
        raise ValueError(f"directions: expected an (R, {k}) array, got shape {dirs.shape}")
    norms = np.linalg.norm(dirs, axis=1)
    if not np.all(np.isfinite(norms)) or np.any(norms == 0):
        raise ValueError("directions: every direction must be finite and non-zero")
    dirs = dirs / norms[:, None]
    if max_distance is None:
        a = np.asarray(robot.exit_points)
        max_distance = float(np.linalg.norm(a.max(axis=0) - a.min(axis=0)))
    if not (np.isfinite(max_distance) and max_distance > 0) or not (np.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"max_distance and tolerance: expected positive numbers, got {max_distance}, {tolerance}")
    if int(samples) < 1:
        raise ValueError(f"samples: expected at least 1, got {samples}")
    w = wrench_set(robot.motion_pattern, wrenches)
    settings, load = _core.WorkspaceSettings(), np.zeros(robot.dof)

    def feasible(points: np.ndarray) -> np.ndarray:
        poses = poses_from_positions(robot, points, orientation)
        return evaluate_poses(robot, poses, w, load, settings, threads)["feasible"]

    if not feasible(c[None, :])[0]:
        raise ValueError(f"centre: {c.tolist()} is not in the wrench-feasible workspace")
    R = dirs.shape[0]
    steps = np.linspace(0.0, max_distance, int(samples) + 1)[1:]
    grid = feasible((c[None, None, :] + steps[None, :, None] * dirs[:, None, :]).reshape(-1, k)).reshape(R, -1)
    bad = ~grid
    reached = bad.any(axis=1)
    first = np.where(reached, bad.argmax(axis=1), grid.shape[1])
    lo = np.where(first > 0, steps[np.maximum(first - 1, 0)], 0.0)
    hi = np.where(reached, steps[np.minimum(first, grid.shape[1] - 1)], max_distance)
    lo = np.where(reached, lo, max_distance)
    open_ = reached.copy()
    while np.any(open_ & (hi - lo > tolerance)):
        todo = np.flatnonzero(open_ & (hi - lo > tolerance))
        mid = (lo[todo] + hi[todo]) / 2
        ok = feasible(c[None, :] + mid[:, None] * dirs[todo])
        lo[todo[ok]] = mid[ok]
        hi[todo[~ok]] = mid[~ok]
    distance = np.where(reached, (lo + hi) / 2, max_distance)
    return Boundary(c, dirs, distance, c[None, :] + distance[:, None] * dirs, reached, float(tolerance))
