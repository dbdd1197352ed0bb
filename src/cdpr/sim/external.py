"""The external wrench on the platform during a run: none, constant, a step, a water jet fixed to
the platform, or any function of time and state."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core
from cdpr._checks import vector
from cdpr.model.patterns import base_wrench, default_direction, pattern_force
from cdpr.sim.result import same_values

__all__ = ["ExternalWrench"]


@dataclass(frozen=True, eq=False)
class ExternalWrench:
    """The external wrench on the platform (at P, in F_b). Build one with the class methods; a
    wrench is given by the rule of :mod:`cdpr.patterns` (the pattern's n coordinates, or 6 values
    with zeros where the pattern cannot take them), checked against the robot when the simulation
    starts.

    Parameters
    ----------
    kind : {"none", "constant", "step", "water_jet", "function"}, default "none"
        What the wrench is; ``ExternalWrench()`` is no external wrench.
    spec : dict
        The kind's values, as the class methods set them.

    Examples
    --------
    >>> import cdpr
    >>> cdpr.ExternalWrench().kind, cdpr.ExternalWrench.constant([0, 12.5, 0, 0, 0, 0]).kind
    ('none', 'constant')
    >>> cdpr.ExternalWrench.water_jet(12.5).nominal("3R3T").tolist()  # along y_b at the home pose
    [0.0, 12.5, 0.0, 0.0, 0.0, 0.0]
    >>> cdpr.ExternalWrench.constant([0, 5, 0, 0, 0, 0]) == cdpr.ExternalWrench.constant([0.0, 5.0, 0, 0, 0, 0])
    True
    """

    kind: str = "none"
    spec: dict = field(default_factory=dict)

    def __eq__(self, other: object) -> bool:
        """The same kind with the same values (vectors element by element; a function by identity)."""
        if not isinstance(other, ExternalWrench):
            return NotImplemented
        return self.kind == other.kind and same_values(self.spec, other.spec)

    __hash__ = None  # type: ignore[assignment]  # (vectors: not hashable)

    @classmethod
    def constant(cls, wrench: ArrayLike) -> "ExternalWrench":
        return cls("constant", {"wrench": vector(wrench, "external wrench")})

    @classmethod
    def step(cls, wrench: ArrayLike, at: float) -> "ExternalWrench":
        """Zero before time ``at``, ``wrench`` from then on."""
        if not math.isfinite(at):
            raise ValueError(f"at: expected a finite time, got {at}")
        return cls("step", {"wrench": vector(wrench, "external wrench"), "step_time": float(at)})

    @classmethod
    def water_jet(cls, magnitude: float, axis: ArrayLike | None = None,
                  point: ArrayLike = (0.0, 0.0, 0.0)) -> "ExternalWrench":
        """A force of ``magnitude`` N along a nozzle ``axis`` fixed to the platform (F_p), applied
        at ``point`` (F_p): it turns with the platform. The axis defaults to the pattern's lateral
        axis (y for 3R3T and 3T, x for the planar patterns); the seed's jet is 12.5 N along y."""
        if not (math.isfinite(magnitude) and magnitude >= 0):
            raise ValueError(f"magnitude: expected a finite number >= 0 (N), got {magnitude}")
        spec: dict[str, Any] = {"magnitude": float(magnitude), "point": vector(point, "point", 3)}
        if axis is not None:
            a = vector(axis, "axis", 3)
            if not np.abs(a).max() > 0:
                raise ValueError("axis: expected a non-zero 3-vector")
            a = a / np.abs(a).max()  # first to the unit box: an axis of 1e308 has a direction too
            spec["axis"] = a / np.linalg.norm(a)
        return cls("water_jet", spec)

    @classmethod
    def function(cls, fn: Callable[[float, np.ndarray], ArrayLike]) -> "ExternalWrench":
        """``fn(time, state) -> wrench`` (n or 6 values, :mod:`cdpr.patterns`), called once per
        control tick (held over the tick) and by the path check at each tick of the desired
        trajectory. The state is the plant's [p, q (w, x, y, z), v, w, theta, theta_dot]."""
        return cls("function", {"function": fn})

    def resolve(self, pattern: str) -> Any:
        """The wrench as the C++ core takes it (``_core.ExternalWrench``, 6-D values), checked
        against ``pattern``.

        Raises
        ------
        ValueError
            Naming a value that cannot act on the pattern.
        """
        spec = self._checked(pattern)
        core = _core.ExternalWrench()
        core.kind = self.kind
        for key, value in spec.items():
            setattr(core, key, value)
        return core

    def _checked(self, pattern: str) -> dict:
        """The spec's values as 6-D wrenches and forces, checked against ``pattern``."""
        spec = dict(self.spec)
        if self.kind in ("constant", "step"):
            spec["wrench"] = base_wrench(pattern, spec["wrench"], "external wrench")
        elif self.kind == "water_jet":
            axis = spec.get("axis", default_direction(pattern))
            spec["axis"] = pattern_force(pattern, axis, "water jet axis")
            force = spec["magnitude"] * spec["axis"]
            base_wrench(pattern, np.r_[force, np.cross(spec["point"], force)], "water jet (its force at its point)")
        elif self.kind == "function":
            fn = spec.pop("function")
            spec["function"] = lambda t, x: base_wrench(pattern, fn(t, np.asarray(x)), "external wrench function value")
        elif self.kind != "none":
            raise ValueError(f"external wrench: unknown kind {self.kind!r}")
        return spec

    def nominal(self, pattern: str) -> np.ndarray:
        """The 6-D wrench at t = 0 in the home orientation, once a step is applied (what SOTDA's
        dw_e defaults to)."""
        spec = self._checked(pattern)
        if self.kind in ("constant", "step"):
            return spec["wrench"]
        if self.kind == "water_jet":
            f = spec["magnitude"] * spec["axis"]
            return np.r_[f, np.cross(spec["point"], f)]
        return np.zeros(6)

