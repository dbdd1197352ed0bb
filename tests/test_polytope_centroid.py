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
