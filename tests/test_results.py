"""The tension distribution's result classes (tension/results.py over the core's bound results):
their numbers against independent checks (equilibrium W t = f, each vertex's cables on the
bounds they name, the path against pose-by-pose solves), and their behaviour as values (read-only,
equal by value, a repr, pickled whole)."""

import pickle

import numpy as np
import pytest

import cdpr
from test_polytope_centroid import rowc_with_symmetric_cables

WRENCH = {"rowc": [0.0, 12.5, 0.0, 0.0, 0.0, 0.0], "planar5": [3.0, 0.0, 0.0], "point5": [0.0, 2.0, 0.0]}


def balanced(robot: cdpr.Robot, pose, wrench) -> np.ndarray:
    """f = -(w_e + w_g), the wrench the cables must balance (conventions.md)."""
    return -(np.asarray(wrench, float) + robot.gravity_wrench(pose))


@pytest.mark.parametrize("name", ["rowc", "planar5", "point5"])
@pytest.mark.parametrize("method", ["barycenter", "sotda", "closed_form", "qp", "optimally_safe"])
def test_solutions_hold_the_platform_and_behave_as_values(name, method):
    robot = cdpr.load_robot(name)
    pose, w = robot.home_pose, WRENCH[name]
    sol = cdpr.solve(robot, pose, w, method)
    assert sol.status == "ok" and sol.method == method
    W = robot.wrench_matrix(pose)
    f = balanced(robot, pose, w)
    # Equilibrium to rounding of the tension scale (the solvers project onto W t = f exactly).
    scale = np.abs(sol.tensions).max()
    assert np.abs(W @ sol.tensions - f).max() <= 1e-9 * scale
    assert sol.residual == pytest.approx(np.linalg.norm(W @ sol.tensions - f), abs=1e-9 * scale)
    assert np.all(sol.tensions >= robot.t_min - 1e-9 * scale) and np.all(sol.tensions <= robot.t_max + 1e-9 * scale)
    assert (sol.margin is not None) == (method == "optimally_safe") and (sol.sotda is not None) == (method == "sotda")
    if method == "optimally_safe":  # the distance to the nearest limit, as the tensions show it
        assert sol.margin == pytest.approx(np.min(np.minimum(sol.tensions - robot.t_min, robot.t_max - sol.tensions)),
                                           abs=1e-9 * scale)
    if method == "sotda":
        d = sol.sotda
        np.testing.assert_array_equal(d.tensions_is, sol.tensions)  # nu = 0: t_IS is the barycenter's
        np.testing.assert_array_equal(d.tensions_bary, cdpr.solve(robot, pose, w, "barycenter").tensions)
        assert not d.tensions_so.flags.writeable and d.candidates.tensions.shape == (len(d.candidates.points),
                                                                                     robot.n_cables)
        np.testing.assert_array_equal(d.candidates.tensions[d.candidates.chosen], d.tensions_so)
    # values: equal to the same solve, unequal to another, read-only, printed, pickled whole
    again = cdpr.solve(robot, pose, w, method)
    assert again == sol and not (again != sol)
    assert cdpr.solve(robot, pose, 2 * np.asarray(w), method) != sol
    with pytest.raises(AttributeError, match="read-only"):
        sol.tensions = np.zeros(robot.n_cables)
    text = repr(sol)
    assert text.startswith("TdaSolution(method=") and "status='ok'" in text
    copy = pickle.loads(pickle.dumps(sol))
    assert copy == sol and type(copy) is type(sol)


def test_feasible_set_vertices_sit_on_the_bounds_they_name():
    """Every redundancy the core enumerates (2 on ROWC, 3 and 4 with extra cables): at each
    vertex, the cables ``active`` names are at the bound ``bounds`` names, every other tension is
    within its limits, and W t = f holds."""
    for robot in (cdpr.load_robot("rowc"), rowc_with_symmetric_cables(1), rowc_with_symmetric_cables(2)):
        pose = robot.home_pose
        fs = cdpr.feasible_set(robot, pose, np.zeros(6))
        r = robot.redundancy
        assert fs.status == "ok" and fs.dimension == r and fs.active.shape == fs.bounds.shape == (len(fs.vertices), r)
        W, f = robot.wrench_matrix(pose), balanced(robot, pose, np.zeros(6))
        scale = robot.t_max.max()
        for t, cables, which in zip(fs.tensions, fs.active, fs.bounds):
            bound = np.where(which == "min", robot.t_min[cables], robot.t_max[cables])
            np.testing.assert_allclose(t[cables], bound, atol=1e-9 * scale)
            assert np.all(t >= robot.t_min - 1e-9 * scale) and np.all(t <= robot.t_max + 1e-9 * scale)
            assert np.abs(W @ t - f).max() <= 1e-9 * scale
        np.testing.assert_allclose(fs.tensions, fs.tensions_at(fs.vertices), atol=1e-12 * scale)
        assert fs == cdpr.feasible_set(robot, pose, np.zeros(6)) and repr(fs).startswith("FeasibleSet(")


def test_path_solution_is_the_pose_by_pose_solves():
    robot = cdpr.load_robot("rowc")
    tda = cdpr.TensionDistribution(robot)
    poses = robot.home_pose + np.outer(np.linspace(-0.2, 0.2, 5), [1, 0, 0.5, 0, 0, 0])
    poses[2] = [1e3, 0.35, 0.59, 0, 0, 0]  # far outside the frame: infeasible, with its message
    w = WRENCH["rowc"]
    path = tda.solve_path(poses, w, "sotda", nu=0.5)
    for k, pose in enumerate(poses):
        one = tda.solve(pose, w, "sotda", nu=0.5)
        np.testing.assert_array_equal(path.tensions[k], one.tensions)
        assert (path.status[k], path.message[k]) == (one.status, one.message)
        assert path.directional_displacement[k] == one.sotda.directional_displacement_is
    assert path.status[2] != "ok" and path.message[2] != ""
    assert pickle.loads(pickle.dumps(path)) == path and tda.solve_path(poses, w, "barycenter").directional_displacement is None
