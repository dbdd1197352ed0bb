"""What a user would call instead of cdpr, on the same problems: the minimum 2-norm tension QP
    minimise |t|^2  subject to  W t = f,  t_min <= t <= t_max
by quadprog, proxsuite, OSQP, Clarabel and scipy's SLSQP, and the minimum 1-norm LP
    minimise sum t  subject to the same constraints
by HiGHS (highspy) and scipy's linprog; plus numpy's pseudo-inverse closed form. Each is given
its problem data ready-made (the set-up a user would cache); only the solve is timed. Solvers
that are not installed are left out (the bench extra installs them)."""

from __future__ import annotations

from typing import Callable

import numpy as np

__all__ = ["qp_solvers", "lp_solvers", "closed_form_numpy"]

Solve = Callable[[], np.ndarray]


def qp_solvers(W: np.ndarray, f: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> dict[str, Solve]:
    """The minimum 2-norm QP by each installed generic solver: name -> a call that returns t."""
    n, m = W.shape
    out: dict[str, Solve] = {}
    try:
        import quadprog

        # (every solver's data bound now: the closures below must not see each other's names)
        out["quadprog"] = lambda G=np.eye(m), a=np.zeros(m), C=np.ascontiguousarray(np.hstack([W.T, np.eye(m), -np.eye(m)])), \
            b=np.concatenate([f, lo, -hi]): quadprog.solve_qp(G, a, C, b, n)[0]
    except ImportError:
        pass
    try:
        import proxsuite

        qp = proxsuite.proxqp.dense.QP(m, n, 0, True)
        qp.settings.eps_abs = 1e-10
        qp.settings.eps_rel = 0.0
        qp.init(np.eye(m), np.zeros(m), W, f, None, None, None, lo, hi)

        def prox() -> np.ndarray:
            qp.solve()
            return qp.results.x.copy()

        out["proxsuite"] = prox
    except (ImportError, AttributeError, TypeError):
        pass
    try:
        import osqp
        import scipy.sparse as sp

        A = sp.csc_matrix(np.vstack([W, np.eye(m)]))
        solver = osqp.OSQP()
        solver.setup(sp.csc_matrix(np.eye(m)), np.zeros(m), A, np.concatenate([f, lo]), np.concatenate([f, hi]),
                     eps_abs=1e-10, eps_rel=1e-10, polishing=True, verbose=False, max_iter=20000)
        out["osqp"] = lambda: solver.solve().x
    except (ImportError, TypeError, ValueError):
        pass
    try:
        import clarabel
        import scipy.sparse as sp

        A_cl = sp.csc_matrix(np.vstack([W, np.eye(m), -np.eye(m)]))
        b_cl = np.concatenate([f, hi, -lo])
        cones = [clarabel.ZeroConeT(n), clarabel.NonnegativeConeT(2 * m)]
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-10
        P = sp.csc_matrix(np.eye(m))

        def cla() -> np.ndarray:
            return np.asarray(clarabel.DefaultSolver(P, np.zeros(m), A_cl, b_cl, cones, settings).solve().x)

        out["clarabel"] = cla
    except (ImportError, AttributeError, TypeError):
        pass
    try:
        from scipy.optimize import minimize

        start = np.clip(np.linalg.pinv(W) @ f, lo, hi)
        cons = {"type": "eq", "fun": lambda t: W @ t - f, "jac": lambda t: W}
        bounds = list(zip(lo, hi))
        out["scipy-slsqp"] = lambda: minimize(lambda t: t @ t, start, jac=lambda t: 2 * t, method="SLSQP",
                                              bounds=bounds, constraints=[cons],
                                              options={"ftol": 1e-14, "maxiter": 200}).x
    except ImportError:
        pass
    return out


def lp_solvers(W: np.ndarray, f: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> dict[str, Solve]:
    """The minimum 1-norm LP by HiGHS: through highspy (set up once) where installed, else
    through scipy's linprog (which sets it up per call)."""
    n, m = W.shape
    out: dict[str, Solve] = {}
    try:
        import highspy

        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = m, n
        lp.col_cost_ = np.ones(m)
        lp.col_lower_, lp.col_upper_ = lo.copy(), hi.copy()
        lp.row_lower_ = lp.row_upper_ = f.copy()
        A = np.asarray(W, dtype=float)
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = np.arange(0, n * m + 1, n)
        lp.a_matrix_.index_ = np.tile(np.arange(n), m)
        lp.a_matrix_.value_ = A.T.ravel()
        h.passModel(lp)

        def highs() -> np.ndarray:
            h.clearSolver()
            h.run()
            return np.asarray(h.getSolution().col_value)

        out["highs"] = highs
    except (ImportError, AttributeError, TypeError):
        from scipy.optimize import linprog

        out["highs"] = lambda: linprog(np.ones(m), A_eq=W, b_eq=f, bounds=list(zip(lo, hi)), method="highs").x
    return out


def closed_form_numpy(W: np.ndarray, f: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> Solve:
    """Pott's closed form t_m + W^+ (f - W t_m) with numpy's pseudo-inverse (recomputed per call,
    as a pose changes W)."""
    tm = 0.5 * (lo + hi)
    return lambda: tm + np.linalg.pinv(W) @ (f - W @ tm)
