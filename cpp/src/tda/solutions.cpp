#include "cdpr/tda/solutions.hpp"

#include <algorithm>

namespace cdpr {

SotdaResult trimmed(const SotdaResult& s) {
  const int k = s.count;
  SotdaResult out(static_cast<int>(s.dX_so.size()), static_cast<int>(s.tensions_so.size()),
                  static_cast<int>(s.lam_so.size()), k);
  out.status = s.status;
  out.message = s.message;
  out.direction = s.direction;
  out.lam_so = s.lam_so;
  out.lam_is = s.lam_is;
  out.lam_bary = s.lam_bary;
  out.tensions_so = s.tensions_so;
  out.tensions_is = s.tensions_is;
  out.tensions_bary = s.tensions_bary;
  out.dX_so = s.dX_so;
  out.dX_is = s.dX_is;
  out.dX_bary = s.dX_bary;
  out.dpd_so = s.dpd_so;
  out.dpd_is = s.dpd_is;
  out.dpd_bary = s.dpd_bary;
  out.count = k;
  out.candidate_lam = s.candidate_lam.leftCols(k);
  out.candidate_tensions = s.candidate_tensions.leftCols(k);
  out.candidate_dpd = s.candidate_dpd.head(k);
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
    if (method == TdaMethod::Sotda) out.directional_displacement(k) = tda.sotda().dpd_is;
    out.status[static_cast<size_t>(k)] = st;
    // messages are string literals: equal messages are one pointer
    const auto seen = std::find(out.messages.begin(), out.messages.end(), result.message);
    out.message_index(k) = static_cast<int>(seen - out.messages.begin());
    if (seen == out.messages.end()) out.messages.push_back(result.message);
  }
  return Status::Ok;
}

}  // namespace cdpr
