"""Defaults and conventions on robots other than ROWC: planar (1R2T), point-mass (3T, 2T), and
7- and 9-cable spatial robots. Every number is checked against an independent computation."""

import warnings

import numpy as np
import pytest

import cdpr
from cdpr.sim import trajectory
from cdpr.model.patterns import base_wrench, pattern_wrench

ROBOTS = ("rowc", "planar5", "point5", "spatial7", "spatial9")


def point2t() -> cdpr.Robot:
    a = [[0, 0, 1], [1, 0, 1], [1, 0, 0], [0, 0, 0]]
    return cdpr.Robot.from_arrays(a, None, t_min=1, t_max=100, ES=1e4, mass=1.0, motion_pattern="2T",
                                  home_pose=[0.5, 0.5], name="point2t")


def _dpd(robot: cdpr.Robot, pose, tensions, dwe, d) -> float:
    """d^T dp from K^-1 dw_e, with the pattern's translation rows written out here."""
    dX = np.linalg.solve(robot.stiffness(pose, tensions), dwe)
    rows = {"3R3T": (0, 1, 2), "1R2T": (0, None, 1), "3T": (0, 1, 2), "2T": (0, None, 1)}[robot.motion_pattern]
    dp = np.array([dX[r] if r is not None else 0.0 for r in rows])
    return float(d @ dp)


@pytest.mark.parametrize("name", ROBOTS)
def test_sotda_direction_defaults_to_the_force_of_dwe(name):
    robot = cdpr.load_robot(name)
    w = np.zeros(robot.dof)
    w[0], w[1] = 4.0, -3.0  # 1R2T: fx, fz; 3R3T and 3T: fx, fy
    sol = cdpr.solve(robot, robot.home_pose, w, "sotda", nu=0.5)
    assert sol.status == "ok", sol.message
    force = base_wrench(robot.motion_pattern, w)[:3]
    np.testing.assert_allclose(sol.sotda.direction, force / np.linalg.norm(force), atol=1e-15)
    assert sol.sotda.directional_displacement_is == pytest.approx(_dpd(robot, robot.home_pose, sol.tensions, w, sol.sotda.direction), rel=1e-9)
    # A wrench without force (a moment, or nothing): the pattern's lateral axis.
    lateral = {"3R3T": [0, 1, 0], "3T": [0, 1, 0], "1R2T": [1, 0, 0], "2T": [1, 0, 0]}[robot.motion_pattern]
    sol0 = cdpr.solve(robot, robot.home_pose, np.zeros(robot.dof), "sotda", nu=0.5)
    assert sol0.status == "ok" and sol0.sotda.direction.tolist() == lateral
    np.testing.assert_array_equal(cdpr.patterns.default_direction(robot.motion_pattern), lateral)


@pytest.mark.parametrize("name", ROBOTS)
def test_every_sotda_field_is_its_own_quantity(name):
    # TensionDistribution.solve reads SOTDA's vectors out of one array the core fills: each field
    # against an independent number (r = 2, 2, 1, 3 off ROWC): the points through t0 + N lam of
    # cdpr.feasible_set, the barycenter point, dX = K(t)^-1 dw_e from Robot.stiffness, d^T dp.
    robot = cdpr.load_robot(name)
    w = np.zeros(robot.dof)
    w[0], w[1] = 3.0, 4.0
    sol = cdpr.TensionDistribution(robot).solve(robot.home_pose, w, "sotda", nu=0.5)
    assert sol.status == "ok", sol.message
    fs = cdpr.feasible_set(robot, robot.home_pose, w)
    scale = float(np.max(robot.t_max))
    np.testing.assert_array_equal(sol.tensions, sol.sotda.tensions_is)
    for point, tensions in ((sol.sotda.point_so, sol.sotda.tensions_so), (sol.sotda.point_is, sol.sotda.tensions_is),
                            (sol.sotda.point_bary, sol.sotda.tensions_bary)):
        assert point.shape == (robot.redundancy,) and tensions.shape == (robot.n_cables,)
        np.testing.assert_allclose(fs.t0 + fs.N @ point, tensions, atol=1e-9 * scale)
    np.testing.assert_allclose(sol.sotda.point_bary, fs.barycenter, atol=1e-9 * scale)
    np.testing.assert_allclose(sol.sotda.point_is, 0.5 * sol.sotda.point_so + 0.5 * sol.sotda.point_bary, atol=1e-9 * scale)
    for dx, dpd, tensions in ((sol.sotda.displacement_is, sol.sotda.directional_displacement_is, sol.sotda.tensions_is),
                              (sol.sotda.displacement_so, sol.sotda.directional_displacement_so, sol.sotda.tensions_so),
                              (sol.sotda.displacement_bary, sol.sotda.directional_displacement_bary, sol.sotda.tensions_bary)):
        expected = np.linalg.solve(robot.stiffness(robot.home_pose, tensions), w)
        np.testing.assert_allclose(dx, expected, rtol=1e-9, atol=1e-12 * np.abs(expected).max())
        assert dpd == pytest.approx(_dpd(robot, robot.home_pose, tensions, w, sol.sotda.direction), rel=1e-9)
    c = sol.sotda.candidates
    assert c.points.shape == (len(c.tensions), robot.redundancy) and c.tensions.shape[1] == robot.n_cables
    np.testing.assert_allclose(c.tensions[c.chosen], sol.sotda.tensions_so, atol=1e-9 * scale)
    np.testing.assert_allclose(c.points[c.chosen], sol.sotda.point_so, atol=1e-9 * scale)
    assert c.directional_displacements[c.chosen] == pytest.approx(sol.sotda.directional_displacement_so, rel=1e-9)
    assert sol.sotda.direction.shape == (3,) and np.linalg.norm(sol.sotda.direction) == pytest.approx(1.0)


def test_point_mass_2t_robot():
    robot = point2t()
    sol = cdpr.solve(robot, robot.home_pose, [2.0, 0.0], "sotda", nu=1.0)
    assert sol.status == "ok" and sol.sotda.direction.tolist() == [1.0, 0.0, 0.0]
    assert sol.sotda.directional_displacement_so == pytest.approx(_dpd(robot, robot.home_pose, sol.sotda.tensions_so, [2.0, 0.0], sol.sotda.direction), rel=1e-9)


@pytest.mark.parametrize("name", ROBOTS + ("point2t",))
def test_one_rule_for_wrenches(name):
    robot = point2t() if name == "point2t" else cdpr.load_robot(name)
    pattern, n = robot.motion_pattern, robot.dof
    rng = np.random.default_rng(7)
    w = rng.uniform(-3, 3, n)
    full = base_wrench(pattern, w)
    keep = cdpr.patterns.rows(pattern)
    assert np.count_nonzero(full) == n and np.all(full[keep] == w)  # n values are the pattern's rows
    a = cdpr.solve(robot, robot.home_pose, w, "qp")
    b = cdpr.solve(robot, robot.home_pose, full, "qp")
    np.testing.assert_array_equal(a.tensions, b.tensions)  # the 6-D form is the same wrench
    np.testing.assert_array_equal(cdpr.feasible_set(robot, robot.home_pose, full).vertices,
                                  cdpr.feasible_set(robot, robot.home_pose, w).vertices)
    for r in range(6):
        if r in keep:
            continue
        off = full.copy()
        off[r] = 1.5
        with pytest.raises(ValueError, match=f"{['fx', 'fy', 'fz', 'mx', 'my', 'mz'][r]} = 1.5 cannot act on a {pattern}"):
            cdpr.solve(robot, robot.home_pose, off, "qp")
    with pytest.raises(ValueError, match=f"takes {n} values"):
        pattern_wrench(pattern, np.zeros(n + 1 if n + 1 != 6 else n + 2))


@pytest.mark.parametrize("name", ("planar5", "point5", "spatial7", "spatial9"))
def test_simulate_takes_the_same_wrenches_and_the_pattern_axis(name):
    robot = cdpr.load_robot(name)
    hold = trajectory.hold(robot.home_pose, 0.4)
    w = np.zeros(robot.dof)
    w[0] = 3.0
    by_rows = cdpr.simulate(robot, hold, wrench=w, method="barycenter")
    by_six = cdpr.simulate(robot, hold, wrench=base_wrench(robot.motion_pattern, w), method="barycenter")
    np.testing.assert_array_equal(by_rows.pose, by_six.pose)
    # The water jet's default axis is the pattern's lateral axis (x for the planar robot, y else):
    # the same run as with that axis given, and the robot held by locked winches yields along it.
    axis = cdpr.patterns.default_direction(robot.motion_pattern)
    jet = cdpr.simulate(robot, hold, wrench=cdpr.ExternalWrench.water_jet(5.0), method="barycenter")
    given = cdpr.simulate(robot, hold, wrench=cdpr.ExternalWrench.water_jet(5.0, axis=axis), method="barycenter")
    np.testing.assert_array_equal(jet.pose, given.pose)
    t = cdpr.solve(robot, robot.home_pose, np.zeros(robot.dof), "barycenter").tensions
    force = pattern_wrench(robot.motion_pattern, np.r_[5.0 * axis, 0, 0, 0])
    moved = cdpr.settle(robot, robot.home_pose, t, force, duration=1.0) - robot.home_pose
    names = cdpr.patterns.coordinate_names(robot.motion_pattern)
    along = moved[names.index("xyz"[int(np.argmax(axis))])]
    assert along > 1e-6 and jet.events["tda_infeasible"] == 0
    if robot.motion_pattern == "1R2T":
        with pytest.raises(ValueError, match="fy = 5 cannot act on a 1R2T robot"):
            cdpr.simulate(robot, hold, wrench=[0, 5, 0, 0, 0, 0])
        with pytest.raises(ValueError, match="water jet axis: fy = 1 cannot act"):
            cdpr.simulate(robot, hold, wrench=cdpr.ExternalWrench.water_jet(5.0, axis=(0, 1, 0)))


def test_mirror_symmetric_ties_are_broken_the_same_way_at_every_pose():
    # point5 is mirror-symmetric about x = 1 and y = 1: under a push along x, the vertices with
    # cables (1, 3) or (2, 4) at t_max give the same d^T dp. A tie left to rounding picks one or
    # the other from pose to pose (SO tensions 90 N apart between 1 ms ticks, cables slack): the
    # tie rule keeps the first candidate, the same at every pose.
    robot = cdpr.load_robot("point5")
    w = [1.0, 0.0, 0.0]
    chosen = []
    for dz in np.linspace(0.0, 1e-3, 50):
        sol = cdpr.solve(robot, robot.home_pose + [0, 0, dz], w, "sotda", nu=1.0)
        chosen.append(sol.sotda.tensions_so.round(6))
    jumps = np.abs(np.diff(np.array(chosen), axis=0)).max()
    assert jumps < 1.0  # N over 20 um steps: continuous (the other candidate is 90 N away)
    with warnings.catch_warnings():
        warnings.simplefilter("error", cdpr.SimulationWarning)  # no slack, no saturation
        res = cdpr.simulate(robot, trajectory.hold(robot.home_pose, 1.0),
                            wrench=cdpr.ExternalWrench.step([0.98, 0, 0], at=0.3), method="sotda", nu=0.9)
    assert res.events["slack_ticks"] == 0 and np.abs(np.diff(res.tensions_cmd, axis=0)).max() < 1.0


def test_loading_warns_about_robots_that_cannot_work():
    # Every anchor at P on a spatial robot: W has rank 3 (no moments): singular at home.
    rowc = cdpr.load_robot("rowc")
    with pytest.warns(cdpr.RobotWarning, match="home pose is singular"):
        robot = cdpr.Robot.from_arrays(rowc.exit_points, np.zeros((8, 3)), t_min=10, t_max=200, ES=6e4, mass=3.0,
                                       inertia=rowc.inertia, home_pose=rowc.home_pose)
    sol = cdpr.solve(robot, robot.home_pose, np.zeros(6), "barycenter")
    fs = cdpr.feasible_set(robot, robot.home_pose, np.zeros(6))
    assert sol.status == fs.status == "singular" and sol.message == fs.message
    assert np.all(sol.tensions == 0.0) and fs.is_empty
    # t_max beyond what the winches give.
    with pytest.warns(cdpr.RobotWarning, match="t_max reaches 1000 N but the winches give at most 288.9 N"):
        rowc.replace(t_max=1000.0)
    # The shipped robots load without a warning (their winches suit their limits).
    with warnings.catch_warnings():
        warnings.simplefilter("error", cdpr.RobotWarning)
        for name in cdpr.shipped_models():
            cdpr.load_robot(name)


@pytest.mark.parametrize("name", ("planar5", "point5", "spatial7"))
def test_path_check_on_other_robots(name):
    robot = cdpr.load_robot(name)
    far = robot.home_pose.copy()
    far[0] += 20.0  # far outside any of these frames
    with pytest.raises(ValueError, match="cannot follow it"):
        cdpr.simulate(robot, trajectory.line(robot.home_pose, far, 0.5), method="qp")


@pytest.mark.parametrize("name", ["planar5", "spatial7"])
def test_displacement_map_defaults_on_other_robots(name):
    """plots.displacement_map's defaults (dw_e = the wrench, d = its force's direction) on a
    planar robot and a 7-cable one: every node inside is d^T K(t)^-1 dw_e from the stiffness; a
    robot whose feasible set is no polygon (r = 1) is an error that says so."""
    from cdpr.plots import displacement_map

    robot = cdpr.load_robot(name)
    if robot.redundancy != 2:
        with pytest.raises(ValueError, match="redundancy 1"):
            displacement_map(robot, robot.home_pose, np.zeros(robot.dof))
        return
    w = np.array([1.5, -2.0, 0.0])  # fx, fz, my: a push in the plane
    L1, L2, v = displacement_map(robot, robot.home_pose, w, grid=25)
    fp = cdpr.feasible_polygon(robot, robot.home_pose, w)
    d = np.r_[w[0], 0.0, w[1]] / np.hypot(w[0], w[1])  # the force's direction in F_b
    inside = np.flatnonzero(np.isfinite(v.ravel()))
    assert inside.size > 50
    for k in inside[::11]:
        t = fp.tensions_at([L1.ravel()[k], L2.ravel()[k]])
        dX = np.linalg.solve(robot.stiffness(robot.home_pose, t), w)  # [x, z, theta]
        assert v.ravel()[k] == pytest.approx(d[0] * dX[0] + d[2] * dX[1], rel=1e-10)


@pytest.mark.parametrize("pattern, expected", [("3R3T", [0.5, 0.25, 0.5, 0, 0, 0]), ("1R2T", [0.5, 0.58, 0]),
                                               ("3T", [0.5, 0.25, 0.5]), ("2T", [0.5, 0.58])])
def test_from_arrays_default_home_pose_is_the_exit_points_centre(pattern, expected):
    planar = pattern in ("1R2T", "2T")
    a = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1.0], [0.5, 0, 0.9]]) if planar else \
        np.array([[0, 0, 0], [1, 0, 0], [1, 0.5, 1], [0, 0.5, 1.0], [0.5, 0.5, 0], [0.5, 0, 1]])
    b = None if pattern in ("3T", "2T") else np.zeros_like(a) + [0.01, 0.0, 0.02]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)  # a made-up robot: only its home pose matters here
        robot = cdpr.Robot.from_arrays(a, b, t_min=0.0, t_max=100.0, ES=1e4, mass=0.1, inertia=[1e-3] * 3,
                                       motion_pattern=pattern)
    np.testing.assert_allclose(robot.home_pose, expected, atol=1e-15)


# The patterns as docs/conventions.md and docs/robot-files.md define them: the pose coordinates
# of each, written out here independently of the core's table.
PATTERN_COORDINATES = {"3R3T": ("x", "y", "z", "phi", "theta", "psi"), "1R2T": ("x", "z", "theta"),
                       "3T": ("x", "y", "z"), "2T": ("x", "z")}


@pytest.mark.parametrize("name", ["rowc", "planar5", "point5", "ipanema"])
def test_robot_pattern_object_against_the_conventions(name):
    """robot.pattern gives the facts of its motion pattern once: the coordinates as the docs
    define them, the screw rows they take, the translations among them, and the wrench rule
    (a 6-D wrench of the pattern's components back to its n values)."""
    robot = cdpr.load_robot(name)
    p = robot.pattern
    coords = PATTERN_COORDINATES[robot.motion_pattern]
    screw = ("x", "y", "z", "phi", "theta", "psi")
    assert p.name == str(p) == robot.motion_pattern and p.dof == robot.dof == len(coords)
    assert p.coordinate_names == coords and p.rows == tuple(screw.index(c) for c in coords)
    assert p.translation_names == tuple(c for c in coords if c in "xyz")
    assert [coords[i] for i in p.translation_rows] == list(p.translation_names)
    assert p.planar == ("y" not in coords) and p.point_mass == (len(p.translation_names) == p.dof)
    w = np.arange(1.0, p.dof + 1.0)
    full = p.base_wrench(w)
    assert full[list(p.rows)].tolist() == w.tolist() and np.count_nonzero(full) == p.dof
    assert p.pattern_wrench(full).tolist() == w.tolist()
    assert robot.pattern is cdpr.load_robot(name).pattern  # one object per pattern
    with pytest.raises(ValueError, match="motion_pattern: expected one of 3R3T"):
        type(p).named("4T")
