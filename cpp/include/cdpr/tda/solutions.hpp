// Answers a caller keeps: one solve's whole answer (the tensions and, for SOTDA, its details) and
// a path's answers, pose by pose. Analysis and set-up code: they allocate their answers (the
// real-time path is TensionDistribution::solve into a TdaResult sized once).
#pragma once
#include <limits>
#include <vector>

#include "cdpr/tda/tension_distribution.hpp"

namespace cdpr {

struct TdaSolution {
  TdaMethod method = TdaMethod::Sotda;
  TdaResult result;
  bool has_sotda = false;       // method is SOTDA: `sotda` holds its details
  SotdaResult sotda{0, 0, 0, 0};  // the candidate table trimmed to the candidates evaluated
  double margin = std::numeric_limits<double>::quiet_NaN();  // optimally_safe: to the nearest limit (N)
};

// A copy of `s` whose candidate table holds only the s.count candidates evaluated.
SotdaResult trimmed(const SotdaResult& s);

// tda.solve(method, pose, w_e, settings, ...) with the whole answer kept in `out`.
Status solve(TensionDistribution& tda, TdaMethod method, const VecN& pose, const VecN& w_e,
             const TdaSettings& settings, TdaSolution& out);

struct PathSolution {
  MatX tensions;                         // m x N: column k the tensions at pose k
  VecX residual;                         // N: |W t - f|
  VecX bound_violation;                  // N
  VecX directional_displacement;         // N: SOTDA's d^T dp at t_IS (m); NaN for other methods
  Eigen::VectorXi iterations;            // N
  std::vector<Status> status;            // N
  Eigen::VectorXi message_index;         // N: the pose's message in `messages`
  std::vector<const char*> messages;     // the distinct messages, in the order they first came
};

// One method at every pose of a path: poses and wrenches n x N (column k: pose k and its
// external wrench). InvalidInput (out left empty) when their sizes are not n x N alike;
// otherwise Ok, each pose's own status in out.status.
Status solve_path(TensionDistribution& tda, TdaMethod method, const Eigen::Ref<const MatX>& poses,
                  const Eigen::Ref<const MatX>& wrenches, const TdaSettings& settings, PathSolution& out);

}  // namespace cdpr
