#include "cdpr/kinematics/forward_geometry.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "cdpr/kinematics/stiffness.hpp"

namespace cdpr {

ForwardGeometry::ForwardGeometry(const Robot& robot)
    : robot_(robot), geometry_(robot), trial_(robot), r_(robot.n_cables()), r_trial_(robot.n_cables()),
      H_(Mat6::Zero()), free_(pattern_mask(robot.pattern())) {}

Status ForwardGeometry::solve(const VecX& lengths, const VecN& guess, const ForwardGeometrySettings& settings,
                              ForwardGeometryResult& result) {
  if (guess.size() != robot_.dof() || !all_finite(guess)) {
    result.iterations = 0;
    result.pose = guess;
    result.residual = 0.0;
    result.message = guess.size() != robot_.dof() ? "invalid input: the guess needs one value per coordinate"
                                                  : "invalid input: the guess has a non-finite coordinate";
    return result.status = Status::InvalidInput;
  }
  const Status st = solve(lengths, pose_from_coordinates(robot_.pattern(), guess), settings, result);
  if (st == Status::InvalidInput) result.pose = guess;  // the guess as given, not a round trip
  return st;
}

Status ForwardGeometry::solve(const VecX& lengths, const Pose& guess, const ForwardGeometrySettings& settings,
                              ForwardGeometryResult& result) {
  const int m = robot_.n_cables();
  result.iterations = 0;
  result.residual = 0.0;
  newton_valid_ = false;
  if (lengths.size() != m || !all_finite(lengths) || (lengths.array() < 0.0).any() || settings.max_iterations < 1 ||
      !(settings.tolerance > 0.0) || !all_finite(guess.p) || !all_finite(guess.R)) {
    result.pose = all_finite(guess.p) && all_finite(guess.R)
                      ? coordinates_from_pose(robot_.pattern(), guess)
                      : VecN::Constant(robot_.dof(), std::numeric_limits<double>::quiet_NaN());
    result.message = lengths.size() != m                                ? "invalid input: lengths need one value per cable"
                     : !all_finite(lengths)                             ? "invalid input: a length is not finite"
                     : (lengths.array() < 0.0).any()                    ? "invalid input: a length is negative"
                     : settings.max_iterations < 1                      ? "invalid input: max_iterations must be >= 1"
                     : !(settings.tolerance > 0.0)                      ? "invalid input: tolerance must be > 0"
                                                                        : "invalid input: the guess is not finite";
    return result.status = Status::InvalidInput;
  }
  Status s = update_geometry(robot_, guess, geometry_);
  if (s != Status::Ok) {
    result.pose = coordinates_from_pose(robot_.pattern(), guess);
    result.message = s == Status::Singular ? "singular: a cable has zero length at the guess"
                                           : "invalid input: the guess is not finite";
    return result.status = s;
  }
  r_ = geometry_.l - lengths;
  double cost = r_.squaredNorm();
  constexpr double kBaseDamping = 1e-6;
  double mu = kBaseDamping;  // Levenberg-Marquardt damping, relative to the normal matrix's diagonal
  double mu_factorised = 0.0;  // the damping in lu_
  Vec6 A = Vec6::Zero();       // the diagonal of W W^T (the damping's scale)
  auto factorise = [&](double damping) {  // lu_ = LU(H_ + damping diag(W W^T))
    Mat6 Hd = H_;
    Hd.diagonal() += damping * (A.array() + 1e-12).matrix();
    lu_.compute(Hd);
    mu_factorised = damping;
  };
  bool converged = false;
  for (int it = 0; it < settings.max_iterations && !converged; ++it) {
    result.iterations = it + 1;
    // Newton's method on the gradient of 1/2 |l(X) - lengths|^2, with J = dl/dX = -W^T:
    //   (W W^T + sum_i r_i A_i) dX = W r,
    // A_i = d^2 l_i / dX^2 being cable i's active-stiffness matrix (stiffness.hpp: dw_i/dX = -A_i).
    // The sum matters because encoder lengths miss the cable stretch, so the residual r does not
    // vanish at the solution: Gauss-Newton alone (W W^T) then converges only linearly (ROWC
    // under load: a factor ~0.3 per step), Newton quadratically.
    // Fixed-size 6 x 6 algebra whatever the pattern: a frozen coordinate's row and column are
    // the identity (scaled) and its gradient zero, so its step is zero.
    const Mat6X& W6 = geometry_.W6;
    length_hessian(geometry_, r_, H_);  // W W^T + sum_i r_i A_i
    Vec6 g = Vec6::Zero();  // W r
    A.setZero();
    for (int i = 0; i < m; ++i) {
      g += r_(i) * W6.col(i);
      A += W6.col(i).cwiseAbs2();
    }
    mask_frozen(free_, std::fmax(1.0, A.cwiseProduct(free_).maxCoeff()), H_);
    A = A.cwiseProduct(free_);  // no damping of the frozen coordinates
    g = g.cwiseProduct(free_);
    bool accepted = false;
    for (int tries = 0; tries < 30 && !accepted; ++tries) {
      // Levenberg-Marquardt damping: far from the solution the Newton matrix may be indefinite;
      // a rejected step raises mu, which turns the step towards the gradient.
      factorise(mu);
      if (!(lu_.min_pivot() > 1e-14 * lu_.max_pivot())) {
        mu *= 10.0;
        continue;
      }
      const Vec6 dX = lu_.solve(g);
      if (!all_finite(dX)) break;
      if (dX.norm() < settings.tolerance) {  // at the fit: a step this small is rounding, and
        accepted = converged = true;         // trying it would only reject it and raise mu
        break;
      }
      Pose p = geometry_.pose;
      apply_screw(dX, p);
      if (update_geometry(robot_, p, trial_) != Status::Ok) {
        mu *= 10.0;
        continue;
      }
      r_trial_ = trial_.l - lengths;
      const double trial_cost = r_trial_.squaredNorm();
      if (trial_cost <= cost) {
        std::swap(geometry_, trial_);
        std::swap(r_, r_trial_);
        cost = trial_cost;
        mu = std::fmax(mu / 10.0, 1e-12);
        accepted = true;
      } else {
        mu *= 10.0;
      }
    }
    if (!accepted) converged = true;  // no step decreases the cost: a (local) minimum
  }
  // The factorisation newton_factorization() hands out: the last Newton matrix with at most the
  // base damping. Near the fit, rounding can reject steps and raise mu; then (or when the last
  // iteration moved nowhere, H_ then being at the result itself) it is factorised again.
  if (result.iterations > 0 && mu_factorised > kBaseDamping) factorise(kBaseDamping);
  newton_valid_ = result.iterations > 0 && lu_.min_pivot() > 1e-14 * lu_.max_pivot();
  result.pose = coordinates_from_pose(robot_.pattern(), geometry_.pose);
  result.residual = std::sqrt(cost);
  result.status = result.residual <= residual_tolerance ? Status::Ok : Status::NotConverged;
  result.message = result.status == Status::Ok
                       ? kNoMessage
                       : "not converged: no pose near the guess reproduces the lengths to residual_tolerance";
  return result.status;
}

}  // namespace cdpr
