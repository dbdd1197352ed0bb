"""SOTDA: ROWC at X0 against the reference numbers, the real-time rule against brute force over
the oracle polygon's vertices, "optimal" against a fine grid, the intermediate solution, and
continuity of the tensions along a straight path."""

import numpy as np
import pytest

import cdpr
import tda_oracles as oracle

WE = np.array([0.0, 50.0, 0.0, 0.0, 0.0, 0.0])


def dpy(robot, pose, t, dwe=WE, d=(0, 1, 0)):
    """d^T dp with dX = K(t)^-1 dw_e, from the (finite-difference-tested) stiffness."""
    return np.asarray(d) @ np.linalg.solve(robot.stiffness(pose, t), dwe)[:3]


def test_rowc_reference(rowc, rowc_ref):
    x0 = rowc_ref["pose"]
    sol = cdpr.solve(rowc, x0, WE, "sotda", nu=1.0)
    assert sol.status == "ok" and not sol.sotda.fallback_used
    np.testing.assert_allclose(sol.sotda.tensions_so, rowc_ref["sotda_vertices_tensions"], atol=1e-7)
    np.testing.assert_allclose(sol.sotda.tensions_bary, rowc_ref["barycenter_tensions"], atol=1e-7)
    assert sol.sotda.directional_displacement_so == pytest.approx(rowc_ref["sotda_vertices_dpy"], rel=1e-9)
    assert sol.sotda.directional_displacement_bary == pytest.approx(rowc_ref["barycenter_dpy"], rel=1e-9)
    assert abs(sol.sotda.directional_displacement_so) < abs(sol.sotda.directional_displacement_bary)
    # cables 4 and 5 at t_max
    np.testing.assert_allclose(sol.sotda.tensions_so[[3, 4]], 200.0, atol=1e-9)
    fp = cdpr.feasible_polygon(rowc, x0, WE)
    assert match(fp.tensions, np.array(rowc_ref["polygon_vertex_tensions_unordered"])) < 1e-7
    vertex_dpy = [dpy(rowc, x0, t) for t in fp.tensions]
    np.testing.assert_allclose(sorted(vertex_dpy), sorted(rowc_ref["polygon_vertex_dpy"]), rtol=1e-9)
    # the displacement reported is K^-1 dw_e at the IS tensions (nu = 1: the SO ones)
    np.testing.assert_allclose(sol.sotda.displacement_is, np.linalg.solve(rowc.stiffness(x0, sol.tensions), WE), rtol=1e-9,
                               atol=1e-15)


def match(A, B):
    D = np.linalg.norm(A[:, None, :] - B[None, :, :], axis=2)
    return max(D.min(axis=1).max(), D.min(axis=0).max())


def test_intermediate_solution_is_the_blend_and_feasible(rowc):
    for nu in np.linspace(0, 1, 11):
        sol = cdpr.solve(rowc, rowc.home_pose, WE, "sotda", nu=nu)
        np.testing.assert_allclose(sol.sotda.point_is, sol.sotda.point_bary + nu * (sol.sotda.point_so - sol.sotda.point_bary), atol=1e-12)
        np.testing.assert_allclose(sol.tensions, sol.sotda.tensions_bary + nu * (sol.sotda.tensions_so - sol.sotda.tensions_bary),
                                   atol=1e-9)
        assert np.all(sol.tensions >= rowc.t_min) and np.all(sol.tensions <= rowc.t_max)
    # the displacement decreases monotonically from the barycenter towards the SO solution here
    d = [cdpr.solve(rowc, rowc.home_pose, WE, "sotda", nu=nu).sotda.directional_displacement_is for nu in np.linspace(0, 1, 11)]
    assert np.all(np.diff(d) < 0)


def test_realtime_rule_and_optimal_against_brute_force():
    rng = np.random.default_rng(11)
    checked = gaps = 0
    for _ in range(80):
        robot, pose, wrench = oracle.random_case(rng)
        p = oracle.problem(robot, pose, wrench)
        poly = oracle.polygon(p)
        if len(poly["vertices"]) < 3:
            continue
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        tda = cdpr.TensionDistribution(robot, sotda_capacity=100 * 100)
        sol = tda.solve(pose, wrench, "sotda", direction=d, nu=1.0)
        assert sol.status == "ok"
        values = np.array([dpy(robot, pose, t, wrench, d) for t in poly["tensions"]])
        at_max = np.any(poly["tensions"] >= robot.t_max - 1e-9 * robot.t_max.max(), axis=1)
        pool = values[at_max] if at_max.any() else values
        assert sol.sotda.fallback_used == (not at_max.any())
        assert abs(sol.sotda.directional_displacement_so) == pytest.approx(np.abs(pool).min(), rel=1e-9, abs=1e-15)
        every = tda.solve(pose, wrench, "sotda", direction=d, mode="all_vertices")
        assert abs(every.sotda.directional_displacement_so) == pytest.approx(np.abs(values).min(), rel=1e-9, abs=1e-15)
        opt = tda.solve(pose, wrench, "sotda", direction=d, mode="optimal")
        grid = tda.solve(pose, wrench, "sotda", direction=d, mode="grid", grid=100)
        assert abs(opt.sotda.directional_displacement_so) <= abs(every.sotda.directional_displacement_so) + 1e-15  # "optimal" never worse than any vertex
        assert abs(opt.sotda.directional_displacement_so) <= abs(grid.sotda.directional_displacement_so) + 1e-15   # nor than a 100 x 100 grid
        assert abs(opt.sotda.directional_displacement_so) <= abs(sol.sotda.directional_displacement_so) + 1e-15
        gaps += abs(sol.sotda.directional_displacement_so) - abs(opt.sotda.directional_displacement_so) > 1e-12
        np.testing.assert_allclose(opt.sotda.directional_displacement_so, dpy(robot, pose, opt.sotda.tensions_so, wrench, d), rtol=1e-9, atol=1e-15)
        checked += 1
    assert checked > 20


def test_optimal_mode_on_rowc_is_not_worse_than_vertices(rowc):
    rng = np.random.default_rng(4)
    for _ in range(30):
        pose = rowc.home_pose + np.r_[rng.uniform(-0.5, 0.5), 0, rng.uniform(-0.15, 0.15), 0, 0, 0]
        v = cdpr.solve(rowc, pose, WE, "sotda")
        o = cdpr.solve(rowc, pose, WE, "sotda", mode="optimal")
        if v.status == "ok":
            assert abs(o.sotda.directional_displacement_so) <= abs(v.sotda.directional_displacement_so) + 1e-15


def test_tensions_are_continuous_along_a_straight_path(rowc):
    """ROWC, 1000 poses from x = 0.9 to 2.1 m (1.2 mm apart), 30 N along y, t_max = 200 N.
    Measure: the largest change of any cable's tension between consecutive poses. Bound: 1 N per
    step (the largest steps seen are 0.09 to 0.19 N); a jump between polygon vertices would be tens
    of newtons."""
    poses = np.linspace([0.9, 0.35, 0.59, 0, 0, 0], [2.1, 0.35, 0.59, 0, 0, 0], 1000)
    tda = cdpr.TensionDistribution(rowc)
    for method, options in (("barycenter", {}), ("qp", {}), ("dykstra", {}), ("sotda", {"nu": 0.9})):
        out = tda.solve_path(poses, [0, 30, 0, 0, 0, 0], method, **options)
        assert set(out.status) == {"ok"}
        step = np.abs(np.diff(out.tensions, axis=0)).max()
        assert step < 1.0, (method, step)
        # and solve_path equals pose-by-pose solves
        k = 437
        np.testing.assert_allclose(out.tensions[k], tda.solve(poses[k], [0, 30, 0, 0, 0, 0], method, **options).tensions,
                                   atol=1e-12)


def test_bad_options_are_named(rowc):
    with pytest.raises(ValueError, match=r"sotda: invalid input: nu must be in \[0, 1\]"):
        cdpr.solve(rowc, rowc.home_pose, WE, "sotda", nu=1.5)
    with pytest.raises(ValueError, match="unknown option"):
        cdpr.solve(rowc, rowc.home_pose, WE, "qp", nu=0.5)
    with pytest.raises(ValueError, match="unknown method"):
        cdpr.solve(rowc, rowc.home_pose, WE, "simplex")
    with pytest.raises(ValueError, match="unknown SOTDA mode"):
        cdpr.solve(rowc, rowc.home_pose, WE, "sotda", mode="best")
    with pytest.raises(ValueError, match="direction: must be a non-zero"):
        cdpr.solve(rowc, rowc.home_pose, WE, "sotda", direction=[0, 0, 0])
    with pytest.raises(ValueError, match=r"wrench: a 3R3T robot takes 6 values \[fx, fy, fz, mx, my, mz\], got 3"):
        cdpr.solve(rowc, rowc.home_pose, [0, 50, 0])
    with pytest.raises(ValueError, match=r"wrench: value 2 of 6 is not a finite number \(nan\)"):
        cdpr.solve(rowc, rowc.home_pose, [0, np.nan, 0, 0, 0, 0])
    with pytest.raises(ValueError, match="gradient: invalid input: .*p"):
        cdpr.solve(rowc, rowc.home_pose, WE, "gradient", p=0.5)  # an error, not a result of zeros
    sol = cdpr.solve(rowc, rowc.home_pose, [0, 3000, 0, 0, 0, 0], "sotda")
    assert sol.status == "infeasible" and np.all(np.isfinite(sol.tensions))
    with pytest.raises(ValueError, match="grid.2 exceeds the solver's candidate capacity"):
        cdpr.solve(rowc, rowc.home_pose, WE, "sotda", mode="grid", grid=2000)
    assert sol.message.startswith("infeasible:")


def test_planar_and_point_mass_robots_against_direct_displacements():
    """Reduced patterns: d^T dp reported by SOTDA equals d^T (translation of K^-1 dw_e) computed
    here, with the pattern's own rows (1R2T: [x, z, theta]; 3T: [x, y, z])."""
    for name, rows in (("planar5", {0: 0, 2: 1}), ("point5", {0: 0, 1: 1, 2: 2})):
        robot = cdpr.load_robot(name)
        w = np.zeros(robot.dof)
        w[0], w[1] = 5.0, -3.0
        for d in ((0, 0, 1), (1, 0, 1), (1, 0, 0)):
            d = np.asarray(d, float) / np.linalg.norm(d)
            for mode in ("vertices", "optimal"):
                sol = cdpr.solve(robot, robot.home_pose, w, "sotda", direction=d, nu=0.5, mode=mode)
                assert sol.status == "ok"
                for t, value in ((sol.tensions, sol.sotda.directional_displacement_is), (sol.sotda.tensions_so, sol.sotda.directional_displacement_so)):
                    dX = np.linalg.solve(robot.stiffness(robot.home_pose, t), w)
                    expected = sum(d[axis] * dX[row] for axis, row in rows.items())
                    assert value == pytest.approx(expected, rel=1e-9, abs=1e-15)
    planar = cdpr.load_robot("planar5")
    with pytest.raises(ValueError, match="direction d has no component along the translations"):
        cdpr.solve(planar, planar.home_pose, [5.0, 0, 0], "sotda", direction=(0, 1, 0))  # y is out of the plane


def test_planar_and_point_mass_robots():
    for name, d in (("planar5", (1, 0, 0)), ("point5", (0, 1, 0))):
        robot = cdpr.load_robot(name)
        w = np.zeros(robot.dof)
        w[0] = 5.0
        sol = cdpr.solve(robot, robot.home_pose, w, "sotda", direction=d, nu=1.0)
        assert sol.status == "ok"
        opt = cdpr.solve(robot, robot.home_pose, w, "sotda", direction=d, mode="optimal")
        assert abs(opt.sotda.directional_displacement_so) <= abs(sol.sotda.directional_displacement_so) + 1e-15
        assert abs(opt.sotda.directional_displacement_so) <= abs(opt.sotda.directional_displacement_bary) + 1e-15  # the vertex rule need not beat the barycenter


def test_option_values_of_the_wrong_type_are_named_errors():
    robot = cdpr.load_robot("rowc")
    td = cdpr.TensionDistribution(robot)
    w = np.zeros(6)
    for options, match in (({"mode": "grid", "grid": [1, 2]}, "grid: expected an integer"),
                           ({"mode": "grid", "grid": "abc"}, "grid: expected an integer"),
                           ({"direction": "abc"}, "direction: expected 3 numbers"),
                           ({"direction": [0.0, 0.0, 0.0]}, "direction: must be a non-zero vector")):
        with pytest.raises(ValueError, match=match):
            td.solve(robot.home_pose, w, "sotda", **options)
    with pytest.raises(ValueError, match="max_iterations: expected an integer from 1 to 2147483647"):
        td.solve(robot.home_pose, w, "qp", max_iterations=1e10)  # beyond a C++ int
    with pytest.raises(ValueError, match="t_ref: expected 8 numbers"):
        td.solve(robot.home_pose, w, "dykstra", t_ref="abc")


def test_a_huge_or_tiny_direction_is_a_direction():
    # d is normalised by the core: the largest double (whose norm overflows, also after Eigen's
    # stableNormalize) and 1e-200 (whose square underflows) along x + y give the tensions of d = (1, 1, 0).
    robot = cdpr.load_robot("rowc")
    td = cdpr.TensionDistribution(robot)
    w = np.array([0.0, 12.5, 0.0, 0.0, 0.0, 0.0])
    ref = td.solve(robot.home_pose, w, "sotda", direction=[1.0, 1.0, 0.0])
    for scale in (np.finfo(float).max, 1e-200):
        sol = td.solve(robot.home_pose, w, "sotda", direction=[scale, scale, 0.0])
        assert sol.status == "ok"
        np.testing.assert_allclose(sol.sotda.direction, [2**-0.5, 2**-0.5, 0.0], rtol=1e-15)
        np.testing.assert_allclose(sol.tensions, ref.tensions, rtol=0, atol=1e-12 * robot.t_max.max())


def test_a_pose_whose_lengths_overflow_is_named_so():
    # 1e291 m is a finite coordinate; the core says the lengths overflow, not "non-finite".
    robot = cdpr.load_robot("rowc")
    with pytest.raises(ValueError, match="cable lengths overflow"):
        cdpr.TensionDistribution(robot).solve([1e291, 0.35, 0.59, 0, 0, 0], np.zeros(6), "qp")


def test_cdpr_solve_keeps_a_solver_per_robot_and_thread_without_state_between_calls():
    import threading

    from cdpr.tension import solve as solve_module

    robot = cdpr.load_robot("rowc")
    x0, w = robot.home_pose, np.array([0.0, 12.5, 0.0, 0.0, 0.0, 0.0])
    fresh = cdpr.TensionDistribution(robot).solve(x0, w, "sotda", nu=0.4)
    first = cdpr.solve(robot, x0, w, "sotda", nu=0.4)
    cdpr.solve(robot, x0, 4 * w, "qp")  # another method and wrench through the same solver
    again = cdpr.solve(robot, x0, w, "sotda", nu=0.4)
    for sol in (first, again):
        np.testing.assert_array_equal(sol.tensions, fresh.tensions)
        np.testing.assert_array_equal(sol.sotda.candidates.points, fresh.sotda.candidates.points)
    mine = solve_module._solver(robot)
    assert solve_module._solver(robot) is mine
    other = []
    thread = threading.Thread(target=lambda: other.append(solve_module._solver(robot)))
    thread.start()
    thread.join()
    assert other[0] is not mine  # each thread its own (a solver's buffers are not shared)
    for _ in range(2 * solve_module._SOLVERS_KEPT):
        cdpr.solve(cdpr.load_robot("planar5"), [1.0, 0.7, 0.05], np.zeros(3), "qp")
    assert len(solve_module._SOLVERS.by_robot) == solve_module._SOLVERS_KEPT


@pytest.mark.parametrize("name", ["rowc", "planar5", "point5", "spatial7", "spatial9"])
def test_without_an_external_wrench_the_small_wrench_is_1_n_along_d_everywhere(name):
    """With no external wrench and no small_wrench, every candidate's d^T dp would be zero and the
    pick arbitrary (two cables at t_min on ROWC, "ok" with an empty message). The core takes 1 N
    along d (the pattern's lateral axis by default) and says so; solve, the workspace's SOTDA
    quantities and the controller's TDA then give the same tensions as with that wrench given,
    and the chosen vertex minimises |d^T dp| over the candidates (computed here from K(t)^-1)."""
    robot = cdpr.load_robot(name)
    home, zero = robot.home_pose, np.zeros(robot.dof)
    d = cdpr.patterns.default_direction(robot.motion_pattern)
    one_newton = cdpr.patterns.pattern_wrench(robot.motion_pattern, np.r_[d, 0, 0, 0])
    sol = cdpr.solve(robot, home, zero, "sotda", nu=1.0)
    given = cdpr.solve(robot, home, zero, "sotda", nu=1.0, small_wrench=one_newton)
    assert sol.status == given.status == "ok" and sol.sotda.small_wrench_assumed and not given.sotda.small_wrench_assumed
    np.testing.assert_array_equal(sol.sotda.small_wrench, one_newton)
    np.testing.assert_array_equal(sol.tensions, given.tensions)
    rows = list(cdpr.patterns.rows(robot.motion_pattern))
    K = [robot.stiffness(home, t) for t in sol.sotda.candidates.tensions]
    free = [k for k in rows if k < 3]
    dpd = [np.asarray(d)[free] @ np.linalg.solve(k, one_newton)[[rows.index(c) for c in free]] for k in K]
    assert np.abs(dpd).max() > 0
    assert abs(dpd[sol.sotda.candidates.chosen]) == pytest.approx(np.abs(dpd).min(), rel=1e-9)
    position = home[[rows.index(c) for c in range(3) if c in rows]][None, :]
    ws = cdpr.workspace(robot, position, wrenches=zero, quantities=["so_gain"], options={"nu": 1.0})
    explicit = cdpr.workspace(robot, position, wrenches=zero, quantities=["so_gain"],
                              options={"nu": 1.0, "small_wrench": one_newton})
    np.testing.assert_array_equal(ws.dataset.so_gain.values, explicit.dataset.so_gain.values)
    # the controller's TDA (encoders at the home pose's lengths, holding it): the same tensions
    l0 = robot.cable_lengths(home)
    ticks = []
    for options in ({}, {"small_wrench": one_newton}):
        controller = cdpr.Controller(robot, cdpr.SimulationSettings(tda=options), method="sotda", nu=1.0)
        controller.reset(home, sol.sotda.tensions_bary)
        ticks.append(controller.update(l0, np.zeros(robot.n_cables), home).tensions)
    np.testing.assert_array_equal(ticks[0], ticks[1])
