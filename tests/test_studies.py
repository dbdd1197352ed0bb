"""Studies: every parameter axis against the robot it stands for evaluated directly, the same
results on 1 and 2 threads and on a local Dask cluster, an interrupted (and a killed) study that
resumes with identical results, and the study file's errors."""

from __future__ import annotations

import os
from contextlib import nullcontext
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import xarray as xr

import cdpr
from cdpr.sim import trajectory
from cdpr.sim.external import ExternalWrench
from cdpr.studies import ClosedLoop, Study, StudyError, load_study, run_study

JET = [0.0, 12.5, 0.0, 0.0, 0.0, 0.0]
X0 = [1.5, 0.35, 0.59]


def _quiet(robot: cdpr.Robot, **changes) -> cdpr.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        return robot.replace(**changes)


def test_parameter_axes_equal_the_robots_they_stand_for(rowc):
    pos = np.array([X0, [1.0, 0.33, 0.9], [2.2, 0.37, 0.3]])
    axes = {"t_max": [150.0, 300.0], "ES_scale": [0.5, 2.0], "exit_spread_y": [0.5, 1.5], "l_extra": [0.0, 1.0]}
    ds = run_study(Study(rowc, pos, axes=axes, wrenches=JET, quantities=["so_gain", "k_min"], chunk_cases=5)).dataset
    assert ds.so_gain.dims == ("t_max", "ES_scale", "exit_spread_y", "l_extra", "point")
    c = rowc.exit_points.mean(axis=0)
    for t_max in axes["t_max"]:
        for es in axes["ES_scale"]:
            for spread in axes["exit_spread_y"]:
                for extra in axes["l_extra"]:
                    a = rowc.exit_points.copy()
                    a[:, 1] = c[1] + spread * (a[:, 1] - c[1])
                    robot = _quiet(rowc, t_max=np.full(8, t_max), ES=rowc.ES * es, exit_points=a,
                                   l_extra=np.full(8, extra))
                    ws = cdpr.workspace(robot, pos, wrenches=JET, quantities=["so_gain", "k_min"])
                    case = ds.sel(t_max=t_max, ES_scale=es, exit_spread_y=spread, l_extra=extra)
                    np.testing.assert_array_equal(case.feasible.values, ws.feasible)
                    np.testing.assert_array_equal(case.margin.values, ws.margin)
                    np.testing.assert_array_equal(case.so_gain.values, ws.quantities["so_gain"])
                    np.testing.assert_array_equal(case.k_min.values, ws.quantities["k_min"])
    # physics, as a second check: a stiffer cable raises K's smallest eigenvalue
    stiff, soft = ds.k_min.sel(ES_scale=2.0).values, ds.k_min.sel(ES_scale=0.5).values
    both = np.isfinite(stiff) & np.isfinite(soft)  # NaN where the load cannot be held
    assert both.sum() > 10 and np.all(stiff[both] > soft[both])


def test_wrench_and_nu_axes(rowc):
    ds = run_study(Study(rowc, [X0], axes={"fy": [5.0, 50.0], "nu": [0.0, 0.5]}, wrenches=JET,
                         quantities=["directional_displacement_is"])).dataset
    for fy in (5.0, 50.0):
        for nu in (0.0, 0.5):
            s = cdpr.solve(rowc, rowc.home_pose, [0, fy, 0, 0, 0, 0], "sotda", nu=nu)
            assert ds.directional_displacement_is.sel(fy=fy, nu=nu).item() == s.sotda.directional_displacement_is


def test_closed_loop_quantity_equals_the_simulation(rowc):
    """The study's closed-loop outputs against cdpr.simulate's runs: the displacements, and the
    transient's overshoot above t_max (SOTDA at nu = 1 commands cables at t_max, so the plant's
    tensions pass it: an event that does not void the steady displacement)."""
    cl = ClosedLoop(duration=0.6, push_at=0.1)
    ds = run_study(Study(rowc, [X0], axes={"kp_scale": [1.0, 2.0]}, wrenches=JET, quantities=["closed_loop"],
                         closed_loop=cl, options={"nu": 1.0})).dataset
    kp, kd = cdpr.default_gains(rowc)
    for scale in (1.0, 2.0):
        peak = -np.inf
        for nu, name in ((0.0, "closed_loop_displacement_bary"), (1.0, "closed_loop_displacement_is")):
            gains = cdpr.SimulationSettings(controller=cdpr.ControllerSettings(kp=kp * scale, kd=kd))
            with pytest.warns(cdpr.SimulationWarning, match="tension above t_max") if nu == 1.0 else nullcontext():
                res = cdpr.simulate(rowc, trajectory.hold(rowc.home_pose, 0.6), gains,
                                    wrench=ExternalWrench.step(JET, at=0.1), method="sotda", nu=nu)
            assert ds[name].sel(kp_scale=scale).item() == pytest.approx(res.pose[-1, 1] - X0[1], rel=1e-12, abs=1e-15)
            peak = max(peak, np.max(res.tensions - rowc.t_max))
        assert ds.closed_loop_ok.sel(kp_scale=scale).item()
        assert ds.closed_loop_peak_over_t_max.sel(kp_scale=scale).item() == peak > 0
    bary = ds.closed_loop_displacement_bary.values
    so = ds.closed_loop_displacement_is.values
    np.testing.assert_allclose(ds.closed_loop_reduction.values, 100 * (1 - np.abs(so) / np.abs(bary)))


def _grid_study(rowc, chunk_cases=700):
    return Study(rowc, cdpr.Grid.over_frame(rowc, (20, 3, 12), inset=0.05), axes={"t_max": [150.0, 250.0]},
                 wrenches=JET, quantities=["so_gain", "closure"], chunk_cases=chunk_cases)


def test_threads_and_a_local_dask_cluster_give_identical_datasets(rowc, tmp_path):
    distributed = pytest.importorskip("distributed", reason="the studies extra (dask.distributed) is not installed")
    study = _grid_study(rowc)
    one = run_study(study, threads=1).dataset
    two = run_study(study, tmp_path / "two.zarr", threads=2).dataset.compute()
    xr.testing.assert_identical(one, two)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        on_dask = run_study(study, scheduler=client).dataset
        by_address = run_study(study, scheduler=cluster.scheduler_address).dataset
    xr.testing.assert_identical(one, on_dask)
    xr.testing.assert_identical(one, by_address)


def test_an_interrupted_study_resumes_and_skips_finished_chunks(rowc, tmp_path):
    study = _grid_study(rowc)
    whole = run_study(study, threads=1).dataset
    store = tmp_path / "s.zarr"

    def stop_after_three(done: int, total: int) -> None:
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(study, store, threads=1, progress=stop_after_three)
    resumed = run_study(study, store, threads=2)
    assert resumed.skipped == 3 and resumed.computed == resumed.chunks - 3 > 0
    xr.testing.assert_identical(whole, resumed.dataset.compute())
    again = run_study(study, store)
    assert again.computed == 0 and again.skipped == again.chunks
    with pytest.raises(StudyError, match="holds another study"):
        run_study(_grid_study(rowc.replace(t_min=np.full(8, 5.0))), store)
    assert run_study(_grid_study(rowc), store, overwrite=True).skipped == resumed.chunks


def test_a_killed_study_resumes(tmp_path):
    config = tmp_path / "study.yaml"
    config.write_text("robot: rowc\npositions: {frame: {points: [24, 4, 16], inset: 0.05}}\n"
                      "axes: {t_max: [150, 200, 250, 300]}\nwrenches: [0, 12.5, 0, 0, 0, 0]\n"
                      "quantities: [rule_gap]\nchunk_cases: 64\n")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "cdpr", "study", str(config), "--out", str(out), "--threads", "1", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    store = out / "study.zarr"
    deadline = time.monotonic() + 120
    done = 0
    while time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
        try:
            done = int(xr.open_zarr(store, consolidated=False).chunk_done.values.sum())
        except Exception:  # noqa: BLE001 - the store is being created
            continue
        if done >= 2:
            proc.send_signal(signal.SIGKILL)
            break
    proc.wait()
    assert done >= 2 and proc.returncode == -signal.SIGKILL, "the study finished before it could be killed"
    finished = subprocess.run([*cmd[:-1], "--json"], capture_output=True, text=True, check=True)
    import json

    summary = json.loads(finished.stdout[finished.stdout.index("{"):])  # (an editable install may print its rebuild first)
    assert summary["skipped"] >= done and summary["computed"] == summary["chunks"] - summary["skipped"] > 0
    fresh = run_study(load_study(config), threads=2).dataset
    xr.testing.assert_identical(fresh, xr.open_zarr(store, consolidated=False).drop_vars("chunk_done").compute())


def test_tables(rowc, tmp_path):
    res = run_study(Study(rowc, [X0, [1.2, 0.35, 0.7]], axes={"t_max": [150.0, 200.0, 250.0]}, wrenches=JET,
                          quantities=["so_gain"]))
    import pandas as pd

    for name in ("t.parquet", "t.csv"):
        path = res.to_table(tmp_path / name)
        table = pd.read_parquet(path) if name.endswith("parquet") else pd.read_csv(path)
        assert len(table) == 6 and {"t_max", "x", "y", "z", "feasible", "margin", "so_gain"} <= set(table.columns)
        row = table[(table.t_max == 200.0) & (table.point == 0)].iloc[0]
        assert row.so_gain == pytest.approx(res.dataset.so_gain.sel(t_max=200.0).values[0], rel=1e-12)


@pytest.mark.parametrize("text, message", [
    ("positions: {points: [[0, 0, 0]]}\n", "robot: missing"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59]]}\nspeed: 1\n", "unknown key.*speed"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59]]}\naxes: {t_maxx: [1]}\n", "axes: unknown parameter 't_maxx'"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59]]}\naxes: {t_max: []}\n", "axes.t_max: expected a non-empty"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59]]}\naxes: {t_max: [1, 1]}\n", "axes.t_max: values repeat"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35]]}\n", r"positions: expected an \(N, 3\)"),
    ("robot: rowc\npositions: {grid: {lower: [0, 0, 0], upper: [1, 1]}}\n", "positions.grid: expected the keys"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59]]}\nwrenches: {lower: [0,0,0,0,0,0], upper: [1,1,0,0,0,0]}\n"
     "axes: {fy: [1, 2]}\n", "axes.fy: a wrench component axis needs a single wrench"),
    ("robot: planar5\npositions: {points: [[0.5, 0.5]]}\naxes: {fy: [1, 2]}\n", "axes: the 1R2T pattern has no fy"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59]]}\naxes: {kp_scale: [1, 2]}\n",
     "axes.kp_scale: a controller axis needs the closed_loop quantity"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59]]}\nquantities: [so_gainn]\n", "quantities: unknown 'so_gainn'"),
    ("robot: nosuchrobot\npositions: {points: [[0, 0, 0]]}\n", "robot: unknown robot"),
    ("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59]]}\nclosed_loop: {duration: 1, push_at: 2}\n"
     "quantities: [closed_loop]\n", "closed_loop: expected 0 <= push_at < duration"),
    ("robot: [rowc\n", "not valid YAML"),
])
def test_study_file_errors_are_named(tmp_path, text, message):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(StudyError, match=message):
        load_study(path)


def test_study_file_reads_a_robot_file_beside_it(tmp_path):
    from cdpr.io import save_yaml

    save_yaml(cdpr.load_robot("planar5"), tmp_path / "mine.yaml")
    (tmp_path / "s.yaml").write_text("robot: mine.yaml\npositions: {frame: {points: 3}}\n")
    s = load_study(tmp_path / "s.yaml")
    planar5 = cdpr.load_robot("planar5")
    for name in ("exit_points", "anchor_points", "t_min", "t_max", "home_pose", "inertia"):
        np.testing.assert_array_equal(getattr(s.robot, name), getattr(planar5, name), err_msg=name)
    assert s.robot.mass == planar5.mass and s.robot.motion_pattern == "1R2T"
    # `frame: {points: 3}`: 3 x 3 positions over the box of the exit points (x and z for a planar robot)
    x, z = planar5.exit_points[:, 0], planar5.exit_points[:, 2]
    X, Z = np.meshgrid(np.linspace(x.min(), x.max(), 3), np.linspace(z.min(), z.max(), 3), indexing="ij")
    assert s.shape == (3, 3)
    np.testing.assert_allclose(s.positions.positions, np.c_[X.ravel(), Z.ravel()], rtol=0, atol=1e-15)


def test_cli_workspace_and_study(tmp_path):
    from cdpr.cli import main

    out = tmp_path / "ws"
    assert main(["workspace", "rowc", "--grid", "12,3,8", "--inset", "0.05", "--force", "0,12.5,0",
                 "--quantity", "so_gain", "--quiet", "--table", str(tmp_path / "ws.csv"), "--out", str(out)]) == 0
    assert (out / "workspace.zarr").is_dir() and (out / "workspace_so_gain.png").is_file()
    import json

    summary = json.loads((out / "summary.json").read_text())
    ws = cdpr.workspace(cdpr.load_robot("rowc"), cdpr.Grid.over_frame(cdpr.load_robot("rowc"), (12, 3, 8), inset=0.05),
                        wrenches=JET)
    assert summary["feasible_cases"] == int(ws.feasible.sum()) and summary["volume"] == pytest.approx(ws.volume)
    (tmp_path / "s.yaml").write_text("robot: point5\npositions: {frame: {points: 4}}\naxes: {t_max: [20, 60]}\n")
    assert main(["study", str(tmp_path / "s.yaml"), "--quiet", "--out", str(tmp_path / "st")]) == 0
    assert main(["study", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "st2")]) == 2
    assert main(["workspace", "planar5", "--grid", "3,3,3", "--out", str(tmp_path / "w2")]) == 2


def test_closed_loop_default_direction_on_a_planar_robot():
    """planar5 (1R2T): the push along x, the displacement along the pattern's x (its default
    direction), equal to the simulation's."""
    robot = cdpr.load_robot("planar5")
    push = [3.0, 0.0, 0.0]
    cl = ClosedLoop(duration=0.5, push_at=0.1)
    ds = run_study(Study(robot, [robot.home_pose[:2]], wrenches=push, load=[0, 0, 0], quantities=["closed_loop"],
                         closed_loop=ClosedLoop(duration=0.5, push_at=0.1, push=tuple(push)),
                         options={"nu": 1.0})).dataset
    res = cdpr.simulate(robot, trajectory.hold(robot.home_pose, cl.duration), wrench=ExternalWrench.step(push, at=0.1),
                        method="sotda", nu=1.0)
    assert ds.closed_loop_ok.item()
    assert ds.closed_loop_displacement_is.item() == pytest.approx(res.pose[-1, 0] - robot.home_pose[0], rel=1e-12,
                                                                  abs=1e-15)
    # the overshoot above t_max over both runs (the barycenter's at nu = 0, then SOTDA's)
    bary = cdpr.simulate(robot, trajectory.hold(robot.home_pose, cl.duration),
                         wrench=ExternalWrench.step(push, at=0.1), method="sotda", nu=0.0)
    peak = max(np.max(run.tensions - robot.t_max) for run in (bary, res))
    assert ds.closed_loop_peak_over_t_max.item() == peak


def _tiny_study(t_max=(50.0, 100.0)):
    robot = cdpr.load_robot("planar5")
    x, z = robot.home_pose[:2]
    positions = [[x, z], [x + 0.05, z], [x, z - 0.05], [x - 0.05, z + 0.05]]
    return Study(robot, positions, axes={"t_max": list(t_max)}, quantities=["closure"], chunk_cases=4)


class _Snapshots:
    """Copies of a folder taken before every file the study store writes (and every rename), and
    beside each, the same with that file half written: the states a run killed at that moment
    leaves on disk."""

    def __init__(self, root, into):
        self.root, self.into, self.states = root, into, []

    def take(self, half_written=None):
        import shutil

        for partial in (False, True) if half_written is not None else (False,):
            copy = self.into / f"{len(self.states):03d}"
            shutil.copytree(self.root, copy, dirs_exist_ok=False, ignore_dangling_symlinks=True)
            if partial:
                target, data = half_written
                where = copy / target.relative_to(self.root)
                where.parent.mkdir(parents=True, exist_ok=True)
                where.write_bytes(data[: len(data) // 2])
            self.states.append(copy)


def _spy_on_writes(monkeypatch, snapshots):
    """Every write of a Zarr store and every rename under ``snapshots.root`` takes a snapshot first
    (and one with the file half written)."""
    import os

    import zarr.storage

    original_set, original_replace = zarr.storage.LocalStore._set, os.replace

    async def spied_set(self, key, value, exclusive=False):
        path = self.root / key
        if snapshots.root in path.parents:
            # (a file half written into the template beside the store is no other state than one not
            # written: the template is dropped whole)
            in_template = path.relative_to(snapshots.root).parts[0].endswith(".partial")
            snapshots.take(half_written=None if in_template else (path, value.to_bytes()))
        return await original_set(self, key, value, exclusive=exclusive)

    def spied_replace(src, dst, *args, **kwargs):
        if Path(dst).parent == snapshots.root:  # the store's own renames (zarr's atomic writes are spied above)
            snapshots.take()
        return original_replace(src, dst, *args, **kwargs)

    monkeypatch.setattr(zarr.storage.LocalStore, "_set", spied_set)
    monkeypatch.setattr(os, "replace", spied_replace)


def test_a_study_killed_at_any_write_resumes_and_overwrite_always_recovers(tmp_path, monkeypatch):
    # The run is stopped (on disk) before each of its writes and halfway through each; every such
    # state must resume to the full result, and --overwrite must recover it too. The lock file the
    # dead run left behind must not block either.
    pytest.importorskip("zarr.storage", reason="needs zarr 3's LocalStore").LocalStore
    study = _tiny_study()
    expected = run_study(study, threads=1).dataset
    out = tmp_path / "run"
    out.mkdir()
    snapshots = _Snapshots(out, tmp_path / "states")
    (tmp_path / "states").mkdir()
    with monkeypatch.context() as m:
        _spy_on_writes(m, snapshots)
        first = run_study(study, out / "study.zarr", threads=1)
    assert first.chunks == 2 and len(snapshots.states) > 40
    for state in snapshots.states:
        for overwrite in (False, True):
            work = tmp_path / "work"
            import shutil

            shutil.rmtree(work, ignore_errors=True)
            shutil.copytree(state, work)
            result = run_study(study, work / "study.zarr", threads=1, overwrite=overwrite)
            xr.testing.assert_identical(expected, result.dataset.compute())
            assert not [p.name for p in work.iterdir() if p.name != "study.zarr"], state  # no leftovers


def test_overwriting_another_study_recovers_from_a_kill_at_any_point(tmp_path, monkeypatch):
    import shutil

    old, new = _tiny_study((50.0, 100.0)), _tiny_study((60.0, 120.0))
    expected = run_study(new, threads=1).dataset
    out = tmp_path / "run"
    run_study(old, out / "study.zarr", threads=1)
    (tmp_path / "states").mkdir()
    snapshots = _Snapshots(out, tmp_path / "states")
    original_rmtree = shutil.rmtree

    def spied_rmtree(path, *args, **kwargs):
        if Path(path).parent == out:
            snapshots.take()
        return original_rmtree(path, *args, **kwargs)

    with monkeypatch.context() as m:
        _spy_on_writes(m, snapshots)
        m.setattr(shutil, "rmtree", spied_rmtree)
        run_study(new, out / "study.zarr", threads=1, overwrite=True)
    for state in snapshots.states:
        work = tmp_path / "work"
        original_rmtree(work, ignore_errors=True)
        shutil.copytree(state, work)
        try:  # without overwrite: the new study resumes, or the old one is named
            run_study(new, work / "study.zarr", threads=1)
        except StudyError as e:
            assert "holds another study" in str(e) and "--overwrite" in str(e)
        result = run_study(new, work / "study.zarr", threads=1, overwrite=True)
        xr.testing.assert_identical(expected, result.dataset.compute())


def test_one_run_at_a_time_holds_a_store_and_a_dead_holder_does_not_block(tmp_path):
    import socket

    store = tmp_path / "out" / "study.zarr"
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time\nfrom pathlib import Path\n"
                               "from cdpr.studies.run import _store_lock\n"
                               "with _store_lock(Path(sys.argv[1])):\n"
                               "    print('held', flush=True)\n    time.sleep(120)\n",
                               str(store)], stdout=subprocess.PIPE, text=True)
    try:
        assert "held\n" in iter(holder.stdout.readline, "")  # (an editable install may print its rebuild first)
        with pytest.raises(StudyError, match=rf"in use by another run \(pid {holder.pid} on "
                                             rf"{socket.gethostname()}, started 20\d\d-"):
            run_study(_tiny_study(), store, threads=1)
        with pytest.raises(StudyError, match="in use by another run"):  # overwrite does not break a live lock
            run_study(_tiny_study(), store, threads=1, overwrite=True)
        config = tmp_path / "s.yaml"
        config.write_text("robot: planar5\npositions: {frame: {points: 3}}\n")
        proc = subprocess.run([sys.executable, "-m", "cdpr", "study", str(config), "--out", str(store.parent)],
                              capture_output=True, text=True)
        assert proc.returncode == 2 and f"in use by another run (pid {holder.pid} on" in proc.stderr
    finally:
        holder.kill()  # SIGKILL: no clean-up; the lock file stays, its lock goes with the process
        holder.wait()
    assert store.with_name(".study.zarr.lock").exists()
    result = run_study(_tiny_study(), store, threads=1)
    assert result.computed == result.chunks and not store.with_name(".study.zarr.lock").exists()


def test_attributes_do_not_depend_on_threads_chunks_or_resumes(tmp_path):
    # The dataset says what was computed, not how: the same study on 1 and 2 threads, chunked two
    # ways, in memory, in a store and resumed there, is the same dataset, attributes included.
    import dataclasses

    study = _tiny_study()
    in_memory = run_study(study, threads=1).dataset
    rechunked = dataclasses.replace(study, chunk_cases=3)
    stored = run_study(rechunked, tmp_path / "a.zarr", threads=2).dataset.compute()

    def stop_after_one(done: int, total: int) -> None:
        if done == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(study, tmp_path / "b.zarr", threads=1, progress=stop_after_one)
    resumed = run_study(study, tmp_path / "b.zarr", threads=2)
    assert resumed.skipped == 1
    for other in (stored, resumed.dataset.compute()):
        xr.testing.assert_identical(in_memory, other)
        assert list(other.data_vars) == list(in_memory.data_vars) and list(other.coords) == list(in_memory.coords)


def test_table_formats_and_paths_are_checked_before_the_study_runs(tmp_path, capsys):
    from cdpr.cli import main

    config = tmp_path / "s.yaml"
    config.write_text("robot: rowc\npositions: {points: [[1.5, 0.35, 0.59], [1.2, 0.35, 0.7]]}\n"
                      "axes: {t_max: [150, 200]}\nquantities: [closure]\n")
    blocker = tmp_path / "file"
    blocker.write_text("")
    for table, message in ((tmp_path / "w.xlsx", "--table " + str(tmp_path / "w.xlsx") + ": cannot write .xlsx "
                            "(the formats: .csv, .parquet)"),
                           (tmp_path / "noext", "cannot write a file without an extension"),
                           (tmp_path / "missing" / "w.csv", "folder " + str(tmp_path / "missing") + " does not exist"),
                           (blocker / "w.csv", "is a file, not a folder")):
        out = tmp_path / f"out-{table.name}"
        assert main(["study", str(config), "--table", str(table), "--quiet", "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
        assert not (out / "study.zarr").exists() and not table.exists()  # nothing ran
    with pytest.raises(StudyError, match="cannot write .xlsx"):
        run_study(load_study(config)).to_table(tmp_path / "w.xlsx")
    # the columns in the study's order: its axes, the positions (the pattern's x, y, z), the variables
    table = tmp_path / "t.csv"
    assert main(["study", str(config), "--table", str(table), "--quiet", "--out", str(tmp_path / "ok")]) == 0
    header = table.read_text().splitlines()[0].split(",")
    assert header == ["t_max", "point", "x", "y", "z", "feasible", "margin", "status_code", "limiting_wrench", "closure"]


def test_a_store_on_a_file_system_without_locks_runs_and_says_so(tmp_path, monkeypatch):
    import errno
    import fcntl

    def no_locks(fd, operation):
        raise OSError(errno.ENOLCK, os.strerror(errno.ENOLCK))

    monkeypatch.setattr(fcntl, "flock", no_locks)
    with pytest.warns(UserWarning, match="the store cannot be locked .*a second run on it at the same time would not"):
        result = run_study(_tiny_study(), tmp_path / "s.zarr", threads=1)
    xr.testing.assert_identical(run_study(_tiny_study(), threads=1).dataset, result.dataset.compute())


def test_pulley_and_frame_parameters_are_the_robots_with_them():
    """A study over pulley_radius and frame_compliance gives, case by case, what the solver gives
    on the robot built with that pulley (vertical axes) and frame stiffness (1 / compliance)."""
    from cdpr.studies import Study, run_study
    rowc = cdpr.load_robot("rowc")
    jet = [0, 12.5, 0, 0, 0, 0]
    study = Study(rowc, [[1.5, 0.35, 0.59]], axes={"pulley_radius": [0.0, 0.02], "frame_compliance": [0.0, 5e-6]},
                  options={"small_wrench": jet}, quantities=["directional_displacement_bary"], wrenches=jet)
    ds = run_study(study).dataset
    for radius in (0.0, 0.02):
        for compliance in (0.0, 5e-6):
            robot = rowc.replace(pulley_radius=radius, pulley_axis=[0, 0, 1] if radius else None,
                                 frame_stiffness=1 / compliance if compliance else np.inf)
            sol = cdpr.TensionDistribution(robot).solve(rowc.home_pose, np.array(jet, float), "sotda", small_wrench=jet)
            value = float(ds.directional_displacement_bary.sel(pulley_radius=radius, frame_compliance=compliance).squeeze())
            assert value == pytest.approx(sol.sotda.directional_displacement_bary, rel=1e-12)
    assert float(ds.directional_displacement_bary.sel(pulley_radius=0.02, frame_compliance=5e-6).squeeze()) > \
        1.1 * float(ds.directional_displacement_bary.sel(pulley_radius=0.0, frame_compliance=0.0).squeeze())
