"""Tension distribution from Python: every TDA method of the C++ core (the feasible set is
:mod:`cdpr.tension.feasible`).

``solve(robot, pose, wrench, method="sotda", **options)`` is the one-call form;
``TensionDistribution(robot)`` keeps the solver's buffers between calls and solves along a path
without a Python loop (``solve_path``). ``wrench`` is the external wrench w_e; gravity is added
from the robot file, and the problem solved is W t = f, f = -(w_e + w_g), t_min <= t <= t_max.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr.model.patterns import pattern_wrench
from cdpr.model.robot import Robot, checked_robot
from cdpr._checks import shown, vector
from cdpr.tension.feasible import FeasibleSet, feasible_polygon, feasible_set
from cdpr.tension.results import PathSolution, SotdaCandidates, SotdaDetails, TdaSolution

__all__ = ["METHODS", "SOTDA_MODES", "STATUSES", "FEASIBILITY_TOLERANCE", "TdaSolution", "SotdaDetails",
           "SotdaCandidates", "PathSolution", "FeasibleSet", "TensionDistribution", "solve", "tda_settings", "feasible_set", "feasible_polygon", "method_options"]

# The method table of the C++ core (tda/tension_distribution.hpp): names, and each method's options.
METHODS: tuple[str, ...] = tuple(_core.METHODS)
SOTDA_MODES: tuple[str, ...] = tuple(_core.SOTDA_MODES)
STATUSES: tuple[str, ...] = tuple(_core.STATUSES)  # by status code (solve_path returns codes)
# Tensions beyond no limit by more than this times max(1 N, |t_min|, |t_max|) are feasible (tda/tda.hpp).
FEASIBILITY_TOLERANCE: float = float(_core.FEASIBILITY_TOLERANCE)
_INT_MAX = 2**31 - 1  # integer options are C++ ints


def method_options(method: str) -> tuple[str, ...]:
    """The options ``method`` takes (the fields of its C++ settings struct), e.g. ``('p',
    'max_iterations', 'tolerance')`` for "gradient".

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.

    Returns
    -------
    tuple of str
        The option names, as :func:`solve` takes them (empty for a method without options).

    Raises
    ------
    ValueError
        For an unknown method.

    Examples
    --------
    >>> import cdpr
    >>> cdpr.method_options("gradient")
    ('p', 'max_iterations', 'tolerance')
    >>> "nu" in cdpr.method_options("sotda")
    True
    """
    if method not in METHODS:
        raise ValueError(f"method: unknown method {method!r} (expected one of {', '.join(METHODS)})")
    return tuple(_core.METHOD_OPTIONS[method][1])


_METHOD_INDEX = {name: k for k, name in enumerate(_core.METHODS)}  # (METHODS is in the core's enum order)


_FLOAT64 = np.dtype(np.float64)  # numpy's built-in dtypes are singletons: compared by identity


def _plain(value: Any, n: int) -> bool:
    """A float64 numpy vector of n entries: what the core takes without conversion."""
    return type(value) is np.ndarray and value.dtype is _FLOAT64 and value.shape == (n,)


class TensionDistribution:
    """A tension distribution solver for one robot, its buffers allocated once.

    Parameters
    ----------
    robot : Robot
    sotda_capacity : int, default 2601
        The most SOTDA candidates the buffers hold: SOTDA's "grid" and "optimal" modes need
        grid^2 <= sotda_capacity (2601 = 51^2), else the solve raises ValueError.

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> tda = cdpr.TensionDistribution(robot)
    >>> sol = tda.solve(robot.home_pose, [0, 50, 0, 0, 0, 0], method="sotda", nu=1.0)
    >>> sol.status, np.round(sol.tensions[[3, 4]], 6)
    ('ok', array([200., 200.]))
    """

    def __init__(self, robot: Robot, *, sotda_capacity: int = 2601):
        robot = checked_robot(robot)
        self.robot = robot
        self._tda = _core.TensionDistribution(robot.core, int(sotda_capacity))
        self._n, self._m = robot.dof, robot.n_cables  # read on every solve
        self._plain_settings: dict[str, Any] = {}      # settings without options, per method

    def _settings(self, method: str, options: dict[str, Any]) -> Any:
        """The C++ settings of ``method`` with ``options`` set (names and shapes checked here,
        ranges by the core at the solve)."""
        allowed = method_options(method)
        group = _core.METHOD_OPTIONS[method][0]
        unknown = sorted(set(options) - set(allowed))
        if unknown:
            raise ValueError(f"{method}: unknown option(s) {', '.join(map(repr, unknown))} "
                             f"(allowed: {', '.join(allowed) or 'none'})")
        settings = _core.TdaSettings()
        if not group:
            return settings
        sub = getattr(settings, group)
        for key, value in options.items():
            if value is None:
                continue  # the default
            if key == "direction":
                value = vector(value, "direction", 3)
                if not np.abs(value).max() > 0:
                    raise ValueError("direction: must be a non-zero vector (omit it for the default: dw_e's force)")
            elif key == "small_wrench":
                value = pattern_wrench(self.robot.motion_pattern, value, "small_wrench")
            elif key == "t_ref":
                value = vector(value, key, self.robot.n_cables)
            elif key == "mode":
                if value not in SOTDA_MODES:
                    raise ValueError(f"mode: unknown SOTDA mode {shown(value)} (expected one of {', '.join(SOTDA_MODES)})")
            elif key in ("grid", "max_iterations"):  # a C++ int
                if (isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating))
                        or not float(value).is_integer() or not 1 <= value <= _INT_MAX):
                    raise ValueError(f"{key}: expected an integer from 1 to {_INT_MAX}, got {shown(value)}")
                value = int(value)
            elif key == "use_improved_closed_form":
                if not isinstance(value, (bool, np.bool_)):
                    raise ValueError(f"{key}: expected True or False, got {shown(value)}")
                value = bool(value)
            else:
                try:
                    value = float(value)
                except (TypeError, ValueError):
                    raise ValueError(f"{key}: expected a number, got {shown(value)}") from None
            setattr(sub, key, value)
        setattr(settings, group, sub)
        return settings

    def _refused(self, method: str, message: str, unchecked: tuple | None) -> ValueError:
        """The error for an input the core refused: the argument checks' own (which name it) for
        inputs passed unchecked, else the core's message."""
        if unchecked is not None:
            vector(unchecked[0], "pose", self.robot.dof)
            pattern_wrench(self.robot.motion_pattern, unchecked[1])
        return ValueError(f"{method}: {message}")

    def _cached_settings(self, method: str, options: dict[str, Any]) -> Any:
        """_settings for solve(), kept for options of plain values (the same call in a loop
        builds them once); the core only reads them."""
        if not options:
            settings = self._plain_settings.get(method)
            if settings is None:
                settings = self._plain_settings[method] = self._settings(method, {})
            return settings
        try:
            key = (method, *sorted(options.items()))
            hash(key)
        except TypeError:  # an array option: built each time
            return self._settings(method, options)
        cache = self.__dict__.setdefault("_settings_cache", {})
        settings = cache.get(key)
        if settings is None:
            settings = self._settings(method, options)
            if len(cache) >= 32:
                cache.clear()
            cache[key] = settings
        return settings

    def checked_settings(self, method: str, options: dict[str, Any]) -> Any:
        """The C++ settings of ``method`` with ``options``, every value checked now (the core
        checks ranges when it solves: one solve at the home pose lets it), for a caller that
        solves later (the simulator's controller).

        Parameters
        ----------
        method : str
            One of :data:`METHODS`.
        options : dict
            The method's options by name, as :meth:`solve` takes them (None: the default).

        Returns
        -------
        cdpr._core.TdaSettings
            The core's settings, to pass to the core's solver.

        Raises
        ------
        ValueError
            For an unknown method or option or a value out of range, named.

        Examples
        --------
        >>> import cdpr
        >>> robot = cdpr.load_robot("rowc")
        >>> tda = cdpr.TensionDistribution(robot)
        >>> tda.checked_settings("sotda", {"nu": 0.5}).sotda.nu
        0.5
        >>> tda.checked_settings("sotda", {"nu": 2.0})
        Traceback (most recent call last):
        ...
        ValueError: sotda: invalid input: nu must be in [0, 1]
        """
        settings = self._settings(method, options)
        # The inputs are checked before the core sees them, so an invalid_input from it is an
        # option out of range (or a method this robot cannot use): an error, named by the core.
        answer = self._tda.solve(_METHOD_INDEX[method], np.array(self.robot.home_pose, dtype=float),
                                 np.zeros(self.robot.dof), settings).result
        if answer.status == "invalid_input":
            raise ValueError(f"{method}: {answer.message}")
        return settings

    def solve(self, pose: ArrayLike, wrench: ArrayLike, method: str = "sotda", **options: Any) -> TdaSolution:
        """Cable tensions that hold the platform at ``pose`` under the external wrench ``wrench``.

        Parameters
        ----------
        pose : array_like, shape (n,)
        wrench : array_like, shape (n,) or (6,)
            External wrench w_e: n values in the pattern's coordinates, or 6 in F_b with zeros
            where the pattern cannot take them (:mod:`cdpr.patterns`). Gravity is added from the
            robot.
        method : str
            One of ``METHODS``.
        **options
            SOTDA: ``nu`` (in [0, 1], default 0), ``direction`` (3-vector in F_b; default: the
            direction of dw_e's force, and where dw_e has no force the pattern's axis, y_b for
            3R3T and 3T, x_b for 1R2T and 2T), ``small_wrench`` (dw_e, the small change of the
            external wrench the displacement is for; default ``wrench``, and where that is zero
            1 N along ``direction``: the solution's ``small_wrench_assumed`` says so), ``mode`` ("vertices"
            default, "all_vertices", "grid", "optimal"), ``grid`` (points per axis, default 50),
            ``optimal_tolerance``.
            qp / lp / optimally_safe: ``max_iterations``, ``tolerance``. dykstra:
            ``max_iterations``, ``tolerance``, ``feasibility_tolerance``, ``t_ref`` (default 0).
            gradient: ``p`` (default 4), ``max_iterations``, ``tolerance``. puncture:
            ``use_improved_closed_form``.

        Returns
        -------
        TdaSolution

        Raises
        ------
        ValueError
            For an unknown method or option, an option out of range, or arrays of the wrong shape
            or with NaN (the message names it).

        Examples
        --------
        >>> import cdpr
        >>> robot = cdpr.load_robot("rowc")
        >>> tda = cdpr.TensionDistribution(robot)
        >>> sol = tda.solve(robot.home_pose, [0, 50, 0, 0, 0, 0])
        >>> sol.method, sol.status, sol.tensions.shape
        ('sotda', 'ok', (8,))
        >>> bool(sol.sotda.directional_displacement_so <= sol.sotda.directional_displacement_is)
        True
        """
        settings = self._cached_settings(method, options)
        n = self._n
        checked = not (_plain(pose, n) and _plain(wrench, n))
        if checked:  # float arrays of the right size go to the core as they are: it checks that
            pose = vector(pose, "pose", n)  # they are finite, and if it refuses them, the checks
            wrench = pattern_wrench(self.robot.motion_pattern, wrench)  # below say why, as always

        solution = TdaSolution(self._tda.solve(_METHOD_INDEX[method], pose, wrench, settings), method)
        if solution.status == "invalid_input":
            raise self._refused(method, solution.message, None if checked else (pose, wrench))
        return solution

    def solve_path(self, poses: ArrayLike, wrenches: ArrayLike, method: str = "sotda", **options: Any) -> PathSolution:
        """One method at every pose of a path (looped in C++).

        Parameters
        ----------
        poses : array_like, shape (N, n)
        wrenches : array_like, shape (N, n) or (n,), or (N, 6) or (6,)
            The external wrench at each pose (one wrench is used for every pose), by the rule of
            :mod:`cdpr.patterns`.

        method : str
            One of ``METHODS``.
        **options
            The method's options, as :meth:`solve` takes them.

        Returns
        -------
        PathSolution
            ``tensions`` (N, m), ``status`` and ``message`` (arrays of N strings), ``residual``
            (N,), ``bound_violation`` (N,), ``iterations`` (N,) and, for SOTDA,
            ``directional_displacement`` (N,): d^T dp at t_IS.

        Raises
        ------
        ValueError
            For an unknown method or option, an option out of range, poses or wrenches of the
            wrong shape or with a non-finite value.

        Examples
        --------
        >>> import numpy as np, cdpr
        >>> robot = cdpr.load_robot("rowc")
        >>> tda = cdpr.TensionDistribution(robot)
        >>> poses = np.array([robot.home_pose, robot.home_pose + [0.1, 0, 0, 0, 0, 0]])
        >>> out = tda.solve_path(poses, [0, 50, 0, 0, 0, 0])
        >>> out.status.tolist(), out.tensions.shape, out.directional_displacement.shape
        (['ok', 'ok'], (2, 8), (2,))
        """
        settings = self._settings(method, options)
        q = np.ascontiguousarray(np.asarray(poses, dtype=float))
        if q.ndim != 2 or q.shape[1] != self.robot.dof:
            raise ValueError(f"poses: expected an (N, {self.robot.dof}) array, got shape {q.shape}")
        w = np.asarray(wrenches, dtype=float)
        if w.ndim == 1:
            w = np.broadcast_to(pattern_wrench(self.robot.motion_pattern, w, "wrenches"), q.shape)
        elif w.ndim == 2 and w.shape[0] == q.shape[0] and w.shape[1] in (self.robot.dof, 6):
            w = np.array([pattern_wrench(self.robot.motion_pattern, row, f"wrenches[{k}]") for k, row in enumerate(w)]) \
                if w.shape[1] != self.robot.dof else w
        else:
            raise ValueError(f"wrenches: expected shape ({q.shape[0]}, {self.robot.dof}) or ({self.robot.dof},), "
                             f"got {np.shape(wrenches)}")
        out = PathSolution(self._tda.solve_path(method, q, np.ascontiguousarray(w), settings), method)
        invalid = np.flatnonzero(out.status == "invalid_input")
        if invalid.size:
            raise ValueError(f"{method}: {out.message[invalid[0]]} (pose {invalid[0]})")
        return out


def solve(robot: Robot, pose: ArrayLike, wrench: ArrayLike, method: str = "sotda", **options: Any) -> TdaSolution:
    """Cable tensions at ``pose`` under the external wrench ``wrench`` by ``method``.

    The one-call form of :meth:`TensionDistribution.solve` (which see for the options). The
    solvers of the last few robots are kept between calls (one per thread), so a loop of
    ``solve`` calls does not rebuild one each time.

    Parameters
    ----------
    robot : Robot
    pose : array_like, shape (n,)
        The pose in the pattern's coordinates (m, rad).
    wrench : array_like, shape (n,) or (6,)
        External wrench w_e: n values in the pattern's coordinates, or 6 in F_b
        (:mod:`cdpr.patterns`). Gravity is added from the robot.
    method : str, default "sotda"
        One of ``METHODS``.
    **options
        The method's options (:meth:`TensionDistribution.solve`, :func:`method_options`).

    Returns
    -------
    TdaSolution

    Raises
    ------
    ValueError
        For an unknown method or option, an option out of range, or arrays of the wrong shape
        or with NaN (the message names it).

    Examples
    --------
    >>> import numpy as np, cdpr
    >>> robot = cdpr.load_robot("rowc")
    >>> sol = cdpr.solve(robot, robot.home_pose, [0, 50, 0, 0, 0, 0], method="qp")
    >>> sol.status, bool(sol.residual < 1e-9)
    ('ok', True)
    """
    return _solver(robot).solve(pose, wrench, method, **options)


_SOLVERS = threading.local()  # per thread (a solver is not shared by threads): robot -> its TensionDistribution
_SOLVERS_KEPT = 8  # the robots most recently solved for keep their solvers (and stay alive)


def _solver(robot: Robot) -> "TensionDistribution":
    """``robot``'s solver in this thread, built on first use and kept for the last few robots."""
    robot = checked_robot(robot)
    cache = getattr(_SOLVERS, "by_robot", None)
    if cache is None:
        cache = _SOLVERS.by_robot = OrderedDict()
    solver = cache.get(robot)
    if solver is None:
        solver = cache[robot] = TensionDistribution(robot)
        if len(cache) > _SOLVERS_KEPT:
            cache.popitem(last=False)
    else:
        cache.move_to_end(robot)
    return solver


def tda_settings(robot: Robot, method: str, **options: Any) -> Any:
    """The C++ core's ``TdaSettings`` for ``method`` with ``options``, every value checked now
    (:meth:`TensionDistribution.checked_settings`), for a caller that solves later: the
    simulator's controller.

    Raises
    ------
    ValueError
        For an unknown method or option, or a value out of range, named.
    """
    return TensionDistribution(robot).checked_settings(method, options)
