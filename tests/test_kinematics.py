"""Poses, forward geometry and batched calls."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import cdpr


def test_pose_from_rotation_and_quaternion(rng):
    for _ in range(50):
        rpy = rng.uniform([-1.5, -1.5, -1.5], [1.5, 1.5, 1.5])
        R = Rotation.from_euler("ZYX", rpy[::-1]).as_matrix()
        p = rng.normal(size=3)
        np.testing.assert_allclose(cdpr.pose_from_rotation(p, R), np.r_[p, rpy], atol=1e-12)
        x, y, z, w = Rotation.from_matrix(R).as_quat()
        np.testing.assert_allclose(cdpr.pose_from_quaternion(p, [w, x, y, z]), np.r_[p, rpy], atol=1e-12)
        np.testing.assert_allclose(cdpr.rotation_matrix(np.r_[p, rpy]), R, atol=1e-14)


def test_pose_helpers_reject_bad_input():
    with pytest.raises(ValueError, match="not a rotation matrix"):
        cdpr.pose_from_rotation([0, 0, 0], np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="not a unit quaternion"):
        cdpr.pose_from_quaternion([0, 0, 0], [1, 1, 0, 0])
    with pytest.raises(ValueError, match="position"):
        cdpr.pose_from_quaternion([0, np.nan, 0], [1, 0, 0, 0])


@pytest.mark.parametrize("name", cdpr.shipped_models())
def test_forward_geometry_round_trip(name, rng):
    robot = cdpr.load_robot(name)
    span = np.ptp(robot.exit_points, axis=0).max()
    for _ in range(20):
        q = robot.home_pose + np.r_[rng.uniform(-0.05, 0.05, min(robot.dof, 3)) * span,
                                    rng.uniform(-0.2, 0.2, max(robot.dof - 3, 0))]
        if robot.motion_pattern == "1R2T":
            q = robot.home_pose + np.r_[rng.uniform(-0.05, 0.05, 2) * span, rng.uniform(-0.2, 0.2)]
        guess = q + rng.uniform(-0.01, 0.01, robot.dof)
        res = robot.forward_geometry(robot.cable_lengths(q), guess)
        assert res.status == "ok"
        assert np.abs(res.pose - q).max() < 1e-9
        assert res.residual < 1e-9


def test_forward_geometry_reports_unreachable_lengths(rowc):
    res = rowc.forward_geometry(np.full(8, 0.01))
    assert res.status == "not_converged"
    assert np.all(np.isfinite(res.pose))
    with pytest.raises(ValueError, match="lengths: expected 8 values"):
        rowc.forward_geometry(np.ones(3))


def test_batched_calls_equal_per_pose_calls(rowc, rng):
    poses = rowc.home_pose + rng.uniform(-0.05, 0.05, (50, 6))
    t = rng.uniform(10, 200, (50, 8))
    L = rowc.cable_lengths(poses)
    W = rowc.wrench_matrix(poses)
    K = rowc.stiffness(poses, t)
    Kp, Ka, Kg = rowc.stiffness(poses, t, parts=True)
    assert L.shape == (50, 8) and W.shape == (50, 6, 8) and K.shape == (50, 6, 6)
    for k in (0, 17, 49):
        np.testing.assert_array_equal(L[k], rowc.cable_lengths(poses[k]))
        np.testing.assert_array_equal(W[k], rowc.wrench_matrix(poses[k]))
        np.testing.assert_array_equal(K[k], rowc.stiffness(poses[k], t[k]))
        np.testing.assert_array_equal(Ka[k], rowc.stiffness(poses[k], t[k], parts=True)[1])
    # one tension set broadcast over the batch
    np.testing.assert_array_equal(rowc.stiffness(poses, t[0])[3], rowc.stiffness(poses[3], t[0]))
    assert rowc.gravity_wrench(poses).shape == (50, 6)


def test_bad_pose_arrays_raise_named_errors(rowc):
    with pytest.raises(ValueError, match=r"takes 6 coordinates per pose"):
        rowc.cable_lengths([1, 2, 3])
    with pytest.raises(ValueError, match="pose 1: non-finite coordinate"):
        rowc.wrench_matrix([rowc.home_pose, [np.nan] * 6])
    with pytest.raises(ValueError, match="zero length"):
        rowc.cable_lengths([2.9, 0.19, 1.65, 0, 0, 0])  # anchor 1 on exit point 1
    with pytest.raises(ValueError, match=r"tensions: expected shape"):
        rowc.stiffness(rowc.home_pose, np.ones(7))
    with pytest.raises(ValueError, match="tensions 0: non-finite"):
        rowc.stiffness(rowc.home_pose, np.r_[np.ones(7), np.inf])


def test_robot_is_immutable(rowc):
    with pytest.raises(AttributeError):
        rowc.mass = 4.0
    with pytest.raises(ValueError):
        rowc.t_max[0] = 1.0  # read-only array
    assert rowc.t_max[0] == 200.0


def test_planar_and_point_patterns_have_their_own_coordinates():
    planar = cdpr.load_robot("planar5")
    assert planar.dof == 3 and planar.wrench_matrix(planar.home_pose).shape == (3, 5)
    point = cdpr.load_robot("point5")
    assert point.dof == 3 and point.wrench_matrix(point.home_pose).shape == (3, 5)
    a = [[0, 0, 1], [1, 0, 1], [1, 0, 0], [0, 0, 0]]
    r2 = cdpr.Robot.from_arrays(a, None, t_min=1, t_max=50, ES=1e4, mass=1.0, motion_pattern="2T", home_pose=[0.5, 0.5])
    W = r2.wrench_matrix([0.5, 0.5])
    assert W.shape == (2, 4)
    np.testing.assert_allclose(W[:, 0], [-np.sqrt(0.5), np.sqrt(0.5)])
