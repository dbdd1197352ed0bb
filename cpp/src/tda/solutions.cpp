#include "cdpr/tda/solutions.hpp"

#include <algorithm>

namespace cdpr {

SotdaResult trimmed(const SotdaResult& s) {
  const int k = s.count;
  SotdaResult out(static_cast<int>(s.displacement_so.size()), static_cast<int>(s.tensions_so.size()),
                  static_cast<int>(s.point_so.size()), k);
  out.status = s.status;
  out.message = s.message;
  out.direction = s.direction;
  out.point_so = s.point_so;
  out.point_is = s.point_is;
  out.point_bary = s.point_bary;
  out.tensions_so = s.tensions_so;
  out.tensions_is = s.tensions_is;
  out.tensions_bary = s.tensions_bary;
  out.displacement_so = s.displacement_so;
  out.displacement_is = s.displacement_is;
  out.displacement_bary = s.displacement_bary;
  out.directional_displacement_so = s.directional_displacement_so;
  out.directional_displacement_is = s.directional_displacement_is;
  out.directional_displacement_bary = s.directional_displacement_bary;
  out.count = k;
  out.candidate_points = s.candidate_points.leftCols(k);
  out.candidate_tensions = s.candidate_tensions.leftCols(k);
  out.candidate_directional_displacements = s.candidate_directional_displacements.head(k);
  out.chosen = s.chosen;
  out.fallback_used = s.fallback_used;
  out.residual = s.residual;
  out.small_wrench = s.small_wrench;
  out.small_wrench_assumed = s.small_wrench_assumed;
  return out;
}

Status solve(TensionDistribution& tda, TdaMethod method, const VecN& pose, const VecN& w_e,
             const TdaSettings& settings, TdaSolution& out) {
  out.method = method;
  out.result.tensions.resize(tda.robot().n_cables());
  const Status st = tda.solve(method, pose, w_e, settings, out.result);
  out.has_sotda = method == TdaMethod::Sotda && st != Status::InvalidInput;
  if (out.has_sotda) out.sotda = trimmed(tda.sotda());
  out.margin = method == TdaMethod::OptimallySafe ? tda.optimally_safe_solver().margin()
                                                  : std::numeric_limits<double>::quiet_NaN();
  return st;
}

Status solve_path(TensionDistribution& tda, TdaMethod method, const Eigen::Ref<const MatX>& poses,
                  const Eigen::Ref<const MatX>& wrenches, const TdaSettings& settings, PathSolution& out) {
  const int n = tda.robot().dof(), m = tda.robot().n_cables();
  const Eigen::Index N = poses.cols();
  out = PathSolution{};
  if (poses.rows() != n || wrenches.rows() != n || wrenches.cols() != N) return Status::InvalidInput;
  out.tensions.resize(m, N);
  out.residual.resize(N);
  out.bound_violation.resize(N);
  out.directional_displacement.setConstant(N, std::numeric_limits<double>::quiet_NaN());
  out.iterations.resize(N);
  out.status.resize(static_cast<size_t>(N));
  out.message_index.resize(N);
  TdaResult result(m);
  for (Eigen::Index k = 0; k < N; ++k) {
    const Status st = tda.solve(method, VecN(poses.col(k)), VecN(wrenches.col(k)), settings, result);
    out.tensions.col(k) = result.tensions;
    out.residual(k) = result.residual;
    out.bound_violation(k) = result.bound_violation;
    out.iterations(k) = result.iterations;
    if (method == TdaMethod::Sotda) out.directional_displacement(k) = tda.sotda().directional_displacement_is;
    out.status[static_cast<size_t>(k)] = st;
    // messages are string literals: equal messages are one pointer
    const auto seen = std::find(out.messages.begin(), out.messages.end(), result.message);
    out.message_index(k) = static_cast<int>(seen - out.messages.begin());
    if (seen == out.messages.end()) out.messages.push_back(result.message);
  }
  return Status::Ok;
}

}  // namespace cdpr
