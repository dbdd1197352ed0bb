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
// otherwise, so the sum is 0 exactly when all are finite. Four sums side by side, so that the
// additions do not wait on each other. At these sizes Eigen's allFinite() costs several times
// more; the real-time path validates its inputs with this.
template <typename Derived>
inline bool all_finite(const Eigen::PlainObjectBase<Derived>& a) {
  const double* x = a.data();
  const Eigen::Index n = a.size();
  double p0 = 0.0, p1 = 0.0, p2 = 0.0, p3 = 0.0;
  for (Eigen::Index b = 0; b < n / 4; ++b) {
    const double* y = x + 4 * b;
    p0 += y[0] - y[0];
    p1 += y[1] - y[1];
    p2 += y[2] - y[2];
    p3 += y[3] - y[3];
  }
  for (Eigen::Index i = n / 4 * 4; i < n; ++i) p0 += x[i] - x[i];
  return (p0 + p1) + (p2 + p3) == 0.0;
}

}  // namespace cdpr
