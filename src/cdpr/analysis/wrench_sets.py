"""Sets of external wrenches for the wrench-feasible workspace.

A pose is wrench-feasible for a set when every wrench of it can be balanced within the tension
limits. The set of wrenches the cables can balance at a pose is convex, so a box (or any convex
polytope) of wrenches is feasible exactly when its vertices are: a box is evaluated through its
2^d vertices (d: the components whose lower and upper values differ).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from typing import Any

import numpy as np

from cdpr.model import patterns
from cdpr._checks import shown

__all__ = ["wrench_set"]


def wrench_set(pattern: str, wrenches: Any, name: str = "wrenches") -> np.ndarray:
    """The wrench set as a (k, n) array of vertices in the pattern's coordinates.

    Parameters
    ----------
    pattern : str
        The robot's motion pattern.
    wrenches : None, array_like or mapping
        ``None``: no external wrench (the static workspace, gravity only); one wrench (n or 6
        values, :mod:`cdpr.patterns`); a list of wrenches, shape (k, n) or (k, 6): the vertices of
        a wrench polytope; or a box ``{"lower": w_lo, "upper": w_hi}``.
    name : str
        The argument's name in error messages.

    Returns
    -------
    numpy.ndarray
        (k, n) wrench vertices.

    Raises
    ------
    ValueError
        For a wrench the pattern cannot take, a box whose lower value exceeds its upper one, or a
        set of more than ``_core.WORKSPACE_MAX_WRENCHES`` vertices.

    Examples
    --------
    >>> wrench_set("2T", {"lower": [-1, 0], "upper": [1, 0]})
    array([[-1.,  0.],
           [ 1.,  0.]])
    """
    from cdpr import _core

    n = patterns.dof(pattern)
    if wrenches is None:
        return np.zeros((1, n))
    if isinstance(wrenches, Mapping):
        keys = set(wrenches)
        if keys != {"lower", "upper"}:
            raise ValueError(f"{name}: a wrench box has the keys 'lower' and 'upper', got {shown(sorted(map(str, keys)))}")
        lo = patterns.pattern_wrench(pattern, wrenches["lower"], f"{name}.lower")
        hi = patterns.pattern_wrench(pattern, wrenches["upper"], f"{name}.upper")
        if np.any(lo > hi):
            k = int(np.argmax(lo > hi))
            raise ValueError(f"{name}: the box's lower {patterns.wrench_names(pattern)[k]} exceeds its upper one")
        free = [i for i in range(n) if lo[i] < hi[i]]
        out = np.repeat(lo[None, :], 2 ** len(free), axis=0)
        for row, corner in enumerate(itertools.product((0, 1), repeat=len(free))):
            for i, c in zip(free, corner):
                out[row, i] = hi[i] if c else lo[i]
        return out
    a = np.asarray(wrenches, dtype=float) if not isinstance(wrenches, str) else None
    if a is None or a.ndim not in (1, 2):
        raise ValueError(f"{name}: expected a wrench, a (k, n) list of wrenches or a box, got {shown(wrenches)}")
    if a.ndim == 1:
        return patterns.pattern_wrench(pattern, a, name)[None, :]
    if a.shape[0] < 1 or a.shape[0] > _core.WORKSPACE_MAX_WRENCHES:
        raise ValueError(f"{name}: expected 1 to {_core.WORKSPACE_MAX_WRENCHES} wrenches, got {a.shape[0]}")
    return np.array([patterns.pattern_wrench(pattern, w, f"{name}[{k}]") for k, w in enumerate(a)])
