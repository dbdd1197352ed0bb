"""The tension distribution's results as read-only classes over the C++ core's own (bound in
``_core``): each field is read from the core's result the first time it is asked for (arrays as
read-only views of the core's storage, no copy) and kept, so that a solve costs only what its
caller reads.

Every result has a repr, and equality by value (arrays compared element by element, NaN equal
to NaN).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from cdpr import _core

__all__ = ["TdaSolution", "SotdaDetails", "SotdaCandidates", "FeasibleSet", "PathSolution"]

STATUSES: tuple[str, ...] = tuple(_core.STATUSES)  # by status code, the core's enum order


class _Field:
    """A field read from the core's result (``source``: the core's name, or a function of the
    result object) on first access; the value then sits in the instance's ``__dict__``, which a
    non-data descriptor gives way to."""

    def __init__(self, source: str | Callable[[Any], Any], doc: str):
        self.source = source
        self.__doc__ = doc

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, owner: type | None = None) -> Any:
        if obj is None:
            return self
        src = self.source
        value = src(obj) if callable(src) else getattr(obj._core, src)
        obj.__dict__[self.name] = value
        return value


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and bool(np.all((a == b) | (_nan(a) & _nan(b))))
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (a != a and b != b)
    return a == b


def _nan(a: np.ndarray) -> np.ndarray:
    return np.isnan(a) if a.dtype.kind == "f" else np.zeros(a.shape, dtype=bool)


class _Result:
    """A read-only result over a core object: ``_FIELDS`` name its fields in repr order."""

    _FIELDS: tuple[str, ...] = ()

    def __init__(self, core: Any, **known: Any):
        self.__dict__["_core"] = core
        self.__dict__.update(known)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only ({name!r} cannot be set)")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only ({name!r} cannot be deleted)")

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(_same(getattr(self, f), getattr(other, f)) for f in self._FIELDS)

    __hash__ = None  # type: ignore[assignment]  # equal by value, and holding arrays

    def __repr__(self) -> str:
        with np.printoptions(precision=6, threshold=20, linewidth=100):
            body = ", ".join(f"{f}={getattr(self, f)!r}" for f in self._FIELDS)
        return f"{type(self).__name__}({body})"

    def __reduce__(self) -> tuple:
        """Pickled as its fields' values (the core's object does not cross processes)."""
        return (_rebuilt, (type(self), {f: getattr(self, f) for f in self._FIELDS}))


def _rebuilt(cls: type, fields: dict[str, Any]) -> Any:
    obj = object.__new__(cls)
    obj.__dict__.update(fields, _core=None)
    return obj


class SotdaCandidates(_Result):
    """The candidates SOTDA evaluated: their points lam of the feasible set (k, r), tensions
    (k, m) and directional displacements d^T dp (k,) in m (NaN where K is singular), and the
    index of the stiffness-oriented one."""

    _FIELDS = ("points", "tensions", "directional_displacements", "chosen")
    points = _Field("candidate_points", "lam of each candidate, (k, r).")
    tensions = _Field("candidate_tensions", "t0 + N lam of each candidate, (k, m), N.")
    directional_displacements = _Field("candidate_directional_displacements", "d^T dp at each candidate, (k,), m.")
    chosen = _Field("chosen", "The index of the stiffness-oriented solution among the candidates.")


class SotdaDetails(_Result):
    """SOTDA's solutions: stiffness-oriented (``_so``), intermediate (``_is``, t_IS for nu) and
    barycenter (``_bary``), each as tensions, its point lam of the feasible set and its
    displacement dX = K(t)^-1 dw_e with the component d^T dp along the direction d; the
    candidates evaluated; the direction d and the small wrench dw_e used."""

    _FIELDS = ("tensions_so", "tensions_is", "tensions_bary", "point_so", "point_is", "point_bary",
               "displacement_so", "displacement_is", "displacement_bary", "directional_displacement_so",
               "directional_displacement_is", "directional_displacement_bary", "candidates", "fallback_used",
               "direction", "small_wrench", "small_wrench_assumed")
    tensions_so = _Field("tensions_so", "The stiffness-oriented tensions t_SO, (m,), N.")
    tensions_is = _Field("tensions_is", "The intermediate solution t_IS (the solve's tensions), (m,), N.")
    tensions_bary = _Field("tensions_bary", "The barycenter's tensions, (m,), N.")
    point_so = _Field("point_so", "lam of t_SO, (r,) (t = t0 + N lam).")
    point_is = _Field("point_is", "lam of t_IS, (r,).")
    point_bary = _Field("point_bary", "lam of the barycenter, (r,).")
    displacement_so = _Field("displacement_so", "dX = K(t_SO)^-1 dw_e, (n,), pattern coordinates (m, rad).")
    displacement_is = _Field("displacement_is", "dX at t_IS, (n,).")
    displacement_bary = _Field("displacement_bary", "dX at the barycenter, (n,).")
    directional_displacement_so = _Field("directional_displacement_so", "d^T dp at t_SO (m): the displacement along d.")
    directional_displacement_is = _Field("directional_displacement_is", "d^T dp at t_IS (m).")
    directional_displacement_bary = _Field("directional_displacement_bary", "d^T dp at the barycenter (m).")
    candidates = _Field(lambda self: SotdaCandidates(self._core), "The candidates evaluated (SotdaCandidates).")
    fallback_used = _Field("fallback_used", "Mode 'vertices' found no vertex with a cable at t_max (all were used).")
    direction = _Field("direction", "The unit direction d used, (3,), F_b.")
    small_wrench = _Field("small_wrench", "The small wrench dw_e used, (n,), pattern coordinates (N, N m).")
    small_wrench_assumed = _Field("small_wrench_assumed", "dw_e would have been zero (no external wrench, none "
                                  "given): 1 N along d was used.")


class TdaSolution(_Result):
    """Result of :func:`cdpr.solve` and :meth:`TensionDistribution.solve`.

    ``tensions`` are the method's tensions (for SOTDA the intermediate solution t_IS);
    ``status`` is "ok", "infeasible" (then ``tensions`` are the least-violating ones the method
    gives; for the heuristic methods closed_form, improved_closed_form, puncture and gradient it
    means their point is outside the limits, not that no feasible set exists), "singular" (then
    ``tensions`` are zero) or "not_converged"; ``message`` says why whenever the status is not
    "ok". ``residual`` is |W t - f| and ``bound_violation`` the largest excess over a tension
    limit (N). ``sotda`` holds SOTDA's details (:class:`SotdaDetails`; None for the other
    methods), ``margin`` the distance to the nearest limit for optimally_safe (None otherwise).
    """

    _FIELDS = ("method", "status", "tensions", "residual", "bound_violation", "iterations", "message", "margin",
               "sotda")
    status = _Field(lambda self: self._result.status, "'ok', 'infeasible', 'singular' or 'not_converged'.")
    tensions = _Field(lambda self: self._result.tensions, "The tensions, (m,), N.")
    residual = _Field(lambda self: self._result.residual, "|W t - f| (N, N m).")
    bound_violation = _Field(lambda self: self._result.bound_violation, "The largest excess over a limit (N).")
    iterations = _Field(lambda self: self._result.iterations, "Iterations of an iterative method (0 for direct ones).")
    message = _Field(lambda self: self._result.message, "Why the status is not 'ok' ('' when it is).")
    margin = _Field(lambda self: self._core.margin if self.method == "optimally_safe" else None,
                    "optimally_safe: the distance to the nearest limit (N); None for the other methods.")
    sotda = _Field(lambda self: None if self._core.sotda is None else SotdaDetails(self._core.sotda),
                   "SOTDA's details (SotdaDetails), None for the other methods.")
    _result = _Field(lambda self: self._core.result, "The core's TdaResult.")

    def __init__(self, core: Any, method: str):
        super().__init__(core, method=method)

    @property
    def ok(self) -> bool:
        """The status is "ok"."""
        return self.status == "ok"


_BOUND_NAMES = np.array(["min", "max"])


class FeasibleSet(_Result):
    """The feasible set {lam : t_min <= t0 + N lam <= t_max} at a pose (conventions.md).

    For redundancy 2 it is the feasible polygon: ``vertices`` (k, 2) counter-clockwise, starting
    at the lowest lam_2 (then lowest lam_1); ``shape`` "empty", "point", "segment" or "polygon";
    ``area``; ``barycenter`` the area centroid. For r = 1 the two segment ends, for r = 3 and 4
    the polytope's vertices, its ``volume`` (N^dimension) and its volume centroid (a flat set's:
    in its own affine hull). ``active`` (k, r) are the cables (0-based) at a bound at each vertex
    and ``bounds`` (k, r) which ("min" or "max"); ``dimension`` is the set's affine dimension (-1
    when empty). An empty set has ``is_empty`` true and status "infeasible"; its
    ``barycenter_tensions`` are then the least-violating tensions. At a singular pose (a cable
    of zero length, or W rank deficient) the status is "singular", with no vertices, zero
    tensions and a NaN barycenter; ``message`` says why.
    """

    _FIELDS = ("status", "message", "t0", "N", "f", "vertices", "tensions", "barycenter", "barycenter_tensions",
               "shape", "area", "volume", "dimension", "active", "bounds")
    status = _Field("status", "'ok', 'infeasible' (empty) or 'singular'.")
    message = _Field("message", "Why the status is not 'ok' ('' when it is).")
    t0 = _Field("t0", "The minimum-norm tensions W^+ f, (m,), N.")
    N = _Field("N", "The orthonormal basis of null(W), (m, r).")
    f = _Field("f", "The wrench the cables balance, -(w_e + w_g), (n,).")
    vertices = _Field("vertices", "lam of each vertex, (k, r).")
    tensions = _Field("vertex_tensions", "The tensions at each vertex, (k, m), N.")
    barycenter = _Field("barycenter", "lam of the set's centroid, (r,).")
    barycenter_tensions = _Field("barycenter_tensions", "The tensions there, (m,), N (least-violating when empty).")
    shape = _Field(lambda self: self._core.shape if self.N.shape[1] == 2 else "",
                   "r = 2: 'empty', 'point', 'segment' or 'polygon'; '' for other redundancies.")
    area = _Field("area", "r = 2: the polygon's area (N^2); NaN otherwise.")
    volume = _Field("volume", "r = 3, 4: the set's volume in its own hull (N^dimension); NaN otherwise.")
    dimension = _Field("dimension", "The set's affine dimension (r unless it is flat; -1 when empty).")
    active = _Field("active", "The cables (0-based) at a bound at each vertex, (k, r).")
    bounds = _Field(lambda self: _BOUND_NAMES[self._core.bounds], "Their bounds, 'min' or 'max', (k, r).")

    @property
    def is_empty(self) -> bool:
        """No lam keeps every tension within its limits."""
        return len(self.vertices) == 0

    def tensions_at(self, lam: ArrayLike) -> np.ndarray:
        """t = t0 + N lam for one lam (r,) or many (k, r)."""
        return self.t0 + np.asarray(lam, dtype=float) @ self.N.T


class PathSolution(_Result):
    """Result of :meth:`TensionDistribution.solve_path`: the method's answer at each of N poses."""

    _FIELDS = ("method", "tensions", "status", "message", "residual", "bound_violation", "iterations",
               "directional_displacement")
    tensions = _Field("tensions", "The tensions at each pose, (N, m), N.")
    status = _Field(lambda self: np.array(STATUSES)[self._core.status_code], "Each pose's status, (N,) strings.")
    message = _Field(lambda self: np.array(self._core.messages or ("",))[self._core.message_index],
                     "Each pose's message, (N,) strings ('' where ok).")
    residual = _Field("residual", "|W t - f| at each pose, (N,).")
    bound_violation = _Field("bound_violation", "The largest excess over a limit at each pose, (N,), N.")
    iterations = _Field("iterations", "Iterations at each pose, (N,).")
    directional_displacement = _Field(
        lambda self: self._core.directional_displacement if self.method == "sotda" else None,
        "SOTDA: d^T dp at t_IS at each pose, (N,), m; None for the other methods.")

    def __init__(self, core: Any, method: str):
        super().__init__(core, method=method)
