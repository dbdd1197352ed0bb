"""The 3-D robot view against the geometry it draws (cable end points from the robot's own
kinematics, colours from the tensions), on every kind of robot; `cdpr view`; the map figure's
colours reaching the polygon's edges."""

from __future__ import annotations

import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import cdpr
from cdpr.cli import main
from cdpr.plots import _fill_outside, displacement_map, robot_3d


def _load(name: str) -> cdpr.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        return cdpr.load_robot(name)


@pytest.mark.parametrize("name", ["rowc", "planar5", "point5", "spatial7", "spatial9", "cogiro"])
def test_cables_run_from_the_exit_points_to_the_anchors(name):
    robot = _load(name)
    pose = robot.home_pose
    t = cdpr.solve(robot, pose, np.zeros(robot.dof), "barycenter").tensions
    fig = robot_3d(robot, pose, t)
    ax = fig.axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_linewidth() == 1.8]
    assert len(lines) == robot.n_cables
    # independent: the anchors from the pose (p + R b_i^p), not from the cable vectors the figure uses
    full = np.zeros(6)
    full[cdpr.patterns.rows(robot.motion_pattern)] = pose
    R = cdpr.rotation_matrix(full)  # Rz Ry Rx of [phi, theta, psi] (1R2T: theta about y; point masses: I)
    anchors = full[:3] + np.asarray(robot.anchor_points) @ R.T
    cmap, lo, hi = plt.get_cmap("plasma"), robot.t_min.min(), robot.t_max.max()
    for i, ln in enumerate(lines):
        x, y, z = ln.get_data_3d()
        np.testing.assert_allclose([x[0], y[0], z[0]], robot.exit_points[i], atol=1e-12)
        np.testing.assert_allclose([x[1], y[1], z[1]], anchors[i], atol=1e-9)
        np.testing.assert_allclose(matplotlib.colors.to_rgba(ln.get_color()), cmap((t[i] - lo) / (hi - lo)), atol=1e-9)
    assert ax.get_xlabel() == "x (m)" and ax.get_zlabel() == "z (m)"
    assert "tension (N)" in fig.axes[1].get_ylabel()  # the colour bar
    plt.close(fig)


def test_bad_input_is_named(rowc):
    with pytest.raises(ValueError, match="tensions: expected 8 finite values"):
        robot_3d(rowc, rowc.home_pose, np.ones(7))
    with pytest.raises(ValueError, match="pose: expected 6 finite values"):
        robot_3d(rowc, [1.0, 2.0])


def test_cdpr_view(tmp_path, capsys):
    assert main(["view", "rowc", "--force", "0,12.5,0", "--nu", "0.9", "--out", str(tmp_path / "v.png")]) == 0
    assert (tmp_path / "v.png").stat().st_size > 10_000 and "tensions by sotda" in capsys.readouterr().out
    assert main(["view", "planar5", "--no-tensions", "--out", str(tmp_path / "p.svg")]) == 0
    assert main(["view", "rowc", "--pose", "9,0,0,0,0,0", "--out", str(tmp_path / "far.png")]) == 1  # infeasible
    assert main(["view", "rowc", "--pose", "1,2", "--out", str(tmp_path / "x.png")]) == 2


def test_map_colours_reach_the_polygon_edges(rowc):
    L1, L2, v = displacement_map(rowc, rowc.home_pose, [0, 50, 0, 0, 0, 0], grid=40)
    filled = _fill_outside(v)
    inside = np.isfinite(v)
    assert np.array_equal(filled[inside], v[inside])  # inside values unchanged
    # every node next to an inside node (those whose cells the polygon's edge crosses) has a colour
    padded = np.pad(inside, 1)
    near = np.zeros_like(inside)
    for di in (0, 1, 2):
        for dj in (0, 1, 2):
            near |= padded[di:di + inside.shape[0], dj:dj + inside.shape[1]]
    assert np.all(np.isfinite(filled[near]))
    lo, hi = np.nanmin(v), np.nanmax(v)
    assert np.all((filled[near] >= lo - 1e-15) & (filled[near] <= hi + 1e-15))  # means of inside values
