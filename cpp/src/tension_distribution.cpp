#include "cdpr/tension_distribution.hpp"

#include <cstring>

namespace cdpr {

const char* to_string(TdaMethod method) {
  switch (method) {
    case TdaMethod::Sotda: return "sotda";
    case TdaMethod::Barycenter: return "barycenter";
    case TdaMethod::Qp: return "qp";
    case TdaMethod::Lp: return "lp";
    case TdaMethod::OptimallySafe: return "optimally_safe";
    case TdaMethod::Dykstra: return "dykstra";
    case TdaMethod::Gradient: return "gradient";
    case TdaMethod::ClosedForm: return "closed_form";
    case TdaMethod::ImprovedClosedForm: return "improved_closed_form";
    case TdaMethod::Puncture: return "puncture";
  }
  return "sotda";
}

bool tda_method_from_string(const char* name, TdaMethod& out) {
  for (int k = 0; k < kTdaMethodCount; ++k) {
    const auto method = static_cast<TdaMethod>(k);
    if (std::strcmp(name, to_string(method)) == 0) {
      out = method;
      return true;
    }
  }
  return false;
}

TensionDistribution::TensionDistribution(const Robot& robot, int sotda_capacity)
    : robot_(robot),
      geometry_(robot),
      f_(VecN::Zero(robot.dof())),
      sotda_(robot, sotda_capacity),
      sotda_result_(robot.dof(), robot.n_cables(), std::max(robot.redundancy(), 1), sotda_.capacity()),
      barycenter_(robot.dof(), robot.n_cables()),
      qp_(robot.dof(), robot.n_cables()),
      lp_(robot.dof(), robot.n_cables()),
      optimally_safe_(robot.dof(), robot.n_cables()),
      dykstra_(robot.dof(), robot.n_cables()),
      gradient_(robot.dof(), robot.n_cables()),
      closed_form_(robot.dof(), robot.n_cables()),
      improved_closed_form_(robot.dof(), robot.n_cables()),
      puncture_(robot.dof(), robot.n_cables()) {}

namespace {

// Clears a result so that no error path returns a previous one; false if it has the wrong size.
bool reset_result(TdaResult& out, int m) {
  out.iterations = 0;
  out.residual = out.bound_violation = 0.0;
  if (out.tensions.size() != m) return false;
  out.tensions.setZero();
  return true;
}

}  // namespace

Status TensionDistribution::solve(TdaMethod method, const VecN& pose, const VecN& w_e, const TdaSettings& s,
                                  TdaResult& out) {
  if (update_geometry(robot_, pose, geometry_) == Status::InvalidInput) {
    reset_result(out, robot_.n_cables());
    return out.status = Status::InvalidInput;
  }
  return solve(method, geometry_, w_e, s, out);  // a zero-length cable is Singular there
}

Status TensionDistribution::solve(TdaMethod method, const Geometry& geometry, const VecN& w_e, const TdaSettings& s,
                                  TdaResult& out) {
  if (!reset_result(out, robot_.n_cables())) return out.status = Status::InvalidInput;
  if (w_e.size() != robot_.dof() || !all_finite(w_e)) return out.status = Status::InvalidInput;
  const Status g = check_geometry(robot_, geometry);
  if (g != Status::Ok) return out.status = g;
  f_ = -(w_e + geometry.wg);  // W t = f
  const TdaProblem p{geometry.W, f_, robot_.t_min(), robot_.t_max()};
  if (method == TdaMethod::Sotda) {
    out.status = sotda_.solve_checked(geometry, w_e, s.sotda, sotda_result_);  // checked above
    out.tensions = sotda_result_.tensions_is;
    if (out.status == Status::Ok || out.status == Status::Infeasible) {
      out.residual = sotda_result_.residual;  // |W t_IS - f|, computed by the solve
      out.bound_violation = bound_violation(p, out.tensions);
    } else {
      tda_measure(p, out);
    }
    return out.status;
  }
  switch (method) {
    case TdaMethod::Sotda: break;
    case TdaMethod::Barycenter: return barycenter_.solve(p, out);
    case TdaMethod::Qp: return qp_.solve(p, s.qp, out);
    case TdaMethod::Lp: return lp_.solve(p, s.lp, out);
    case TdaMethod::OptimallySafe: return optimally_safe_.solve(p, s.lp, out);
    case TdaMethod::Dykstra: return dykstra_.solve(p, s.dykstra, out);
    case TdaMethod::Gradient: return gradient_.solve(p, s.gradient, out);
    case TdaMethod::ClosedForm: return closed_form_.solve(p, out);
    case TdaMethod::ImprovedClosedForm: return improved_closed_form_.solve(p, out);
    case TdaMethod::Puncture: return puncture_.solve(p, s.puncture, out);
  }
  return out.status = Status::InvalidInput;
}

}  // namespace cdpr
