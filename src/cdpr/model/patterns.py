"""Motion patterns and the one rule for wrenches, forces and directions.

The pattern facts (names, degrees of freedom, which rows of a 6-D screw or wrench a pattern keeps,
its default lateral axis) come from the C++ core (``cdpr._core.PATTERNS``, model/motion_pattern.hpp).

**Wrenches.** Everywhere (``solve``, ``feasible_set``, ``simulate``, ``settle``, the CLI's
``--wrench``), a wrench is given either

- in the pattern's coordinates, n values: 3R3T ``[fx, fy, fz, mx, my, mz]``, 1R2T
  ``[fx, fz, my]``, 3T ``[fx, fy, fz]``, 2T ``[fx, fz]``; or
- as a full 6-D wrench ``[fx, fy, fz, mx, my, mz]`` at P in F_b, whose components the pattern
  cannot take (1R2T: fy, mx, mz; 3T: every moment; 2T: fy and every moment) must be zero.

A force (the CLI's ``--force``, a water jet's axis) is 3 values in F_b with the same check on
its components, and a direction (SOTDA's ``direction``) must have a component the pattern moves
along. Anything else is a ``ValueError`` that names the argument and the component.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
__all__ = ["PATTERNS", "MotionPattern", "dof", "rows", "is_planar", "is_point_mass", "default_direction", "coordinate_names", "wrench_names", "pattern_wrench",
           "base_wrench", "pattern_force"]

PATTERNS: tuple[str, ...] = tuple(_core.PATTERNS)
_SCREW = ("x", "y", "z", "rx", "ry", "rz")
_WRENCH = ("fx", "fy", "fz", "mx", "my", "mz")
_POSE = ("x", "y", "z", "phi", "theta", "psi")
_WHAT = {"3R3T": "moves and turns freely", "1R2T": "moves in the x-z plane and turns about y",
         "3T": "is a point mass (no moments)", "2T": "is a point mass in the x-z plane"}


def _info(pattern: str) -> dict:
    if pattern not in _core.PATTERNS:
        raise ValueError(f"motion_pattern: expected one of {', '.join(PATTERNS)}, got {pattern!r}")
    return _core.PATTERNS[pattern]


def dof(pattern: str) -> int:
    """Number of degrees of freedom n of a pattern.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).

    Returns
    -------
    int
        n: 6, 3, 3 or 2.

    Raises
    ------
    ValueError
        For an unknown pattern.

    Examples
    --------
    >>> from cdpr.model.patterns import dof
    >>> dof("3R3T"), dof("1R2T")
    (6, 3)
    """
    return int(_info(pattern)["dof"])


def rows(pattern: str) -> list[int]:
    """The rows of a 6-D screw [dp; dphi] or wrench [f; m] that are the pattern's coordinates.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).

    Returns
    -------
    list of int
        The n row indices (0 to 5), increasing.

    Raises
    ------
    ValueError
        For an unknown pattern.

    Examples
    --------
    >>> from cdpr.model.patterns import rows
    >>> rows("1R2T")
    [0, 2, 4]
    """
    return list(_info(pattern)["rows"])


def is_planar(pattern: str) -> bool:
    """Whether the pattern moves in the x-z plane (it has no y translation): 1R2T and 2T.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        For an unknown pattern.

    Examples
    --------
    >>> from cdpr.model.patterns import is_planar
    >>> is_planar("1R2T"), is_planar("3T")
    (True, False)
    """
    return 1 not in rows(pattern)


def is_point_mass(pattern: str) -> bool:
    """Whether the pattern has no rotation (every cable anchored at P): 3T and 2T.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        For an unknown pattern.

    Examples
    --------
    >>> from cdpr.model.patterns import is_point_mass
    >>> is_point_mass("3T"), is_point_mass("1R2T")
    (True, False)
    """
    return max(rows(pattern)) < 3


def default_direction(pattern: str) -> np.ndarray:
    """The pattern's default lateral axis in F_b: y_b for 3R3T and 3T, x_b for 1R2T and 2T.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).

    Returns
    -------
    ndarray, shape (3,)
        The unit axis in F_b (a new array).

    Raises
    ------
    ValueError
        For an unknown pattern.

    Examples
    --------
    >>> from cdpr.model.patterns import default_direction
    >>> default_direction("3R3T").tolist(), default_direction("2T").tolist()
    ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
    """
    return np.array(_info(pattern)["default_direction"], dtype=float)


def coordinate_names(pattern: str) -> list[str]:
    """Names of the pose coordinates, e.g. ``['x', 'z', 'theta']`` for 1R2T (the pattern's rows
    of [x, y, z, phi, theta, psi]: the 1R2T rotation is about y, theta).

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).

    Returns
    -------
    list of str
        The n names, in the order of the pattern's pose.

    Raises
    ------
    ValueError
        For an unknown pattern.

    Examples
    --------
    >>> from cdpr.model.patterns import coordinate_names
    >>> coordinate_names("1R2T")
    ['x', 'z', 'theta']
    """
    return [_POSE[r] for r in rows(pattern)]


def wrench_names(pattern: str) -> list[str]:
    """Names of the wrench coordinates, e.g. ``['fx', 'fz', 'my']`` for 1R2T.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).

    Returns
    -------
    list of str
        The n names, in the order of the pattern's wrench.

    Raises
    ------
    ValueError
        For an unknown pattern.

    Examples
    --------
    >>> from cdpr.model.patterns import wrench_names
    >>> wrench_names("3T")
    ['fx', 'fy', 'fz']
    """
    return [_WRENCH[r] for r in rows(pattern)]


def base_wrench(pattern: str, wrench: ArrayLike, name: str = "wrench") -> np.ndarray:
    """The 6-D wrench [fx, fy, fz, mx, my, mz] (F_b, at P) of ``wrench`` given by the rule above.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).
    wrench : array_like
        n values in the pattern's coordinates, or 6 values [fx, fy, fz, mx, my, mz] (N, N m).
    name : str, default "wrench"
        The argument's name, for the error messages.

    Returns
    -------
    ndarray, shape (6,)
        The wrench in F_b at P, zero in the components the pattern cannot take (a new array).

    Raises
    ------
    ValueError
        For an unknown pattern, a wrench that is not a 1-D list of finite numbers, a count
        other than n or 6, or a component the pattern cannot take.

    Examples
    --------
    >>> from cdpr.model.patterns import base_wrench
    >>> base_wrench("1R2T", [1.0, 2.0, 0.5]).tolist()
    [1.0, 0.0, 2.0, 0.0, 0.5, 0.0]
    """
    n, keep = dof(pattern), rows(pattern)
    a = vector(wrench, name)
    names = wrench_names(pattern)
    if a.size == n:
        out = np.zeros(6)
        out[keep] = a
        return out
    if a.size != 6:
        also = "" if n == 6 else " or a 6-D wrench [fx, fy, fz, mx, my, mz]"
        raise ValueError(f"{name}: a {pattern} robot takes {n} values [{', '.join(names)}]{also}, got {a.size}")
    off = [r for r in range(6) if r not in keep and a[r] != 0.0]
    if off:
        comp = ", ".join(f"{_WRENCH[r]} = {a[r]:g}" for r in off)
        raise ValueError(f"{name}: {comp} cannot act on a {pattern} robot (it {_WHAT[pattern]}): give "
                         f"[{', '.join(names)}], or set {', '.join(_WRENCH[r] for r in range(6) if r not in keep)} to 0")
    return a.copy()


def pattern_wrench(pattern: str, wrench: ArrayLike, name: str = "wrench") -> np.ndarray:
    """The wrench in the pattern's coordinates (n values) of ``wrench`` given by the rule above.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).
    wrench : array_like
        n values in the pattern's coordinates, or 6 values [fx, fy, fz, mx, my, mz] (N, N m).
    name : str, default "wrench"
        The argument's name, for the error messages.

    Returns
    -------
    ndarray, shape (n,)
        The wrench's rows :func:`rows` of the pattern.

    Raises
    ------
    ValueError
        As :func:`base_wrench`: an unknown pattern, a wrench that is not a 1-D list of finite
        numbers, a count other than n or 6, or a component the pattern cannot take.

    Examples
    --------
    >>> from cdpr.model.patterns import pattern_wrench
    >>> pattern_wrench("1R2T", [1, 0, 2, 0, 0.5, 0]).tolist()
    [1.0, 2.0, 0.5]
    """
    return base_wrench(pattern, wrench, name)[rows(pattern)]


def pattern_force(pattern: str, force: ArrayLike, name: str = "force") -> np.ndarray:
    """A force [fx, fy, fz] in F_b, checked against the pattern's translations (1R2T and 2T: fy = 0).

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T" (:data:`PATTERNS`).
    force : array_like, shape (3,)
        [fx, fy, fz] in F_b, N.
    name : str, default "force"
        The argument's name, for the error messages.

    Returns
    -------
    ndarray, shape (3,)
        The force as floats.

    Raises
    ------
    ValueError
        For an unknown pattern, a force that is not a 1-D list of finite numbers, a count other
        than 3, or a component the pattern cannot take (fy for 1R2T and 2T).

    Examples
    --------
    >>> from cdpr.model.patterns import pattern_force
    >>> pattern_force("2T", [1, 0, 2]).tolist()
    [1.0, 0.0, 2.0]
    >>> pattern_force("2T", [1, 1, 2])
    Traceback (most recent call last):
    ...
    ValueError: force: fy = 1 cannot act on a 2T robot (it is a point mass in the x-z plane): give [fx, fz], or set fy, mx, my, mz to 0
    """
    f = vector(force, name)
    if f.size != 3:
        raise ValueError(f"{name}: expected 3 values [fx, fy, fz] in F_b, got {f.size}")
    base_wrench(pattern, np.r_[f, 0.0, 0.0, 0.0], name)
    return f


@dataclass(frozen=True)
class MotionPattern:
    """A motion pattern's facts in one object (what ``Robot.pattern`` gives): read once from the
    core, not looked up again by name at every use. The functions of this module give the same
    facts by name. Built by :meth:`named` (the fields are the core's, for a pattern's name).

    Parameters
    ----------
    name : str
        "3R3T", "1R2T", "3T" or "2T".
    dof : int
        n, the number of pose coordinates.
    rows : tuple of int
        The rows of a 6-D screw or wrench that are the pattern's coordinates (:func:`rows`).
    planar, point_mass : bool
        The platform moves in the x-z plane; it does not turn.
    coordinate_names, wrench_names : tuple of str
        The pose's and the wrench's coordinates ("x", ..., "psi"; "fx", ..., "mz").
    translation_rows : tuple of int
        The indices, among the n coordinates, of the translations.
    translation_names : tuple of str
        Their names: ("x", "y", "z"), or ("x", "z") for the planar patterns.

    Examples
    --------
    >>> from cdpr.model.patterns import MotionPattern
    >>> p = MotionPattern.named("1R2T")
    >>> p.dof, p.rows, p.coordinate_names, p.translation_rows, p.translation_names
    (3, (0, 2, 4), ('x', 'z', 'theta'), (0, 1), ('x', 'z'))
    >>> p.pattern_wrench([1, 0, 2, 0, 0.5, 0]).tolist()
    [1.0, 2.0, 0.5]
    """

    name: str
    dof: int
    rows: tuple[int, ...]
    planar: bool
    point_mass: bool
    coordinate_names: tuple[str, ...]
    wrench_names: tuple[str, ...]
    translation_rows: tuple[int, ...]
    translation_names: tuple[str, ...]

    @staticmethod
    @lru_cache(maxsize=None)
    def named(pattern: str) -> "MotionPattern":
        """The pattern called ``pattern`` (a ValueError naming the choices for another name)."""
        keep, names = tuple(rows(pattern)), tuple(coordinate_names(pattern))
        trans = tuple(i for i, r in enumerate(keep) if r < 3)
        return MotionPattern(pattern, dof(pattern), keep, is_planar(pattern), is_point_mass(pattern), names,
                             tuple(wrench_names(pattern)), trans, tuple(names[i] for i in trans))

    @property
    def default_direction(self) -> np.ndarray:
        """The default lateral axis d, (3,) in F_b (a new array: :func:`default_direction`)."""
        return default_direction(self.name)

    def base_wrench(self, wrench: ArrayLike, name: str = "wrench") -> np.ndarray:
        """As :func:`base_wrench` for this pattern."""
        return base_wrench(self.name, wrench, name)

    def pattern_wrench(self, wrench: ArrayLike, name: str = "wrench") -> np.ndarray:
        """As :func:`pattern_wrench` for this pattern."""
        return pattern_wrench(self.name, wrench, name)

    def pattern_force(self, force: ArrayLike, name: str = "force") -> np.ndarray:
        """As :func:`pattern_force` for this pattern."""
        return pattern_force(self.name, force, name)

    def __str__(self) -> str:
        return self.name
