"""`cdpr bench`: every solver timed side by side with what a user would call instead, on the
same problems, in the same run and interleaved (one call of each in turn), after checking that
both sides return the same tensions. Records are plain dicts (JSON-ready); figures, never
assertions."""

from __future__ import annotations

import os
import platform
import time
import warnings
from datetime import date
from typing import Any, Callable

import numpy as np

from cdpr.bench.cases import Case, cases
from cdpr.bench.generic import closed_form_numpy, lp_solvers, qp_solvers
from cdpr.tension.solve import TensionDistribution, solve

__all__ = ["run", "machine", "markdown_table", "METHODS"]

METHODS = ("barycenter", "sotda", "qp", "lp", "optimally_safe", "dykstra", "closed_form", "improved_closed_form",
           "puncture")
# Agreement tolerance on tensions, relative to the tension scale max(1 N, |t_max|): the QP and LP
# solvers are asked for 1e-10; 1e-6 leaves room for the interior-point ones' final accuracy.
_AGREE = 1e-6


def machine() -> dict:
    """The machine the figures come from."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(), "system": platform.system(),
            "load_average": os.getloadavg()[0] if hasattr(os, "getloadavg") else None, "date": date.today().isoformat()}


def _interleaved(calls: dict[str, Callable[[], Any]], rounds: int) -> dict[str, np.ndarray]:
    """Per-call times (us) of each call, one call of each in turn, ``rounds`` times."""
    times = {k: np.empty(rounds) for k in calls}
    for r in range(rounds):
        for name, call in calls.items():
            start = time.perf_counter_ns()
            call()
            times[name][r] = (time.perf_counter_ns() - start) / 1e3
    return times


def _record(method: str, case: Case, implementation: str, us: np.ndarray, agrees: bool | None = None, **extra: Any) -> dict:
    return {"method": method, "case": case.name, "implementation": implementation, "m": case.robot.n_cables,
            "us_per_call_median": float(np.median(us)), "us_per_call_p99": float(np.percentile(us, 99)),
            "agrees": agrees, "tolerance": _AGREE if agrees is not None else None, "allocations": None, **extra}


def _agree(t: np.ndarray, ref: np.ndarray, scale: float) -> bool:
    return bool(np.all(np.isfinite(t)) and np.abs(np.asarray(t) - ref).max() <= _AGREE * scale)


def _solver_records(case: Case, rounds: int, cpp_calls: int) -> list[dict]:
    robot = case.robot
    tda = TensionDistribution(robot)
    W = robot.wrench_matrix(case.pose)
    f = -(case.wrench + robot.gravity_wrench(case.pose))
    lo, hi = robot.t_min, robot.t_max
    scale = max(1.0, float(np.abs(hi).max()))
    out = []
    for method in METHODS:
        if method in ("barycenter", "sotda") and robot.redundancy > 4:
            continue
        ref = tda.solve(case.pose, case.wrench, method)
        settings = tda._settings(method, {})
        calls: dict[str, Callable[[], Any]] = {
            "cdpr-python": lambda: tda.solve(case.pose, case.wrench, method),
            "cdpr.solve": lambda: solve(robot, case.pose, case.wrench, method),
        }
        others: dict[str, Callable[[], np.ndarray]] = {}
        if method == "qp":
            others = qp_solvers(W, f, lo, hi)
        elif method == "lp":
            others = lp_solvers(W, f, lo, hi)
        elif method == "closed_form":
            others = {"numpy-ref": closed_form_numpy(W, f, lo, hi)}
        agrees = {}
        for name, call in others.items():
            try:
                t = np.asarray(call(), dtype=float)
            except Exception:  # noqa: BLE001 - a generic solver that fails is reported, not fatal
                agrees[name] = False
                continue
            if method == "lp":  # the LP's optimum may be a face: the same objective, and feasible
                ok = (abs(t.sum() - ref.tensions.sum()) <= _AGREE * scale * len(t)
                      and np.abs(W @ t - f).max() <= _AGREE * scale and np.all(t >= lo - _AGREE * scale)
                      and np.all(t <= hi + _AGREE * scale))
                agrees[name] = bool(ok) and ref.status == "ok"
            else:
                agrees[name] = _agree(t, ref.tensions, scale) and ref.status == "ok"
            calls[name] = call
        # the C++ loop: batches of about 2 ms each (the per-call time of a batch is one sample)
        once = tda._tda.time_solve(method, case.pose, case.wrench, settings, 10)
        batch = int(np.clip(2e-3 / max(once, 1e-9), 10, cpp_calls))
        cpp = np.array([tda._tda.time_solve(method, case.pose, case.wrench, settings, batch) * 1e6
                        for _ in range(max(5, rounds // 20))])
        per_call = max(float(np.median(_interleaved(calls, 3)[name])) for name in calls)
        times = _interleaved(calls, int(np.clip(2.0e6 / max(per_call, 1.0), 20, rounds)))  # about 2 s per row at most
        times["cdpr-cpp"] = cpp
        for name, us in times.items():
            implementation = "cdpr-python" if name == "cdpr.solve" else name
            rec = _record(method, case, implementation, us, agrees.get(name), status=ref.status,
                          api={"cdpr-cpp": "TensionDistribution::solve (C++ loop)", "cdpr-python":
                               "TensionDistribution.solve", "cdpr.solve": "cdpr.solve"}.get(name, "generic solver"))
            out.append(rec)
    return out


def _path_records(rounds: int) -> list[dict]:
    """The batched path: ROWC along the reproduction's 10 s line (1000 poses), solve_path."""
    from cdpr.sim import trajectory
    import cdpr

    rowc = cdpr.load_robot("rowc")
    poses = trajectory.line([0.9, 0.35, 0.59, 0, 0, 0], [2.1, 0.35, 0.59, 0, 0, 0], 10.0).sample(np.linspace(0, 10, 1000))[0]
    wrenches = np.tile([0, 30.0, 0, 0, 0, 0], (len(poses), 1))
    tda = cdpr.TensionDistribution(rowc)
    case = Case("rowc line, 1000 poses", rowc, poses[0], wrenches[0])
    out = []
    for method in ("barycenter", "sotda", "qp"):
        us = []
        for _ in range(max(3, rounds // 50)):
            start = time.perf_counter_ns()
            tda.solve_path(poses, wrenches, method)
            us.append((time.perf_counter_ns() - start) / 1e3 / len(poses))
        out.append(_record(method, case, "cdpr-batch", np.array(us), api="TensionDistribution.solve_path (per pose)"))
    return out


def _simulation_records(quick: bool) -> list[dict]:
    """The closed loop's real-time factor on ROWC's 10 s line: the built-in plant, and MuJoCo as
    the plant (where installed) with RK4 and with its semi-implicit Euler."""
    import cdpr
    from cdpr.sim import trajectory

    rowc = cdpr.load_robot("rowc").replace(t_max=np.full(8, 150.0))
    duration = 1.0 if quick else 10.0
    line = trajectory.line([0.9, 0.35, 0.59, 0, 0, 0], [2.1, 0.35, 0.59, 0, 0, 0], duration)
    out = []
    for plant, integrator in (("builtin", "rk4"), ("mujoco", "rk4"), ("mujoco", "semi_implicit_euler")):
        runs = []
        for _ in range(1 if quick else 3):
            start = time.perf_counter()
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", cdpr.SimulationWarning)  # the speed limit, briefly
                    cdpr.simulate(rowc, line, cdpr.SimulationSettings(integrator=integrator), wrench=[0, 30, 0, 0, 0, 0],
                                  method="sotda", nu=0.9, plant=plant)
            except ImportError:
                break
            runs.append(time.perf_counter() - start)
        if not runs:
            continue
        wall = float(np.median(runs))
        case = Case(f"rowc line, {duration:g} s closed loop, {integrator}", rowc, rowc.home_pose, np.zeros(6))
        out.append(_record("simulate", case, "cdpr-cpp" if plant == "builtin" else "mujoco",
                           np.array(runs) / (duration * 1000) * 1e6,
                           api=f"cdpr.simulate(plant='{plant}', SimulationSettings(integrator='{integrator}')) per control tick",
                           real_time_factor=duration / wall))
    return out


def _workspace_records(rounds: int) -> list[dict]:
    """Study throughput: wrench feasibility and the SOTDA gain per position (cdpr.workspace, one thread)."""
    import cdpr

    rowc = cdpr.load_robot("rowc")
    grid = cdpr.Grid.over_frame(rowc, (20, 5, 20))
    case = Case("rowc workspace, 2000 positions", rowc, rowc.home_pose, np.array([0, 12.5, 0, 0, 0, 0]))
    out = []
    for method, quantities in (("workspace feasibility", ()), ("workspace SOTDA gain", ("so_gain",))):
        us = []
        for _ in range(max(3, rounds // 50)):
            start = time.perf_counter_ns()
            cdpr.workspace(rowc, grid, wrenches=case.wrench, quantities=quantities, threads=1)
            us.append((time.perf_counter_ns() - start) / 1e3 / 2000)
        out.append(_record(method, case, "cdpr-batch", np.array(us), api="cdpr.workspace, 1 thread (per position)",
                           cases_per_second=1e6 / float(np.median(us))))
    return out


def run(quick: bool = False, progress: Callable[[str], None] | None = None) -> dict:
    """Every record, with the machine they come from.

    Parameters
    ----------
    quick : bool
        Fewer cases and rounds (a smoke run).
    progress : callable, optional
        Called with a line of text as each part starts.

    Returns
    -------
    dict
        ``{"machine": {...}, "records": [...]}``.

    Examples
    --------
    >>> from cdpr.bench.run import _record, Case
    >>> import numpy as np, cdpr
    >>> r = cdpr.load_robot("rowc")
    >>> _record("qp", Case("x", r, r.home_pose, np.zeros(6)), "cdpr-cpp", np.array([1.0, 2.0, 3.0]))["us_per_call_median"]
    2.0
    """
    rounds = 200 if quick else 2000
    cpp_calls = 200 if quick else 2000
    say = progress or (lambda text: None)
    records: list[dict] = []
    for case in cases(quick):
        say(f"solvers: {case.name}")
        records += _solver_records(case, rounds, cpp_calls)
    say("batched path")
    records += _path_records(rounds)
    say("workspace throughput")
    records += _workspace_records(rounds)
    say("closed-loop simulation")
    records += _simulation_records(quick)
    return {"machine": machine(), "records": records}


def markdown_table(result: dict) -> str:
    """The records as Markdown: one row per method and case, one column per implementation
    (median us per call; x: ratio to cdpr-cpp; a cross where the tensions disagree)."""
    recs = result["records"]
    column = lambda r: "cdpr.solve" if r["api"] == "cdpr.solve" else r["implementation"]  # noqa: E731
    impls = [i for i in ("cdpr-cpp", "cdpr-python", "cdpr.solve", "cdpr-batch", "numpy-ref", "quadprog", "proxsuite",
                         "osqp", "clarabel", "scipy-slsqp", "highs", "mujoco") if any(column(r) == i for r in recs)]
    m = result["machine"]
    load = "" if m.get("load_average") is None else f", load average {m['load_average']:.1f} at the start"
    lines = [f"Machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}{load}. Median us per call "
             "(ratio to cdpr-cpp in brackets); \u2717 where a solver's tensions differ from cdpr's by more than "
             f"{_AGREE:g} of the tension scale.", "",
             "| method | case | " + " | ".join(impls) + " |", "|---|---|" + "---|" * len(impls)]
    groups: dict[tuple, dict] = {}
    for r in recs:
        groups.setdefault((r["method"], r["case"]), {})[column(r)] = r
    for (method, case), row in groups.items():
        base = row.get("cdpr-cpp", {}).get("us_per_call_median")
        cells = []
        for impl in impls:
            r = row.get(impl)
            if r is None:
                cells.append("")
                continue
            text = f"{r['us_per_call_median']:.3g}"
            if base and impl != "cdpr-cpp" and method != "simulate":
                text += f" ({r['us_per_call_median'] / base:.0f}x)" if r["us_per_call_median"] / base >= 10 else \
                    f" ({r['us_per_call_median'] / base:.1f}x)"
            if r.get("real_time_factor"):
                text += f", {r['real_time_factor']:.0f}x real time"
            if r["agrees"] is False:
                text += " \u2717"
            cells.append(text)
        lines.append(f"| {method} | {case} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
