#include "cdpr/core/pose.hpp"

#include <cmath>

namespace cdpr {

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return S;
}

Mat3 rotation_from_rpy(double phi, double theta, double psi) {
  const double cf = std::cos(phi), sf = std::sin(phi);
  const double ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  Mat3 R;  // Rz(psi) * Ry(theta) * Rx(phi), expanded
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return R;
}

Vec3 rpy_from_rotation(const Mat3& R) {
  const double s = std::fmax(-1.0, std::fmin(1.0, -R(2, 0)));
  const double theta = std::asin(s);
  if (std::fabs(R(2, 0)) > 1.0 - 1e-12) {  // gimbal lock: only phi -/+ psi is defined; take phi = 0
    const double psi = std::atan2(-R(0, 1), R(1, 1));
    return Vec3(0.0, theta, psi);
  }
  // "+ 0.0" turns -0.0 into 0.0, so that an identity rotation prints as zeros.
  return Vec3(std::atan2(R(2, 1), R(2, 2)) + 0.0, theta + 0.0, std::atan2(R(1, 0), R(0, 0)) + 0.0);
}

Mat3 rotation_from_quaternion(double w, double x, double y, double z) {
  // R(q / |q|) = I + (2 / |q|^2) (...): the normalisation folds into one factor, no square root
  // (the plant's RK4 stages hold quaternions slightly off the unit sphere).
  const double n2 = w * w + x * x + y * y + z * z;
  const double s = n2 > 0.0 ? 2.0 / n2 : 0.0;
  Mat3 R;
  R << 1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y),  //
      s * (x * y + w * z), 1 - s * (x * x + z * z), s * (y * z - w * x),   //
      s * (x * z - w * y), s * (y * z + w * x), 1 - s * (x * x + y * y);
  return R;
}

Eigen::Vector4d quaternion_from_rotation(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the representative with w >= 0 (deterministic)
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

Mat3 exp_so3(const Vec3& w) {
  const double a = w.norm();
  const Mat3 W = skew(w);
  if (a < 1e-8) return Mat3::Identity() + W + 0.5 * W * W;  // series, exact to O(a^3)
  return Mat3::Identity() + (std::sin(a) / a) * W + ((1.0 - std::cos(a)) / (a * a)) * W * W;
}

Vec3 log_so3(const Mat3& R) {
  const Vec3 v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(a) axis
  const double c = std::fmax(-1.0, std::fmin(1.0, 0.5 * (R.trace() - 1.0)));
  const double s = 0.5 * v.norm();
  const double a = std::atan2(s, c);
  if (a < 1e-8) return 0.5 * v;
  if (a < M_PI - 1e-6) return (a / (2.0 * s)) * v;
  // Near pi: the axis from the symmetric part, R + R^T = 2 cos(a) I + 2 (1 - cos a) axis axis^T.
  const Mat3 B = 0.5 * (R + R.transpose()) - c * Mat3::Identity();
  int k;
  B.diagonal().maxCoeff(&k);
  Vec3 axis = B.col(k) / std::sqrt(std::fmax(B(k, k), 1e-300));
  if (axis.dot(v) < 0.0) axis = -axis;
  return a * axis.normalized();
}

void apply_screw(const Vec6& dX, Pose& pose) {
  pose.p += dX.head<3>();
  pose.R = exp_so3(dX.tail<3>()) * pose.R;
}

}  // namespace cdpr
