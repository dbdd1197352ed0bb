"""The seed study's experiments on the ROWC model, each a function returning plain numbers
(JSON-ready) and writing its figures and CSV files into a folder."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import cdpr
from cdpr.sim import trajectory
from cdpr.sim.external import ExternalWrench
from cdpr.sim.settings import SimulationSettings
from cdpr.sim.simulate import settle, simulate

X0 = np.array([1.5, 0.35, 0.59, 0.0, 0.0, 0.0])
W_MAP = np.array([0.0, 50.0, 0.0, 0.0, 0.0, 0.0])
F_STATIC = np.array([0.0, 30.0, 0.0, 0.0, 0.0, 0.0])
F_JET = np.array([0.0, 12.5, 0.0, 0.0, 0.0, 0.0])
NU = [round(0.1 * k, 1) for k in range(10)]
PATH = (np.array([0.9, 0.35, 0.59, 0, 0, 0]), np.array([2.1, 0.35, 0.59, 0, 0, 0]))


def rowc(t_max: float = 200.0) -> cdpr.Robot:
    base = cdpr.load_robot("rowc")
    if t_max == 200.0:
        return base
    return cdpr.Robot.from_arrays(base.exit_points, base.anchor_points, t_min=10.0, t_max=t_max, ES=base.ES,
                                  mass=base.mass, inertia=base.inertia, home_pose=base.home_pose,
                                  name=f"rowc_tmax{t_max:g}")


def _csv(path: Path, header: list[str], rows: np.ndarray) -> None:
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(",".join(header) + "\n")
        for row in np.atleast_2d(rows):
            f.write(",".join(f"{v:.9g}" for v in row) + "\n")


def _save(fig: Any, out: Path, name: str) -> list[str]:
    files = []
    for ext in ("png", "svg"):
        # fixed metadata so that the files do not change from run to run
        fig.savefig(out / f"{name}.{ext}", dpi=120, metadata={"Date": None} if ext == "svg" else {"Software": None})
        files.append(f"{name}.{ext}")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return files


def study_map(out: Path, quick: bool) -> dict:
    """Seed Fig. 4 left: dp_y over the feasible polygon at X0, w_e = dw_e = 50 N along y."""
    from cdpr.plots import displacement_map, plot_polygon  # (matplotlib: only when a study runs)

    robot = rowc()
    grid = 40 if quick else 150
    fp = cdpr.feasible_polygon(robot, X0, W_MAP)
    L1, L2, v = displacement_map(robot, X0, W_MAP, direction=(0, 1, 0), grid=grid)
    inside = np.isfinite(v)
    _csv(out / "map_grid.csv", ["lam1", "lam2", "dpy_mm"], np.c_[L1[inside], L2[inside], v[inside] * 1e3])
    vertex_dpy = np.array([np.linalg.solve(robot.stiffness(X0, t), W_MAP)[1] for t in fp.tensions])
    _csv(out / "map_vertices.csv", ["vertex", "lam1", "lam2", *[f"t_{i + 1}" for i in range(8)], "dpy_mm"],
         np.c_[np.arange(1, len(vertex_dpy) + 1), fp.vertices, fp.tensions, vertex_dpy * 1e3])
    tda = cdpr.TensionDistribution(robot)
    vert = tda.solve(X0, W_MAP, "sotda", nu=1.0)
    opt = tda.solve(X0, W_MAP, "sotda", mode="optimal")
    is_dpy = {f"{nu:.1f}": tda.solve(X0, W_MAP, "sotda", nu=nu).sotda.directional_displacement_is * 1e3 for nu in NU}
    files = _save(plot_polygon(robot, X0, W_MAP, nu=NU, grid=grid), out, "fig_map")
    return {
        "dpy_min_mm": opt.sotda.directional_displacement_so * 1e3,  # the true minimum over the polygon ("optimal" SOTDA)
        "dpy_max_mm": float(max(np.nanmax(v), vertex_dpy.max()) * 1e3),
        "grid_min_mm": float(np.nanmin(v) * 1e3),
        "range_mm": float((max(np.nanmax(v), vertex_dpy.max()) - opt.sotda.directional_displacement_so) * 1e3),
        "vertices_dpy_mm": (vertex_dpy * 1e3).tolist(),
        "vertices_range_mm": float(np.ptp(vertex_dpy) * 1e3),
        "so_dpy_mm": vert.sotda.directional_displacement_so * 1e3,
        "barycenter_dpy_mm": vert.sotda.directional_displacement_bary * 1e3,
        "so_tensions": vert.sotda.tensions_so.tolist(),
        "so_cables_at_tmax": [int(i) + 1 for i in np.flatnonzero(vert.sotda.tensions_so >= robot.t_max - 1e-9)],
        "is_dpy_mm": is_dpy,
        "grid": grid,
        "figures": files,
    }


def _static(force: np.ndarray, name: str, out: Path, quick: bool, jet: bool = False) -> dict:
    """Displacement along y under ``force`` at X0 for each nu: the model estimate K^-1 dw_e, the
    locked-winch simulation and the closed loop with encoder feedback."""
    robot = rowc()
    tda = cdpr.TensionDistribution(robot)
    model, locked, closed = [], [], []
    hold = trajectory.hold(X0, 1.2 if quick else 2.5)
    for nu in NU:
        # tensions chosen before the push (no external wrench), oriented for the expected push
        t = tda.solve(X0, np.zeros(6), "sotda", nu=nu, small_wrench=force).tensions
        model.append(np.linalg.solve(robot.stiffness(X0, t), force)[1])
        locked.append((settle(robot, X0, t, force, duration=2.0 if quick else 4.0) - X0)[1])
        # closed loop: the push starts at 0.2 s; the water jet's force turns with the platform
        push = ExternalWrench.function(lambda t, x, f=force: np.zeros(6) if t < 0.2 else _jet_wrench(f, x)) if jet else \
            ExternalWrench.step(force, at=0.2)
        res = simulate(robot, hold, SimulationSettings(tda={"small_wrench": force}), wrench=push, method="sotda", nu=nu)
        closed.append(res.pose[-1, 1] - X0[1])
    model, locked, closed = (np.array(a) * 1e3 for a in (model, locked, closed))
    _csv(out / f"{name}.csv", ["nu", "model_mm", "locked_mm", "closed_loop_mm"], np.c_[NU, model, locked, closed])
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6), constrained_layout=True)
    # the model and the locked-winch simulation nearly coincide: the model on top, as a dashed line
    # with filled markers, the simulation as larger hollow squares beneath it
    ax.plot(NU, locked, "s", ms=9, mfc="none", mew=1.4, color="tab:orange", label="simulated, winches locked", zorder=2)
    ax.plot(NU, model, "o--", ms=4, lw=1.4, color="tab:blue", label="model K$^{-1}$ dw$_e$", zorder=3)
    ax.plot(NU, closed, "^-", ms=6, color="tab:green", label="simulated, closed loop (encoders)", zorder=2)
    ax.set_xlabel(r"$\nu$ (0: barycenter, towards the SO solution)")
    ax.set_ylabel("displacement along y (mm)")
    ax.set_title(f"ROWC at X0, {force[1]:g} N along y: displacement against SOTDA's nu = 0 ... {NU[-1]:g}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
    files = _save(fig, out, f"fig_{name}")
    pct = lambda a: (100 * (1 - a / a[0])).tolist()  # reduction against nu = 0 (barycenter)
    return {"force_N": float(force[1]), "nu": NU, "model_mm": model.tolist(), "locked_mm": locked.tolist(),
            "closed_loop_mm": closed.tolist(), "reduction_pct": pct(model), "locked_reduction_pct": pct(locked),
            "closed_loop_reduction_pct": pct(closed), "figures": files}


def _jet_wrench(force: np.ndarray, state: np.ndarray) -> np.ndarray:
    """The water jet: ``force`` (F_b at rest) fixed to the platform, so it turns with it."""
    R = cdpr.rotation_from_quaternion(state[3:7])  # the plant's state: [p, q (w, x, y, z), v, w]
    return np.r_[R @ force[:3], 0.0, 0.0, 0.0]


def study_static(out: Path, quick: bool) -> dict:
    """Seed Fig. 4 right: 30 N along y."""
    return _static(F_STATIC, "static", out, quick)


def study_water_jet(out: Path, quick: bool) -> dict:
    """The water jet: 12.5 N along y, the same static study."""
    return _static(F_JET, "water_jet", out, quick, jet=True)


def study_trajectory(out: Path, quick: bool) -> dict:
    """Seed Fig. 5: t_max = 150 N, 30 N along y throughout, a straight line 0.9 -> 2.1 m (quintic,
    10 s), nu = 0 and 0.9: the tension profiles and their statistics."""
    robot = rowc(150.0)
    duration = 3.0 if quick else 10.0
    line = trajectory.line(*PATH, duration)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True, layout="constrained")
    stats = {}
    for ax, nu in zip(axes, (0.0, 0.9)):
        res = simulate(robot, line, wrench=F_STATIC, method="sotda", nu=nu)
        key = "nu_0" if nu == 0 else "nu_0_9"
        res.to_csv(out / f"trajectory_{key}.csv", every=10)  # 100 Hz of the 1 kHz log
        mean = res.tensions.mean(axis=0)
        top2 = [int(i) + 1 for i in np.argsort(-mean, kind="stable")[:2]]
        stats[key] = {"nu": nu, "mean_tension": float(res.tensions.mean()), "mean_tension_per_cable": mean.tolist(),
                      "top2_cables": top2, "top2_mean_N": [float(mean[i - 1]) for i in top2],
                      "max_tension_N": float(res.tensions.max()), "min_tension_N": float(res.tensions.min()),
                      # continuity: the largest command change between ticks once the start-up transient
                      # (the PD catching the constant push it does not know, first 0.5 s) is over, and
                      # the largest overall (ticks 1.., tick 0 being the initialisation)
                      "max_step_N": float(np.abs(np.diff(res.tensions_cmd[res.time >= 0.5], axis=0)).max()),
                      "max_step_startup_N": float(np.abs(np.diff(res.tensions_cmd[1:], axis=0)).max()),
                      "max_position_error_mm": float(np.abs(res.pose_error[res.time >= 0.5, :3]).max() * 1e3),
                      "max_position_error_startup_mm": float(np.abs(res.pose_error[:, :3]).max() * 1e3),
                      "events": res.events}
        for i in range(robot.n_cables):
            ax.plot(res.time, res.tensions[:, i], lw=1, label=f"cable {i + 1}")
        for limit, name in ((10.0, "t_min"), (150.0, "t_max")):
            ax.axhline(limit, color="k", ls="--", lw=0.8)
            ax.annotate(f"{name} = {limit:g} N", (res.time[-1], limit), xytext=(-4, 3), textcoords="offset points",
                        ha="right", va="bottom", fontsize=8)
        ax.set_title(rf"SOTDA, $\nu$ = {nu:g}: 30 N along y, x from 0.9 to 2.1 m", fontsize=10)
        ax.set_xlabel("time (s)")
        if nu:
            mid = len(res.time) // 2
            mid_state = (res.pose_desired[mid], res.tensions[mid])
    axes[0].set_ylabel("tension (N)")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=8, fontsize=8, frameon=False)
    files = _save(fig, out, "fig_trajectory_tensions")
    from cdpr.plots import robot_3d

    fig = robot_3d(robot, mid_state[0], mid_state[1], path=line.sample(np.linspace(0, duration, 50))[0],
                   title=f"ROWC (t_max 150 N) halfway along the path, nu = 0.9: cables coloured by tension")
    files += _save(fig, out, "fig_trajectory_path")
    return {**stats, "t_max_N": 150.0, "duration_s": duration, "figures": files}


def study_realtime_rule(out: Path, quick: bool) -> dict:
    """The real-time rule ("vertices") against the optimum over the polygon: at the map pose and
    at every tick of the trajectory (static tension distribution at the desired poses)."""
    robot = rowc(150.0)
    tda = cdpr.TensionDistribution(robot)
    ticks = 200 if quick else 1000
    poses = trajectory.line(*PATH, 10.0).sample(np.linspace(0, 10.0, ticks))[0]
    vert = tda.solve_path(poses, F_STATIC, "sotda", nu=1.0)
    opt = tda.solve_path(poses, F_STATIC, "sotda", nu=1.0, mode="optimal")
    gap = (np.abs(vert.directional_displacement) - np.abs(opt.directional_displacement)) * 1e3
    _csv(out / "realtime_rule.csv", ["x", "vertices_dpy_mm", "optimal_dpy_mm", "gap_mm"],
         np.c_[poses[:, 0], vert.directional_displacement * 1e3, opt.directional_displacement * 1e3, gap])
    m200 = rowc()
    v0 = cdpr.solve(m200, X0, W_MAP, "sotda", nu=1.0).sotda.directional_displacement_so
    o0 = cdpr.solve(m200, X0, W_MAP, "sotda", mode="optimal").sotda.directional_displacement_so
    return {"gap_mm": float((abs(v0) - abs(o0)) * 1e3), "trajectory_ticks": ticks,
            "trajectory_gap_max_mm": float(gap.max()), "trajectory_gap_mean_mm": float(gap.mean()),
            "trajectory_optimal_found_pct": float(100 * np.mean(gap < 1e-9))}


STUDIES = {"map": study_map, "static": study_static, "trajectory": study_trajectory, "water_jet": study_water_jet,
           "realtime_rule": study_realtime_rule}
