#include "cdpr/tda/affine_stiffness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/kinematics/stiffness.hpp"

namespace cdpr {

AffineStiffness::AffineStiffness(const Robot& robot)
    : robot_(robot),
      r_(robot.redundancy()),
      free_(pattern_mask(robot.pattern())),
      K0_(Mat6::Zero()),
      Kj_(std::max(r_, 0), Mat6::Zero()),
      K_(Mat6::Zero()),
      dwe_(Vec6::Zero()),
      d_(Vec6::Zero()),
      dX_(Vec6::Zero()),
      y_(Vec6::Zero()),
      tmp_(Vec6::Zero()),
      lam_(VecX::Zero(std::max(r_, 2))) {}

void AffineStiffness::assemble(const Geometry& geometry, const TensionSpace& space) {
  Mat6 K6, Kg6;
  cable_stiffness(geometry, space.t0, K6);  // K_p + sum_i t0_i A_i
  gravity_stiffness(robot_, geometry, Kg6);
  K6 += Kg6;
  // Frozen coordinates: identity rows and columns in K0 (scaled like K), zero in K_j.
  K0_ = K6;
  mask_frozen(free_, std::fmax(1.0, K6.diagonal().cwiseProduct(free_).cwiseAbs().maxCoeff()), K0_);
  for (int j = 0; j < r_; ++j) {
    active_stiffness(geometry, space.N.col(j), Kj_[j]);  // K_j = sum_i N_ij A_i
    mask_frozen(free_, 0.0, Kj_[j]);
  }
}

void AffineStiffness::set_load(const Vec6& dwe, const Vec6& direction) {
  dwe_ = dwe;
  d_ = direction;
}

bool AffineStiffness::evaluate(const VecX& lam, double& g) {
  K_ = K0_;  // K(lam) = K0 + sum_j lam_j K_j
  for (int j = 0; j < r_; ++j) K_ += lam(j) * Kj_[j];
  lu_.compute(K_);
  if (!(lu_.min_pivot() > 1e-13 * lu_.max_pivot())) {
    g = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  dX_ = lu_.solve(dwe_);  // dX = K^-1 dw_e
  g = d_.dot(dX_);        // d^T dp
  return std::isfinite(g);
}

bool AffineStiffness::evaluate(const Eigen::Vector2d& lam, double& g) {
  lam_(0) = lam(0);
  lam_(1) = lam(1);
  return evaluate(lam_, g);
}

bool AffineStiffness::derivatives(const Eigen::Vector2d& lam, double& g, Eigen::Vector2d& grad,
                                  Eigen::Matrix2d& hess) {
  if (!evaluate(lam, g)) return false;
  y_ = lu_.solve_transposed(d_);  // K^T y = d, so g = y^T dw_e and dg = -y^T dK dX
  const Vec6 dX = dX_;
  Vec6 z[2];
  for (int j = 0; j < 2; ++j) {
    tmp_.noalias() = Kj_[j] * dX;
    grad(j) = -y_.dot(tmp_);
    z[j] = lu_.solve(tmp_);  // z_j = K^-1 K_j dX
  }
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 2; ++k) {
      tmp_.noalias() = Kj_[k] * z[j];
      double h = y_.dot(tmp_);
      tmp_.noalias() = Kj_[j] * z[k];
      h += y_.dot(tmp_);
      hess(j, k) = h;  // d2g/dlam_j dlam_k = y^T (K_k z_j + K_j z_k)
    }
  return true;
}

}  // namespace cdpr
