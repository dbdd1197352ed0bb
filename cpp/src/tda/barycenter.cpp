#include "cdpr/tda/barycenter.hpp"

#include <algorithm>

namespace cdpr {

BarycenterSolver::BarycenterSolver(int n, int m)
    : n_(n),
      m_(m),
      space_solver_(n, m),
      space_{VecX::Zero(m), MatX::Zero(m, std::max(m - n, 0)), 0},
      polygon_solver_(m),
      polygon_(m),
      segment_solver_(m),
      segment_(m),
      polytope_solver_(m, std::max(m - n, 1)),
      polytope_(m, std::max(m - n, 1)),
      lam_(VecX::Zero(std::max(m - n, 0))) {
  // The verdict's tolerance (tda.hpp): the feasible-set solvers' default, set here explicitly.
  polygon_solver_.tolerance = segment_solver_.tolerance = polytope_solver_.tolerance = kFeasibilityTolerance;
}

Status BarycenterSolver::solve(const TdaProblem& p, TdaResult& out) {
  if (!tda_begin(n_, m_, p, out)) return out.status;
  const Status st = solve_checked(p, out.tensions);
  tda_measure(p, out);
  return tda_fail(out, st, message_);
}

Status BarycenterSolver::solve_checked(const TdaProblem& p, VecX& tensions) {
  const int r = m_ - n_;
  if (r >= 3 && !polytope_solver_.valid()) {
    tensions.setZero();
    message_ = "invalid input: the barycenter supports redundancy r <= 4 (polytope_capacity)";
    return Status::InvalidInput;
  }
  const Status space_status = space_solver_.compute(p.W, p.f, space_);
  if (space_status != Status::Ok) {
    tensions.setZero();
    message_ = space_status == Status::Singular ? kRankDeficientWMessage
                                                : "invalid input: the tension space cannot be computed";
    return space_status;
  }
  if (r == 0) {  // the unique equilibrium t0, judged by the shared rule (tda.hpp)
    tensions = space_.t0;
    if (bound_violation(p, tensions) <= feasibility_tolerance(p)) {
      clamp_to_limits(p, tensions);
      message_ = kNoMessage;
      return Status::Ok;
    }
    message_ = "infeasible: the only equilibrium tensions (W square) violate a limit";
    return Status::Infeasible;
  }
  // The feasible-set solvers apply the shared verdict with their default tolerance, which is
  // kFeasibilityTolerance relative to the same scale (polygon.hpp, polytope.hpp).
  Status st;
  if (r == 1) {
    st = segment_solver_.compute(space_.t0, space_.N, p.t_min, p.t_max, segment_);
    lam_(0) = segment_.midpoint;
    tensions = segment_.midpoint_tensions;
    message_ = segment_.message;
  } else if (r == 2) {
    st = polygon_solver_.compute(space_.t0, space_.N, p.t_min, p.t_max, polygon_);
    lam_ = polygon_.barycenter;
    tensions = polygon_.barycenter_tensions;
    message_ = polygon_.message;
  } else {
    st = polytope_solver_.compute(space_.t0, space_.N, p.t_min, p.t_max, polytope_);
    lam_ = polytope_.centroid;
    tensions = polytope_.centroid_tensions;
    message_ = polytope_.message;
  }
  return st;
}

int BarycenterSolver::vertex_count() const {
  const int r = m_ - n_;
  if (r == 1) return segment_.is_empty() ? 0 : 2;
  if (r == 2) return polygon_.count;
  return r >= 3 ? polytope_.count : 0;
}

void BarycenterSolver::vertex(int k, VecX& lam) const {
  const int r = m_ - n_;
  if (r == 1) lam(0) = k == 0 ? segment_.lam_lo : segment_.lam_hi;
  else if (r == 2) lam.head<2>() = polygon_.vertices.col(k);
  else lam = polytope_.vertices.col(k);
}

}  // namespace cdpr
