import json
import os
import subprocess
import sys

import numpy as np
import pytest

from cdpr.cli import main


def test_show_json_matches_the_library(capsys, rowc):
    assert main(["show", "rowc", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["cable_lengths"], rowc.cable_lengths(rowc.home_pose))
    K = rowc.stiffness(rowc.home_pose, np.full(8, 100.0))
    # The CLI sums K_p + K_a + K_g from the parts, the library in one pass: rounding differs, and
    # entries that are zero in exact arithmetic are rounding noise of the size of the matrix.
    np.testing.assert_allclose(out["stiffness"], K, rtol=1e-12, atol=1e-14 * np.abs(K).max())


def test_show_text_and_errors(capsys):
    assert main(["show", "rowc", "--pose", "1.4,0.35,0.6,0,0,0.1", "--tension", "50"]) == 0
    text = capsys.readouterr().out
    assert "Wrench matrix W (6 x 8)" in text and "Stiffness K" in text
    assert main(["show", "rowc", "--pose", "1,2"]) == 2
    assert "takes 6 coordinates" in capsys.readouterr().err
    assert main(["show", "nope"]) == 2
    assert "unknown robot 'nope'" in capsys.readouterr().err


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "cdpr", "models"], capture_output=True, text=True, check=True).stdout
    assert "rowc" in out and "cogiro" in out


def test_solve_table_and_json(capsys, rowc):
    assert main(["solve", "rowc", "--wrench", "0,50,0,0,0,0", "--nu", "0.9"]) == 0
    text = capsys.readouterr().out
    assert "t_IS (nu=0.9)" in text and "status ok" in text
    assert main(["solve", "rowc", "--wrench", "0,50,0,0,0,0", "--method", "qp", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    import cdpr

    expected = cdpr.solve(rowc, rowc.home_pose, [0, 50, 0, 0, 0, 0], "qp").tensions
    np.testing.assert_allclose(out["tensions"], expected)
    assert main(["solve", "rowc", "--wrench", "0,3000,0,0,0,0"]) == 1  # infeasible: non-zero exit
    assert "status infeasible" in capsys.readouterr().out
    assert main(["solve", "rowc", "--method", "qp", "--nu", "0.5"]) == 2
    assert "--nu: not an option of method qp (its options: max_iterations, tolerance)" in capsys.readouterr().err


def test_polygon_json_and_plots(capsys, tmp_path, rowc):
    assert main(["polygon", "rowc", "--wrench", "0,50,0,0,0,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["shape"] == "polygon" and len(out["vertices"]) == 6
    for ext in ("png", "svg"):
        path = tmp_path / f"polygon.{ext}"
        assert main(["polygon", "rowc", "--wrench", "0,50,0,0,0,0", "--plot", str(path), "--nu", "0,0.5,0.9"]) == 0
        assert path.stat().st_size > 5000
    capsys.readouterr()


def test_displacement_map_matches_direct_computation(rowc):
    import cdpr
    from cdpr.plots import displacement_map

    we = np.array([0, 50, 0, 0, 0, 0.0])
    fp = cdpr.feasible_polygon(rowc, rowc.home_pose, we)
    L1, L2, v = displacement_map(rowc, rowc.home_pose, we, direction=(0, 1, 0), grid=30)
    inside = np.isfinite(v.ravel())
    assert 300 < inside.sum() < 900  # the polygon fills part of its bounding box
    # every node inside, against K(t)^-1 dw_e from the (finite-difference-tested) stiffness; the
    # map's K(lam) is the same sum assembled in another order: agreement to rounding
    for k in np.flatnonzero(inside)[::7]:
        t = fp.tensions_at([L1.ravel()[k], L2.ravel()[k]])
        assert np.all(t >= rowc.t_min - 1e-9) and np.all(t <= rowc.t_max + 1e-9)
        expected = np.linalg.solve(rowc.stiffness(rowc.home_pose, t), we)[1]
        assert v.ravel()[k] == pytest.approx(expected, rel=1e-11)
    # the map's minimum is not below the "optimal" SOTDA value
    opt = cdpr.solve(rowc, rowc.home_pose, we, "sotda", mode="optimal")
    assert np.nanmin(v) >= opt.directional_displacement_so - 1e-15


def test_simulate_writes_logs_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "rowc", "--path", "1.4,0.35,0.59,0,0,0", "1.6,0.35,0.59,0,0,0", "--duration", "0.3",
                 "--force", "0,30,0", "--method", "sotda", "--nu", "0.9", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["events"]["tda_infeasible"] == 0
    for name in ("result.csv", "result.npz", "tensions.png", "pose_error.png", "displacement.png"):
        assert (out / name).stat().st_size > 1000
    import cdpr

    res = cdpr.SimulationResult.from_npz(out / "result.npz")
    assert res.time.shape == (300,)
    capsys.readouterr()


def test_simulate_with_the_mujoco_plant(tmp_path, capsys):
    import numpy as np

    import cdpr

    runs = {}
    for plant in ("builtin", "mujoco"):
        out = tmp_path / plant
        assert main(["simulate", "rowc", "--path", "1.4,0.35,0.59,0,0,0", "1.5,0.35,0.59,0,0,0", "--duration", "0.3",
                     "--force", "0,30,0", "--plant", plant, "--out", str(out)]) == 0
        runs[plant] = cdpr.SimulationResult.from_npz(out / "result.npz")
    assert runs["mujoco"].meta["plant"] == "mujoco"
    # The same run from either plant (seen: 1.2e-6 m apart, with 10 mm of start-up yield).
    assert np.abs(runs["builtin"].pose - runs["builtin"].pose_desired).max() > 5e-3
    assert np.abs(runs["builtin"].pose - runs["mujoco"].pose).max() < 1e-5
    capsys.readouterr()


def _err(capsys, argv, code=2):
    assert main(argv) == code, argv
    return capsys.readouterr().err.strip()


def test_one_option_table_for_python_and_the_cli(capsys):
    import cdpr

    # The same table (the fields of the method's C++ settings) decides in Python and on the
    # command line: every option of every method is accepted by both, anything else by neither.
    assert cdpr.method_options("gradient") == ("p", "max_iterations", "tolerance")
    assert cdpr.method_options("barycenter") == ()
    rowc = cdpr.load_robot("rowc")
    for method in cdpr.METHODS:
        for other in ("nu", "p", "t_ref", "use_improved_closed_form"):
            if other not in cdpr.method_options(method):
                with pytest.raises(ValueError, match=f"{method}: unknown option"):
                    cdpr.solve(rowc, rowc.home_pose, np.zeros(6), method, **{other: 1})
                assert f"not an option of method {method}" in _err(capsys, ["solve", "rowc", "--method", method,
                                                                           "--option", f"{other}=1"])
    assert _err(capsys, ["simulate", "rowc", "--method", "qp", "--nu", "0.5", "--duration", "0.1", "--out", "x"]) == \
        "cdpr: error: --nu: not an option of method qp (its options: max_iterations, tolerance)"
    assert "gradient: invalid input" in _err(capsys, ["solve", "rowc", "--method", "gradient", "--option", "p=0.5"])
    with pytest.raises(ValueError, match="gradient: invalid input"):
        cdpr.solve(cdpr.load_robot("rowc"), cdpr.load_robot("rowc").home_pose, np.zeros(6), "gradient", p=0.5)
    assert main(["solve", "rowc", "--method", "qp", "--option", "max_iterations=500", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "ok"
    assert "--option colour: not an option of method qp" in _err(capsys, ["solve", "rowc", "--method", "qp",
                                                                          "--option", "colour=red"])


def test_wrench_and_force_messages(capsys):
    # --force takes [fx, fy, fz]; --wrench the pattern's coordinates or 6 values, by one rule.
    assert _err(capsys, ["solve", "rowc", "--force", "0,nan,0"]) == \
        "cdpr: error: --force: value 2 of 3 is not a finite number (nan)"
    assert _err(capsys, ["solve", "rowc", "--force", "0,1,2,3"]) == \
        "cdpr: error: --force: expected 3 values [fx, fy, fz] in F_b, got 4"
    err = _err(capsys, ["solve", "planar5", "--force", "0,5,0"])
    assert "--force: fy = 5 cannot act on a 1R2T robot (it moves in the x-z plane and turns about y)" in err
    err = _err(capsys, ["simulate", "planar5", "--water-jet", "5", "--jet-axis", "0,1,0", "--duration", "0.1",
                        "--out", "unused"])
    assert "water jet axis: fy = 1 cannot act on a 1R2T robot" in err
    err = _err(capsys, ["solve", "planar5", "--wrench", "1,2,3,4"])
    assert "--wrench: a 1R2T robot takes 3 values [fx, fz, my] or a 6-D wrench [fx, fy, fz, mx, my, mz], got 4" in err
    # The same force by either flag, and in Python.
    assert main(["solve", "planar5", "--force", "2,0,-1", "--json"]) == 0
    by_force = json.loads(capsys.readouterr().out)
    assert main(["solve", "planar5", "--wrench", "2,-1,0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["tensions"] == by_force["tensions"]


def test_planar_robot_polygon_and_default_direction(capsys, tmp_path):
    import cdpr

    planar = cdpr.load_robot("planar5")
    # SOTDA on a planar robot with no direction: d is the external force's (was y_b: invalid_input).
    sol = cdpr.solve(planar, planar.home_pose, [3.0, -4.0, 0.0], "sotda", nu=0.5)
    assert sol.status == "ok" and np.allclose(sol.direction, [0.6, 0.0, -0.8])
    assert cdpr.solve(planar, planar.home_pose, np.zeros(3), "sotda").direction.tolist() == [1.0, 0.0, 0.0]
    path = tmp_path / "planar.png"
    assert main(["polygon", "planar5", "--force", "3,0,-4", "--plot", str(path)]) == 0
    assert path.stat().st_size > 5000
    capsys.readouterr()
    # The SO point of the plot is inside the polygon (it was drawn at lam = 0, outside).
    from matplotlib.path import Path as MplPath

    fp = cdpr.feasible_polygon(planar, planar.home_pose, [3.0, -4.0, 0.0])
    so = cdpr.solve(planar, planar.home_pose, [3.0, -4.0, 0.0], "sotda", nu=1.0)
    assert MplPath(fp.vertices).contains_point(so.point_so, radius=1e-6)
    # Any redundancy: a 7-cable robot's feasible set is a segment (was: "use feasible_set").
    assert main(["polygon", "point5", "--json"]) == 0
    capsys.readouterr()


def test_file_system_errors_are_one_line_and_early(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    cases = [
        (["polygon", "rowc", "--plot", str(tmp_path / "missing" / "p.png")], "folder"),
        (["polygon", "rowc", "--plot", str(blocker / "p.png")], "is a file, not a folder"),
        (["simulate", "rowc", "--duration", "0.1", "--out", str(blocker / "run")], "--out"),
        (["simulate", "rowc", "--duration", "0.1", "--out", str(blocker)], "a file is in the way"),
        (["reproduce", "--quick", "--out", str(blocker)], "a file is in the way"),
    ]
    for argv, fragment in cases:
        err = _err(capsys, argv)
        assert err.startswith("cdpr: error: ") and fragment in err and "\n" not in err, (argv, err)
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if not os.access(locked, os.W_OK):  # (root can write anywhere)
            err = _err(capsys, ["simulate", "rowc", "--duration", "30", "--out", str(locked / "run")])
            assert "cannot write there" in err
    finally:
        locked.chmod(0o700)


def test_broken_pipe_is_quiet():
    # `cdpr show rowc | head -1`: the reader leaves; no traceback.
    proc = subprocess.Popen([sys.executable, "-m", "cdpr", "show", "rowc"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in err and "BrokenPipe" not in err, err


def test_version_models_and_singular_poses(capsys):
    import cdpr

    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.strip() == f"cdpr {cdpr.__version__}"
    assert main(["models"]) == 0
    for line in capsys.readouterr().out.splitlines():
        description = line.split("  ", 1)[1].strip()
        assert description.endswith(("...", ".", ")")) or len(description) < 60, line  # cut at a word, marked
    # A singular pose: solve and polygon say the same thing, and exit 1.
    rowc = cdpr.load_robot("rowc")
    pose = np.r_[rowc.exit_points[0] - rowc.anchor_points[0], 0, 0, 0]  # B_1 on A_1: a zero-length cable
    argv = ["--pose", ",".join(f"{v:.17g}" for v in pose)]
    err_solve = _err(capsys, ["solve", "rowc", *argv], 1)
    err_polygon = _err(capsys, ["polygon", "rowc", *argv], 1)
    assert "singular: a cable has zero length" in err_solve and err_solve == err_polygon


def test_simulate_says_what_happened_and_exits_1(capsys, tmp_path):
    out = tmp_path / "run"
    far = ["--path", "1.5,0.35,0.59,0,0,0", "10,0.35,0.59,0,0,0", "--duration", "1"]
    err = _err(capsys, ["simulate", "rowc", *far, "--out", str(out)])
    # names the flag that gave the path and the flag that runs it anyway (not the Python parameter)
    assert err.startswith("cdpr: error: --path: robot rowc cannot follow it") and "--run-anyway runs it" in err
    assert "on_infeasible_path" not in err
    code = main(["simulate", "rowc", "--path", "1.5,0.35,0.59,0,0,0", "1.9,0.35,0.59,0,0,0", "--duration", "0.3",
                 "--winch", "torque_limit=0.9", "--force", "0,30,0", "--nu", "0.9", "--run-anyway", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 1 and "motor at its torque limit" in captured.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["problems"] and any(e["kind"] == "motor_saturated" for e in summary["event_log"])
    assert "motor at its torque limit" in captured.out  # the summary printed
