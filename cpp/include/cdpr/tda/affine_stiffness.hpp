// The stiffness over the tension space, K(lam) = K0 + sum_j lam_j K_j (conventions.md,
// "Stiffness": K_a is linear in t, and t = t0 + N lam), with
//     K0 = K_p + K_g + sum_i t0_i A_i,   K_j = sum_i N_ij A_i   (A_i: stiffness.hpp),
// and what SOTDA evaluates on it: dX = K(lam)^-1 dw_e, g = d^T dp, and g's gradient and Hessian
// in lam (r = 2), so that a point costs one LU.
//
// The algebra is 6 x 6 whatever the pattern, so that it runs on fixed-size matrices: a frozen
// coordinate's row and column of K0 are the identity (scaled like K), and zero in K_j, dw_e and
// d, so the pattern's block of K^-1 dw_e is the pattern's K^-1 dw_e and the rest is zero.
// Allocation-free after construction.
#pragma once
#include <vector>

#include "cdpr/core/lu6.hpp"
#include "cdpr/kinematics/geometry.hpp"
#include "cdpr/tension/tension_space.hpp"

namespace cdpr {

class AffineStiffness {
 public:
  explicit AffineStiffness(const Robot& robot);
  // K0 and the K_j at a geometry and its tension space (t0, N).
  void assemble(const Geometry& geometry, const TensionSpace& space);
  // The small wrench dw_e and the direction d of g = d^T dp, both as 6-D screws (zero in the
  // frozen coordinates; d's moment part zero).
  void set_load(const Vec6& dwe, const Vec6& direction);
  // g = d^T dp at lam (its first r entries); false if K(lam) is singular (g is then NaN) or g is
  // not finite. dX() is K(lam)^-1 dw_e.
  bool evaluate(const VecX& lam, double& g);
  bool evaluate(const Eigen::Vector2d& lam, double& g);
  // g, its gradient and Hessian at lam (r = 2): dg/dlam_j = -y^T K_j dX with K^T y = d, and
  // d2g/dlam_j dlam_k = y^T (K_k z_j + K_j z_k), z_j = K^-1 K_j dX. False if K is singular.
  bool derivatives(const Eigen::Vector2d& lam, double& g, Eigen::Vector2d& grad, Eigen::Matrix2d& hess);
  const Vec6& dX() const { return dX_; }

 private:
  const Robot& robot_;
  int r_;
  Vec6 free_;  // 1 for the pattern's screw coordinates
  Mat6 K0_;
  std::vector<Mat6> Kj_;  // r of them
  Mat6 K_;
  Lu6 lu_;
  Vec6 dwe_, d_, dX_, y_, tmp_;
  VecX lam_;  // a 2-vector's lam as VecX
};

}  // namespace cdpr
