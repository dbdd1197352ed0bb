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

namespace {

// Newton-Euler about P, the one place it is written (platform.hpp): the centre of mass at c from
// P, I_c the inertia there as a map v -> I_c v, a twist rate [a; alpha] and angular velocity w,
// all in one frame:
//   F = m (a + alpha x c + w x (w x c)),  M_P = I_c alpha + w x (I_c w) + c x F.
template <typename Inertia>
Vec6 newton_euler(double m, const Vec3& c, Inertia&& I_c, const Vec3& a, const Vec3& alpha, const Vec3& w) {
  Vec6 wrench;
  wrench.head<3>() = m * (a + alpha.cross(c) + w.cross(w.cross(c)));  // F = m a_c
  wrench.tail<3>() = I_c(alpha) + w.cross(I_c(w)) + c.cross(wrench.head<3>());
  return wrench;
}

}  // namespace

void platform_bias(const Robot& robot, const Mat3& R, const Vec3& w, Vec6& b) {
  b = platform_wrench(robot, R, Vec3::Zero(), Vec3::Zero(), w);  // b = M [0; 0] + b
}

Vec6 platform_wrench(const Robot& robot, const Mat3& R, const Vec3& a, const Vec3& alpha, const Vec3& w) {
  const Mat3 Rt = R.transpose();
  // I_c v = R I^p R^T v, as three products of vectors
  auto I_c = [&](const Vec3& v) -> Vec3 { return R * (robot.inertia() * (Rt * v)); };
  return newton_euler(robot.mass(), R * robot.com(), I_c, a, alpha, w);
}

Vec6 platform_wrench_in_platform_frame(const Robot& robot, const Vec3& a, const Vec3& alpha, const Vec3& w) {
  auto I_p = [&](const Vec3& v) -> Vec3 { return robot.inertia() * v; };
  return newton_euler(robot.mass(), robot.com(), I_p, a, alpha, w);
}

double platform_kinetic_energy(const Robot& robot, const Mat3& R, const Vec3& v, const Vec3& w) {
  const Vec3 c = R * robot.com();
  const Vec3 v_c = v + w.cross(c);
  const Mat3 I_c = R * robot.inertia() * R.transpose();
  return 0.5 * robot.mass() * v_c.squaredNorm() + 0.5 * w.dot(I_c * w);
}

}  // namespace cdpr
