#include "cdpr/sim/platform.hpp"

namespace cdpr {

void platform_mass_matrix(const Robot& robot, const Mat3& R, Mat6& M) {
  const double m = robot.mass();
  const Vec3 c = R * robot.com();                          // c = R c^p
  const Mat3 I_c = R * robot.inertia() * R.transpose();    // I_c = R I^p R^T
  const Mat3 C = skew(c);
  M.topLeftCorner<3, 3>() = m * Mat3::Identity();
  M.topRightCorner<3, 3>() = -m * C;
  M.bottomLeftCorner<3, 3>() = m * C;
  M.bottomRightCorner<3, 3>() = I_c - m * C * C;           // inertia transported to P (parallel axes)
}

void platform_bias(const Robot& robot, const Mat3& R, const Vec3& w, Vec6& b) {
  const double m = robot.mass();
  const Vec3 c = R * robot.com();
  const Mat3 I_c = R * robot.inertia() * R.transpose();
  const Vec3 centripetal = w.cross(w.cross(c));            // acceleration of the com at alpha = 0, a = 0
  b.head<3>() = m * centripetal;
  b.tail<3>() = w.cross(I_c * w) + m * c.cross(centripetal);
}

Vec6 platform_wrench(const Robot& robot, const Mat3& R, const Vec3& a, const Vec3& alpha, const Vec3& w) {
  const Vec3 c = R * robot.com();
  const Mat3 Rt = R.transpose();
  Vec6 wrench;
  wrench.head<3>() = robot.mass() * (a + alpha.cross(c) + w.cross(w.cross(c)));  // F = m a_c
  // I_c v = R I^p R^T v, as three products of vectors
  const Vec3 I_alpha = R * (robot.inertia() * (Rt * alpha)), I_w = R * (robot.inertia() * (Rt * w));
  wrench.tail<3>() = I_alpha + w.cross(I_w) + c.cross(wrench.head<3>());
  return wrench;
}

double platform_kinetic_energy(const Robot& robot, const Mat3& R, const Vec3& v, const Vec3& w) {
  const Vec3 c = R * robot.com();
  const Vec3 v_c = v + w.cross(c);
  const Mat3 I_c = R * robot.inertia() * R.transpose();
  return 0.5 * robot.mass() * v_c.squaredNorm() + 0.5 * w.dot(I_c * w);
}

}  // namespace cdpr
