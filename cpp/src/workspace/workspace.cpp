// The workspace evaluator (workspace.hpp): margin LPs per wrench, the closure LP, and the load
// quantities from the barycenter and SOTDA solvers.
#include "cdpr/workspace/workspace.hpp"

#include <algorithm>
#include <cmath>

#include "cdpr/kinematics/stiffness.hpp"

namespace cdpr {

namespace {

TensionSpace make_space(int n, int m) {
  TensionSpace ts;
  ts.t0 = VecX::Zero(m);
  ts.N = MatX::Zero(m, std::max(m - n, 0));
  return ts;
}

// Relative tolerance of the closure LP: t is scaled to mean tension at most 1, so an index below
// this is zero to rounding (the LP's slacks are accurate to about 1e-15 of that scale).
constexpr double kClosureTolerance = 1e-10;

}  // namespace

WorkspaceEvaluator::WorkspaceEvaluator(const Robot& robot)
    : robot_(robot),
      n_(robot.dof()),
      m_(robot.n_cables()),
      r_(robot.redundancy()),
      geometry_(robot),
      f_(VecN::Zero(robot.dof())),
      tda_(robot.n_cables()),
      margin_solver_(robot.dof(), robot.n_cables()),
      closure_space_solver_(robot.dof(), robot.n_cables()),
      closure_space_(make_space(robot.dof(), robot.n_cables())),
      closure_lp_(std::max(robot.redundancy(), 0) + 1, robot.n_cables() + 1),
      barycenter_(robot.dof(), robot.n_cables()),
      sotda_(robot),
      sotda_result_(robot.dof(), robot.n_cables(), std::max(robot.redundancy(), 0), sotda_.capacity()),
      eigen_(robot.dof()),
      K_(MatN::Zero(robot.dof(), robot.dof())) {}

Status WorkspaceEvaluator::evaluate(const VecN& pose, const Eigen::Ref<const MatX>& wrenches, const VecN& load,
                                    const WorkspaceSettings& settings, WorkspacePoint& out) {
  out = WorkspacePoint{};
  const auto fail = [&out](Status s, const char* message) {
    out.status = s;
    out.message = message;
    return s;
  };
  if (wrenches.rows() != n_ || wrenches.cols() < 1 || wrenches.cols() > kMaxWrenches)
    return fail(Status::InvalidInput, "invalid input: wrenches must be n x k with 1 <= k <= 4096");
  if (load.size() != n_) return fail(Status::InvalidInput, "invalid input: the load wrench needs n values");
  if (!all_finite(load)) return fail(Status::InvalidInput, "invalid input: the load wrench has a non-finite entry");
  for (Eigen::Index j = 0; j < wrenches.cols(); ++j)
    for (int i = 0; i < n_; ++i)
      if (!std::isfinite(wrenches(i, j))) return fail(Status::InvalidInput, "invalid input: a wrench has a non-finite entry");
  if (r_ < 0) return fail(Status::InvalidInput, "invalid input: fewer cables than degrees of freedom");
  if (settings.rule_gap && r_ > 2)
    return fail(Status::InvalidInput, "invalid input: the rule gap needs SOTDA's optimal mode, which supports r <= 2");
  if ((settings.set_size || settings.stiffness || settings.sotda || settings.rule_gap) && r_ > 4)
    return fail(Status::InvalidInput, "invalid input: the load quantities need the feasible set, supported for r <= 4");

  const Status g = update_geometry(robot_, pose, geometry_);
  if (g != Status::Ok) return fail(g, geometry_message(robot_, pose, geometry_, g));

  // Wrench feasibility and margin: the smallest optimally-safe margin over the set.
  double margin = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < wrenches.cols(); ++j) {
    f_ = -(wrenches.col(j) + geometry_.wg);
    const TdaProblem p{geometry_.W, f_, robot_.t_min(), robot_.t_max()};
    const Status s = margin_solver_.solve(p, settings.lp, tda_);
    if (s == Status::Singular) return fail(s, kRankDeficientWMessage);
    if (s == Status::InvalidInput || s == Status::NotConverged) return fail(s, tda_.message);
    if (margin_solver_.margin() < margin) {
      margin = margin_solver_.margin();
      out.limiting_wrench = static_cast<int>(j);
    }
  }
  out.margin = margin;
  {
    const VecN zero = VecN::Zero(n_);
    const TdaProblem p{geometry_.W, zero, robot_.t_min(), robot_.t_max()};
    out.feasible = margin >= -feasibility_tolerance(p);
  }
  out.status = Status::Ok;
  out.message = kNoMessage;

  if (settings.closure && !closure_index(out.closure))
    return fail(Status::NotConverged, "not converged: the closure LP did not reach an optimum");
  load_quantities(load, settings, out);
  return out.status;
}

// max s subject to s - (N lam)_i <= 0 (every cable), (1^T N) lam <= m: with rank(W) = n checked by
// the margin solves, N spans W's null space, so t = N lam ranges over every null-space tension.
bool WorkspaceEvaluator::closure_index(double& index) {
  if (r_ == 0) {  // W square and invertible: only t = 0 balances nothing
    index = 0.0;
    return true;
  }
  const VecN zero = VecN::Zero(n_);
  if (closure_space_solver_.compute(geometry_.W, zero, closure_space_) != Status::Ok) return false;
  const MatX& N = closure_space_.N;
  for (int i = 0; i < m_; ++i) {
    closure_lp_.A.row(i).head(r_) = -N.row(i);
    closure_lp_.A(i, r_) = 1.0;
    closure_lp_.b(i) = 0.0;
  }
  closure_lp_.A.row(m_).head(r_) = N.colwise().sum();
  closure_lp_.A(m_, r_) = 0.0;
  closure_lp_.b(m_) = m_;
  closure_lp_.c.setZero();
  closure_lp_.c(r_) = -1.0;
  if (closure_lp_.solve(500, 1e-13) != LpOutcome::Optimal) return false;
  const double s = closure_lp_.x()(r_);
  index = s > kClosureTolerance ? std::min(s, 1.0) : 0.0;
  return true;
}

void WorkspaceEvaluator::load_quantities(const VecN& load, const WorkspaceSettings& settings, WorkspacePoint& out) {
  if (settings.set_size || settings.stiffness) {
    f_ = -(load + geometry_.wg);
    const TdaProblem p{geometry_.W, f_, robot_.t_min(), robot_.t_max()};
    if (barycenter_.solve(p, tda_) == Status::Ok) {
      if (settings.set_size) {
        if (r_ == 0) out.set_size = 0.0;
        else if (r_ == 1) out.set_size = barycenter_.segment().lam_hi - barycenter_.segment().lam_lo;
        else if (r_ == 2) out.set_size = barycenter_.polygon().area;
        else out.set_size = barycenter_.polytope().dimension == r_ ? barycenter_.polytope().volume : 0.0;
      }
      if (settings.stiffness) {
        stiffness(robot_, geometry_, tda_.tensions, K_);
        eigen_.compute((K_ + K_.transpose()) / 2.0, Eigen::EigenvaluesOnly);
        if (eigen_.info() == Eigen::Success) {
          const double lo = eigen_.eigenvalues()(0), hi = eigen_.eigenvalues()(n_ - 1);
          out.k_min = lo;
          out.k_condition = lo > 0.0 ? hi / lo : std::numeric_limits<double>::infinity();
        }
      }
    }
  }
  if (settings.sotda || settings.rule_gap) {
    sotda_settings_ = settings.sotda_settings;
    sotda_settings_.mode = SotdaMode::Vertices;
    sotda_settings_.displacements = true;
    if (sotda_.solve(geometry_, load, sotda_settings_, sotda_result_) != Status::Ok) return;
    const double so = sotda_result_.directional_displacement_so, bary = sotda_result_.directional_displacement_bary;
    if (settings.sotda) {
      out.directional_displacement_bary = bary;
      out.directional_displacement_so = so;
      out.directional_displacement_is = sotda_result_.directional_displacement_is;
      if (bary != 0.0) out.so_gain = 100.0 * (std::abs(bary) - std::abs(so)) / std::abs(bary);
    }
    if (settings.rule_gap) {
      sotda_settings_.mode = SotdaMode::Optimal;
      if (sotda_.solve(geometry_, load, sotda_settings_, sotda_result_) == Status::Ok)
        out.rule_gap = std::abs(so) - std::abs(sotda_result_.directional_displacement_so);
    }
  }
}

}  // namespace cdpr
