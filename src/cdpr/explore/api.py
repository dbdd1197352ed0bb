"""The explorer's JSON API, as plain functions (the server in server.py only routes to them):
what the page shows for a robot, a pose, a wrench, tension limits, a method and nu. Every
number comes from the C++ core through cdpr's own functions (cdpr.solve, cdpr.feasible_set, the
SOTDA displacement map, Robot.cable_paths), in SI units (the page converts for display)."""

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


def _list(a: np.ndarray | None, digits: int | None = 9) -> Any:
    """JSON-ready numbers, rounded to ``digits`` decimals (None: as they are); NaN as null."""
    if a is None:
        return None
    a = np.asarray(a, dtype=float)
    out = (a if digits is None else np.round(a, digits)).astype(object)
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
    >>> answer["status"], len(answer["tensions"]), len(answer["polygon"]["vertices"]), answer["polygon"]["map"]
    ('ok', 8, 6, None)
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
        # SOTDA's dw_e is the wrench, or the core's 1 N along its direction when there is none
        options = {"nu": float(nu)} if method == "sotda" else {}
        sol = tda.solve(pose, wrench, method, **options)
        a = np.asarray(robot.exit_points)
        paths = np.asarray(robot.cable_paths(pose))  # A_i, the arc over the pulley to T_i, B_i
        anchors = paths[:, -1]
        status, message, beyond = self._own_limits(sol.status, sol.message, sol.tensions)
        out = {"status": status, "message": message, "solver_status": sol.status, "method": method, "nu": float(nu),
               "tensions": _list(sol.tensions), "t_min": _list(t_min), "t_max": _list(t_max),
               "robot_t_min": _list(base.t_min), "robot_t_max": _list(base.t_max), "beyond_robot_limits": beyond,
               "outside_frame": self._outside_frame(pose, anchors),
               "lengths": _list(lengths), "exit_points": _list(a), "anchors": _list(anchors),
               "platform": _list(np.vstack([anchors, anchors[:1]])),  # (a closed loop; point masses: P)
               **self._cables(robot, pose, paths), "polygon": None}
        if robot.redundancy == 2:  # the polygon and its points always, the map when asked for
            out["polygon"] = self._polygon(robot, tda, pose, wrench, float(nu), bool(request.get("map", True)))
        out["compute_ms"] = (time.perf_counter() - start) * 1e3
        return out

    @staticmethod
    def _cables(robot: Robot, pose: np.ndarray, paths: np.ndarray) -> dict:
        """The cables' polylines as the page draws them (a point exit's: A_i, B_i; over a pulley:
        A_i, the wrapped arc to T_i, B_i) and, for a robot with pulleys, each pulley's circle and
        a stretch of its swivel axis (None without pulleys)."""
        from cdpr.plots import _cable_polylines, _pulley_outlines

        radius = np.asarray(robot.pulley_radius, dtype=float)
        pulleys = [{"cable": i + 1, "radius": float(radius[i]), "circle": _list(circle), "axis": _list(swivel)}
                   for i, circle, swivel in _pulley_outlines(robot, pose)]
        return {"cable_paths": [_list(line) for line in _cable_polylines(robot, paths)],
                "pulleys": pulleys if robot.has_pulleys else None}

    def _own_limits(self, status: str, message: str, tensions: np.ndarray) -> tuple[str, str, list[dict]]:
        """The answer's status and message against the robot's own limits, and the cables that
        break them: a solution within the page's (wider) limits but outside the robot's is not
        "ok" but "beyond_robot_limits"."""
        t = np.asarray(tensions, dtype=float)
        t_min, t_max = np.asarray(self.robot.t_min, dtype=float), np.asarray(self.robot.t_max, dtype=float)
        slack = 1e-9 * max(1.0, float(np.max(np.abs(t_max))))  # rounding, not a breach
        beyond = [{"cable": i + 1, "tension": float(t[i]), "limit": name, "value": float(limit[i])}
                  for i in range(t.size) for name, limit, over in (("t_min", t_min, t_min - t), ("t_max", t_max, t - t_max))
                  if np.isfinite(t[i]) and over[i] > slack]
        if not beyond or status != "ok":
            return status, message, beyond
        what = "; ".join(f"cable {b['cable']} at {b['tension']:.4g} N is {'above' if b['limit'] == 't_max' else 'below'} "
                         f"its {b['limit']} of {b['value']:g} N" for b in beyond)
        return "beyond_robot_limits", f"within the page's limits, but beyond the robot's own: {what}", beyond

    def _outside_frame(self, pose: np.ndarray, anchors: np.ndarray) -> str | None:
        """Why the platform is outside the frame (the exit points' box), or None when it is inside:
        its reference point P or an attachment point beyond the box along a coordinate."""
        r = self.robot
        a = np.asarray(r.exit_points, dtype=float)
        lo, hi = a.min(axis=0), a.max(axis=0)
        full = np.zeros(6)
        full[patterns.rows(r.motion_pattern)] = pose
        names = [n for n in patterns.coordinate_names(r.motion_pattern) if n in ("x", "y", "z")]
        slack = 1e-9 * max(1.0, float(np.max(hi - lo)))
        for label, point in (("the platform's point P", full[:3]), *((f"attachment point {i + 1}", b)
                                                                        for i, b in enumerate(anchors))):
            for name in names:
                k = "xyz".index(name)
                if not lo[k] - slack <= point[k] <= hi[k] + slack:
                    return (f"outside the frame: {label} is at {name} = {point[k]:.4g} m, the exit points span "
                            f"{lo[k]:.4g} to {hi[k]:.4g} m")
        return None

    @staticmethod
    def _polygon(robot: Robot, tda: TensionDistribution, pose: np.ndarray, wrench: np.ndarray, nu: float,
                 with_map: bool) -> dict | None:
        fs = feasible_set(robot, pose, wrench)
        if fs.status != "ok" or fs.is_empty:
            return {"status": fs.status, "message": fs.message, "vertices": []}
        so = tda.solve(pose, wrench, "sotda", nu=nu)
        result = {"status": "ok", "message": "", "vertices": _list(fs.vertices), "barycenter": _list(so.sotda.point_bary),
                  "so": _list(so.sotda.point_so), "is": _list(so.sotda.point_is),
                  "directional_displacement_so": float(so.sotda.directional_displacement_so),
                  "directional_displacement_bary": float(so.sotda.directional_displacement_bary),
                  "directional_displacement_is": float(so.sotda.directional_displacement_is), "map": None}
        if fs.shape == "polygon" and with_map:
            from cdpr.plots import _fill_outside, displacement_map

            L1, L2, values = displacement_map(robot, pose, wrench, small_wrench=so.sotda.small_wrench, direction=so.sotda.direction,
                                              grid=_MAP_GRID)
            # the nodes just outside the polygon take their inside neighbours' values, so that the
            # page, which clips the map to the polygon, colours it up to its edges
            # (not rounded: on a small robot the map's values differ in their sixth significant digit)
            result["map"] = {"lam1": _list(L1[0]), "lam2": _list(L2[:, 0]), "directional_displacement": _list(values, None),
                             "directional_displacement_filled": _list(_fill_outside(values), None)}
        return result
