"""One chunk of a study: a rectangular region of its axes, evaluated on one thread (the schedulers
of run.py spread chunks over threads or Dask workers; the result of a case does not depend on
which chunk, thread or worker evaluated it)."""

from __future__ import annotations

import itertools
import warnings
from collections import OrderedDict
from typing import Any

import numpy as np

from cdpr.analysis.grid import Grid
from cdpr.analysis.workspace import poses_from_positions, workspace
from cdpr.analysis.wrench_sets import wrench_set
from cdpr.model import patterns
from cdpr.model.robot import Robot, RobotWarning
from cdpr.studies.config import Study
from cdpr.studies.parameters import PARAMETERS, apply_robot_parameters

__all__ = ["Region", "evaluate_region", "output_variables", "CLOSED_LOOP_OUTPUTS"]

Region = tuple[slice, ...]  # one slice per dimension of the study
CLOSED_LOOP_OUTPUTS = ("closed_loop_ok", "closed_loop_displacement_bary", "closed_loop_displacement_is",
                       "closed_loop_reduction", "closed_loop_peak_over_t_max")
# Events that leave the platform held as asked: a tension above t_max in the transient (SOTDA at
# nu = 1 commands vertices with a cable at t_max, so the plant's overshoot is expected; the study
# reports its size) does not void the steady displacement.
_HOLD_KEEPING_EVENTS = frozenset({"above_t_max"})
_ROBOTS: "OrderedDict[tuple, Robot]" = OrderedDict()  # the robots of recent parameter values (per process)


def output_variables(study: Study) -> list[str]:
    """The dataset's variables, in order."""
    names = ["feasible", "margin", "status_code", "limiting_wrench"]
    for q in study.quantities:
        if q == "static":
            names += ["static_feasible", "static_margin"]
        elif q == "closed_loop":
            names += list(CLOSED_LOOP_OUTPUTS)
        else:
            names.append(q)
    return names


def _robot(study: Study, values: dict[str, float]) -> Robot:
    key = (study.fingerprint(), *sorted((k, v) for k, v in values.items() if PARAMETERS[k].kind == "robot"))
    robot = _ROBOTS.get(key)
    if robot is None:
        robot = apply_robot_parameters(study.robot, values)  # (its warnings: see evaluate_region)
        _ROBOTS[key] = robot
        if len(_ROBOTS) > 64:
            _ROBOTS.popitem(last=False)
    return robot


def _positions(study: Study, region: Region) -> np.ndarray:
    pos_region = region[len(study.axes):]
    if isinstance(study.positions, Grid):
        axes = [a[s] for a, s in zip(study.positions.axes, pos_region)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1)
    return study.positions[pos_region[0]]


def _closed_loop(study: Study, robot: Robot, poses: np.ndarray, push: np.ndarray, options: dict[str, Any],
                 values: dict[str, float]) -> dict[str, np.ndarray]:
    from cdpr.sim import trajectory
    from cdpr.sim.controller import default_gains
    from cdpr.sim.external import ExternalWrench
    from cdpr.sim.settings import ControllerSettings, SimulationSettings
    from cdpr.sim.simulate import simulate
    from cdpr.tension.solve import solve

    cl = study.closed_loop
    assert cl is not None
    kp, kd = default_gains(robot)
    kp, kd = kp * values.get("kp_scale", 1.0), kd * values.get("kd_scale", 1.0)
    sotda = {k: v for k, v in options.items() if k in ("direction", "small_wrench")}
    settings = SimulationSettings(controller=ControllerSettings(kp=kp, kd=kd), tda=sotda, on_infeasible_path="warn")
    rows = [r for r in robot.pattern.rows if r < 3]
    trans = list(robot.pattern.translation_rows)
    nu = float(options.get("nu", 1.0))
    out = {k: np.full(len(poses), np.nan) for k in CLOSED_LOOP_OUTPUTS}
    out["closed_loop_ok"] = np.zeros(len(poses), dtype=bool)
    for k, pose in enumerate(poses):
        # d as SOTDA in the loop takes it (the loop's small wrench is the push): the core's rule
        d = solve(robot, pose, push, "sotda", **sotda).sotda.direction[rows]
        disp, peak = [], -np.inf
        for blend in (0.0, nu):
            try:
                res = simulate(robot, trajectory.hold(pose, cl.duration), settings,
                               wrench=ExternalWrench.step(push, at=cl.push_at), method="sotda", nu=blend)
            except ValueError:
                res = None
            if res is None or any(e.kind not in _HOLD_KEEPING_EVENTS for e in res.event_log):
                disp.append(np.nan)  # saturation, slack, a failed solve: no steady displacement
            else:
                disp.append(float(d @ (res.pose[-1, trans] - pose[trans])))
            if res is not None:
                peak = max(peak, float(np.max(res.tensions - robot.t_max)))
        out["closed_loop_displacement_bary"][k], out["closed_loop_displacement_is"][k] = disp
        out["closed_loop_ok"][k] = bool(np.all(np.isfinite(disp)))
        out["closed_loop_peak_over_t_max"][k] = peak if np.isfinite(peak) else np.nan
        if np.all(np.isfinite(disp)) and disp[0] != 0:
            out["closed_loop_reduction"][k] = 100.0 * (1.0 - abs(disp[1]) / abs(disp[0]))
    return out


def evaluate_region(study: Study, region: Region) -> dict[str, np.ndarray]:
    """Every output variable over ``region`` (one slice per dimension), shaped like it.

    The warnings of swept robots (RobotWarning: unusable at home, t_max above the winches) and of
    closed-loop runs (SimulationWarning: events) are not shown: the outputs carry them (status,
    NaN, closed_loop_ok). run_study holds the same filter around all its threads, as
    catch_warnings is not thread-safe."""
    from cdpr.sim.simulate import SimulationWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobotWarning)
        warnings.simplefilter("ignore", SimulationWarning)
        return _evaluate_region(study, region)


def _evaluate_region(study: Study, region: Region) -> dict[str, np.ndarray]:
    names = list(study.axes)
    param_ranges = [range(*s.indices(v.size)) for s, v in zip(region, study.axes.values())]
    positions = _positions(study, region)
    shape = (*(len(r) for r in param_ranges), *(len(range(*s.indices(n))) for s, n in
                                                  zip(region[len(names):], study.shape[len(names):])))
    variables = output_variables(study)
    out = {v: np.empty((int(np.prod(shape[:len(names)])), positions.shape[0]),
                       dtype=bool if v.endswith(("feasible", "_ok")) else np.int8 if v == "status_code"
                       else np.int32 if v == "limiting_wrench" else float) for v in variables}
    ws_quantities = [q for q in study.quantities if q != "closed_loop"]
    pattern = study.robot.motion_pattern
    wrench_names = patterns.wrench_names(pattern)
    from cdpr import _core

    codes = {s: k for k, s in enumerate(_core.STATUSES)}
    for row, index in enumerate(itertools.product(*param_ranges)):
        values = {n: float(study.axes[n][i]) for n, i in zip(names, index)}
        robot = _robot(study, values)
        wrenches, load = study.wrenches, study.load
        components = {n: v for n, v in values.items() if PARAMETERS[n].kind == "wrench"}
        if components:
            w = wrench_set(pattern, wrenches)[0].copy()
            for n, v in components.items():
                w[wrench_names.index(n)] = v
            wrenches = w
        options = dict(study.options)
        if "nu" in values:
            options["nu"] = values["nu"]
        sotda = {k: v for k, v in options.items() if k in ("nu", "direction", "small_wrench")}  # (the workspace's)
        ws = workspace(robot, positions, wrenches=wrenches, orientation=study.orientation, load=load,
                       quantities=ws_quantities, options=sotda, threads=1)
        out["feasible"][row] = ws.feasible
        out["margin"][row] = ws.margin
        out["status_code"][row] = [codes[s] for s in ws.status]
        out["limiting_wrench"][row] = ws.limiting_wrench
        for key, v in ws.quantities.items():
            out[key][row] = v
        if "closed_loop" in study.quantities:
            assert study.closed_loop is not None
            push = ws.load if study.closed_loop.push is None else patterns.pattern_wrench(pattern, study.closed_loop.push,
                                                                                          "closed_loop.push")
            poses = poses_from_positions(robot, positions, study.orientation)
            for key, v in _closed_loop(study, robot, poses, push, options, values).items():
                out[key][row] = v
    return {k: v.reshape(shape) for k, v in out.items()}
