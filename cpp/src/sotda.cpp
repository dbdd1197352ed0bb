#include "cdpr/sotda.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "cdpr/stiffness.hpp"

namespace cdpr {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kEdgeSamples = 32;
constexpr int kMinOptimalGrid = 16;
// Candidates whose |d^T dp| differ by less than this, relative, are tied: an LU solve of K, whose
// condition number stays far below 1e6 on a held platform, is accurate to ~1e-10 relative.
constexpr double kTieTolerance = 1e-9;

int vertex_capacity(int m, int r) {  // the most vertices the feasible set can have
  if (r == 1) return 2;
  if (r == 2) return 2 * m;
  return polytope_capacity(m, r);
}
}  // namespace

const char* to_string(SotdaMode mode) {
  switch (mode) {
    case SotdaMode::Vertices: return "vertices";
    case SotdaMode::AllVertices: return "all_vertices";
    case SotdaMode::Grid: return "grid";
    case SotdaMode::Optimal: return "optimal";
  }
  return "vertices";
}

bool sotda_mode_from_string(const char* name, SotdaMode& out) {
  for (SotdaMode m : {SotdaMode::Vertices, SotdaMode::AllVertices, SotdaMode::Grid, SotdaMode::Optimal})
    if (std::strcmp(name, to_string(m)) == 0) {
      out = m;
      return true;
    }
  return false;
}

SotdaResult::SotdaResult(int n, int m, int r, int capacity)
    : lam_so(VecX::Zero(r)),
      lam_is(VecX::Zero(r)),
      lam_bary(VecX::Zero(r)),
      tensions_so(VecX::Zero(m)),
      tensions_is(VecX::Zero(m)),
      tensions_bary(VecX::Zero(m)),
      dX_so(VecN::Zero(n)),
      dX_is(VecN::Zero(n)),
      dX_bary(VecN::Zero(n)),
      candidate_lam(MatX::Zero(r, capacity)),
      candidate_tensions(MatX::Zero(m, capacity)),
      candidate_dpd(VecX::Zero(capacity)) {}

SotdaSolver::SotdaSolver(const Robot& robot, int capacity)
    : robot_(robot),
      n_(robot.dof()),
      m_(robot.n_cables()),
      r_(robot.n_cables() - robot.dof()),
      capacity_(std::max(std::max(capacity, 1), vertex_capacity(robot.n_cables(), robot.n_cables() - robot.dof()) + 2 * robot.n_cables() + 2)),
      geometry_(robot),
      feasible_(robot.dof(), robot.n_cables()),
      space_(feasible_.tension_space()),
      polygon_(feasible_.polygon()),
      segment_(feasible_.segment()),
      free_(pattern_mask(robot.pattern())),
      K0_(Mat6::Zero()),
      Kj_(std::max(r_, 0), Mat6::Zero()),
      K_(Mat6::Zero()),
      dwe_(Vec6::Zero()),
      dtrans_(Vec6::Zero()),
      dX6_(Vec6::Zero()),
      y_(Vec6::Zero()),
      tmp2_(Vec6::Zero()),
      dX_best_(Vec6::Zero()),
      lam_(VecX::Zero(std::max(r_, 1))),
      lam2_(VecX::Zero(std::max(r_, 1))) {}

// The stiffness algebra is 6 x 6 whatever the pattern, so that it runs on fixed-size matrices:
// a frozen coordinate's row and column of K0 are the identity (scaled), and zero in K_j, dw_e
// and d, so the pattern's block of K^-1 dw_e is the pattern's K^-1 dw_e and the rest is zero.
bool SotdaSolver::evaluate(const VecX& lam, double& dpd) {
  K_ = K0_;  // K(lam) = K0 + sum_j lam_j K_j
  for (int j = 0; j < r_; ++j) K_ += lam(j) * Kj_[j];
  lu_.compute(K_);
  if (!(lu_.min_pivot() > 1e-13 * lu_.max_pivot())) {
    dpd = kNaN;
    return false;
  }
  dX6_ = lu_.solve(dwe_);  // dX = K^-1 dw_e
  dpd = dtrans_.dot(dX6_);  // d^T dp
  return std::isfinite(dpd);
}

bool SotdaSolver::evaluate(const VecX& lam, double& dpd, VecN& dX) {
  const bool ok = evaluate(lam, dpd);
  const auto& idx = screw_indices(robot_.pattern());
  for (int c = 0; c < n_; ++c) dX(c) = ok ? dX6_(idx[c]) : 0.0;
  return ok;
}

bool SotdaSolver::evaluate(const Eigen::Vector2d& lam, double& dpd) {
  lam_(0) = lam(0);
  lam_(1) = lam(1);
  return evaluate(lam_, dpd);
}

bool SotdaSolver::derivatives(const Eigen::Vector2d& lam, double& g, Eigen::Vector2d& grad, Eigen::Matrix2d& hess) {
  if (!evaluate(lam, g)) return false;
  y_ = lu_.solve_transposed(dtrans_);  // K^T y = d, so g = y^T dw_e and dg = -y^T dK dX
  const Vec6 dX = dX6_;
  Vec6 z[2];
  for (int j = 0; j < 2; ++j) {
    tmp2_.noalias() = Kj_[j] * dX;
    grad(j) = -y_.dot(tmp2_);
    z[j] = lu_.solve(tmp2_);  // z_j = K^-1 K_j dX
  }
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 2; ++k) {
      tmp2_.noalias() = Kj_[k] * z[j];
      double h = y_.dot(tmp2_);
      tmp2_.noalias() = Kj_[j] * z[k];
      h += y_.dot(tmp2_);
      hess(j, k) = h;  // d2g/dlam_j dlam_k = y^T (K_k z_j + K_j z_k)
    }
  return true;
}

void SotdaSolver::add_candidate(const VecX& lam, SotdaResult& out) {
  if (out.count >= capacity_) return;
  const int c = out.count++;
  out.candidate_lam.col(c) = lam.head(r_);
  auto t = out.candidate_tensions.col(c);
  t = space_.t0;  // t = t0 + N lam, without a temporary
  t.noalias() += space_.N.lazyProduct(lam.head(r_));  // lazy: m x r with r small, no GEMV call
  t = t.cwiseMax(robot_.t_min()).cwiseMin(robot_.t_max());  // moves a value by at most the tolerance
  double dpd;
  evaluate(lam, dpd);
  out.candidate_dpd(c) = dpd;
  // The SO candidate so far: the first of least |d^T dp|, where "less" means by more than the
  // rounding of K^-1 dw_e (kTieTolerance, relative). Mirror-symmetric robots have vertex pairs
  // whose |d^T dp| are equal in exact arithmetic; without the tolerance, rounding chose between
  // them afresh at each pose, and the tensions jumped between the two (90 N on point5 under a
  // push along its mirror plane, tick to tick).
  if (std::fabs(dpd) < best_abs_dpd_ * (1.0 - kTieTolerance)) {
    best_abs_dpd_ = std::fabs(dpd);
    dX_best_ = dX6_;
    out.chosen = c;
  }
}

double SotdaSolver::residual(const VecN& f, const VecX& t) {
  return (g_->W.lazyProduct(t) - f).norm();  // |W t - f|
}

bool SotdaSolver::inside(const Eigen::Vector2d& lam, double slack) const {
  for (int i = 0; i < m_; ++i) {
    const double t = space_.t0(i) + space_.N(i, 0) * lam(0) + space_.N(i, 1) * lam(1);
    if (t < robot_.t_min()(i) - slack || t > robot_.t_max()(i) + slack) return false;
  }
  return true;
}

Status SotdaSolver::solve(const VecN& pose, const VecN& w_e, const SotdaSettings& s, SotdaResult& out) {
  g_ = &geometry_;
  return solve_prepared(update_geometry(robot_, pose, geometry_), w_e, s, out);
}

Status SotdaSolver::solve(const Geometry& geometry, const VecN& w_e, const SotdaSettings& s, SotdaResult& out) {
  g_ = &geometry;  // read during this call only
  return solve_prepared(check_geometry(robot_, geometry), w_e, s, out);
}

Status SotdaSolver::solve_prepared(Status geometry_status, const VecN& w_e, const SotdaSettings& s,
                                   SotdaResult& out) {
  out.count = 0;
  out.chosen = -1;
  best_abs_dpd_ = std::numeric_limits<double>::infinity();
  out.fallback_used = false;
  out.residual = 0.0;
  // Until a solution is found every output is zero, so that no error returns a previous result.
  out.lam_so.setZero();
  out.lam_is.setZero();
  out.lam_bary.setZero();
  out.tensions_so.setZero();
  out.tensions_is.setZero();
  out.tensions_bary.setZero();
  out.dX_so.setZero();
  out.dX_is.setZero();
  out.dX_bary.setZero();
  out.dpd_so = out.dpd_is = out.dpd_bary = 0.0;
  const bool sizes_ok = out.lam_so.size() == r_ && out.tensions_so.size() == m_ && out.dX_so.size() == n_ &&
                        out.candidate_lam.cols() >= capacity_ && out.candidate_lam.rows() == r_ &&
                        out.candidate_tensions.rows() == m_ && out.candidate_tensions.cols() >= capacity_ &&
                        out.candidate_dpd.size() >= capacity_;
  auto invalid = [&](const char* why) {
    out.message = why;
    return out.status = Status::InvalidInput;
  };
  if (r_ < 1) return invalid("invalid input: SOTDA needs redundancy r >= 1 (more cables than degrees of freedom)");
  if (!sizes_ok) return invalid("invalid input: the result was not built for this robot and solver capacity");
  if (const char* why = check_settings(s, r_, capacity_)) return invalid(why);
  if (s.dwe.size() != 0 && s.dwe.size() != n_)
    return invalid("invalid input: dwe needs one value per coordinate of the pattern (or none: w_e)");
  if (w_e.size() != n_) return invalid("invalid input: w_e needs one value per coordinate of the pattern");
  if (!all_finite(w_e)) return invalid("invalid input: w_e has a non-finite entry");

  Status st = geometry_status;
  if (st != Status::Ok) {
    out.message = st == Status::Singular ? "singular: a cable has zero length at this pose (no direction)"
                                         : "invalid input: the pose is not finite, or the geometry is not this robot's";
    return out.status = st;
  }
  const Geometry& geometry = *g_;
  const VecN f = -(w_e + geometry.wg);  // W t = f, f = -(w_e + w_g)
  const TdaProblem problem{geometry.W, f, robot_.t_min(), robot_.t_max()};
  // Tension space t0, N, the feasible set and its barycenter.
  // (The problem is valid: the geometry is checked, w_e is finite and the robot's limits are.)
  st = feasible_.solve_checked(problem, out.tensions_bary);
  if (st != Status::Ok && st != Status::Infeasible) {
    out.tensions_bary.setZero();
    out.message = feasible_.message();  // why the feasible set could not be computed
    return out.status = st;  // outputs still zero
  }
  out.lam_bary = feasible_.barycenter();
  const int n_vertices = feasible_.vertex_count();

  const auto& idx = screw_indices(robot_.pattern());
  dwe_.setZero();
  for (int c = 0; c < n_; ++c) dwe_(idx[c]) = s.dwe.size() ? s.dwe(c) : w_e(c);
  // d: as given; else the direction of dw_e's force; else the pattern's default axis.
  const Vec3 force = dwe_.head<3>();
  Vec3 d = s.direction.cwiseAbs().maxCoeff() > 0.0 ? s.direction
           : force.cwiseAbs().maxCoeff() > 0.0     ? force
                                                   : default_direction(robot_.pattern());
  d /= d.cwiseAbs().maxCoeff();  // first to the unit box: a force of 1e308 N or of 1e-200 N has a direction too
  d.normalize();
  dtrans_.setZero();
  dtrans_.head<3>() = d.cwiseProduct(free_.head<3>());  // d^T dp, dp = translation of dX
  if (dtrans_.norm() < 1e-12) {  // d is orthogonal to every translation of the pattern (planar: y)
    out.tensions_bary.setZero();
    out.lam_bary.setZero();
    return invalid("invalid input: direction d has no component along the translations of the motion pattern");
  }
  out.direction = d;
  tension_scale_ = std::fmax(1.0, robot_.t_max().cwiseAbs().maxCoeff());

  // K(lam) = K0 + sum_j lam_j K_j  (K0 = K_p + K_g + sum_i t0_i A_i, K_j = sum_i N_ij A_i)
  Mat6 K6, Kg6;
  cable_stiffness(geometry, space_.t0, K6);
  gravity_stiffness(robot_, geometry, Kg6);
  K6 += Kg6;
  // Frozen coordinates: identity rows and columns in K0 (scaled like K), zero in K_j.
  K0_ = K6;
  mask_frozen(free_, std::fmax(1.0, K6.diagonal().cwiseProduct(free_).cwiseAbs().maxCoeff()), K0_);
  for (int j = 0; j < r_; ++j) {
    active_stiffness(geometry, space_.N.col(j), Kj_[j]);
    mask_frozen(free_, 0.0, Kj_[j]);
  }

  if (s.displacements) evaluate(out.lam_bary, out.dpd_bary, out.dX_bary);
  if (st == Status::Infeasible) {  // every solution is the least-violating tensions
    out.lam_so = out.lam_is = out.lam_bary;
    out.tensions_so = out.tensions_is = out.tensions_bary;
    out.dX_so = out.dX_is = out.dX_bary;
    out.dpd_so = out.dpd_is = out.dpd_bary;
    out.residual = residual(f, out.tensions_is);
    out.message = feasible_.message();  // the feasible-set solver's: empty, least-violating tensions returned
    return out.status = Status::Infeasible;
  }

  auto vertex_lam = [&](int k, VecX& lam) { feasible_.vertex(k, lam); };
  auto vertex_at_max = [&](int k) {  // the real-time rule: a cable at t_max
    const double tol = 1e-9 * tension_scale_;
    for (int i = 0; i < m_; ++i)
      if (feasible_.vertex_tension(k, i) >= robot_.t_max()(i) - tol) return true;
    return false;
  };

  switch (s.mode) {
    case SotdaMode::Vertices:
      for (int k = 0; k < n_vertices; ++k)
        if (vertex_at_max(k)) {
          vertex_lam(k, lam_);
          add_candidate(lam_, out);
        }
      if (out.count == 0) out.fallback_used = true;
      [[fallthrough]];
    case SotdaMode::AllVertices:
      if (s.mode == SotdaMode::AllVertices || out.fallback_used)
        for (int k = 0; k < n_vertices; ++k) {
          vertex_lam(k, lam_);
          add_candidate(lam_, out);
        }
      break;
    case SotdaMode::Grid: {
      if (r_ == 1) {
        for (int g = 0; g < s.grid; ++g) {
          lam_(0) = segment_.lam_lo + (segment_.lam_hi - segment_.lam_lo) * g / (s.grid - 1);
          add_candidate(lam_, out);
        }
        break;
      }
      const Eigen::Vector2d lo = polygon_.vertices.leftCols(n_vertices).rowwise().minCoeff();
      const Eigen::Vector2d hi = polygon_.vertices.leftCols(n_vertices).rowwise().maxCoeff();
      for (int gy = 0; gy < s.grid; ++gy)
        for (int gx = 0; gx < s.grid; ++gx) {
          const Eigen::Vector2d p(lo(0) + (hi(0) - lo(0)) * gx / (s.grid - 1),
                                  lo(1) + (hi(1) - lo(1)) * gy / (s.grid - 1));
          if (!inside(p, 1e-9 * tension_scale_)) continue;
          lam_.head<2>() = p;
          add_candidate(lam_, out);
        }
      if (out.count == 0) {  // a sliver thinner than the grid: its vertices
        out.fallback_used = true;
        for (int k = 0; k < n_vertices; ++k) {
          vertex_lam(k, lam_);
          add_candidate(lam_, out);
        }
      }
      break;
    }
    case SotdaMode::Optimal:
      for (int k = 0; k < n_vertices; ++k) {
        vertex_lam(k, lam_);
        add_candidate(lam_, out);
      }
      if (r_ == 2) optimal_r2(out, std::max(s.grid, kMinOptimalGrid), s.optimal_tolerance * tension_scale_);
      else optimal_r1(out, s.optimal_tolerance * tension_scale_);
      break;
  }

  // The SO solution: the candidate of least |d^T dp| (out.chosen, kept by add_candidate).
  if (out.chosen < 0) {
    out.tensions_bary.setZero();
    out.lam_bary.setZero();
    out.dX_bary.setZero();
    out.dpd_bary = 0.0;
    out.message = "singular: the stiffness matrix K is singular at every candidate";
    return out.status = Status::Singular;
  }
  out.lam_so = out.candidate_lam.col(out.chosen);
  out.tensions_so = out.candidate_tensions.col(out.chosen);
  out.dpd_so = out.candidate_dpd(out.chosen);
  for (int c = 0; c < n_; ++c) out.dX_so(c) = dX_best_(idx[c]);  // kept by add_candidate
  // Intermediate solution: lam_IS = lam_bary + nu (lam_SO - lam_bary).
  out.lam_is = out.lam_bary + s.nu * (out.lam_so - out.lam_bary);
  out.tensions_is = space_.t0;
  out.tensions_is.noalias() += space_.N.lazyProduct(out.lam_is);
  out.tensions_is = out.tensions_is.cwiseMax(robot_.t_min()).cwiseMin(robot_.t_max());
  if (s.displacements) evaluate(out.lam_is, out.dpd_is, out.dX_is);
  out.residual = residual(f, out.tensions_is);
  out.message = kNoMessage;
  return out.status = Status::Ok;
}

const char* SotdaSolver::check_settings(const SotdaSettings& s, int r, int capacity) {
  if (!(std::isfinite(s.nu) && s.nu >= 0.0 && s.nu <= 1.0)) return "invalid input: nu must be in [0, 1]";
  if (!all_finite(s.direction)) return "invalid input: direction has a non-finite entry";
  if (s.dwe.size() != 0 && !all_finite(s.dwe)) return "invalid input: dwe has a non-finite entry";
  if (!(s.optimal_tolerance > 0.0 && std::isfinite(s.optimal_tolerance)))
    return "invalid input: optimal_tolerance must be a finite number > 0";
  // The polytope (r >= 3) has vertices only: Grid and Optimal need r <= 2.
  if ((s.mode == SotdaMode::Grid || s.mode == SotdaMode::Optimal) && r > 2)
    return "invalid input: SOTDA modes grid and optimal need redundancy r <= 2 (use vertices or all_vertices)";
  // Grid samples grid^2 candidates; Optimal as many interior points (at least 16^2): the same bound
  // keeps a solve's work within the capacity the solver was built for.
  const bool gridded = s.mode == SotdaMode::Grid || s.mode == SotdaMode::Optimal;
  if (gridded && s.grid < 2) return "invalid input: grid must be at least 2 points per axis";
  if (gridded && s.grid > capacity / s.grid)
    return "invalid input: grid^2 exceeds the solver's candidate capacity (sotda_capacity)";
  return nullptr;
}

// ---- Optimal mode ----------------------------------------------------------------------------

void SotdaSolver::optimal_r2(SotdaResult& out, int grid, double tol) {
  const int nv = polygon_.count;
  // (1) samples: vertices (already candidates), edges, interior grid. Track a sample of each sign.
  bool have_pos = false, have_neg = false;
  Eigen::Vector2d pos = Eigen::Vector2d::Zero(), neg = pos, best_interior = pos;
  double best_interior_value = std::numeric_limits<double>::infinity();
  auto note = [&](const Eigen::Vector2d& p, double g) {
    if (!std::isfinite(g)) return;
    if (g > 0.0 && !have_pos) {
      have_pos = true;
      pos = p;
    }
    if (g < 0.0 && !have_neg) {
      have_neg = true;
      neg = p;
    }
  };
  double g;
  for (int k = 0; k < nv; ++k) note(polygon_.vertices.col(k), out.candidate_dpd(k));
  const int n_edges = nv >= 3 ? nv : (nv == 2 ? 1 : 0);
  for (int e = 0; e < n_edges; ++e) {
    const Eigen::Vector2d a = polygon_.vertices.col(e), b = polygon_.vertices.col((e + 1) % nv);
    for (int j = 1; j < kEdgeSamples - 1; ++j) {
      const Eigen::Vector2d p = a + (b - a) * (double(j) / (kEdgeSamples - 1));
      if (evaluate(p, g)) note(p, g);
    }
  }
  if (nv >= 3) {
    const Eigen::Vector2d lo = polygon_.vertices.leftCols(nv).rowwise().minCoeff();
    const Eigen::Vector2d hi = polygon_.vertices.leftCols(nv).rowwise().maxCoeff();
    for (int gy = 1; gy < grid - 1; ++gy)
      for (int gx = 1; gx < grid - 1; ++gx) {
        const Eigen::Vector2d p(lo(0) + (hi(0) - lo(0)) * gx / (grid - 1), lo(1) + (hi(1) - lo(1)) * gy / (grid - 1));
        if (!inside(p, 0.0) || !evaluate(p, g)) continue;
        note(p, g);
        if (std::fabs(g) < best_interior_value) {
          best_interior_value = std::fabs(g);
          best_interior = p;
        }
      }
  }
  // (2) a sign change: bisection on the segment between the two samples (inside by convexity).
  if (have_pos && have_neg) {
    Eigen::Vector2d a = pos, b = neg;
    for (int it = 0; it < 200 && (a - b).norm() > tol; ++it) {
      const Eigen::Vector2d c = 0.5 * (a + b);
      if (!evaluate(c, g)) break;
      if (g == 0.0) {
        a = b = c;
        break;
      }
      (g > 0.0 ? a : b) = c;
    }
    lam_.head<2>() = 0.5 * (a + b);
    add_candidate(lam_, out);
    return;
  }
  const double sign = have_neg ? -1.0 : 1.0;  // minimise sign * g (> 0 on every sample)
  auto value = [&](const Eigen::Vector2d& p) {
    double v;
    return evaluate(p, v) ? sign * v : std::numeric_limits<double>::infinity();
  };
  // (3a) edges: the best sample, then golden-section search in its bracket.
  for (int e = 0; e < n_edges; ++e) {
    const Eigen::Vector2d a = polygon_.vertices.col(e), b = polygon_.vertices.col((e + 1) % nv);
    const double len = (b - a).norm();
    if (len <= tol) continue;
    int jbest = 0;
    double vbest = std::numeric_limits<double>::infinity();
    for (int j = 0; j < kEdgeSamples; ++j) {
      const double v = value(a + (b - a) * (double(j) / (kEdgeSamples - 1)));
      if (v < vbest) {
        vbest = v;
        jbest = j;
      }
    }
    if (jbest == 0 || jbest == kEdgeSamples - 1) continue;  // the vertex is the edge's best
    double lo = double(jbest - 1) / (kEdgeSamples - 1), hi = double(jbest + 1) / (kEdgeSamples - 1);
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
    double f1 = value(a + (b - a) * x1), f2 = value(a + (b - a) * x2);
    while ((hi - lo) * len > tol) {
      if (f1 < f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - phi * (hi - lo);
        f1 = value(a + (b - a) * x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + phi * (hi - lo);
        f2 = value(a + (b - a) * x2);
      }
    }
    lam_.head<2>() = a + (b - a) * (0.5 * (lo + hi));
    add_candidate(lam_, out);
  }
  // (3b) interior: Newton on sign * g from the best interior sample (gradient steps where the
  // Hessian is not positive definite), kept only if it converges inside the polygon.
  if (nv >= 3 && std::isfinite(best_interior_value)) {
    const double size = (polygon_.vertices.leftCols(nv).rowwise().maxCoeff() -
                         polygon_.vertices.leftCols(nv).rowwise().minCoeff()).norm();
    Eigen::Vector2d p = best_interior, grad;
    Eigen::Matrix2d hess;
    for (int it = 0; it < 50; ++it) {
      if (!derivatives(p, g, grad, hess)) break;
      grad *= sign;
      hess *= sign;
      Eigen::Vector2d step;
      const double det = hess.determinant();
      if (hess(0, 0) > 0.0 && det > 0.0) {
        step = -hess.inverse() * grad;
      } else {
        step = -grad * (0.1 * size / std::fmax(grad.norm(), 1e-300));  // a descent step, backtracked below
      }
      // backtrack until the value decreases and the point stays inside
      const double v0 = sign * g;
      double alpha = 1.0;
      bool moved = false;
      for (int bt = 0; bt < 30; ++bt, alpha *= 0.5) {
        const Eigen::Vector2d q = p + alpha * step;
        if (inside(q, 0.0) && value(q) < v0) {
          p = q;
          moved = true;
          break;
        }
      }
      if (!moved || alpha * step.norm() < tol) break;
    }
    lam_.head<2>() = p;
    add_candidate(lam_, out);
  }
}

void SotdaSolver::optimal_r1(SotdaResult& out, double tol) {
  const double a = segment_.lam_lo, b = segment_.lam_hi;
  if (b - a <= tol) return;
  const int n = 64;
  VecX& p = lam_;
  auto g_at = [&](double x) {
    double v;
    p(0) = x;
    return evaluate(p, v) ? v : kNaN;
  };
  double prev_x = a, prev_g = g_at(a);
  int best_j = 0;
  double best_v = std::fabs(prev_g);
  for (int j = 1; j < n; ++j) {
    const double x = a + (b - a) * j / (n - 1), gx = g_at(x);
    if (std::isfinite(gx) && std::isfinite(prev_g) && (gx > 0.0) != (prev_g > 0.0)) {  // a zero: bisection
      double lo = prev_x, hi = x, glo = prev_g;
      while (hi - lo > tol) {
        const double c = 0.5 * (lo + hi), gc = g_at(c);
        if ((gc > 0.0) == (glo > 0.0)) {
          lo = c;
          glo = gc;
        } else {
          hi = c;
        }
      }
      p(0) = 0.5 * (lo + hi);
      add_candidate(p, out);
      return;
    }
    if (std::fabs(gx) < best_v) {
      best_v = std::fabs(gx);
      best_j = j;
    }
    prev_x = x;
    prev_g = gx;
  }
  if (best_j == 0 || best_j == n - 1) return;  // an end point (already a candidate) is the best
  double lo = a + (b - a) * (best_j - 1) / (n - 1), hi = a + (b - a) * (best_j + 1) / (n - 1);
  while (hi - lo > tol) {  // golden section on |g|
    const double x1 = hi - 0.618033988749895 * (hi - lo), x2 = lo + 0.618033988749895 * (hi - lo);
    if (std::fabs(g_at(x1)) < std::fabs(g_at(x2))) hi = x2;
    else lo = x1;
  }
  p(0) = 0.5 * (lo + hi);
  add_candidate(p, out);
}

}  // namespace cdpr
