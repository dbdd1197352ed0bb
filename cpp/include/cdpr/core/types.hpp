// Common Eigen types of the cdpr core.
#pragma once
#include <Eigen/Dense>

namespace cdpr {

constexpr int kMaxDof = 6;  // the largest motion pattern (3R3T) has 6 degrees of freedom

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat3X = Eigen::Matrix3Xd;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
// A wrench, pose or small displacement in the motion pattern's own coordinates (n <= 6):
// fixed maximum size, so these never touch the heap.
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;

// Whether every entry is finite, in one branch-free pass: x - x is 0 for a finite x and NaN
// otherwise, so the sum is 0 exactly when all are finite. At these sizes Eigen's allFinite()
// costs several times more; the real-time path validates its inputs with this.
template <typename Derived>
inline bool all_finite(const Eigen::PlainObjectBase<Derived>& a) {
  const double* x = a.data();
  double probe = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) probe += x[i] - x[i];
  return probe == 0.0;
}

}  // namespace cdpr
