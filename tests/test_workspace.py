"""The workspace evaluator against independent oracles: scipy's HiGHS for the margin and closure
LPs, pair enumeration for the feasible polygon's area, numpy's eigenvalues for K, cdpr.solve's
SOTDA for the displacement quantities, and a fine scan along each ray for the boundary."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import linprog

import cdpr
from cdpr.analysis import Grid, wrench_set

from tda_oracles import lp_max_margin, polygon, problem

JET = np.array([0.0, 12.5, 0.0, 0.0, 0.0, 0.0])
ROBOTS = ["rowc", "planar5", "point5", "spatial7", "spatial9", "cogiro"]


def _load(name: str) -> cdpr.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        return cdpr.load_robot(name)


def _closure_lp(W: np.ndarray) -> float:
    """max s s.t. W t = 0, t_i >= s, sum t <= m, over t (m) and s."""
    n, m = W.shape
    c = np.r_[np.zeros(m), -1.0]
    A_ub = np.block([[-np.eye(m), np.ones((m, 1))], [np.ones((1, m)), np.zeros((1, 1))]])
    b_ub = np.r_[np.zeros(m), m]
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=np.c_[W, np.zeros(n)], b_eq=np.zeros(n),
                  bounds=[(None, None)] * (m + 1), method="highs")
    assert res.status == 0
    return -res.fun


def _centre(robot: cdpr.Robot) -> np.ndarray:
    rows = [i for i, c in enumerate(cdpr.patterns.coordinate_names(robot.motion_pattern)) if c in "xyz"]
    return robot.home_pose[rows]


def _sample(robot: cdpr.Robot, count: int, rng: np.random.Generator, spread: float = 1.0) -> np.ndarray:
    """Positions around the home pose, out to ``spread`` of the frame's half-span (so that both
    verdicts occur)."""
    g = Grid.over_frame(robot, 2)
    half = (np.array(g.upper) - np.array(g.lower)) / 2
    return _centre(robot) + rng.uniform(-spread, spread, (count, half.size)) * half


@pytest.mark.parametrize("name", ROBOTS)
def test_membership_and_margin_equal_the_lp_oracle(name, rng):
    robot = _load(name)
    pos = _sample(robot, 120, rng)
    w = rng.normal(0, 5, robot.dof)
    ws = cdpr.workspace(robot, pos, wrenches=w)
    ok = ws.status == "ok"
    assert ok.mean() > 0.9  # a few may fall on singular poses, none expected in practice
    margins = np.array([lp_max_margin(problem(robot, p, w)) if o else np.nan for p, o in zip(ws.poses, ok)])
    # Two LPs on the same data: their optima agree to the solvers' tolerance (1e-10 relative to the
    # tension scale, a few hundred N here), far below the margins' spread.
    scale = max(1.0, np.abs(robot.t_max).max())
    np.testing.assert_allclose(ws.margin[ok], margins[ok], atol=1e-7 * scale)
    tol = 1e-9 * scale
    assert np.array_equal(ws.feasible[ok], margins[ok] >= -tol)
    assert 0 < ws.feasible.sum() < len(pos)  # both verdicts met, so the check compares something


def test_a_wrench_box_is_feasible_iff_every_wrench_in_it_is(rowc, rng):
    box = {"lower": [-5, 0, -5, 0, 0, 0], "upper": [5, 25, 5, 0, 0, 0]}
    vertices = wrench_set("3R3T", box)
    assert vertices.shape == (8, 6)
    pos = _sample(rowc, 40, rng)
    ws = cdpr.workspace(rowc, pos, wrenches=box)
    inside = rng.uniform(np.array(box["lower"]), np.array(box["upper"]), (20, 6))
    for pose, feasible, margin in zip(ws.poses, ws.feasible, ws.margin):
        by_vertex = [lp_max_margin(problem(rowc, pose, v)) for v in vertices]
        assert margin == pytest.approx(min(by_vertex), abs=1e-6)
        if feasible:  # convexity: every wrench of the box is then feasible
            assert min(lp_max_margin(problem(rowc, pose, w)) for w in inside) >= min(by_vertex) - 1e-6
    assert 0 < ws.feasible.sum() < len(pos)


@pytest.mark.parametrize("name", ROBOTS)
def test_closure_index_equals_the_lp_oracle(name, rng):
    robot = _load(name)
    pos = _sample(robot, 25, rng, spread=1.5)
    ws = cdpr.workspace(robot, pos, quantities=["closure"])
    ok = ws.status == "ok"
    expected = np.array([_closure_lp(robot.wrench_matrix(p)) for p in ws.poses[ok]])
    # Both LPs are scaled to a mean tension of at most 1: their optima agree to about 1e-9.
    np.testing.assert_allclose(ws.quantities["closure"][ok], np.where(expected > 1e-10, expected, 0.0), atol=1e-8)
    if name == "cogiro":  # suspended: no cable pulls down, so no tensions balance each other
        assert np.all(expected < 1e-10)
    else:
        assert np.any(expected > 1e-3) and np.any(expected < 1e-10)  # inside and outside the closure workspace


def test_load_quantities_equal_independent_computations(rowc):
    pos = np.array([[1.5, 0.35, 0.59], [1.2, 0.36, 0.8], [1.8, 0.34, 0.45]])
    ws = cdpr.workspace(rowc, pos, wrenches=JET, quantities=["set_size", "k_min", "k_condition", "so_gain",
                                                               "directional_displacement_bary",
                                                               "directional_displacement_so",
                                                               "directional_displacement_is", "rule_gap"],
                        options={"nu": 0.5})
    for k, pose in enumerate(ws.poses):
        assert ws.quantities["set_size"][k] == pytest.approx(polygon(problem(rowc, pose, JET))["area"], rel=1e-9)
        t = cdpr.solve(rowc, pose, JET, "barycenter").tensions
        Ks = rowc.stiffness(pose, t)
        ev = np.linalg.eigvalsh((Ks + Ks.T) / 2)
        assert ws.quantities["k_min"][k] == pytest.approx(ev[0], rel=1e-9)
        assert ws.quantities["k_condition"][k] == pytest.approx(ev[-1] / ev[0], rel=1e-9)
        s = cdpr.solve(rowc, pose, JET, "sotda", nu=0.5)
        assert ws.quantities["directional_displacement_so"][k] == pytest.approx(s.sotda.directional_displacement_so, rel=1e-12)
        assert ws.quantities["directional_displacement_bary"][k] == pytest.approx(s.sotda.directional_displacement_bary, rel=1e-12)
        assert ws.quantities["directional_displacement_is"][k] == pytest.approx(s.sotda.directional_displacement_is, rel=1e-12)
        bary, so = abs(s.sotda.directional_displacement_bary), abs(s.sotda.directional_displacement_so)
        assert ws.quantities["so_gain"][k] == pytest.approx(100 * (bary - so) / bary, rel=1e-12)
        opt = cdpr.solve(rowc, pose, JET, "sotda", mode="optimal").sotda.directional_displacement_so
        assert ws.quantities["rule_gap"][k] == pytest.approx(so - abs(opt), abs=1e-12)
        assert ws.quantities["rule_gap"][k] >= -1e-12  # the optimum is at least as good as the rule


def test_a_frame_grid_shrinks_the_frame_and_refuses_to_grow_it(rowc):
    # inset per side, along the pattern's translations only (planar5: x and z; its y extent is 0)
    a = rowc.exit_points
    g = Grid.over_frame(rowc, 3, inset=0.05)
    np.testing.assert_allclose(g.lower, a.min(axis=0) + 0.05)
    np.testing.assert_allclose(g.upper, a.max(axis=0) - 0.05)
    planar = cdpr.load_robot("planar5")
    assert len(Grid.over_frame(planar, 3, inset=0.1).lower) == 2
    for bad in (-1.0, 0.22, float("nan")):  # rowc's frame is 0.42 m deep along y
        with pytest.raises(ValueError, match=r"inset: expected 0 to 0.21 m \(half the frame's extent along y"):
            Grid.over_frame(rowc, 3, inset=bad)


def test_results_do_not_depend_on_the_number_of_threads(rowc):
    g = Grid.over_frame(rowc, (9, 3, 7), inset=0.05)
    runs = [cdpr.workspace(rowc, g, wrenches=JET, quantities=["so_gain", "closure", "static"], threads=t)
            for t in (1, 2, 3)]
    for other in runs[1:]:
        assert np.array_equal(other.feasible, runs[0].feasible)
        assert np.array_equal(other.margin, runs[0].margin, equal_nan=True)
        for key, v in runs[0].quantities.items():
            assert np.array_equal(other.quantities[key], v, equal_nan=True), key


@pytest.mark.parametrize("name", ["rowc", "planar5", "point5", "spatial9"])
def test_ray_boundary_is_a_transition_within_tolerance(name):
    robot = _load(name)
    centre = _centre(robot)
    b = cdpr.workspace_boundary(robot, centre, 12, tolerance=1e-5)
    assert b.reached.all()
    inner = cdpr.workspace(robot, b.points - 2e-5 * b.directions)
    outer = cdpr.workspace(robot, b.points + 2e-5 * b.directions)
    assert inner.feasible.all() and not outer.feasible.any()
    # The first exit: a fine scan of every ray up to the boundary stays feasible.
    steps = np.linspace(0, 1, 200)[:, None, None] * (b.distance[None, :, None] - 2e-5) * b.directions[None]
    assert cdpr.workspace(robot, (centre + steps).reshape(-1, centre.size)).feasible.all()


@pytest.mark.parametrize("name", ["planar5", "point5", "spatial7", "spatial9", "rowc", "ipanema"])
def test_defaults_on_every_kind_of_robot(name):
    robot = _load(name)
    g = Grid.over_frame(robot, 6, inset=0.02)
    ws = cdpr.workspace(robot, g, quantities=["static", "closure"])
    assert ws.positions.shape == (6 ** g.positions.shape[1], g.positions.shape[1])
    assert ws.feasible.any() and 0 < ws.frame_fraction <= 1
    assert np.array_equal(ws.feasible, ws.quantities["static_feasible"])  # no wrench set: the static workspace
    home = cdpr.workspace(robot, _centre(robot)[None, :])
    assert home.feasible[0]
    ds = ws.dataset
    assert tuple(ds.feasible.dims) == tuple(cdpr.analysis.translation_names(robot.motion_pattern))
    assert ds.margin.attrs["units"] == "N"


def test_dataset_of_a_sample_has_a_point_dimension(rowc, rng):
    ws = cdpr.workspace(rowc, _sample(rowc, 10, rng), wrenches=JET, quantities=["so_gain"])
    ds = ws.dataset
    assert ds.feasible.dims == ("point",) and ds.sizes["point"] == 10
    np.testing.assert_array_equal(ds.x.values, ws.positions[:, 0])
    assert ds.attrs["robot"] == "rowc"


def test_singular_and_bad_input_named(rowc):
    point = _load("point5")
    at_exit = point.exit_points[:1]  # a cable of zero length
    ws = cdpr.workspace(point, at_exit)
    assert ws.status[0] == "singular" and not ws.feasible[0] and np.isnan(ws.margin[0])
    assert "zero length" in ws.message[0]
    with pytest.raises(ValueError, match=r"positions: expected an \(N, 3\)"):
        cdpr.workspace(rowc, [[1.0, 2.0]])
    with pytest.raises(ValueError, match="positions: row 1 is not finite"):
        cdpr.workspace(rowc, [[1.5, 0.35, 0.6], [np.nan, 0.3, 0.5]])
    with pytest.raises(ValueError, match="quantities: unknown 'volume'"):
        cdpr.workspace(rowc, [[1.5, 0.35, 0.6]], quantities=["volume"])
    with pytest.raises(ValueError, match="rule_gap needs SOTDA's optimal mode"):
        cdpr.workspace(_load("spatial9"), [[0.0, 0.0, 0.0]], wrenches=[1, 0, 0, 0, 0, 0], quantities=["rule_gap"])
    with pytest.raises(ValueError, match="wrenches: the box's lower fy exceeds"):
        cdpr.workspace(rowc, [[1.5, 0.35, 0.6]], wrenches={"lower": [0, 1, 0, 0, 0, 0], "upper": [0] * 6})
    with pytest.raises(ValueError, match="fy"):
        cdpr.workspace(_load("planar5"), [[0.0, 0.0]], wrenches=[0, 1, 0, 0, 0, 0])
    with pytest.raises(ValueError, match="orientation: the 3T pattern has no rotation"):
        cdpr.workspace(point, at_exit, orientation=[0.1])
    with pytest.raises(ValueError, match="options: unknown option"):
        cdpr.workspace(rowc, [[1.5, 0.35, 0.6]], wrenches=JET, quantities=["so_gain"], options={"mode": "grid"})
    with pytest.raises(ValueError, match="centre: .* is not in the wrench-feasible workspace"):
        cdpr.workspace_boundary(rowc, [10.0, 10.0, 10.0])
