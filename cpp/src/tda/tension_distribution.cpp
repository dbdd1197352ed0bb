#include "cdpr/tda/tension_distribution.hpp"

#include "cdpr/core/enum_names.hpp"

#include <cmath>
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

const char* settings_group(TdaMethod method) {
  switch (method) {
    case TdaMethod::Sotda: return "sotda";
    case TdaMethod::Qp: return "qp";
    case TdaMethod::Lp:
    case TdaMethod::OptimallySafe: return "lp";
    case TdaMethod::Dykstra: return "dykstra";
    case TdaMethod::Gradient: return "gradient";
    case TdaMethod::Puncture: return "puncture";
    case TdaMethod::Barycenter:
    case TdaMethod::ClosedForm:
    case TdaMethod::ImprovedClosedForm: return "";
  }
  return "";
}

bool tda_method_from_string(const char* name, TdaMethod& out) {
  return enum_from_name<TdaMethod, kTdaMethodCount>(name, out);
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

Status finish(TdaResult& out, Status st) {
  // Finite inputs whose numbers overflow (a wrench of 1e300 N, limits near the double range):
  // the method's arithmetic gave inf or NaN. Not a result: say so, with zero tensions.
  if (!all_finite(out.tensions) || !std::isfinite(out.residual)) {
    out.tensions.setZero();
    out.residual = out.bound_violation = 0.0;
    out.message = "invalid input: the numbers overflow (a wrench or tension limit far beyond double range)";
    return out.status = Status::InvalidInput;
  }
  out.status = st;
  if (st == Status::Ok) out.message = kNoMessage;
  else if (out.message == nullptr || out.message[0] == '\0') out.message = default_message(st);
  return st;
}

}  // namespace

Status TensionDistribution::solve(TdaMethod method, const VecN& pose, const VecN& w_e, const TdaSettings& s,
                                  TdaResult& out) {
  if (update_geometry(robot_, pose, geometry_) == Status::InvalidInput) {
    reset_result(out, robot_.n_cables());
    out.message = pose.size() != robot_.dof() ? "invalid input: the pose needs one value per coordinate of the pattern"
                  : !pose.allFinite()          ? "invalid input: the pose has a non-finite coordinate"
                                               : "invalid input: the pose is so far away that the cable lengths overflow "
                                                 "(coordinates beyond 1e150 m)";
    return out.status = Status::InvalidInput;
  }
  return solve(method, geometry_, w_e, s, out);  // a zero-length cable is Singular there
}

Status TensionDistribution::solve(TdaMethod method, const Geometry& geometry, const VecN& w_e, const TdaSettings& s,
                                  TdaResult& out) {
  if (!reset_result(out, robot_.n_cables())) {
    out.message = "invalid input: the result's tension vector is not one per cable";
    return out.status = Status::InvalidInput;
  }
  if (w_e.size() != robot_.dof() || !all_finite(w_e)) {
    out.message = w_e.size() != robot_.dof() ? "invalid input: w_e needs one value per coordinate of the pattern"
                                             : "invalid input: w_e has a non-finite entry";
    return out.status = Status::InvalidInput;
  }
  const Status g = check_geometry(robot_, geometry);
  if (g != Status::Ok) {
    out.message = g == Status::Singular ? geometry_message(robot_, VecN(), geometry, g)
                                        : "invalid input: the geometry is not this robot's, or not finite";
    return out.status = g;
  }
  f_ = -(w_e + geometry.wg);  // W t = f
  const TdaProblem p{geometry.W, f_, robot_.t_min(), robot_.t_max()};
  out.message = kNoMessage;
  if (method == TdaMethod::Sotda) {
    const Status st = sotda_.solve_checked(geometry, w_e, s.sotda, sotda_result_);  // checked above
    out.tensions = sotda_result_.tensions_is;
    out.message = sotda_result_.message;
    if (st == Status::Ok || st == Status::Infeasible) {
      out.residual = sotda_result_.residual;  // |W t_IS - f|, computed by the solve
      out.bound_violation = bound_violation(p, out.tensions);
    } else {
      tda_measure(p, out);
    }
    return finish(out, st);
  }
  Status st = Status::InvalidInput;
  switch (method) {
    case TdaMethod::Sotda: break;
    case TdaMethod::Barycenter: st = barycenter_.solve(p, out); break;
    case TdaMethod::Qp: st = qp_.solve(p, s.qp, out); break;
    case TdaMethod::Lp: st = lp_.solve(p, s.lp, out); break;
    case TdaMethod::OptimallySafe: st = optimally_safe_.solve(p, s.lp, out); break;
    case TdaMethod::Dykstra: st = dykstra_.solve(p, s.dykstra, out); break;
    case TdaMethod::Gradient: st = gradient_.solve(p, s.gradient, out); break;
    case TdaMethod::ClosedForm: st = closed_form_.solve(p, out); break;
    case TdaMethod::ImprovedClosedForm: st = improved_closed_form_.solve(p, out); break;
    case TdaMethod::Puncture: st = puncture_.solve(p, s.puncture, out); break;
  }
  return finish(out, st);
}

}  // namespace cdpr
