"""Swivelling pulleys through the Python API, against independent references: the tangent point
found by scipy's root finder on the tangency condition, finite differences of the lengths (-W^T)
and of the cables' wrench at fixed unstrained lengths (K), the point-exit limit r_p -> 0, forward
geometry's round trip, the robot file's checks and round trip, and the solvers on robots of every
pattern with pulleys."""
import numpy as np
import pytest
from scipy.optimize import brentq

import cdpr
from cdpr.io import save_yaml
from cdpr.model.robot import MODELS_DIR

SHIPPED = ["rowc", "planar5", "point5", "spatial7", "spatial9"]


def with_pulleys(robot: cdpr.Robot, radius: float = 0.03) -> cdpr.Robot:
    """The robot with a pulley at every exit point, its swivel axis vertical (+z: in the plane of
    the planar patterns too), or along x for a cable that hangs (nearly) straight down its
    vertical, whose anchor would sit on a vertical axis."""
    B = robot.tangent_points(robot.home_pose) - robot.cable_vectors(robot.home_pose)
    hanging = np.linalg.norm((B - robot.exit_points)[:, :2], axis=1) < 0.1
    axes = np.where(hanging[:, None], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    return robot.replace(pulley_radius=radius, pulley_axis=axes)


def screw_step(robot: cdpr.Robot, q: np.ndarray, j: int, h: float) -> np.ndarray:
    """q moved by h along the pattern's screw coordinate j (R <- exp([dphi]x) R for rotations)."""
    pattern = robot.pattern
    if robot.motion_pattern == "3R3T":
        from scipy.spatial.transform import Rotation
        R = Rotation.from_euler("ZYX", q[[5, 4, 3]])
        out = q.copy()
        if j < 3:
            out[j] += h
        else:
            w = np.zeros(3)
            w[j - 3] = h
            out[[5, 4, 3]] = (Rotation.from_rotvec(w) * R).as_euler("ZYX")
        return out
    out = q.copy()
    out[j] += h  # 1R2T (x, z, theta about y: rotations about one axis add), 3T, 2T
    assert pattern.dof == len(q)
    return out


def tangent_by_root(a, e, r, B):
    """The wrap angle, tangent point and length by brentq on (B - T).(T - C) = 0 along the circle,
    T(phi) = C + r (-cos phi n + sin phi e), where the cable leaves along its travel direction."""
    d = B - a
    n = d - d.dot(e) * e
    n /= np.linalg.norm(n)
    C = a + r * n
    T = lambda phi: C + r * (-np.cos(phi) * n + np.sin(phi) * e)
    f = lambda phi: (B - T(phi)).dot(T(phi) - C)
    grid = np.linspace(0.0, 2 * np.pi, 4001)
    for lo, hi in zip(grid[:-1], grid[1:]):
        mid = 0.5 * (lo + hi)
        leaves_forward = (B - T(mid)).dot(np.sin(mid) * n + np.cos(mid) * e) > 0
        if np.sign(f(lo)) != np.sign(f(hi)) and leaves_forward:
            phi = brentq(f, lo, hi, xtol=1e-15, rtol=1e-15)
            return phi, T(phi), r * phi + np.linalg.norm(B - T(phi))
    raise AssertionError("no tangent found")


def test_lengths_and_directions_match_a_tangent_found_numerically():
    robot = cdpr.load_robot("rowc_pulleys")
    rng = np.random.default_rng(1)
    poses = robot.home_pose + rng.uniform(-1, 1, (10, 6)) * [0.3, 0.1, 0.3, 0.3, 0.3, 0.3]
    for q in poses:
        lengths, u, T = robot.cable_lengths(q), robot.unit_vectors(q), robot.tangent_points(q)
        _, wrap = robot.pulley_angles(q)
        B = T - robot.cable_vectors(q)  # the free segment ends at p + R b_i^p
        radial = (B - robot.exit_points) - np.sum((B - robot.exit_points) * robot.pulley_axis, axis=1)[:, None] * robot.pulley_axis
        np.testing.assert_allclose(robot.swivel_directions(q), radial / np.linalg.norm(radial, axis=1)[:, None], atol=1e-14)
        np.testing.assert_allclose(B, q[:3] + robot.anchor_points @ cdpr.rotation_matrix(q).T, atol=1e-14)
        for i in range(robot.n_cables):
            phi, T_ref, l_ref = tangent_by_root(robot.exit_points[i], robot.pulley_axis[i], robot.pulley_radius[i], B[i])
            # brentq to 1e-15 relative on a condition with slope ~ r |B - C|: angles to ~1e-13
            assert abs(wrap[i] - phi) < 1e-12
            np.testing.assert_allclose(T[i], T_ref, atol=1e-13)
            assert abs(lengths[i] - l_ref) < 1e-13
            np.testing.assert_allclose(u[i], (T_ref - B[i]) / np.linalg.norm(T_ref - B[i]), atol=1e-12)


@pytest.mark.parametrize("name", SHIPPED)
def test_finite_differences_of_the_lengths_give_minus_w_transposed(name):
    robot = with_pulleys(cdpr.load_robot(name))
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(5):
        q = robot.home_pose + rng.uniform(-0.1, 0.1, robot.dof)
        W = robot.wrench_matrix(q)
        J = np.array([(robot.cable_lengths(screw_step(robot, q, j, h)) - robot.cable_lengths(screw_step(robot, q, j, -h)))
                      / (2 * h) for j in range(robot.dof)])
        # central differences over 1e-6 m: h^2 l''' / 6 ~ 1e-12 plus round-off 1e-16 / 1e-6
        np.testing.assert_allclose(J, -W, atol=1e-8)


@pytest.mark.parametrize("name", SHIPPED)
def test_stiffness_matches_finite_differences_of_the_cable_wrench(name):
    """K = -d(W t + w_g)/dX with t_i = t_i0 + k_i (l_i - l_i0) (elastic cables at fixed unstrained
    lengths, k_i frozen at the reference pose), by central differences."""
    robot = with_pulleys(cdpr.load_robot(name))
    rng = np.random.default_rng(3)
    h = 1e-5
    for _ in range(3):
        q = robot.home_pose + rng.uniform(-0.1, 0.1, robot.dof)
        t0 = rng.uniform(20, 150, robot.n_cables)
        k, l0 = robot.cable_stiffness(q), robot.cable_lengths(q)

        def wrench(x):
            t = t0 + k * (robot.cable_lengths(x) - l0)
            return robot.wrench_matrix(x) @ t + robot.gravity_wrench(x)

        K_fd = -np.array([(wrench(screw_step(robot, q, j, h)) - wrench(screw_step(robot, q, j, -h))) / (2 * h)
                          for j in range(robot.dof)]).T
        K = robot.stiffness(q, t0)
        # the differences' truncation error h^2 / 6 |K'''| ~ 1e-10 of |K|
        assert np.linalg.norm(K - K_fd) < 1e-7 * np.linalg.norm(K_fd)


def test_a_vanishing_radius_gives_the_point_exit_model():
    rowc = cdpr.load_robot("rowc")
    tiny, zero = with_pulleys(rowc, 1e-13), with_pulleys(rowc, 0.0)
    assert tiny.has_pulleys and not zero.has_pulleys
    rng = np.random.default_rng(4)
    q = rowc.home_pose + rng.uniform(-0.1, 0.1, (5, 6))
    t = rng.uniform(20, 150, (5, 8))
    np.testing.assert_allclose(tiny.cable_lengths(q), rowc.cable_lengths(q), atol=1e-12, rtol=0)
    np.testing.assert_allclose(tiny.wrench_matrix(q), rowc.wrench_matrix(q), atol=1e-12, rtol=0)
    K, K_tiny = rowc.stiffness(q, t), tiny.stiffness(q, t)
    assert np.abs(K_tiny - K).max() < 1e-12 * np.abs(K).max()
    # radius 0: the point exit itself, bit for bit
    assert np.array_equal(zero.cable_lengths(q), rowc.cable_lengths(q))
    assert np.array_equal(zero.stiffness(q, t), rowc.stiffness(q, t))


def test_forward_geometry_recovers_the_pose_from_wrapped_lengths():
    robot = cdpr.load_robot("rowc_pulleys")
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = robot.home_pose + rng.uniform(-1, 1, 6) * [0.2, 0.05, 0.2, 0.2, 0.2, 0.2]
        res = robot.forward_geometry(robot.cable_lengths(q))
        assert res.status == "ok", res.message
        np.testing.assert_allclose(res.pose, q, atol=1e-9)


def test_singular_routes_are_named_errors_and_statuses():
    robot = cdpr.load_robot("rowc_pulleys")
    # cable 1's anchor (0.1, -0.05, -0.15) on its vertical swivel axis through (3, 0.14, 1.5)
    q = np.array([2.9, 0.19, 1.0, 0, 0, 0])
    with pytest.raises(ValueError, match="on its pulley's swivel axis"):
        robot.cable_lengths(q)
    sol = cdpr.TensionDistribution(robot).solve(q, np.zeros(6), "barycenter")
    assert sol.status == "singular" and "swivel axis" in sol.message
    assert np.all(np.isfinite(sol.tensions))
    # cable 1's anchor 1 cm from its pulley's centre (3 - 0.02, 0.14, 1.5): inside the circle
    q_in = np.array([3.0 - 0.02 - 0.1, 0.14 + 0.05, 1.5 + 0.15 + 0.01, 0, 0, 0])
    with pytest.raises(ValueError, match="inside its pulley circle"):
        robot.pulley_angles(q_in)


def _file(tmp_path, cables_extra: str = "", defaults_extra: str = "", pattern_file: str = "rowc"):
    text = (MODELS_DIR / f"{pattern_file}.yaml").read_text()
    text = text.replace("defaults:\n", "defaults:\n" + defaults_extra, 1)
    if cables_extra:
        text = text.replace("anchor_point: [ 0.1, -0.05, -0.15]}", "anchor_point: [ 0.1, -0.05, -0.15], " + cables_extra + "}", 1)
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("defaults_extra, cable_extra, field", [
    ("  pulley: {radius: -0.01, axis: [0, 0, 1]}\n", "", "defaults.pulley.radius: must be >= 0"),
    ("  pulley: {radius: 0.02, axis: [0, 0, 0]}\n", "", "defaults.pulley.axis: the zero vector"),
    ("  pulley: {radius: 0.02}\n", "", "cables[0].pulley.axis: required key is missing"),
    ("  pulley: {radius: 0.02, axis: [0, 0, 1], colour: red}\n", "", "defaults.pulley: unknown key"),
    ("", "pulley: {axis: [0, 0, 1]}", "cables[0].pulley.radius: required key is missing"),
    ("", "pulley: {radius: 0.02, axis: [0, 0, .nan]}", "cables[0].pulley.axis: not a finite number"),
])
def test_robot_file_pulleys_are_checked_naming_the_field(tmp_path, defaults_extra, cable_extra, field):
    with pytest.raises(cdpr.RobotFileError, match=field.replace(".", r"\.").replace("[", r"\[").replace("]", r"\]")):
        cdpr.load_robot(_file(tmp_path, cable_extra, defaults_extra))


def test_a_planar_pulley_axis_stays_in_the_plane(tmp_path):
    with pytest.raises(cdpr.RobotFileError, match=r"pulley\.axis: a planar pattern"):
        with_pulleys(cdpr.load_robot("planar5")).replace(pulley_axis=[0.0, 0.5, 1.0])
    # [x, z] is accepted as for points
    text = (MODELS_DIR / "planar5.yaml").read_text().replace("defaults:\n", "defaults:\n  pulley: {radius: 0.02, axis: [3, 4]}\n", 1)
    (tmp_path / "p.yaml").write_text(text)
    np.testing.assert_array_equal(cdpr.load_robot(tmp_path / "p.yaml").pulley_axis[0], [0.6, 0, 0.8])


def test_cable_keys_override_the_defaults_key_by_key(tmp_path):
    robot = cdpr.load_robot(_file(tmp_path, "pulley: {radius: 0.05}", "  pulley: {radius: 0.02, axis: [0, 0, 2]}\n"))
    assert robot.pulley_radius.tolist() == [0.05] + [0.02] * 7
    np.testing.assert_array_equal(robot.pulley_axis, np.tile([0.0, 0.0, 1.0], (8, 1)))  # normalised
    point = cdpr.load_robot(_file(tmp_path, "pulley: {radius: 0}", "  pulley: {radius: 0.02, axis: [0, 0, 1]}\n"))
    rowc, pulleys = cdpr.load_robot("rowc"), cdpr.load_robot("rowc_pulleys")
    q = rowc.home_pose
    assert point.cable_lengths(q)[0] == rowc.cable_lengths(q)[0]  # cable 1 leaves from its exit point
    assert point.cable_lengths(q)[1] == pulleys.cable_lengths(q)[1]
    assert point.pulley_angles(q)[1][0] == 0.0


@pytest.mark.parametrize("name", ["rowc_pulleys", "planar5"])
def test_a_saved_robot_with_pulleys_reads_back_equal(tmp_path, name):
    robot = cdpr.load_robot(name)
    if not robot.has_pulleys:
        robot = with_pulleys(robot).replace(pulley_radius=np.linspace(0.0, 0.04, robot.n_cables))
    back = cdpr.load_robot(save_yaml(robot, tmp_path / "r.yaml"))
    np.testing.assert_array_equal(back.pulley_radius, robot.pulley_radius)
    np.testing.assert_array_equal(back.pulley_axis, robot.pulley_axis)
    np.testing.assert_array_equal(back.cable_lengths(robot.home_pose), robot.cable_lengths(robot.home_pose))


@pytest.mark.parametrize("name", SHIPPED)
def test_tension_distributions_hold_the_platform_over_pulleys(name):
    """Every robot kind with pulleys: the barycenter and SOTDA tensions satisfy W t = f with the
    pulleys' W, within the limits; the feasible set's vertices hold their bounds."""
    robot = with_pulleys(cdpr.load_robot(name))
    tda = cdpr.TensionDistribution(robot)
    q = robot.home_pose
    w_e = np.zeros(robot.dof)
    f = -(w_e + robot.gravity_wrench(q))
    W = robot.wrench_matrix(q)
    for method in ("barycenter", "sotda", "qp", "closed_form"):
        if method == "sotda" and robot.redundancy < 1:
            continue
        sol = tda.solve(q, w_e, method)
        assert sol.status == "ok", (method, sol.message)
        np.testing.assert_allclose(W @ sol.tensions, f, atol=1e-9 * np.abs(robot.t_max).max())
        assert np.all(sol.tensions >= robot.t_min - 1e-9) and np.all(sol.tensions <= robot.t_max + 1e-9)


def _settled_and_static(robot: cdpr.Robot, we: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pose where the built-in plant settles under ``we`` ramped in smoothly (locked winches),
    and the root of the full nonlinear statics W(X) t(X) + w_e + w_g = 0 by scipy, with the cable
    law written here: t_i = (l_i(X) - l0_i) / ((l0_i + l_extra,i) / E S + 1 / k_frame,i) (the
    cable and the frame's spring in series) at the locked unstrained lengths."""
    from scipy.optimize import root
    from cdpr import trajectory
    ramp = 1.0
    smooth = lambda s: 0.0 if s <= 0 else 1.0 if s >= 1 else s ** 3 * (10 - 15 * s + 6 * s * s)
    # zeta = 0.5: the lateral mode, across the cables, is damped only by their small angles
    settings = cdpr.SimulationSettings(plant=cdpr.PlantParameters(damping_ratio=0.5, winches_locked=True))
    wrench = cdpr.ExternalWrench.function(lambda t, state: smooth(t / ramp) * we)
    res = cdpr.simulate(robot, trajectory.hold(robot.home_pose, 3.0), settings, wrench=wrench, method="barycenter")
    assert res.events.get("slack_ticks", 0) == 0
    t0, l_home = res.tensions[0], robot.cable_lengths(robot.home_pose)
    ES, le, c = robot.ES, robot.l_extra, 1.0 / robot.frame_stiffness
    l0 = (ES * (l_home - t0 * c) - t0 * le) / (ES + t0)  # t0 = (l - l0) / ((l0 + le) / ES + c)

    def statics(x):
        t = np.maximum(0.0, (robot.cable_lengths(x) - l0) / ((l0 + le) / ES + c))
        return robot.wrench_matrix(x) @ t + we + robot.gravity_wrench(x)

    static = root(statics, robot.home_pose, tol=1e-12)
    assert np.abs(statics(static.x)).max() < 1e-8, static.message
    return res.pose[-1], static.x


def test_the_plant_settles_at_the_static_equilibrium_over_pulleys_and_frame_springs():
    """Locked winches, 12.5 N along y: the built-in plant (its own cable forces over the pulleys,
    through the frame's springs, integrated) settles where the independent statics put it; the
    pulleys and the frame springs each move that equilibrium far more than the agreement."""
    we = np.array([0.0, 12.5, 0.0, 0.0, 0.0, 0.0])
    settled = {}
    for name in ("rowc", "rowc_pulleys"):
        for frame in (np.inf, 2e5):
            robot = cdpr.load_robot(name).replace(frame_stiffness=frame)
            simulated, static = _settled_and_static(robot, we)
            # the ringing left 2 s after the ramp (measured: 3e-8 m) and the integrator's error
            assert np.abs(simulated - static).max() < 1e-7, (name, frame, simulated - static)
            settled[name, frame] = simulated[1] - robot.home_pose[1]
    assert abs(settled["rowc_pulleys", np.inf] - settled["rowc", np.inf]) > 1e-5
    assert abs(settled["rowc", 2e5] - settled["rowc", np.inf]) > 1e-5


def test_swivel_angles_turn_with_the_anchor_and_paths_follow_the_route():
    """Turning the platform's position about a pulley's vertical axis by an angle turns that
    pulley's swivel angle by the same angle and leaves its wrap unchanged; the drawn path runs
    A -> arc -> T -> B with the wrapped length."""
    robot = cdpr.load_robot("rowc_pulleys")
    q = robot.home_pose.copy()
    a = robot.exit_points[2]  # cable 3, axis +z through a
    swivel0, wrap0 = robot.pulley_angles(q)
    for turn in (0.05, -0.1):
        c, s = np.cos(turn), np.sin(turn)
        q1 = q.copy()
        q1[:2] = a[:2] + np.array([[c, -s], [s, c]]) @ (q[:2] - a[:2])
        q1[5] = turn  # the platform turns with it, so B_3 keeps its place relative to a
        swivel, wrap = robot.pulley_angles(q1)
        assert abs(np.angle(np.exp(1j * (swivel[2] - swivel0[2] - turn)))) < 1e-12
        assert abs(wrap[2] - wrap0[2]) < 1e-12
    path = robot.cable_paths(q, arc_points=200)
    np.testing.assert_allclose(path[:, 0], robot.exit_points, atol=1e-15)
    np.testing.assert_allclose(path[:, -2], robot.tangent_points(q), atol=1e-15)
    np.testing.assert_allclose(path[:, -1], robot.tangent_points(q) - robot.cable_vectors(q), atol=1e-15)
    # the polyline's length: the arc's chords fall short of r beta by r beta^3 / (24 k^2)
    drawn = np.linalg.norm(np.diff(path, axis=1), axis=2).sum(axis=1)
    np.testing.assert_allclose(drawn, robot.cable_lengths(q), atol=1e-6)
    with pytest.raises(ValueError, match="arc_points"):
        robot.cable_paths(q, arc_points=1)
