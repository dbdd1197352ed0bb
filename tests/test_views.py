"""The 3-D robot view against the geometry it draws (cable end points from the robot's own
kinematics, colours from the tensions), on every kind of robot; cables over pulleys along their
arcs and the pulleys' circles, against the exit points, the tangent points and the pose's anchor
points; `cdpr view`; the map figure's colours reaching the polygon's edges."""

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
from reference_geometry import anchor_points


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


def _pulley_robot(kind: str) -> cdpr.Robot:
    """The shipped robot with pulleys, or ROWC with pulleys on some cables or about other axes."""
    if kind == "rowc_pulleys":
        return cdpr.load_robot("rowc_pulleys")
    rowc = cdpr.load_robot("rowc")
    if kind == "three_of_eight":
        return rowc.replace(pulley_radius=[0.03] * 3 + [0.0] * 5, pulley_axis=[0, 0, 1])
    return rowc.replace(pulley_radius=0.05, pulley_axis=[1, 0, 0])


@pytest.mark.parametrize("kind", ["rowc_pulleys", "three_of_eight", "x_axes"])
@pytest.mark.parametrize("pose", [None, [1.2, 0.3, 0.7, 0.05, -0.04, 0.1]], ids=["home", "turned"])
def test_cables_over_pulleys_wrap_their_circles(kind, pose):
    """A cable over a pulley: from its exit point A_i over an arc of radius r_i about the centre
    C_i = A_i + r_i n_i (n_i across the swivel axis towards B_i) to its tangent point T_i, then to
    B_i; a point exit's cable straight from A_i to B_i. Each pulley's circle: radius r_i about C_i,
    in the plane of its axis and B_i, through A_i and T_i."""
    robot = _pulley_robot(kind)
    pose = robot.home_pose if pose is None else np.asarray(pose)
    fig = robot_3d(robot, pose)
    ax = fig.axes[0]
    cables = [ln for ln in ax.get_lines() if ln.get_linewidth() == 1.8]
    circles = [ln for ln in ax.get_lines() if ln.get_linewidth() == 0.9]
    axes = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    a, e, r = robot.exit_points, robot.pulley_axis, robot.pulley_radius
    B, T = anchor_points(robot, pose), robot.tangent_points(pose)
    over = np.flatnonzero(r > 0)
    assert len(cables) == robot.n_cables and len(circles) == len(axes) == len(over)
    assert [ln.get_label() for ln in ax.get_lines()].count("pulleys") == 1  # one legend entry
    _, wrap = robot.pulley_angles(pose)
    for i, ln in enumerate(cables):
        xyz = np.array(ln.get_data_3d()).T
        np.testing.assert_allclose(xyz[0], a[i], atol=1e-12)
        np.testing.assert_allclose(xyz[-1], B[i], atol=1e-9)
        if r[i] == 0:
            assert len(xyz) == 2
            continue
        np.testing.assert_allclose(xyz[-2], T[i], atol=1e-12)
        d = B[i] - a[i]
        n = (d - (d @ e[i]) * e[i]) / np.linalg.norm(d - (d @ e[i]) * e[i])
        arc = xyz[:-1]
        np.testing.assert_allclose(np.linalg.norm(arc - (a[i] + r[i] * n), axis=1), r[i], rtol=1e-9)
        np.testing.assert_allclose((arc - a[i]) @ np.cross(n, e[i]), 0, atol=1e-12)  # in the pulley's plane
        chord = 2 * r[i] * np.sin(wrap[i] / (2 * (len(arc) - 1)))  # equal steps of the wrap angle
        np.testing.assert_allclose(np.linalg.norm(np.diff(arc, axis=0), axis=1), chord, rtol=1e-9)
    for ln, i in zip(circles, over):
        xyz = np.array(ln.get_data_3d()).T
        d = B[i] - a[i]
        n = (d - (d @ e[i]) * e[i]) / np.linalg.norm(d - (d @ e[i]) * e[i])
        c = a[i] + r[i] * n
        np.testing.assert_allclose(np.linalg.norm(xyz - c, axis=1), r[i], rtol=1e-9)
        np.testing.assert_allclose((xyz - a[i]) @ np.cross(n, e[i]), 0, atol=1e-12)
        assert np.linalg.norm(xyz - a[i], axis=1).min() < 1e-12  # through the exit point
        assert np.linalg.norm(T[i] - c) == pytest.approx(r[i], rel=1e-9)
        assert np.ptp(xyz, axis=0).max() == pytest.approx(2 * r[i], rel=1e-3)  # its true size
    for ln, i in zip(axes, over):
        xyz = np.array(ln.get_data_3d()).T
        np.testing.assert_allclose(xyz.mean(axis=0), a[i], atol=1e-12)
        np.testing.assert_allclose(np.cross(xyz[1] - xyz[0], e[i]), 0, atol=1e-12)  # along the swivel axis
    plt.close(fig)


def test_a_robot_without_pulleys_draws_no_pulley(rowc):
    fig = robot_3d(rowc)
    labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
    assert "pulleys" not in labels and "swivel axes" not in labels
    assert all(len(ln.get_data_3d()[0]) == 2 for ln in fig.axes[0].get_lines())  # straight segments only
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
