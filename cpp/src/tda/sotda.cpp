#include "cdpr/tda/sotda.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "cdpr/core/grid.hpp"
#include "cdpr/tension/tension_limits.hpp"

namespace cdpr {

namespace {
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
    : point_so(VecX::Zero(r)),
      point_is(VecX::Zero(r)),
      point_bary(VecX::Zero(r)),
      tensions_so(VecX::Zero(m)),
      tensions_is(VecX::Zero(m)),
      tensions_bary(VecX::Zero(m)),
      displacement_so(VecN::Zero(n)),
      displacement_is(VecN::Zero(n)),
      displacement_bary(VecN::Zero(n)),
      small_wrench(VecN::Zero(n)),
      candidate_points(MatX::Zero(r, capacity)),
      candidate_tensions(MatX::Zero(m, capacity)),
      candidate_directional_displacements(VecX::Zero(capacity)) {}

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
      stiffness_(robot),
      dX_best_(Vec6::Zero()),
      lam_(VecX::Zero(std::max(r_, 1))),
      tension_scale_(tension_scale(robot.t_min(), robot.t_max())) {}

bool SotdaSolver::displacement(const VecX& lam, double& dpd, VecN& dX) {
  const bool ok = stiffness_.evaluate(lam, dpd);
  const auto& idx = screw_indices(robot_.pattern());
  for (int c = 0; c < n_; ++c) dX(c) = ok ? stiffness_.dX()(idx[c]) : 0.0;
  return ok;
}

void SotdaSolver::add_candidate(const VecX& lam, SotdaResult& out) {
  if (out.count >= capacity_) return;
  const int c = out.count++;
  out.candidate_points.col(c) = lam.head(r_);
  auto t = out.candidate_tensions.col(c);
  t = space_.t0;  // t = t0 + N lam, without a temporary
  t.noalias() += space_.N.lazyProduct(lam.head(r_));  // lazy: m x r with r small, no GEMV call
  t = t.cwiseMax(robot_.t_min()).cwiseMin(robot_.t_max());  // moves a value by at most the tolerance
  double dpd;
  stiffness_.evaluate(lam, dpd);
  out.candidate_directional_displacements(c) = dpd;
  // The SO candidate so far: the first of least |d^T dp|, where "less" means by more than the
  // rounding of K^-1 dw_e (kTieTolerance, relative). Mirror-symmetric robots have vertex pairs
  // whose |d^T dp| are equal in exact arithmetic; without the tolerance, rounding chose between
  // them afresh at each pose, and the tensions jumped between the two (on point5 under a push
  // along its mirror plane, tick to tick).
  if (std::fabs(dpd) < best_abs_dpd_ * (1.0 - kTieTolerance)) {
    best_abs_dpd_ = std::fabs(dpd);
    dX_best_ = stiffness_.dX();
    out.chosen = c;
  }
}

void SotdaSolver::add_candidate(const Eigen::Vector2d& lam, SotdaResult& out) {
  lam_.head<2>() = lam;
  add_candidate(lam_, out);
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

void SotdaSolver::polygon_box(Eigen::Vector2d& lo, Eigen::Vector2d& hi) const {
  lo = polygon_.vertices.leftCols(polygon_.count).rowwise().minCoeff();
  hi = polygon_.vertices.leftCols(polygon_.count).rowwise().maxCoeff();
}

Status SotdaSolver::solve(const VecN& pose, const VecN& w_e, const SotdaSettings& s, SotdaResult& out) {
  g_ = &geometry_;
  return solve_prepared(update_geometry(robot_, pose, geometry_), w_e, s, out);
}

Status SotdaSolver::solve(const Geometry& geometry, const VecN& w_e, const SotdaSettings& s, SotdaResult& out) {
  g_ = &geometry;  // read during this call only
  return solve_prepared(check_geometry(robot_, geometry), w_e, s, out);
}

const char* SotdaSolver::input_error(const VecN& w_e, const SotdaSettings& s, const SotdaResult& out) const {
  const bool sizes_ok = out.point_so.size() == r_ && out.tensions_so.size() == m_ && out.displacement_so.size() == n_ &&
                        out.candidate_points.cols() >= capacity_ && out.candidate_points.rows() == r_ &&
                        out.candidate_tensions.rows() == m_ && out.candidate_tensions.cols() >= capacity_ &&
                        out.candidate_directional_displacements.size() >= capacity_;
  if (r_ < 1) return "invalid input: SOTDA needs redundancy r >= 1 (more cables than degrees of freedom)";
  if (!sizes_ok) return "invalid input: the result was not built for this robot and solver capacity";
  if (const char* why = check_settings(s, r_, capacity_)) return why;
  if (s.small_wrench.size() != 0 && s.small_wrench.size() != n_)
    return "invalid input: small_wrench needs one value per coordinate of the pattern (or none: w_e)";
  if (w_e.size() != n_) return "invalid input: w_e needs one value per coordinate of the pattern";
  if (!all_finite(w_e)) return "invalid input: w_e has a non-finite entry";
  return nullptr;
}

bool SotdaSolver::set_load(const VecN& w_e, const SotdaSettings& s, Vec3& d, SotdaResult& out) {
  const auto& idx = screw_indices(robot_.pattern());
  Vec6 dwe = Vec6::Zero();
  for (int c = 0; c < n_; ++c) dwe(idx[c]) = s.small_wrench.size() ? s.small_wrench(c) : w_e(c);
  // d: as given; else the direction of dw_e's force; else the pattern's default axis.
  const Vec3 force = dwe.head<3>();
  d = s.direction.cwiseAbs().maxCoeff() > 0.0 ? s.direction
      : force.cwiseAbs().maxCoeff() > 0.0     ? force
                                              : default_direction(robot_.pattern());
  d /= d.cwiseAbs().maxCoeff();  // first to the unit box: a force of 1e308 N or of 1e-200 N has a direction too
  d.normalize();
  Vec6 dtrans = Vec6::Zero();
  dtrans.head<3>() = d.cwiseProduct(free_.head<3>());  // d^T dp, dp = translation of dX
  out.small_wrench_assumed = dwe.cwiseAbs().maxCoeff() == 0.0;
  if (out.small_wrench_assumed && dtrans.norm() >= 1e-12)
    dwe.head<3>() = dtrans.head<3>().normalized();  // 1 N along d (file comment)
  for (int c = 0; c < n_; ++c) out.small_wrench(c) = dwe(idx[c]);
  stiffness_.set_load(dwe, dtrans);
  return !(dtrans.norm() < 1e-12);  // false: d is orthogonal to every translation of the pattern (planar: y)
}

Status SotdaSolver::solve_prepared(Status geometry_status, const VecN& w_e, const SotdaSettings& s,
                                   SotdaResult& out) {
  out.count = 0;
  out.chosen = -1;
  best_abs_dpd_ = std::numeric_limits<double>::infinity();
  out.fallback_used = false;
  out.residual = 0.0;
  // Until a solution is found every output is zero, so that no error returns a previous result.
  out.point_so.setZero();
  out.point_is.setZero();
  out.point_bary.setZero();
  out.tensions_so.setZero();
  out.tensions_is.setZero();
  out.tensions_bary.setZero();
  out.displacement_so.setZero();
  out.displacement_is.setZero();
  out.displacement_bary.setZero();
  out.directional_displacement_so = out.directional_displacement_is = out.directional_displacement_bary = 0.0;
  auto invalid = [&](const char* why) {
    out.message = why;
    return out.status = Status::InvalidInput;
  };
  if (const char* why = input_error(w_e, s, out)) return invalid(why);
  if (geometry_status != Status::Ok) {
    out.message = geometry_status == Status::Singular
                      ? geometry_message(robot_, VecN(), *g_, geometry_status)
                      : "invalid input: the pose is not finite, or the geometry is not this robot's";
    return out.status = geometry_status;
  }
  const Geometry& geometry = *g_;
  const VecN f = -(w_e + geometry.wg);  // W t = f, f = -(w_e + w_g)
  const TdaProblem problem{geometry.W, f, robot_.t_min(), robot_.t_max()};
  // Tension space t0, N, the feasible set and its barycenter.
  // (The problem is valid: the geometry is checked, w_e is finite and the robot's limits are.)
  const Status st = feasible_.solve_checked(problem, out.tensions_bary);
  if (st != Status::Ok && st != Status::Infeasible) {
    out.tensions_bary.setZero();
    out.message = feasible_.message();  // why the feasible set could not be computed
    return out.status = st;  // outputs still zero
  }
  out.point_bary = feasible_.barycenter();
  Vec3 d;
  if (!set_load(w_e, s, d, out)) {
    out.tensions_bary.setZero();
    out.point_bary.setZero();
    return invalid("invalid input: direction d has no component along the translations of the motion pattern");
  }
  out.direction = d;
  stiffness_.assemble(geometry, space_);

  if (s.displacements) displacement(out.point_bary, out.directional_displacement_bary, out.displacement_bary);
  if (st == Status::Infeasible) {  // every solution is the least-violating tensions
    out.point_so = out.point_is = out.point_bary;
    out.tensions_so = out.tensions_is = out.tensions_bary;
    out.displacement_so = out.displacement_is = out.displacement_bary;
    out.directional_displacement_so = out.directional_displacement_is = out.directional_displacement_bary;
    out.residual = residual(f, out.tensions_is);
    out.message = feasible_.message();  // the feasible-set solver's: empty, least-violating tensions returned
    return out.status = Status::Infeasible;
  }

  switch (s.mode) {
    case SotdaMode::Vertices:
      vertex_candidates(true, out);
      if (out.count == 0) {
        out.fallback_used = true;
        vertex_candidates(false, out);
      }
      break;
    case SotdaMode::AllVertices:
      vertex_candidates(false, out);
      break;
    case SotdaMode::Grid:
      grid_candidates(s.grid, out);
      break;
    case SotdaMode::Optimal:
      vertex_candidates(false, out);
      if (r_ == 2) optimal_r2(out, std::max(s.grid, kMinOptimalGrid), s.optimal_tolerance * tension_scale_);
      else optimal_r1(out, s.optimal_tolerance * tension_scale_);
      break;
  }
  return finish(f, s, out);
}

void SotdaSolver::vertex_candidates(bool at_max_only, SotdaResult& out) {
  const double tol = 1e-9 * tension_scale_;
  auto at_max = [&](int k) {  // the real-time rule: a cable at t_max
    for (int i = 0; i < m_; ++i)
      if (feasible_.vertex_tension(k, i) >= robot_.t_max()(i) - tol) return true;
    return false;
  };
  for (int k = 0; k < feasible_.vertex_count(); ++k)
    if (!at_max_only || at_max(k)) {
      feasible_.vertex(k, lam_);
      add_candidate(lam_, out);
    }
}

void SotdaSolver::grid_candidates(int grid, SotdaResult& out) {
  if (r_ == 1) {  // grid points along the segment
    for (int g = 0; g < grid; ++g) {
      lam_(0) = segment_.lam_lo + (segment_.lam_hi - segment_.lam_lo) * g / (grid - 1);
      add_candidate(lam_, out);
    }
    return;
  }
  Eigen::Vector2d lo, hi;
  polygon_box(lo, hi);
  for_each_grid_point(lo, hi, grid, true, [&](const Eigen::Vector2d& p) {
    if (inside(p, 1e-9 * tension_scale_)) add_candidate(p, out);
  });
  if (out.count == 0) {  // a sliver thinner than the grid: its vertices
    out.fallback_used = true;
    vertex_candidates(false, out);
  }
}

Status SotdaSolver::finish(const VecN& f, const SotdaSettings& s, SotdaResult& out) {
  // The SO solution: the candidate of least |d^T dp| (out.chosen, kept by add_candidate).
  if (out.chosen < 0) {
    out.tensions_bary.setZero();
    out.point_bary.setZero();
    out.displacement_bary.setZero();
    out.directional_displacement_bary = 0.0;
    out.message = "singular: the stiffness matrix K is singular at every candidate";
    return out.status = Status::Singular;
  }
  const auto& idx = screw_indices(robot_.pattern());
  out.point_so = out.candidate_points.col(out.chosen);
  out.tensions_so = out.candidate_tensions.col(out.chosen);
  out.directional_displacement_so = out.candidate_directional_displacements(out.chosen);
  for (int c = 0; c < n_; ++c) out.displacement_so(c) = dX_best_(idx[c]);  // kept by add_candidate
  // Intermediate solution: lam_IS = point_bary + nu (lam_SO - point_bary).
  out.point_is = out.point_bary + s.nu * (out.point_so - out.point_bary);
  out.tensions_is = space_.t0;
  out.tensions_is.noalias() += space_.N.lazyProduct(out.point_is);
  out.tensions_is = out.tensions_is.cwiseMax(robot_.t_min()).cwiseMin(robot_.t_max());
  if (s.displacements) displacement(out.point_is, out.directional_displacement_is, out.displacement_is);
  out.residual = residual(f, out.tensions_is);
  out.message = kNoMessage;
  return out.status = Status::Ok;
}

const char* SotdaSolver::check_settings(const SotdaSettings& s, int r, int capacity) {
  if (!(std::isfinite(s.nu) && s.nu >= 0.0 && s.nu <= 1.0)) return "invalid input: nu must be in [0, 1]";
  if (!all_finite(s.direction)) return "invalid input: direction has a non-finite entry";
  if (s.small_wrench.size() != 0 && !all_finite(s.small_wrench)) return "invalid input: small_wrench has a non-finite entry";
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

}  // namespace cdpr
