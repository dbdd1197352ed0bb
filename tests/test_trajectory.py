"""Trajectories in pose coordinates: derivatives, rest conditions, peak velocities, joins, clamping
and input validation (pure Python)."""

import numpy as np
import pytest

from cdpr.sim.trajectory import Trajectory, hold, line, waypoints

START = np.array([0.10, -0.20, 0.50, 0.05, -0.10, 0.20])
END = np.array([0.90, 0.35, 0.30, -0.15, 0.20, -0.40])
POSES = np.array([START, END, [0.5, 0.5, 0.5, 0.0, 0.0, 0.0], [0.5, 0.5, 0.8, 0.0, 0.0, 0.3]])
DURATIONS = [1.5, 0.8, 2.0]

CASES = {
    "line quintic": line(START, END, 2.0),
    "line trapezoidal": line(START, END, 2.0, law="trapezoidal"),
    "line triangular": line(START, END, 2.0, law="trapezoidal", accel_fraction=0.5),
    "waypoints quintic": waypoints(POSES, DURATIONS),
    "waypoints trapezoidal": waypoints(POSES, DURATIONS, law="trapezoidal", accel_fraction=0.2),
}


def switching_times(traj: Trajectory) -> np.ndarray:
    """Knots and, for the trapezoid, the times where the acceleration jumps."""
    t0, dt = traj.times[:-1], np.diff(traj.times)
    a = traj.accel_fraction
    extra = [t0 + a * dt, t0 + (1 - a) * dt] if traj.law == "trapezoidal" else []
    return np.concatenate([traj.times, *extra])


def smooth_times(traj: Trajectory, rng: np.random.Generator, count: int = 400, margin: float = 1e-3) -> np.ndarray:
    """Random times inside (0, duration), away from every switching time."""
    t = rng.uniform(0, traj.duration, 4 * count)
    far = np.min(np.abs(t[:, None] - switching_times(traj)[None, :]), axis=1) > margin
    return t[far][:count]


@pytest.mark.parametrize("name", CASES)
def test_velocity_and_acceleration_match_central_differences(name, rng):
    traj = CASES[name]
    t = smooth_times(traj, rng)
    h = 1e-6
    X, Xd, Xdd = traj.sample(t)
    Xp, Xdp, _ = traj.sample(t + h)
    Xm, Xdm, _ = traj.sample(t - h)
    vel_scale, acc_scale = np.abs(Xd).max(), np.abs(Xdd).max()
    np.testing.assert_allclose(Xd, (Xp - Xm) / (2 * h), rtol=1e-6, atol=1e-6 * vel_scale)
    np.testing.assert_allclose(Xdd, (Xdp - Xdm) / (2 * h), rtol=1e-6, atol=1e-6 * acc_scale)
    assert X.shape == Xd.shape == Xdd.shape == (len(t), 6)


@pytest.mark.parametrize("name", CASES)
def test_knots_are_exact_and_at_rest(name):
    traj = CASES[name]
    X, Xd, Xdd = traj.sample(traj.times)
    np.testing.assert_array_equal(X, traj.poses)  # exact, not approximately
    np.testing.assert_array_equal(Xd, 0.0)
    if traj.law == "quintic":
        np.testing.assert_array_equal(Xdd, 0.0)
    # Just inside each segment the velocity is small (continuous through zero).
    eps = 1e-9
    _, Xd_in, _ = traj.sample(np.r_[traj.times[:-1] + eps, traj.times[1:] - eps])
    assert np.abs(Xd_in).max() < 1e-6


def test_line_ends_and_hold_are_exact():
    traj = line(START, END, 2.0)
    assert traj.duration == 2.0 and traj.n == 6 and traj.n_segments == 1
    X, _, _ = traj.sample([0.0, 2.0])
    np.testing.assert_array_equal(X, [START, END])
    h = hold(START, 3.0)
    X, Xd, Xdd = h.sample(np.linspace(-1, 4, 51))
    np.testing.assert_array_equal(X, np.broadcast_to(START, X.shape))
    np.testing.assert_array_equal(Xd, 0.0)
    np.testing.assert_array_equal(Xdd, 0.0)
    assert h.duration == 3.0


def test_quintic_peak_velocity():
    T = 2.0
    traj = line(START, END, T)
    t = np.linspace(0, T, 20001)
    _, Xd, _ = traj.sample(t)
    peak = np.abs(Xd).max(axis=0)
    np.testing.assert_allclose(peak, 15 / 8 * np.abs(END - START) / T, rtol=1e-12)
    np.testing.assert_allclose(traj.sample(T / 2)[1], 15 / 8 * (END - START) / T, rtol=1e-12)
    # Zero acceleration at mid-segment, the largest |acceleration| 10 / sqrt(3) * distance / T^2.
    np.testing.assert_allclose(traj.sample(T / 2)[2], 0.0, atol=1e-12)
    _, _, Xdd = traj.sample(t)
    np.testing.assert_allclose(np.abs(Xdd).max(axis=0), 10 / np.sqrt(3) * np.abs(END - START) / T**2, rtol=1e-6)


@pytest.mark.parametrize("a", [0.1, 0.25, 0.4, 0.5])
def test_trapezoidal_peak_velocity_and_phases(a):
    T = 3.0
    traj = line(START, END, T, law="trapezoidal", accel_fraction=a)
    distance = END - START
    v = distance / (T * (1 - a))
    t = np.linspace(0, T, 30001)
    _, Xd, Xdd = traj.sample(t)
    np.testing.assert_allclose(np.abs(Xd).max(axis=0), np.abs(v), rtol=1e-12)
    # Cruise at the peak velocity with zero acceleration, constant acceleration v / (a T) before.
    cruise = (t > a * T + 1e-9) & (t < (1 - a) * T - 1e-9)
    np.testing.assert_allclose(Xd[cruise], np.broadcast_to(v, Xd[cruise].shape), rtol=1e-12)
    np.testing.assert_array_equal(Xdd[cruise], 0.0)
    rise, fall = t < a * T - 1e-9, (t > (1 - a) * T + 1e-9) & (t < T)
    np.testing.assert_allclose(Xdd[rise], np.broadcast_to(v / (a * T), Xdd[rise].shape), rtol=1e-12)
    np.testing.assert_allclose(Xdd[fall], np.broadcast_to(-v / (a * T), Xdd[fall].shape), rtol=1e-12)
    assert traj.accel_fraction == a


@pytest.mark.parametrize("law", ["quintic", "trapezoidal"])
def test_waypoint_joins_are_continuous(law):
    traj = waypoints(POSES, DURATIONS, law=law)
    np.testing.assert_allclose(traj.times, np.r_[0, np.cumsum(DURATIONS)])
    joins = traj.times[1:-1]
    for eps in (1e-6, 1e-9):
        Xl, Xdl, _ = traj.sample(joins - eps)
        Xr, Xdr, _ = traj.sample(joins + eps)
        np.testing.assert_allclose(Xl, POSES[1:-1], atol=10 * eps)
        np.testing.assert_allclose(Xr, POSES[1:-1], atol=10 * eps)
        assert np.abs(Xdl).max() < 1e3 * eps and np.abs(Xdr).max() < 1e3 * eps
    # A scalar duration applies to every segment.
    same = waypoints(POSES, 1.0, law=law)
    np.testing.assert_array_equal(same.times, [0.0, 1.0, 2.0, 3.0])


@pytest.mark.parametrize("name", CASES)
def test_times_outside_the_duration_clamp(name):
    traj = CASES[name]
    X, Xd, Xdd = traj.sample([-5.0, -1e-12, traj.duration + 1e-12, traj.duration + 7.0])
    np.testing.assert_array_equal(X, [traj.poses[0], traj.poses[0], traj.poses[-1], traj.poses[-1]])
    np.testing.assert_array_equal(Xd, 0.0)
    np.testing.assert_array_equal(Xdd, 0.0)


def test_sample_shapes():
    traj = line([0.0, 1.0, 2.0], [1.0, 1.0, 0.0], 1.0)
    X, Xd, Xdd = traj.sample(0.3)
    assert X.shape == Xd.shape == Xdd.shape == (3,)
    X, Xd, Xdd = traj.sample([0.3])
    assert X.shape == (1, 3)
    X, _, _ = traj.sample(np.zeros(0))
    assert X.shape == (0, 3)
    assert traj.times.flags.writeable is False and traj.poses.flags.writeable is False
    with pytest.raises(AttributeError, match="immutable"):
        traj.law = "trapezoidal"
    assert "quintic" in repr(traj)


def test_constructor_from_knot_times():
    traj = Trajectory([0.0, 1.0, 2.5], [[0.0], [1.0], [0.0]], law="trapezoidal", accel_fraction=0.3)
    assert traj.duration == 2.5 and traj.n == 1 and traj.n_segments == 2 and traj.law == "trapezoidal"
    np.testing.assert_array_equal(traj.sample([1.0, 2.5])[0], [[1.0], [0.0]])


@pytest.mark.parametrize("call, match", [
    (lambda: line([0, 0, np.nan], [1, 1, 1], 1.0), "^start: non-finite value$"),
    (lambda: line([0, 0, 0], [1, np.inf, 1], 1.0), "^end: non-finite value$"),
    (lambda: line([0, 0, 0], [1, 1], 1.0), "^end: expected 3 coordinates, got shape"),
    (lambda: line([[0, 0, 0]], [1, 1, 1], 1.0), "^start: expected a 1-D pose"),
    (lambda: line([], [], 1.0), "^start: expected a 1-D pose"),
    (lambda: line([0, 0], [1, 1], 0.0), "^duration: expected a positive duration"),
    (lambda: line([0, 0], [1, 1], -2.0), "^duration: expected a positive duration"),
    (lambda: line([0, 0], [1, 1], np.nan), "^duration: non-finite value$"),
    (lambda: line([0, 0], [1, 1], [1.0, 2.0]), "^duration: expected a scalar"),
    (lambda: line([0, 0], [1, 1], 1.0, law="cubic"), "^law: expected one of quintic, trapezoidal, got 'cubic'$"),
    (lambda: line([0, 0], [1, 1], 1.0, law="trapezoidal", accel_fraction=0.0), "^accel_fraction: expected a number"),
    (lambda: line([0, 0], [1, 1], 1.0, law="trapezoidal", accel_fraction=0.6), "^accel_fraction: expected a number"),
    (lambda: line([0, 0], [1, 1], 1.0, accel_fraction=np.nan), "^accel_fraction: non-finite value$"),
    (lambda: line(["a", "b"], [1, 1], 1.0), "^start: expected numbers$"),
    (lambda: hold([0, np.nan], 1.0), "^pose: non-finite value$"),
    (lambda: hold(np.zeros((2, 2)), 1.0), "^pose: expected a 1-D pose"),
    (lambda: hold([0, 0], 0.0), "^duration: expected a positive duration"),
    (lambda: waypoints([[0, 0]], [1.0]), r"^poses: expected an \(s \+ 1, n\) array of at least 2 poses"),
    (lambda: waypoints([0, 1, 2], [1.0, 1.0]), r"^poses: expected an \(s \+ 1, n\) array"),
    (lambda: waypoints([[0, 0], [1, np.nan]], [1.0]), "^poses: non-finite value$"),
    (lambda: waypoints([[0, 0], [1, 1], [2, 2]], [1.0]), "^durations: expected a scalar or 2 values"),
    (lambda: waypoints([[0, 0], [1, 1], [2, 2]], [1.0, 0.0]), "^durations: expected positive durations"),
    (lambda: waypoints([[0, 0], [1, 1]], [np.inf]), "^durations: non-finite value$"),
    (lambda: waypoints([[0, 0], [1, 1]], 1.0, law="linear"), "^law: expected one of"),
    (lambda: Trajectory([0.0, 1.0, 1.0], [[0], [1], [2]]), "^times: expected strictly increasing knot times$"),
    (lambda: Trajectory([0.5, 1.0], [[0], [1]]), "^times: expected the first knot time to be 0"),
    (lambda: Trajectory([0.0], [[0]]), "^times: expected a 1-D array of at least 2 knot times"),
    (lambda: Trajectory([0.0, 1.0], [[0], [1], [2]]), r"^poses: expected shape \(2, n\)"),
    (lambda: line([0, 0], [1, 1], 1.0).sample([0.0, np.nan]), "^times: non-finite value$"),
    (lambda: line([0, 0], [1, 1], 1.0).sample(np.zeros((2, 2))), "^times: expected a scalar or a 1-D array"),
])
def test_errors_name_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_a_motion_whose_velocity_overflows_is_rejected():
    # Finite knots 1e308 m apart over 10 ms: the velocity (1e310 m/s) is beyond double range.
    with pytest.raises(ValueError, match="knot 0 to knot 1 .* beyond the range of a number"):
        line([0.0, 0.0], [1e308, 0.0], 0.01)
    with pytest.raises(ValueError, match="beyond the range"):
        line([-1e308, 0.0], [1e308, 0.0], 1.0)  # the difference itself overflows
    line([0.0, 0.0], [1e300, 0.0], 1.0)  # large but representable: a path
