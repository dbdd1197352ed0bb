// Platform pose and rotation helpers (conventions.md, "Frames and pose").
#pragma once
#include "cdpr/core/types.hpp"

namespace cdpr {

// Position of P in F_b and orientation R of F_p in F_b.
struct Pose {
  Vec3 p = Vec3::Zero();
  Mat3 R = Mat3::Identity();
};

// Cross-product matrix [v]x, so that skew(v) * w = v x w.
Mat3 skew(const Vec3& v);

// R = Rz(psi) Ry(theta) Rx(phi)  (roll-pitch-yaw, conventions.md).
Mat3 rotation_from_rpy(double phi, double theta, double psi);

// Inverse of rotation_from_rpy; theta in [-pi/2, pi/2] (at theta = +-pi/2, phi is set to 0).
Vec3 rpy_from_rotation(const Mat3& R);

// Rotation of the quaternion (w, x, y, z) normalised: R(q / |q|) for 1e-150 < |q| < 1e150 (|q|^2
// must neither underflow nor overflow); I for q = 0.
Mat3 rotation_from_quaternion(double w, double x, double y, double z);
// The unit quaternion (w, x, y, z) of a rotation matrix, the representative with w >= 0.
Eigen::Vector4d quaternion_from_rotation(const Mat3& R);

// exp([w]x): the rotation by angle |w| about w / |w| (Rodrigues).
Mat3 exp_so3(const Vec3& w);

// Rotation vector of R (inverse of exp_so3, angle in [0, pi]).
Vec3 log_so3(const Mat3& R);

// Applies a small displacement screw dX = [dp; dphi] in F_b: p <- p + dp, R <- exp([dphi]x) R.
void apply_screw(const Vec6& dX, Pose& pose);

}  // namespace cdpr
