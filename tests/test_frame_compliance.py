"""The frame's spring at each exit point, in series with the cable: the model's stiffness, the
plant's cable law (its equilibrium is checked in tests/test_pulleys.py against scipy's root of the
full statics), the robot file's checks; a rigid frame leaves every number as it was."""
import numpy as np
import pytest

import cdpr


@pytest.mark.parametrize("name", ["rowc", "planar5", "point5", "spatial7", "spatial9"])
def test_series_stiffness_and_the_static_displacement(name):
    """k_i = 1 / (1 / k_cable,i + 1 / k_frame,i), and K^-1 dw_e is the displacement that scipy's
    root of the full statics gives under a small extra wrench (to its second order, dw^2)."""
    from scipy.optimize import root
    rowc = cdpr.load_robot(name)
    frame = np.linspace(1e5, 8e5, rowc.n_cables)
    robot = rowc.replace(frame_stiffness=frame)
    x0 = robot.home_pose
    np.testing.assert_allclose(robot.cable_stiffness(x0), 1 / (1 / rowc.cable_stiffness(x0) + 1 / frame), rtol=1e-15)
    t0 = cdpr.TensionDistribution(robot).solve(x0, np.zeros(robot.dof), "barycenter").tensions
    l_home = robot.cable_lengths(x0)
    # k_i at the pose frozen, as K assumes: t_i = t0_i + k_i (l_i(X) - l_i(X0))
    k = robot.cable_stiffness(x0)
    dw = 0.1 * np.array([0.3, 1.0, -0.2, 0.01, 0.02, -0.01])[list(robot.pattern.rows)]

    def statics(x):
        t = t0 + k * (robot.cable_lengths(x) - l_home)
        return robot.wrench_matrix(x) @ t + robot.gravity_wrench(x) + dw

    moved = root(statics, x0, tol=1e-13).x
    predicted = np.linalg.solve(robot.stiffness(x0, t0), dw)
    # first order in dw: the rest (the pose's angles against the screw's rotation vector, K's
    # change) is ~|dX| of |dX|, below 1e-4 of it at |dX| <= 5e-5
    assert np.abs(moved - x0 - predicted).max() < 1e-3 * np.abs(predicted).max()
    # the frame's springs make the robot softer than the rigid frame's
    rigid = np.linalg.solve(rowc.stiffness(x0, t0), dw)
    assert np.linalg.norm(predicted) > 1.005 * np.linalg.norm(rigid)  # by k_cable / k_frame: 1.2 % (spatial9) and more


def test_a_rigid_frame_is_the_model_without_springs_bit_for_bit():
    rowc = cdpr.load_robot("rowc")
    rigid = rowc.replace(frame_stiffness=np.inf)
    q = rowc.home_pose + np.array([0.1, 0.02, -0.1, 0.1, 0.0, 0.05])
    t = np.full(8, 80.0)
    assert np.array_equal(rigid.cable_stiffness(q), rowc.cable_stiffness(q))
    assert np.array_equal(rigid.stiffness(q, t), rowc.stiffness(q, t))
    assert np.all(rowc.frame_stiffness == np.inf)


@pytest.mark.parametrize("value", [0.0, -5e5, float("nan")])
def test_a_frame_stiffness_must_be_positive(value):
    with pytest.raises(cdpr.RobotFileError, match=r"cables\[3\]\.frame_stiffness: must be > 0"):
        cdpr.load_robot("rowc").replace(frame_stiffness=[np.inf] * 3 + [value] + [np.inf] * 4)


def test_frame_stiffness_in_a_robot_file_and_its_round_trip(tmp_path):
    from cdpr.io import save_yaml
    from cdpr.model.robot import MODELS_DIR
    text = (MODELS_DIR / "rowc.yaml").read_text().replace("defaults:\n", "defaults:\n  frame_stiffness: 4.0e5\n", 1)
    text = text.replace("anchor_point: [ 0.1, -0.05, -0.15]}", "anchor_point: [ 0.1, -0.05, -0.15], frame_stiffness: .inf}", 1)
    (tmp_path / "f.yaml").write_text(text)
    robot = cdpr.load_robot(tmp_path / "f.yaml")
    assert robot.frame_stiffness.tolist() == [np.inf] + [4e5] * 7
    back = cdpr.load_robot(save_yaml(robot, tmp_path / "back.yaml"))
    np.testing.assert_array_equal(back.frame_stiffness, robot.frame_stiffness)
    np.testing.assert_array_equal(back.stiffness(robot.home_pose, np.full(8, 50.0)),
                                  robot.stiffness(robot.home_pose, np.full(8, 50.0)))
