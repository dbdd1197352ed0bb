"""ROWC at its home pose: the displacement under a sideways push depends on which equilibrium
tension set holds the platform. Every equilibrium set is t = t0 + N lam (W t = f); here two of
them: the one closest to 80 N in every cable, and the one closest to 120 N. The figure (into
$CDPR_FIGURES, or a temporary folder) shows both displacements."""

import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import cdpr

robot = cdpr.load_robot("rowc")
x0 = robot.home_pose
W = robot.wrench_matrix(x0)
w_e = np.array([0.0, 50.0, 0.0, 0.0, 0.0, 0.0])  # 50 N along the base y axis
f = -(w_e + robot.gravity_wrench(x0))             # W t = f

t0 = np.linalg.lstsq(W, f, rcond=None)[0]         # minimum-norm equilibrium tensions
_, _, Vt = np.linalg.svd(W)
N = Vt[6:].T                                      # null-space basis: W N = 0
shown = []
for level in (80.0, 120.0):
    t = t0 + N @ (N.T @ (np.full(8, level) - t0))  # equilibrium set closest to `level` N
    K_p, K_a, K_g = robot.stiffness(x0, t, parts=True)
    dX = np.linalg.solve(K_p + K_a + K_g, w_e)
    print(f"near {level:.0f} N: tensions {np.round(t, 1)} N (residual {np.linalg.norm(W @ t - f):.0e}), "
          f"dp_y = {dX[1] * 1e3:.3f} mm, |K_a|/|K_p| = {np.linalg.norm(K_a) / np.linalg.norm(K_p):.4f}")
    shown.append((level, dX[1] * 1e3))
fig, ax = plt.subplots(figsize=(4.8, 3.2), constrained_layout=True)
ax.bar([f"near {lv:.0f} N" for lv, _ in shown], [d for _, d in shown], color=["tab:blue", "tab:orange"])
ax.set_ylabel("dp_y under 50 N (mm)")
ax.set_title("ROWC at X0: same equilibrium, different stiffness", fontsize=10)
out = Path(os.environ.get("CDPR_FIGURES") or tempfile.mkdtemp()) / "stiffness_rowc.png"
fig.savefig(out, dpi=100)
print(f"figure: {out}")
