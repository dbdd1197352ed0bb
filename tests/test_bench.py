"""`cdpr bench`: its comparisons are only reported when both sides agree, so the generic solvers
must find cdpr's tensions: the minimum 2-norm QP by quadprog, proxsuite, OSQP, Clarabel and SLSQP,
and the minimum 1-norm LP by HiGHS, on ROWC and the seeded random robots (an independent oracle
of cdpr's qp and lp as well); and the command writes its records."""

from __future__ import annotations

import json

import numpy as np
import pytest

import cdpr
from cdpr.bench.cases import cases, random_spatial_robot
from cdpr.bench.generic import closed_form_numpy, lp_solvers, qp_solvers
from cdpr.cli import main


# By index, not by case: robots held by pytest's parameters until the interpreter exits are
# reported by nanobind as leaked at shutdown.
@pytest.mark.parametrize("index", range(6))
def test_generic_solvers_find_cdprs_tensions(index):
    case = cases(quick=True)[index]
    robot = case.robot
    W = robot.wrench_matrix(case.pose)
    f = -(case.wrench + robot.gravity_wrench(case.pose))
    scale = max(1.0, float(np.abs(robot.t_max).max()))
    qp = cdpr.solve(robot, case.pose, case.wrench, "qp")
    assert qp.status == "ok"
    solvers = qp_solvers(W, f, robot.t_min, robot.t_max)
    assert "scipy-slsqp" in solvers  # at least one oracle everywhere (scipy is a test dependency)
    for name, call in solvers.items():
        # the solvers are asked for 1e-10; the interior-point ones end within about 1e-8 of the scale
        np.testing.assert_allclose(call(), qp.tensions, atol=1e-6 * scale, err_msg=name)
    lp = cdpr.solve(robot, case.pose, case.wrench, "lp")
    for name, call in lp_solvers(W, f, robot.t_min, robot.t_max).items():
        t = call()
        assert t.sum() == pytest.approx(lp.tensions.sum(), abs=1e-6 * scale), name  # optimal faces may differ
    cf = cdpr.solve(robot, case.pose, case.wrench, "closed_form")
    np.testing.assert_allclose(closed_form_numpy(W, f, robot.t_min, robot.t_max)(), cf.tensions, atol=1e-9 * scale)


def test_random_robots_are_seeded_and_usable():
    a, b = random_spatial_robot(10), random_spatial_robot(10)
    np.testing.assert_array_equal(a.exit_points, b.exit_points)
    assert cdpr.solve(a, a.home_pose, np.zeros(6), "qp").status == "ok"


def test_cdpr_bench_quick_writes_its_records(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out), "--markdown", str(tmp_path / "bench.md")]) == 0
    result = json.loads(out.read_text())
    records = result["records"]
    keys = {"method", "case", "implementation", "m", "us_per_call_median", "us_per_call_p99", "agrees", "allocations"}
    assert all(keys <= set(r) for r in records)
    compared = [r for r in records if r["agrees"] is not None]
    assert compared and all(r["agrees"] for r in compared), [r for r in compared if not r["agrees"]]
    assert {"cdpr-cpp", "cdpr-python", "cdpr-batch", "scipy-slsqp", "highs"} <= {r["implementation"] for r in records}
    assert all(r["us_per_call_median"] > 0 for r in records)
    assert "| qp | rowc X0" in (tmp_path / "bench.md").read_text()
