#include "cdpr/geometry.hpp"

#include "cdpr/stiffness.hpp"

#include <cmath>
#include <limits>

namespace cdpr {

Geometry::Geometry(const Robot& robot) {
  const int m = robot.n_cables(), n = robot.dof();
  b.setZero(3, m);
  L.setZero(3, m);
  l.setZero(m);
  u.setZero(3, m);
  k.setZero(m);
  W6.setZero(6, m);
  W.setZero(n, m);
  wg6.setZero();
  wg.setZero(n);
}

Status update_geometry(const Robot& robot, const Pose& pose, Geometry& g) {
  if (!all_finite(pose.p) || !all_finite(pose.R)) return Status::InvalidInput;
  const int m = robot.n_cables(), n = robot.dof();
  const auto& idx = screw_indices(robot.pattern());
  g.pose = pose;
  Status status = Status::Ok;
  // Two cables at a time in SIMD registers (an odd count repeats its last cable in the second
  // lane and stores one), read from and written to the column-major storage entry by entry: at
  // m ~ 8, Eigen's per-column block expressions cost more than the arithmetic (forward geometry
  // runs this twice per control tick).
  using A2 = Eigen::Array2d;
  const Mat3& R = pose.R;
  auto bcast = [](double value) { return A2::Constant(value); };
  const A2 R00 = bcast(R(0, 0)), R01 = bcast(R(0, 1)), R02 = bcast(R(0, 2)), R10 = bcast(R(1, 0)),
           R11 = bcast(R(1, 1)), R12 = bcast(R(1, 2)), R20 = bcast(R(2, 0)), R21 = bcast(R(2, 1)),
           R22 = bcast(R(2, 2));
  const A2 p0 = bcast(pose.p(0)), p1 = bcast(pose.p(1)), p2 = bcast(pose.p(2));
  const double* bp = robot.anchor_points().data();
  const double* ap = robot.exit_points().data();
  const double *ES = robot.ES().data(), *l_extra = robot.l_extra().data();
  double *b = g.b.data(), *L = g.L.data(), *u = g.u.data(), *w = g.W6.data(), *lo = g.l.data(), *ko = g.k.data();
  for (int i = 0; i < m; i += 2) {
    const int j = i + 1 < m ? i + 1 : i;  // the second lane's cable
    auto pair = [&](const double* v, int stride, int r) { return A2(v[stride * i + r], v[stride * j + r]); };
    const A2 bx = pair(bp, 3, 0), by = pair(bp, 3, 1), bz = pair(bp, 3, 2);
    const A2 b0 = R00 * bx + R01 * by + R02 * bz;  // b_i = R b_i^p
    const A2 b1 = R10 * bx + R11 * by + R12 * bz;
    const A2 b2 = R20 * bx + R21 * by + R22 * bz;
    const A2 L0 = pair(ap, 3, 0) - p0 - b0, L1 = pair(ap, 3, 1) - p1 - b1, L2 = pair(ap, 3, 2) - p2 - b2;  // L_i = a_i - p - b_i
    const A2 l = (L0 * L0 + L1 * L1 + L2 * L2).sqrt();  // l_i = |L_i|
    A2 inv = l.max(1e-12).inverse();
    if (!(l(0) > 1e-12) || !(l(1) > 1e-12)) {  // a zero-length cable: no direction
      status = Status::Singular;
      if (!(l(0) > 1e-12)) inv(0) = 0.0;
      if (!(l(1) > 1e-12)) inv(1) = 0.0;
    }
    const A2 u0 = L0 * inv, u1 = L1 * inv, u2 = L2 * inv;  // u_i = L_i / l_i
    const A2 k = pair(ES, 1, 0) / (l + pair(l_extra, 1, 0));  // k_i = E S / (l_i + l_extra,i)
    const A2 c0 = b1 * u2 - b2 * u1, c1 = b2 * u0 - b0 * u2, c2 = b0 * u1 - b1 * u0;  // b_i x u_i
    const int lanes = j > i ? 2 : 1;
    for (int lane = 0; lane < lanes; ++lane) {
      const int c = i + lane;
      double *bc = b + 3 * c, *Lc = L + 3 * c, *uc = u + 3 * c, *wc = w + 6 * c;
      bc[0] = b0(lane), bc[1] = b1(lane), bc[2] = b2(lane);
      Lc[0] = L0(lane), Lc[1] = L1(lane), Lc[2] = L2(lane);
      uc[0] = wc[0] = u0(lane), uc[1] = wc[1] = u1(lane), uc[2] = wc[2] = u2(lane);  // W column [u_i; b_i x u_i]
      wc[3] = c0(lane), wc[4] = c1(lane), wc[5] = c2(lane);
      lo[c] = l(lane);
      ko[c] = k(lane);
    }
  }
  const Vec3 mg = robot.mass() * robot.gravity();
  g.wg6.head<3>() = mg;                                                   // w_g = [m g; c x m g]
  g.wg6.tail<3>() = (pose.R * robot.com()).cross(mg);
  // A pose far beyond double range (|p| ~ 1e155 m and more) overflows l_i = |L_i| to inf, and
  // u_i = L_i / l_i to 0: finite numbers that mean nothing. Such a pose is not a valid input.
  if (!all_finite(g.l) || !all_finite(g.wg6)) status = Status::InvalidInput;
  if (n == 6) {  // 3R3T: every row, one contiguous copy
    g.W = g.W6;
    g.wg = g.wg6;
    return status;
  }
  for (int r = 0; r < n; ++r) {
    g.W.row(r) = g.W6.row(idx[r]);
    g.wg(r) = g.wg6(idx[r]);
  }
  return status;
}


Status check_geometry(const Robot& robot, const Geometry& g) {
  const int m = robot.n_cables(), n = robot.dof();
  if (g.W.rows() != n || g.W.cols() != m || g.wg.size() != n || g.W6.cols() != m || g.l.size() != m ||
      !all_finite(g.W) || !all_finite(g.wg) || !all_finite(g.l))
    return Status::InvalidInput;
  return g.l.minCoeff() > 1e-12 ? Status::Ok : Status::Singular;
}

Status update_geometry(const Robot& robot, const VecN& q, Geometry& g) {
  if (q.size() != robot.dof() || !all_finite(q)) return Status::InvalidInput;
  return update_geometry(robot, pose_from_coordinates(robot.pattern(), q), g);
}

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
