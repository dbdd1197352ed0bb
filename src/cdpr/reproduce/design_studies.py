"""The design studies that ship with cdpr (cdpr/studies/shipped/*.yaml), run for the report:
ROWC's workspace with the stiffness-oriented gain over it, the gain's sensitivity at X0, and the
closed-loop parameters that would explain the prototype's measurements. Each writes its Zarr
store, small CSV summaries and figures, and returns plain numbers."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from cdpr.analysis.grid import Grid
from cdpr.studies import load_study, run_study
from cdpr.reproduce.studies import X0, _csv, _save

# The prototype's measurements (seed): 26 to 36 mm under the 30 N push, up to 24.8 % reduction.
MEASURED_MM = (26.0, 36.0)
MEASURED_REDUCTION_PCT = 24.8


def _run(name: str, out: Path, quick: bool, **changes: object):
    study = load_study(name)
    if changes:
        study = dataclasses.replace(study, **changes)
    store = out / f"{name}.zarr"
    return study, run_study(study, store, overwrite=True).dataset.compute()


def study_workspace(out: Path, quick: bool) -> dict:
    """ROWC's wrench-feasible workspace for the jet (12.5 N) and 50 N, and the SO gain over it."""
    from cdpr.plots import workspace_cloud, workspace_slices

    base = load_study("rowc_workspace")
    grid = Grid.over_frame(base.robot, (21, 5, 11) if quick else base.positions.points)
    study, ds = _run("rowc_workspace", out, quick, positions=grid)
    robot = study.robot
    rows, numbers = [], {}
    for fy in ds.fy.values:
        case = ds.sel(fy=fy)
        feasible = case.feasible.values
        gain = case.so_gain.values[feasible]
        volume = float(feasible.sum() * grid.cell_volume)
        frame = float(np.prod(np.ptp(np.asarray(robot.exit_points), axis=0)))
        at_x0 = case.sel(x=X0[0], y=X0[1], z=X0[2], method="nearest")
        numbers[f"fy_{fy:g}"] = {
            "volume_m3": volume, "frame_fraction_pct": 100 * volume / frame, "feasible_pct": 100 * float(feasible.mean()),
            "gain_mean_pct": float(np.nanmean(gain)), "gain_max_pct": float(np.nanmax(gain)),
            "gain_negative_pct": 100 * float(np.mean(gain < 0)), "gain_at_x0_pct": float(at_x0.so_gain),
        }
        rows.append([fy, volume, 100 * volume / frame, np.nanmean(gain), np.nanmax(gain), 100 * np.mean(gain < 0)])
    static = ds.isel(fy=0).static_feasible.values
    numbers["static_volume_m3"] = float(static.sum() * grid.cell_volume)
    _csv(out / "workspace_summary.csv", ["fy_N", "volume_m3", "frame_fraction_pct", "gain_mean_pct", "gain_max_pct",
                                          "gain_negative_pct"], np.array(rows))
    files = []
    for fy in ds.fy.values:
        fig = workspace_slices(ds.sel(fy=fy), "so_gain", robot=robot, axis="y",
                               title=f"ROWC, {fy:g} N along y: SO gain over the barycenter (w_e = dw_e), nu = 1")
        files += _save(fig, out, f"fig_workspace_gain_{fy:g}N")
    fig = workspace_cloud(ds.sel(fy=ds.fy.values[0]), "so_gain", robot=robot,
                          title=f"ROWC: positions that hold {ds.fy.values[0]:g} N along y, coloured by the SO gain")
    files += _save(fig, out, "fig_workspace_cloud")
    return {**numbers, "grid_points": list(grid.points), "cases": int(ds.feasible.size), "figures": files}


def study_sensitivity(out: Path, quick: bool) -> dict:
    """The SO gain at X0 against t_max, t_min, E S and the frame's depth (one at a time through
    the seed's values, from the product study)."""
    import matplotlib.pyplot as plt

    axes = None
    if quick:
        axes = {"t_max": [150.0, 200.0, 300.0], "t_min": [10.0], "ES_scale": [0.5, 1.0, 2.0],
                "exit_spread_y": [0.75, 1.0, 1.5]}
    study, ds = _run("rowc_sensitivity", out, quick, **({"axes": axes} if axes else {}))
    seed = {"t_max": 200.0, "t_min": 10.0, "ES_scale": 1.0, "exit_spread_y": 1.0}
    labels = {"t_max": "t_max (N)", "t_min": "t_min (N)", "ES_scale": "E S / the model's", "exit_spread_y": "frame depth / the model's"}
    fig, axs = plt.subplots(1, 4, figsize=(14, 3.6), sharey=True, constrained_layout=True)
    numbers = {}
    for ax, name in zip(axs, seed):
        cut = ds.sel({k: v for k, v in seed.items() if k != name}).isel(point=0)
        values, gain = cut[name].values, cut.so_gain.values
        numbers[name] = {"values": values.tolist(), "gain_pct": gain.tolist(),
                         "dp_bary_mm": (cut.directional_displacement_bary.values * 1e3).tolist(),
                         "dp_so_mm": (cut.directional_displacement_so.values * 1e3).tolist()}
        ax.plot(values, gain, "o-")
        ax.axvline(seed[name], color="k", ls=":", lw=0.8, label="the model's value")
        ax.set_xlabel(labels[name])
        ax.grid(True, alpha=0.3)
    axs[0].set_ylabel("SO gain over the barycenter (%)")
    axs[0].legend(fontsize=8, loc="best")
    fig.suptitle("ROWC at X0, tensions oriented for 12.5 N along y (K$^{-1}$ dw$_e$, nu = 1): sensitivity of the gain")
    files = _save(fig, out, "fig_sensitivity")
    gain = ds.so_gain.values
    _csv(out / "sensitivity.csv", ["parameter_value", "gain_pct"],
         np.array([[v, g] for n in seed for v, g in zip(numbers[n]["values"], numbers[n]["gain_pct"])]))
    return {"cut": numbers, "gain_min_pct": float(np.nanmin(gain)), "gain_max_pct": float(np.nanmax(gain)),
            "rule_gap_max_mm": float(np.nanmax(ds.rule_gap.values) * 1e3), "cases": int(gain.size), "figures": files}


def study_prototype_gap(out: Path, quick: bool) -> dict:
    """The closed-loop displacement and its reduction over the pulleys, the frame's stiffness,
    E S, winch compliance and gains, against the prototype's measurements."""
    import matplotlib.pyplot as plt

    changes: dict = {}
    if quick:
        base = load_study("rowc_prototype_gap")
        changes = {"axes": {"pulley_radius": [0.0, 0.03], "frame_compliance": [0.0, 2e-5], "ES_scale": [0.5, 1.0],
                            "l_extra": [0.0, 3.0], "kp_scale": [1.0, 2.0]},
                   "closed_loop": dataclasses.replace(base.closed_loop, duration=1.2)}
    study, ds = _run("rowc_prototype_gap", out, quick, **changes)
    table = ds.isel(point=0).to_dataframe().reset_index()
    lengths, ES = study.robot.cable_lengths(study.robot.home_pose), study.robot.ES
    # the cables' stiffness against the model's E S / l, averaged over the cables at X0 (the
    # point-exit lengths): k = s E S / (l + l_extra) in series with the frame's 1 / c
    cable = lambda s, le, c: (s * ES / (lengths + le)) / (1.0 + c * s * ES / (lengths + le))
    table["stiffness_factor"] = [float(np.mean(cable(s, le, c) * lengths / ES)) for s, le, c in
                                 zip(table.ES_scale, table.l_extra, table.frame_compliance)]
    table["bary_mm"] = table.closed_loop_displacement_bary * 1e3
    table["so_mm"] = table.closed_loop_displacement_is * 1e3
    ok = table[table.closed_loop_ok.astype(bool)]
    inside = ok[(ok.bary_mm >= MEASURED_MM[0]) & (ok.bary_mm <= MEASURED_MM[1]) & (ok.closed_loop_reduction >= 20.0)]
    model_cables = ok[(ok.ES_scale == 1.0) & (ok.l_extra == 0.0)]
    # the seed's own explanation: its cables and winches, with the pulleys and the frame's give
    seed_named = model_cables[(model_cables.pulley_radius > 0) | (model_cables.frame_compliance > 0)]
    _csv(out / "prototype_gap.csv", ["pulley_radius_m", "frame_compliance_m_per_N", "ES_scale", "l_extra_m", "kp_scale",
                                     "stiffness_factor", "ok", "bary_mm", "so_mm", "reduction_pct"],
         table[["pulley_radius", "frame_compliance", "ES_scale", "l_extra", "kp_scale", "stiffness_factor",
                "closed_loop_ok", "bary_mm", "so_mm", "closed_loop_reduction"]].to_numpy(dtype=float))
    fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    ax.axvspan(*MEASURED_MM, ymin=0, ymax=1, color="0.9", label="measured displacement (26-36 mm)")
    ax.axhline(MEASURED_REDUCTION_PCT, color="k", ls=":", lw=0.8, label="measured reduction (24.8 %)")
    dots = ax.scatter(ok.bary_mm, ok.closed_loop_reduction, c=ok.stiffness_factor, cmap="viridis", s=36,
                      edgecolor="k", linewidth=0.3)
    fig.colorbar(dots, ax=ax, label="cable stiffness / the model's")
    ax.set_xlabel("closed-loop displacement at nu = 0 (mm)")
    ax.set_ylabel(f"reduction at nu = {study.options.get('nu', 1.0):g} (%)")
    ax.set_title("ROWC, 30 N push at X0: which parameters give the measurements?", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(True, alpha=0.3)
    files = _save(fig, out, "fig_prototype_gap")
    cases = lambda frame: [{"pulley_radius_m": float(r.pulley_radius), "frame_compliance_m_per_N": float(r.frame_compliance),
                            "ES_scale": float(r.ES_scale), "l_extra_m": float(r.l_extra), "kp_scale": float(r.kp_scale),
                            "stiffness_factor": float(r.stiffness_factor),
                            "bary_mm": float(r.bary_mm), "so_mm": float(r.so_mm),
                            "reduction_pct": float(r.closed_loop_reduction)} for r in frame.itertuples()]
    return {"cases": len(table), "ok_cases": len(ok), "events_cases": len(table) - len(ok),
            "nu": float(study.options.get("nu", 1.0)), "inside_measured": cases(inside),
            "model_cables_max_reduction_pct": float(model_cables.closed_loop_reduction.max()) if len(model_cables) else None,
            "model_cables_max_bary_mm": float(model_cables.bary_mm.max()) if len(model_cables) else None,
            "seed_named_max_bary_mm": float(seed_named.bary_mm.max()) if len(seed_named) else None,
            "seed_named_max_reduction_pct": float(seed_named.closed_loop_reduction.max()) if len(seed_named) else None,
            "ok_stiffness_factor_min": float(ok.stiffness_factor.min()) if len(ok) else None,
            "figures": files}
