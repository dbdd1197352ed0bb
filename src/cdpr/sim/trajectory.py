"""Trajectories in pose coordinates: holds, straight lines and rest-to-rest waypoint sequences.

A :class:`Trajectory` is a sequence of straight segments in pose space (any number n of
coordinates, e.g. a motion pattern's pose [x, y, z, phi, theta, psi]) between knot poses, the
platform at rest at every knot. Along segment j, from pose P_j at time t_j to P_{j+1} at t_{j+1},

    X(t) = P_j + s(tau) (P_{j+1} - P_j),   tau = (t - t_j) / (t_{j+1} - t_j),

with a rest-to-rest law s: [0, 1] -> [0, 1], s(0) = 0, s(1) = 1, s'(0) = s'(1) = 0:

- ``"quintic"``: s = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero velocity and acceleration at both ends;
  peak velocity 15/8 of the mean velocity, at mid-segment);
- ``"trapezoidal"``: constant acceleration for the fraction ``accel_fraction`` (a) of the segment's
  duration, constant velocity, then constant deceleration for the last fraction a (peak velocity
  1 / (1 - a) of the mean velocity; a = 0.5 is the triangular profile). The acceleration jumps at
  the switching points.

The angles are interpolated coordinate by coordinate (a straight line in pose space, not a
geodesic in SO(3)); velocities and accelerations are the time derivatives of the coordinates (m/s,
rad/s, m/s^2, rad/s^2), not angular velocity vectors.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["LAWS", "Trajectory", "hold", "line", "waypoints"]

LAWS = ("quintic", "trapezoidal")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _finite(value: ArrayLike, name: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: non-finite value")
    return a


def _pose(value: ArrayLike, name: str, n: int | None = None) -> np.ndarray:
    p = _finite(value, name)
    if p.ndim != 1 or p.size == 0:
        raise ValueError(f"{name}: expected a 1-D pose (n,), got shape {p.shape}")
    if n is not None and p.shape != (n,):
        raise ValueError(f"{name}: expected {n} coordinates, got shape {p.shape}")
    return p


def _duration(value: ArrayLike, name: str) -> float:
    d = _finite(value, name)
    if d.ndim != 0:
        raise ValueError(f"{name}: expected a scalar, got shape {d.shape}")
    if d <= 0:
        raise ValueError(f"{name}: expected a positive duration (s), got {float(d):g}")
    return float(d)


def _law(law: str, accel_fraction: float) -> tuple[str, float]:
    if law not in LAWS:
        raise ValueError(f"law: expected one of {', '.join(LAWS)}, got {law!r}")
    a = _finite(accel_fraction, "accel_fraction")
    if a.ndim != 0 or not 0.0 < a <= 0.5:
        raise ValueError(f"accel_fraction: expected a number in (0, 0.5], got {a.tolist()}")
    return law, float(a)


def _profile(law: str, a: float, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s(tau), s'(tau), s''(tau) of the law for tau in [0, 1] (derivatives with respect to tau)."""
    if law == "quintic":
        s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
        sd = 30.0 * tau**2 * (1.0 + tau * (-2.0 + tau))
        sdd = 60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau))
        return s, sd, sdd
    v = 1.0 / (1.0 - a)  # peak rate
    acc = v / a
    rise, fall = tau < a, tau >= 1.0 - a
    r = 1.0 - tau
    s = np.where(rise, 0.5 * acc * tau**2, np.where(fall, 1.0 - 0.5 * acc * r**2, 0.5 * acc * a**2 + v * (tau - a)))
    sd = np.where(rise, acc * tau, np.where(fall, acc * r, v))
    sdd = np.where(rise, acc, np.where(fall, -acc, 0.0))
    return s, sd, sdd


class Trajectory:
    """A rest-to-rest piecewise straight trajectory in pose space (immutable).

    Build one with :func:`hold`, :func:`line` or :func:`waypoints`, or directly from knots.

    Parameters
    ----------
    times : array_like, shape (s + 1,)
        Knot times (s), strictly increasing, starting at 0; ``duration`` is the last one.
    poses : array_like, shape (s + 1, n)
        Knot poses; the platform is at rest at each of them.
    law : {"quintic", "trapezoidal"}
        The rest-to-rest law of every segment (module docstring).
    accel_fraction : float
        Trapezoidal law only: the fraction of each segment's duration spent accelerating (and
        decelerating), in (0, 0.5].

    Raises
    ------
    ValueError
        Naming the argument: wrong shape, non-finite number, times not increasing from 0,
        unknown law, accel_fraction out of range.

    Examples
    --------
    >>> from cdpr.sim.trajectory import Trajectory
    >>> traj = Trajectory([0.0, 1.0, 3.0], [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    >>> traj.duration, traj.n, traj.n_segments
    (3.0, 2, 2)
    """

    __slots__ = ("_times", "_poses", "_law", "_accel_fraction", "_dt", "_delta")

    def __init__(self, times: ArrayLike, poses: ArrayLike, law: str = "quintic", accel_fraction: float = 0.25):
        law, a = _law(law, accel_fraction)
        t = _finite(times, "times")
        if t.ndim != 1 or t.size < 2:
            raise ValueError(f"times: expected a 1-D array of at least 2 knot times, got shape {t.shape}")
        if t[0] != 0.0:
            raise ValueError(f"times: expected the first knot time to be 0, got {t[0]:g}")
        if np.any(np.diff(t) <= 0):
            raise ValueError("times: expected strictly increasing knot times")
        P = _finite(poses, "poses")
        if P.ndim != 2 or P.shape[0] != t.size or P.shape[1] == 0:
            raise ValueError(f"poses: expected shape ({t.size}, n) (one pose per knot time), got {P.shape}")
        # The law's peak acceleration is below 6 |D| / dt^2 (quintic: 10 / sqrt(3)) or |D| / (a (1 - a) dt^2)
        # (trapezoidal): finite numbers whose velocity or acceleration overflow are no path.
        with np.errstate(over="ignore", invalid="ignore"):
            dt, delta = np.diff(t), np.diff(P, axis=0)
            peak = np.abs(delta).max(axis=1) / dt / dt * max(6.0, 1.0 / (a * (1.0 - a)))
        if not np.all(np.isfinite(peak)):
            k = int(np.flatnonzero(~np.isfinite(peak))[0])
            raise ValueError(f"poses: the motion from knot {k} to knot {k + 1} over {dt[k]:g} s has a velocity or "
                             "acceleration beyond the range of a number")
        for name, value in (("_times", _readonly(t)), ("_poses", _readonly(P)), ("_law", law),
                            ("_accel_fraction", a), ("_dt", dt), ("_delta", delta)):
            object.__setattr__(self, name, value)

    def __setattr__(self, key: str, value: object) -> None:
        raise AttributeError("a Trajectory is immutable; build a new one instead")

    def __eq__(self, other: object) -> bool:
        """The same knots, law and acceleration fraction."""
        if not isinstance(other, Trajectory):
            return NotImplemented
        return (self._law == other._law and self._accel_fraction == other._accel_fraction
                and np.array_equal(self._times, other._times) and np.array_equal(self._poses, other._poses))

    __hash__ = None  # type: ignore[assignment]  # (arrays: not hashable)

    def __repr__(self) -> str:
        extra = f", accel_fraction={self._accel_fraction:g}" if self._law == "trapezoidal" else ""
        return (f"Trajectory(n={self.n}, segments={self.n_segments}, duration={self.duration:g}, "
                f"law={self._law!r}{extra})")

    # --- description --------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Total duration (s)."""
        return float(self._times[-1])

    @property
    def n(self) -> int:
        """Number of pose coordinates."""
        return int(self._poses.shape[1])

    @property
    def n_segments(self) -> int:
        return int(self._dt.size)

    @property
    def times(self) -> np.ndarray:
        """Knot times (s + 1,) (s), read-only."""
        return self._times

    @property
    def poses(self) -> np.ndarray:
        """Knot poses (s + 1, n), read-only."""
        return self._poses

    @property
    def law(self) -> str:
        return self._law

    @property
    def accel_fraction(self) -> float:
        return self._accel_fraction

    # --- evaluation ---------------------------------------------------------------------------
    def sample(self, times: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose, velocity and acceleration at ``times``.

        Times before 0 give the start pose and after ``duration`` the end pose, both with zero
        velocity and acceleration. Where the trapezoidal law's acceleration jumps (switching
        points, knots), the value returned is the one just after the time (right-continuous);
        at ``duration`` it is zero.

        Parameters
        ----------
        times : float or array_like, shape (k,)
            Times (s).

        Returns
        -------
        X, Xd, Xdd : ndarray, shape (k, n), or (n,) for a scalar time
            Pose, velocity (per second) and acceleration (per second squared).

        Raises
        ------
        ValueError
            For non-finite times or an array of more than one dimension.

        Examples
        --------
        >>> import numpy as np
        >>> from cdpr.sim.trajectory import line
        >>> traj = line([0.0, 0.0, 0.5], [0.8, 0.0, 0.5], duration=2.0)
        >>> X, Xd, Xdd = traj.sample([0.0, 1.0, 2.0])
        >>> X[:, 0].tolist(), float(Xd[1, 0])  # peak velocity 15/8 * 0.8 / 2
        ([0.0, 0.4, 0.8], 0.75)
        """
        t = _finite(times, "times")
        if t.ndim > 1:
            raise ValueError(f"times: expected a scalar or a 1-D array, got shape {t.shape}")
        scalar = t.ndim == 0
        t = np.atleast_1d(t)
        tc = np.clip(t, 0.0, self.duration)
        j = np.clip(np.searchsorted(self._times, tc, side="right") - 1, 0, self.n_segments - 1)
        dt = self._dt[j]
        tau = np.clip((tc - self._times[j]) / dt, 0.0, 1.0)
        s, sd, sdd = _profile(self._law, self._accel_fraction, tau)
        D = np.take(self._delta, j, axis=0)  # (take: faster than fancy indexing)
        # From the nearer knot, so that the knots (and a hold) are reproduced exactly:
        # P_j + s D, or P_{j+1} + (s - 1) D. Per-time factors first, then one product per array.
        far = (s >= 0.5).astype(np.intp)
        X = np.take(self._poses, j + far, axis=0)
        X += (s - far)[:, None] * D
        moving = (t >= 0.0) & (t < self.duration)
        Xd = (sd / dt)[:, None] * D
        Xdd = (sdd / dt**2)[:, None] * D
        Xd[~moving] = 0.0  # at rest outside [0, duration), and +0.0 rather than 0 * D
        Xdd[~moving] = 0.0
        if scalar:
            return X[0], Xd[0], Xdd[0]
        return X, Xd, Xdd


def hold(pose: ArrayLike, duration: float) -> Trajectory:
    """A static pose held for ``duration`` seconds.

    Parameters
    ----------
    pose : array_like, shape (n,)
    duration : float
        Positive (s).

    Returns
    -------
    Trajectory
        One segment from ``pose`` to ``pose``.

    Raises
    ------
    ValueError
        Naming ``pose`` or ``duration``.

    Examples
    --------
    >>> from cdpr.sim.trajectory import hold
    >>> traj = hold([0.1, 0.2, 0.3], 1.5)
    >>> X, Xd, Xdd = traj.sample(0.7)
    >>> X.tolist(), Xd.tolist()
    ([0.1, 0.2, 0.3], [0.0, 0.0, 0.0])
    """
    p = _pose(pose, "pose")
    return Trajectory([0.0, _duration(duration, "duration")], [p, p])


def line(start: ArrayLike, end: ArrayLike, duration: float, law: str = "quintic", *,
         accel_fraction: float = 0.25) -> Trajectory:
    """A rest-to-rest straight line in pose space from ``start`` to ``end``.

    Parameters
    ----------
    start, end : array_like, shape (n,)
        End poses.
    duration : float
        Positive (s).
    law : {"quintic", "trapezoidal"}
        The rest-to-rest law (module docstring).
    accel_fraction : float
        Trapezoidal law only: fraction of ``duration`` spent accelerating (and decelerating),
        in (0, 0.5].

    Returns
    -------
    Trajectory
        One segment, from ``start`` at time 0 to ``end`` at ``duration``.

    Raises
    ------
    ValueError
        Naming the argument: wrong shape, non-finite number, duration <= 0, unknown law,
        accel_fraction out of range.

    Examples
    --------
    >>> from cdpr.sim.trajectory import line
    >>> traj = line([0.0, 0.0], [0.3, 0.0], 1.0, law="trapezoidal", accel_fraction=0.25)
    >>> X, Xd, Xdd = traj.sample(0.5)
    >>> round(float(Xd[0]), 12)  # 0.3 / (1 * (1 - 0.25))
    0.4
    """
    p0 = _pose(start, "start")
    p1 = _pose(end, "end", p0.size)
    return Trajectory([0.0, _duration(duration, "duration")], [p0, p1], law, accel_fraction)


def waypoints(poses: ArrayLike, durations: ArrayLike, law: str = "quintic", *,
              accel_fraction: float = 0.25) -> Trajectory:
    """Straight lines through a sequence of poses, at rest at each of them.

    Parameters
    ----------
    poses : array_like, shape (s + 1, n)
        The waypoints, at least two.
    durations : float or array_like, shape (s,)
        The duration of each segment (s, positive); a scalar applies to every segment. (From
        absolute knot times, build ``Trajectory(times, poses, law)`` directly.)
    law : {"quintic", "trapezoidal"}
        The rest-to-rest law of every segment.
    accel_fraction : float
        Trapezoidal law only, as in :func:`line`.

    Returns
    -------
    Trajectory
        s segments, the knot times the cumulative sums of ``durations`` from 0.

    Raises
    ------
    ValueError
        Naming the argument: wrong shape, non-finite number, a duration <= 0, unknown law,
        accel_fraction out of range.

    Examples
    --------
    >>> from cdpr.sim.trajectory import waypoints
    >>> traj = waypoints([[0.0, 0.0], [0.2, 0.0], [0.2, 0.1]], [1.0, 0.5])
    >>> traj.duration, traj.sample(1.0)[0].tolist()
    (1.5, [0.2, 0.0])
    """
    P = _finite(poses, "poses")
    if P.ndim != 2 or P.shape[0] < 2 or P.shape[1] == 0:
        raise ValueError(f"poses: expected an (s + 1, n) array of at least 2 poses, got shape {P.shape}")
    s = P.shape[0] - 1
    d = _finite(durations, "durations")
    if d.ndim == 0:
        d = np.full(s, float(d))
    if d.shape != (s,):
        raise ValueError(f"durations: expected a scalar or {s} values (one per segment), got shape {d.shape}")
    if np.any(d <= 0):
        raise ValueError(f"durations: expected positive durations (s), got {d.min():g}")
    return Trajectory(np.r_[0.0, np.cumsum(d)], P, law, accel_fraction)
