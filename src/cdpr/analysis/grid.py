"""Grids of platform positions: the pattern's translations over a box."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cdpr.model import patterns
from cdpr.model.robot import Robot
from cdpr._checks import shown

__all__ = ["Grid", "translation_names"]


def translation_names(pattern: str) -> list[str]:
    """The pattern's translation coordinates: ``['x', 'y', 'z']`` (3R3T, 3T) or ``['x', 'z']``.

    Parameters
    ----------
    pattern : str
        The motion pattern: "3R3T", "1R2T", "3T" or "2T".

    Returns
    -------
    list of str
        ``['x', 'y', 'z']`` for 3R3T and 3T, ``['x', 'z']`` for the planar 1R2T and 2T.

    Raises
    ------
    ValueError
        For an unknown pattern.

    Examples
    --------
    >>> from cdpr.analysis import translation_names
    >>> translation_names("1R2T"), translation_names("3T")
    (['x', 'z'], ['x', 'y', 'z'])
    """
    return list(patterns.MotionPattern.named(pattern).translation_names)


@dataclass(frozen=True)
class Grid:
    """A regular grid of positions: ``points[j]`` values from ``lower[j]`` to ``upper[j]`` along
    each translation of the pattern (m), in the order of :func:`translation_names`.

    Parameters
    ----------
    lower, upper : sequence of float
        The box's corners, one value per translation (1 to 3), m; finite, lower <= upper.
    points : sequence of int
        The number of grid values along each translation (>= 1).

    Raises
    ------
    ValueError
        For sizes that differ or are not 1 to 3, non-finite or crossed bounds, or points that
        are not positive integers.

    Examples
    --------
    >>> g = Grid(lower=(0.0, 0.0), upper=(1.0, 2.0), points=(3, 5))
    >>> g.positions.shape
    (15, 2)
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    points: tuple[int, ...]

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.lower, dtype=float), np.asarray(self.upper, dtype=float)
        pts = np.asarray(self.points)
        if not (lo.ndim == hi.ndim == pts.ndim == 1 and lo.size == hi.size == pts.size and 1 <= lo.size <= 3):
            raise ValueError(f"grid: lower, upper and points need one value per translation, got "
                             f"{shown(self.lower)}, {shown(self.upper)}, {shown(self.points)}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))) or np.any(lo > hi):
            raise ValueError(f"grid: lower and upper must be finite with lower <= upper, got {shown(self.lower)}, "
                             f"{shown(self.upper)}")
        if not all(isinstance(p, (int, np.integer)) and not isinstance(p, bool) and p >= 1 for p in self.points):
            raise ValueError(f"grid: points must be positive integers, got {shown(self.points)}")
        object.__setattr__(self, "lower", tuple(map(float, lo)))
        object.__setattr__(self, "upper", tuple(map(float, hi)))
        object.__setattr__(self, "points", tuple(map(int, self.points)))

    @classmethod
    def over_frame(cls, robot: Robot, points: int | Sequence[int], *, inset: float = 0.0) -> "Grid":
        """A grid over the box the exit points span (the frame), shrunk by ``inset`` m per side
        (``inset`` >= 0 and at most half the frame's extent along each of the pattern's
        translations: a ValueError otherwise)."""
        names = list(robot.pattern.translation_names)
        rows = ["xyz".index(n) for n in names]
        a = np.asarray(robot.exit_points)[:, rows]
        extent = a.max(axis=0) - a.min(axis=0)
        if not (np.isfinite(inset) and 0.0 <= inset <= 0.5 * extent.min()):
            narrow = names[int(np.argmin(extent))]
            raise ValueError(f"inset: expected 0 to {0.5 * extent.min():g} m (half the frame's extent along {narrow}, "
                             f"{extent.min():g} m), got {shown(inset)}")
        pts = (points,) * len(names) if isinstance(points, (int, np.integer)) else tuple(points)
        return cls(tuple(a.min(axis=0) + inset), tuple(a.max(axis=0) - inset), pts)

    @classmethod
    def from_spec(cls, spec: Mapping[str, Any], name: str = "grid") -> "Grid":
        """A grid from ``{"lower": [...], "upper": [...], "points": [...] or n}`` (a study file)."""
        if not isinstance(spec, Mapping) or set(spec) != {"lower", "upper", "points"}:
            raise ValueError(f"{name}: expected the keys lower, upper and points, got {shown(spec)}")
        lower = tuple(np.atleast_1d(np.asarray(spec["lower"], dtype=float)))
        pts = spec["points"]
        points = (pts,) * len(lower) if isinstance(pts, (int, np.integer)) else tuple(pts)
        return cls(lower, tuple(np.atleast_1d(np.asarray(spec["upper"], dtype=float))), points)

    @property
    def axes(self) -> list[np.ndarray]:
        """The values along each translation."""
        return [np.linspace(lo, hi, n) for lo, hi, n in zip(self.lower, self.upper, self.points)]

    @property
    def positions(self) -> np.ndarray:
        """(N, k) positions, the last translation varying fastest (C order of ``points``)."""
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)

    @property
    def cell_volume(self) -> float:
        """The volume (area in the plane) each grid point stands for: the product of the spacings
        (a single-point axis counts 1)."""
        return float(np.prod([(hi - lo) / (n - 1) if n > 1 else 1.0
                              for lo, hi, n in zip(self.lower, self.upper, self.points)]))
