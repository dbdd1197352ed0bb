#include "cdpr/stiffness.hpp"

namespace cdpr {

void passive_stiffness(const Geometry& g, Mat6& K_p) {
  K_p.setZero();
  for (Eigen::Index i = 0; i < g.W6.cols(); ++i) K_p.noalias() += g.k(i) * g.W6.col(i) * g.W6.col(i).transpose();
}

void active_stiffness_of_cable(const Geometry& g, int i, Mat6& A) {
  // A_i = (1/l_i) [[P, -P B], [B P, -B P B]] - [[0, 0], [0, [u]x B]], P = I - u u^T, B = [b_i]x,
  // expanded into outer products with c = b x u (the moment row of W) so that no 3 x 3 product
  // is formed: P B = B + u c^T, B P = B - c u^T, B P B = b b^T - |b|^2 I + c c^T,
  // [u]x B = b u^T - (u.b) I.
  const Vec3 u = g.u.col(i), b = g.b.col(i);
  const Vec3 c = b.cross(u);
  const Mat3 B = skew(b);
  const double s = 1.0 / g.l(i);
  A.topLeftCorner<3, 3>() = s * (Mat3::Identity() - u * u.transpose());
  A.topRightCorner<3, 3>() = -s * (B + u * c.transpose());
  A.bottomLeftCorner<3, 3>() = s * (B - c * u.transpose());
  A.bottomRightCorner<3, 3>() = -s * (b * b.transpose() + c * c.transpose()) - b * u.transpose();
  A.bottomRightCorner<3, 3>().diagonal().array() += s * b.squaredNorm() + u.dot(b);
}

void active_stiffness(const Geometry& g, const VecX& tensions, Mat6& K_a) {
  K_a.setZero();
  Mat6 A;
  for (Eigen::Index i = 0; i < g.W6.cols(); ++i) {
    active_stiffness_of_cable(g, static_cast<int>(i), A);
    K_a += tensions(i) * A;
  }
}

void gravity_stiffness(const Robot& robot, const Geometry& g, Mat6& K_g) {
  K_g.setZero();
  const Vec3 mg = robot.mass() * robot.gravity();
  K_g.bottomRightCorner<3, 3>() = -skew(mg) * skew(g.pose.R * robot.com());
}

void reduce_to_pattern(MotionPattern pattern, const Mat6& K6, MatN& K) {
  const int n = dof(pattern);
  const auto& idx = screw_indices(pattern);
  K.resize(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) K(r, c) = K6(idx[r], idx[c]);
}

void stiffness(const Robot& robot, const Geometry& g, const VecX& tensions, MatN& K) {
  Mat6 Kp, Ka, Kg;
  passive_stiffness(g, Kp);
  active_stiffness(g, tensions, Ka);
  gravity_stiffness(robot, g, Kg);
  reduce_to_pattern(robot.pattern(), Kp + Ka + Kg, K);
}

}  // namespace cdpr
