"""`cdpr reproduce --quick`: the report's numbers are consistent with independent computations,
and two runs give byte-identical CSV/JSON."""

import json
import filecmp

import numpy as np
import pytest

import cdpr
from cdpr.cli import main
from figure_checks import checked_saves

X0 = np.array([1.5, 0.35, 0.59, 0, 0, 0])


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """The quick reproduction, every figure checked as it is saved (tests/figure_checks.py):
    its folder, its results and {figure file: problems}."""
    out = tmp_path_factory.mktemp("repro")
    with checked_saves() as figures:
        assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    return out, json.loads((out / "results.json").read_text()), figures


@pytest.fixture(scope="module")
def run(saved):
    return saved[:2]


def test_every_figure_is_drawn_whole(saved):
    """No text off the canvas, nothing clipped by its axes, no colour bar far from its plot, in
    every figure of the report (PNG and SVG)."""
    figures = saved[2]
    assert {f for f in figures if f.endswith(".png")} >= {"fig_map.png", "fig_static.png", "fig_trajectory_tensions.png",
                                                           "fig_trajectory_path.png", "fig_water_jet.png",
                                                           "fig_workspace_cloud.png", "fig_sensitivity.png",
                                                           "fig_prototype_gap.png"}
    assert {name: problems for name, problems in figures.items() if problems} == {}


def test_required_keys(run):
    _, r = run
    for key in ("map.dpy_min_mm", "map.dpy_max_mm", "map.vertices_dpy_mm", "static.nu", "static.model_mm",
                "static.locked_mm", "static.closed_loop_mm", "static.reduction_pct", "trajectory.nu_0.mean_tension",
                "trajectory.nu_0.top2_cables", "trajectory.nu_0_9.mean_tension", "trajectory.nu_0_9.top2_cables",
                "trajectory.nu_0.max_step_N", "trajectory.nu_0_9.max_step_N", "realtime_rule.gap_mm"):
        node = r
        for part in key.split("."):
            node = node[part]
    for name in ("report.md", "report.html", "fig_map.png", "fig_map.svg", "fig_static.png", "static.csv",
                 "fig_trajectory_tensions.png", "fig_trajectory_path.svg", "map_grid.csv", "water_jet.csv"):
        assert (run[0] / name).stat().st_size > 200, name
    assert "<table" in (run[0] / "report.html").read_text()


def test_map_minimum_is_the_optimal_sotda_value(run):
    _, r = run
    robot = cdpr.load_robot("rowc")
    opt = cdpr.solve(robot, X0, [0, 50, 0, 0, 0, 0], "sotda", mode="optimal")
    assert r["map"]["dpy_min_mm"] == pytest.approx(opt.sotda.directional_displacement_so * 1e3, rel=1e-9)
    assert r["map"]["grid_min_mm"] >= r["map"]["dpy_min_mm"] - 1e-9
    assert min(r["map"]["vertices_dpy_mm"]) >= r["map"]["dpy_min_mm"] - 1e-9
    assert r["map"]["so_cables_at_tmax"] == [4, 5]
    # independently: a dense grid of the polygon, computed here, never goes below the minimum
    # and comes within its resolution of it
    from matplotlib.path import Path

    w = np.array([0, 50, 0, 0, 0, 0.0])
    fp = cdpr.feasible_polygon(robot, X0, w)
    lo, hi = fp.vertices.min(axis=0), fp.vertices.max(axis=0)
    lam = np.stack(np.meshgrid(np.linspace(lo[0], hi[0], 200), np.linspace(lo[1], hi[1], 200)), -1).reshape(-1, 2)
    lam = lam[Path(fp.vertices).contains_points(lam)]
    t = fp.tensions_at(lam)
    K = robot.stiffness(np.broadcast_to(X0, (len(t), 6)), t)
    v = np.linalg.solve(K, np.broadcast_to(w, (len(t), 6))[..., None])[:, 1, 0]  # dp_y = e_y^T K^-1 dw_e
    assert np.nanmin(v) * 1e3 >= r["map"]["dpy_min_mm"] - 1e-9
    assert np.nanmin(v) * 1e3 - r["map"]["dpy_min_mm"] < 0.02 * r["map"]["range_mm"]


def test_static_model_is_k_inverse_and_locked_agrees(run):
    _, r = run
    s = r["static"]
    robot = cdpr.load_robot("rowc")
    f = np.array([0, 30.0, 0, 0, 0, 0])
    for nu, model, locked in zip(s["nu"], s["model_mm"], s["locked_mm"]):
        t = cdpr.solve(robot, X0, np.zeros(6), "sotda", nu=nu, small_wrench=f).tensions
        assert model == pytest.approx(np.linalg.solve(robot.stiffness(X0, t), f)[1] * 1e3, rel=1e-9)
        assert locked == pytest.approx(model, rel=0.02)
    assert np.all(np.diff(s["reduction_pct"]) > 0) and s["reduction_pct"][0] == 0
    assert np.all(np.array(s["closed_loop_mm"]) > np.array(s["locked_mm"]))  # the controller part adds


def test_trajectory_and_realtime_rule(run):
    _, r = run
    t = r["trajectory"]
    assert t["nu_0_9"]["mean_tension"] > t["nu_0"]["mean_tension"]
    assert t["nu_0"]["events"]["tda_infeasible"] == 0 and t["nu_0_9"]["events"]["tda_infeasible"] == 0
    assert r["realtime_rule"]["gap_mm"] >= -1e-12 and r["realtime_rule"]["trajectory_gap_max_mm"] >= -1e-12


def test_two_runs_are_byte_identical(run, tmp_path):
    out, _ = run
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--study", "map", "--study", "static"]) == 0
    for name in ("map_grid.csv", "map_vertices.csv", "static.csv"):
        assert filecmp.cmp(out / name, tmp_path / name, shallow=False), name
    a = json.loads((out / "results.json").read_text())
    b = json.loads((tmp_path / "results.json").read_text())
    assert a["map"] == b["map"] and a["static"] == b["static"]
    # and a whole second run of everything gives the same results.json, byte for byte
    again = tmp_path / "again"
    assert main(["reproduce", "--quick", "--out", str(again)]) == 0
    assert (again / "results.json").read_bytes() == (out / "results.json").read_bytes()
    assert (again / "trajectory_nu_0_9.csv").read_bytes() == (out / "trajectory_nu_0_9.csv").read_bytes()


def test_a_rerun_of_one_study_removes_the_other_studies_files(tmp_path):
    mine = tmp_path / "notes.txt"
    mine.write_text("the user's own file")
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--study", "map", "--study", "static"]) == 0
    assert (tmp_path / "static.csv").is_file()
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--study", "map"]) == 0
    assert not (tmp_path / "static.csv").exists() and not (tmp_path / "fig_static.png").exists()
    assert (tmp_path / "map_grid.csv").is_file() and mine.read_text() == "the user's own file"
    report = (tmp_path / "report.md").read_text()
    assert "Static experiment" not in report and "Displacement map" in report


def test_the_design_studies_are_reported(run):
    out, r = run
    assert r["workspace"]["fy_12.5"]["volume_m3"] > r["workspace"]["fy_50"]["volume_m3"] > 0  # more load, less room
    assert len(r["sensitivity"]["cut"]["t_max"]["gain_pct"]) == len(r["sensitivity"]["cut"]["t_max"]["values"])
    assert r["prototype_gap"]["ok_cases"] + r["prototype_gap"]["events_cases"] == r["prototype_gap"]["cases"]
    report = (out / "report.md").read_text()
    for heading in ("## 6. Workspace", "## 7. Sensitivity", "## 8. What would explain"):
        assert heading in report
    # the workspace volume equals a direct evaluation of the same grid
    ds = __import__("xarray").open_zarr(out / "rowc_workspace.zarr", consolidated=False)
    robot = cdpr.load_robot("rowc")
    grid = cdpr.Grid.over_frame(robot, tuple(r["workspace"]["grid_points"]))
    ws = cdpr.workspace(robot, grid, wrenches=[0, 12.5, 0, 0, 0, 0])
    assert int(ds.feasible.sel(fy=12.5).values.sum()) == int(ws.feasible.sum())
    assert r["workspace"]["fy_12.5"]["volume_m3"] == pytest.approx(ws.volume, rel=1e-9)


def test_an_unknown_study_is_named(tmp_path, capsys):
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--study", "mapp"]) == 2
    err = capsys.readouterr().err
    assert "--study: unknown 'mapp'" in err and "prototype_gap" in err
