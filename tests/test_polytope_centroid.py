"""The barycenter for redundancy 3 and 4 is the volume centroid of the feasible polytope: checked
against an independent computation (scipy's Qhull: the convex hull of the vertices, its Delaunay
simplices' volumes and centroids), on ROWC with one and two extra cables at random poses.
Self-contained: the robots are built here."""

import math
import warnings

import numpy as np
import pytest

import cdpr

scipy_spatial = pytest.importorskip("scipy.spatial")


def extra_cable_robot(base: cdpr.Robot, extra: int, rng: np.random.Generator) -> cdpr.Robot:
    """ROWC plus `extra` top cables above the middle of the x = 3 m and x = 0 faces, exit points
    jittered by up to 5 cm so that every case differs."""
    a = np.vstack([base.exit_points, [[3.0, 0.35, 1.5], [0.0, 0.35, 1.5]][:extra]])
    b = np.vstack([base.anchor_points, [[0.1, 0.0, -0.15], [-0.1, 0.0, -0.15]][:extra]])
    a = a + rng.uniform(-0.05, 0.05, a.shape)
    with warnings.catch_warnings():  # random robots: t_max above ROWC's winches (RobotWarning)
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        return cdpr.Robot.from_arrays(a, b, t_min=5.0, t_max=300.0, ES=6e4, mass=3.0, inertia=base.inertia,
                                      home_pose=base.home_pose)


def qhull_centroid(vertices: np.ndarray) -> tuple[np.ndarray, float]:
    """Volume centroid and volume of the convex hull of the points (rows), by Delaunay simplices."""
    d = vertices.shape[1]
    tri = scipy_spatial.Delaunay(vertices)
    vol_total, moment = 0.0, np.zeros(d)
    for simplex in tri.simplices:
        p = vertices[simplex]
        vol = abs(np.linalg.det(p[1:] - p[0])) / math.factorial(d)
        vol_total += vol
        moment += vol * p.mean(axis=0)  # a simplex's centroid is its vertices' mean
    return moment / vol_total, vol_total


@pytest.mark.parametrize("extra", [1, 2], ids=["r3", "r4"])
def test_barycenter_is_the_volume_centroid(extra):
    rng = np.random.default_rng(11 + extra)
    base = cdpr.load_robot("rowc")
    checked, far = 0, 0.0
    for _ in range(30):
        robot = extra_cable_robot(base, extra, rng)
        pose = base.home_pose + np.r_[rng.uniform(-0.3, 0.3, 3), 0, 0, 0]
        wrench = np.r_[rng.uniform(-20, 20, 3), 0, 0, 0]
        fs = cdpr.feasible_set(robot, pose, wrench)
        if fs.status != "ok" or len(fs.vertices) <= fs.vertices.shape[1]:
            continue
        # Qhull needs a full-dimensional set: skip flat ones (their own test is in C++).
        if np.linalg.matrix_rank(fs.vertices[1:] - fs.vertices[0], tol=1e-6) < fs.vertices.shape[1]:
            continue
        centroid, volume = qhull_centroid(fs.vertices)
        # Both sides are exact up to rounding (they agree to ~1e-12 N here): the shared
        # feasibility tolerance, 1e-9 relative to the largest limit, is a generous bound.
        np.testing.assert_allclose(fs.barycenter, centroid, atol=1e-9 * 300.0)
        t = fs.t0 + fs.N @ centroid
        np.testing.assert_allclose(fs.barycenter_tensions, np.clip(t, 5.0, 300.0), atol=1e-6)
        far = max(far, float(np.abs(fs.N @ (fs.vertices.mean(axis=0) - centroid)).max()))
        checked += 1
    assert checked >= 10
    assert far > 1.0  # the vertex mean is not the answer on these cases (it differs by newtons)


# ---- near symmetric poses ---------------------------------------------------------------------
def rowc_with_symmetric_cables(extra: int) -> cdpr.Robot:
    """ROWC with a ninth cable from the middle of the frame's top (exit [1.5, 0.35, 1.5], anchor
    [0, 0, 0.15]) and a tenth from below its middle ([1.5, 0.35, -0.3] to [0, 0, -0.15]): mirror
    symmetric about its home pose, where, without external wrench, bounds of mirrored cables
    coincide and every vertex is degenerate (up to 8 bounds through one)."""
    rowc = cdpr.load_robot("rowc")
    a = np.vstack([rowc.exit_points, [[1.5, 0.35, 1.5], [1.5, 0.35, -0.3]][:extra]])
    b = np.vstack([rowc.anchor_points, [[0.0, 0.0, 0.15], [0.0, 0.0, -0.15]][:extra]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        return cdpr.Robot.from_arrays(a, b, t_min=rowc.t_min[0], t_max=rowc.t_max[0], ES=rowc.ES[0],
                                      mass=rowc.mass, inertia=rowc.inertia, winch=rowc.winch,
                                      home_pose=rowc.home_pose)


@pytest.mark.parametrize("extra", [1, 2], ids=["r3", "r4"])
def test_barycenter_is_continuous_through_a_symmetric_pose(extra):
    """Stepping through the symmetric home pose 1e-10 m (or rad) at a time along each pose
    coordinate, the barycenter's tensions change by at most 1e-6 N per step, and the set's
    volume by at most 1e-8 of itself. (Tension slopes here are ~100 N per m and the volume's
    ~3e-9 of itself per step, so a continuous centroid moves ~1e-8 N per step; a facet
    decomposition that takes vertex clusters for faces jumps up to 7 N and 40 % of the volume.)"""
    robot = rowc_with_symmetric_cables(extra)
    home = np.asarray(robot.home_pose, float)
    ref = cdpr.feasible_set(robot, home, np.zeros(6))
    assert ref.status == "ok" and ref.dimension == 2 + extra
    worst, worst_volume = 0.0, 0.0
    for axis in range(6):
        previous = None
        for k in range(-50, 51):
            pose = home.copy()
            pose[axis] += k * 1e-10
            fs = cdpr.feasible_set(robot, pose, np.zeros(6))
            assert fs.status == "ok"
            if previous is not None:
                worst = max(worst, float(np.abs(fs.barycenter_tensions - previous.barycenter_tensions).max()))
                worst_volume = max(worst_volume, abs(fs.volume / previous.volume - 1.0))
            previous = fs
    assert worst <= 1e-6, worst
    assert worst_volume <= 1e-8, worst_volume


def monte_carlo_moments(fs: cdpr.FeasibleSet, t_min: np.ndarray, t_max: np.ndarray, rng: np.random.Generator,
                        samples: int) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Centroid, its standard errors, volume and its standard error of the feasible set, from
    points drawn uniformly in the vertices' bounding box (in batches)."""
    lo, hi = fs.vertices.min(axis=0), fs.vertices.max(axis=0)
    box = float(np.prod(hi - lo))
    inside, total, first, second = 0, 0, np.zeros(len(lo)), np.zeros(len(lo))
    while total < samples:
        lam = rng.uniform(lo, hi, (min(500_000, samples - total), len(lo)))
        t = fs.t0 + lam @ fs.N.T
        keep = lam[((t >= t_min) & (t <= t_max)).all(axis=1)]
        inside += len(keep)
        total += len(lam)
        first += keep.sum(axis=0)
        second += (keep ** 2).sum(axis=0)
    mean = first / inside
    sem = np.sqrt(np.maximum(second / inside - mean ** 2, 0.0) / inside)
    p = inside / total
    return mean, sem, p * box, box * np.sqrt(p * (1 - p) / total)


@pytest.mark.parametrize("extra", [1, 2], ids=["r3", "r4"])
def test_barycenter_near_a_symmetric_pose_matches_monte_carlo(extra):
    """Near-degenerate sets (poses 1e-11 to 1e-8 from the symmetric home pose, random
    directions): the volume centroid and the volume against Monte Carlo sampling, to 5
    standard errors of the estimate (2 million points each; about 0.1 N and 0.2 % here), and for
    r = 3 against the convex hull of the vertices (Qhull): the centroid to the feasibility
    tolerance (1e-9 of the largest limit), the volume to 1e-8 of itself (what the tie-break's
    relaxation, 1e-10 of the largest limit over every facet, leaves after its first-order
    correction where bounds nearly coincide; 3e-9 here). Among the poses is one 1.9e-9 m from home
    where a decomposition read off the vertices' active bounds is 16.7 N off and gives a volume of
    9.34e6 against Monte Carlo's 1.575e7."""
    robot = rowc_with_symmetric_cables(extra)
    home = np.asarray(robot.home_pose, float)
    rng = np.random.default_rng(7 + extra)
    offsets = [np.r_[1.9e-9, 0, 0, 0, 0, 0]]
    for size in (1e-11, 1e-10, 1e-9, 1e-8):
        direction = rng.normal(size=6)
        offsets.append(size * direction / np.abs(direction).max())
    for offset in offsets:
        fs = cdpr.feasible_set(robot, home + offset, np.zeros(6))
        assert fs.status == "ok" and fs.dimension == 2 + extra
        mean, sem, volume, volume_se = monte_carlo_moments(fs, robot.t_min, robot.t_max, rng, 2_000_000)
        assert np.all(np.abs(fs.barycenter - mean) <= 5 * sem), (offset, fs.barycenter, mean, sem)
        assert abs(fs.volume - volume) <= 5 * volume_se, (offset, fs.volume, volume, volume_se)
        if extra == 1:
            centroid, hull_volume = qhull_centroid(fs.vertices)
            np.testing.assert_allclose(fs.barycenter, centroid, atol=1e-9 * robot.t_max.max())
            assert fs.volume == pytest.approx(hull_volume, rel=1e-8)
