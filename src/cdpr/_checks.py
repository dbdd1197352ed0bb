"""Checks of arguments shared by every module: vectors of numbers (their size, finite), and
values and paths as error messages print them (bounded, on one line)."""

from __future__ import annotations

import os
import reprlib
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

class _Plain(reprlib.Repr):
    """reprlib's shortened repr, with numpy's scalars as the plain numbers they are (2.0, not
    np.float64(2.0)), at any depth."""

    def repr1(self, x: Any, level: int) -> str:
        return super().repr1(x.item() if isinstance(x, np.generic) else x, level)


_SHOWN = _Plain()
_SHOWN.maxlevel, _SHOWN.maxlist, _SHOWN.maxtuple, _SHOWN.maxdict = 3, 8, 8, 6
_SHOWN.maxstring = _SHOWN.maxother = _SHOWN.maxlong = 60


def shown(value: Any) -> str:
    """A value as an error message prints it: its repr, shortened (a YAML alias can expand a
    kilobyte file into a value of gigabytes, a nested list can be deeper than repr can go)."""
    return _SHOWN.repr(value)


def shown_path(path: str | os.PathLike) -> str:
    """A path on one line: as it is, or its repr when it holds a control character."""
    text = os.fspath(path)
    return text if text.isprintable() else repr(text)


def vector(value: ArrayLike, name: str, size: int | None = None) -> np.ndarray:
    """``value`` as a 1-D float array of ``size`` finite numbers (any size when None).

    Raises
    ------
    ValueError
        Naming ``name``: not numbers, the wrong shape, or a value that is not finite.
    """
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected {size or 'a list of'} numbers, got {shown(value)}") from None
    if a.ndim != 1 or (size is not None and a.size != size):
        want = f"{size} values" if size else "a list of numbers"
        raise ValueError(f"{name}: expected {want}, got shape {a.shape}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise ValueError(f"{name}: value {bad[0] + 1} of {a.size} is not a finite number ({a[bad[0]]})")
    return a
