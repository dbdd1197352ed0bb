"""The explorer's JSON API, as plain functions (the server in server.py only routes to them):
what the page shows for a robot, a pose, a wrench, tension limits, a method and nu. Every
number comes from the C++ core through cdpr's own functions (cdpr.solve, cdpr.feasible_set, the
SOTDA displacement map)."""

from __future__ import annotations

import time
import warnings
from typing import Any

import numpy as np

from cdpr.model import patterns
from cdpr.model.robot import Robot, RobotWarning
from cdpr.tension.feasible import feasible_set
from cdpr.tension.solve import METHODS, TensionDistribution

__all__ = ["ApiError", "Explorer"]

_MAP_GRID = 36  # nodes per axis of the d^T dp map on the page
_KEYS = {"pose", "wrench", "method", "nu", "t_min", "t_max", "map"}


class ApiError(ValueError):
    """A request the API cannot answer; the message names the field (HTTP 400)."""


def _numbers(value: Any, size: int, name: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ApiError(f"{name}: expected {size} numbers, got {value!r:.80}") from None
    if a.shape == () and size >= 1:
        a = np.full(size, float(a))
    if a.shape != (size,):
        raise ApiError(f"{name}: expected {size} numbers, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ApiError(f"{name}: every value must be finite")
    return a


def _list(a: np.ndarray | None, digits: int = 9) -> Any:
    """JSON-ready numbers: NaN as null."""
    if a is None:
        return None
    a = np.asarray(a, dtype=float)
    out = np.round(a, digits).astype(object)
    out[~np.isfinite(a)] = None
    return out.tolist()


class Explorer:
    """The state behind one explorer page: a robot, and the robots with changed tension limits
    that the page asked for (the last few kept).

    Parameters
    ----------
    robot : Robot
        The robot the page shows.

    Examples
    --------
    >>> import cdpr
    >>> from cdpr.explore import Explorer
    >>> explorer = Explorer(cdpr.load_robot("rowc"))
    >>> explorer.info()["coordinates"]
    ['x', 'y', 'z', 'phi', 'theta', 'psi']
    >>> answer = explorer.solve({"wrench": [0, 12.5, 0, 0, 0, 0], "map": False})
    >>> answer["status"], len(answer["tensions"]), answer["polygon"]
    ('ok', 8, None)
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self._limited: dict[tuple, tuple[Robot, TensionDistribution]] = {}

    def info(self) -> dict:
        """GET /api/robot: the robot and the ranges of the page's controls."""
        r = self.robot
        names = patterns.coordinate_names(r.motion_pattern)
        a = np.asarray(r.exit_points)
        lo, hi = a.min(axis=0), a.max(axis=0)
        ranges = []
        for name, home in zip(names, r.home_pose):
            if name in ("x", "y", "z"):
                k = "xyz".index(name)
                ranges.append([float(lo[k]), float(hi[k])])
            else:
                ranges.append([float(home) - 0.5, float(home) + 0.5])
        return {"name": r.name, "motion_pattern": r.motion_pattern, "n_cables": r.n_cables, "dof": r.dof,
                "redundancy": r.redundancy, "coordinates": names, "coordinate_ranges": ranges,
                "wrench_names": patterns.wrench_names(r.motion_pattern), "home_pose": _list(r.home_pose),
                "t_min": _list(r.t_min), "t_max": _list(r.t_max), "methods": list(METHODS),
                "exit_points": _list(a), "frame": {"lower": _list(lo), "upper": _list(hi)}}

    def _robot(self, t_min: np.ndarray, t_max: np.ndarray) -> tuple[Robot, TensionDistribution]:
        key = (tuple(t_min), tuple(t_max))
        if key not in self._limited:
            if np.any(t_min > t_max):
                raise ApiError("t_min / t_max: t_min exceeds t_max for a cable")
            if np.any(t_min < 0):
                raise ApiError("t_min: tensions cannot be negative")
            with warnings.catch_warnings():  # limits the page is trying out: its status says what happens
                warnings.simplefilter("ignore", RobotWarning)
                robot = self.robot.replace(t_min=t_min, t_max=t_max)
            if len(self._limited) >= 8:
                self._limited.pop(next(iter(self._limited)))
            self._limited[key] = (robot, TensionDistribution(robot))
        return self._limited[key]

    def solve(self, request: dict) -> dict:
        """POST /api/solve: tensions, geometry and (redundancy 2) the polygon with its map.

        Raises
        ------
        ApiError
            For an unknown key or method, numbers of the wrong size or not finite, limits that
            contradict each other, or nu outside [0, 1].
        """
        start = time.perf_counter()
        if not isinstance(request, dict):
            raise ApiError("request: expected a JSON object")
        unknown = sorted(set(request) - _KEYS)
        if unknown:
            raise ApiError(f"request: unknown key(s) {', '.join(unknown)} (allowed: {', '.join(sorted(_KEYS))})")
        base = self.robot
        n, m = base.dof, base.n_cables
        pose = _numbers(request.get("pose", base.home_pose), n, "pose")
        wrench = _numbers(request.get("wrench", np.zeros(n)), n, "wrench")
        t_min = _numbers(request.get("t_min", base.t_min), m, "t_min")
        t_max = _numbers(request.get("t_max", base.t_max), m, "t_max")
        method = request.get("method", "sotda")
        if method not in METHODS:
            raise ApiError(f"method: unknown {method!r:.40} (expected one of {', '.join(METHODS)})")
        nu = request.get("nu", 0.0)
        if isinstance(nu, bool) or not isinstance(nu, (int, float)) or not 0.0 <= nu <= 1.0:
            raise ApiError(f"nu: expected a number in [0, 1], got {nu!r:.40}")
        robot, tda = self._robot(t_min, t_max)
        try:
            lengths = robot.cable_lengths(pose)
        except ValueError as e:
            raise ApiError(f"pose: {e}") from None
        # SOTDA's dw_e: the wrench, or 1 N along the pattern's lateral axis when there is none
        small = wrench if np.any(wrench != 0) else patterns.pattern_wrench(
            robot.motion_pattern, np.r_[patterns.default_direction(robot.motion_pattern), 0, 0, 0])
        options = {"nu": float(nu), "small_wrench": small} if method == "sotda" else {}
        sol = tda.solve(pose, wrench, method, **options)
        a = np.asarray(robot.exit_points)
        anchors = a - np.asarray(robot.cable_vectors(pose))
        out = {"status": sol.status, "message": sol.message, "method": method, "nu": float(nu),
               "tensions": _list(sol.tensions), "t_min": _list(t_min), "t_max": _list(t_max),
               "lengths": _list(lengths), "exit_points": _list(a), "anchors": _list(anchors),
               "platform": _list(np.vstack([anchors, anchors[:1]])), "polygon": None}  # (a closed loop; point masses: P)
        if robot.redundancy == 2 and request.get("map", True):
            out["polygon"] = self._polygon(robot, tda, pose, wrench, small, float(nu))
        out["compute_ms"] = (time.perf_counter() - start) * 1e3
        return out

    @staticmethod
    def _polygon(robot: Robot, tda: TensionDistribution, pose: np.ndarray, wrench: np.ndarray, small: np.ndarray,
                 nu: float) -> dict | None:
        fs = feasible_set(robot, pose, wrench)
        if fs.status != "ok" or fs.is_empty:
            return {"status": fs.status, "message": fs.message, "vertices": []}
        so = tda.solve(pose, wrench, "sotda", nu=nu, small_wrench=small)
        result = {"status": "ok", "message": "", "vertices": _list(fs.vertices), "barycenter": _list(so.point_bary),
                  "so": _list(so.point_so), "is": _list(so.point_is),
                  "dpd_so_mm": so.directional_displacement_so * 1e3, "dpd_bary_mm": so.directional_displacement_bary * 1e3,
                  "dpd_is_mm": so.directional_displacement * 1e3, "map": None}
        if fs.shape == "polygon":
            from cdpr.plots import displacement_map

            L1, L2, values = displacement_map(robot, pose, wrench, small_wrench=small, direction=so.direction,
                                              grid=_MAP_GRID)
            result["map"] = {"lam1": _list(L1[0]), "lam2": _list(L2[:, 0]), "values_mm": _list(values * 1e3, 6)}
        return result
