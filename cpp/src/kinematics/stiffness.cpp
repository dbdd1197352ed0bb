#include "cdpr/kinematics/stiffness.hpp"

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
  // Over a pulley, 1 / s_i (the free length) and the swivel term kappa_i g g^T, g = [q_i; b_i x q_i]
  // (model/pulley.hpp).
  const Vec3 u = g.u.col(i), b = g.b.col(i);
  const Vec3 c = b.cross(u);
  const Mat3 B = skew(b);
  const double s = 1.0 / (g.pulleys ? g.free_length(i) : g.l(i));
  A.topLeftCorner<3, 3>() = s * (Mat3::Identity() - u * u.transpose());
  A.topRightCorner<3, 3>() = -s * (B + u * c.transpose());
  A.bottomLeftCorner<3, 3>() = s * (B - c * u.transpose());
  A.bottomRightCorner<3, 3>() = -s * (b * b.transpose() + c * c.transpose()) - b * u.transpose();
  A.bottomRightCorner<3, 3>().diagonal().array() += s * b.squaredNorm() + u.dot(b);
  if (g.pulleys && g.swivel_term(i) != 0.0) {
    Vec6 w;
    w << g.plane_normal.col(i), b.cross(g.plane_normal.col(i));
    A.noalias() += g.swivel_term(i) * w * w.transpose();
  }
}

namespace {

// K = sum_i c_i A_i (+ sum_i k_i w_i w_i^T, or W W^T, by `gram`) without forming any A_i. Summing the
// per-cable expansion (active_stiffness_of_cable) with alpha_i = c_i / l_i, w_i = [u_i; b_i x u_i]:
//   sum_i c_i A_i = -sum_i alpha_i w_i w_i^T
//                   + [[sigma I, -[beta]x], [[beta]x, delta I - sum_i b_i (alpha_i b_i + c_i u_i)^T]]
// with sigma = sum alpha_i, beta = sum alpha_i b_i, delta = sum alpha_i |b_i|^2 + c_i u_i.b_i;
// the first term joins the passive part as one weighted Gram matrix. Less work than forming the m
// matrices A_i and summing them; SOTDA runs it three times per solve.
// The Gram block's own weights: none, k_i (K_p) or 1 (W W^T).
enum class Gram { None, Passive, Unit };

// The pulleys' swivel terms sum_i c_i kappa_i g_i g_i^T, g_i = [q_i; b_i x q_i] (model/pulley.hpp).
void add_swivel_terms(const Geometry& g, const Eigen::Ref<const VecX>& c, Mat6& K) {
  for (Eigen::Index i = 0; i < g.W6.cols(); ++i) {
    const double weight = c(i) * g.swivel_term(i);
    if (weight == 0.0) continue;
    const Vec3 q = g.plane_normal.col(i);
    Vec6 w;
    w << q, g.b.col(i).cross(q);
    K.noalias() += weight * w * w.transpose();
  }
}

void stiffness_sum(const Geometry& g, const Eigen::Ref<const VecX>& c, Gram gram, Mat6& K) {
  // The Gram matrix is symmetric: its lower triangle only, in aligned column pieces (12 of the
  // 18 two-entry pieces of a whole 6 x 6 update), mirrored at the end.
  Mat6 G = Mat6::Zero();
  Mat3 S = Mat3::Zero();
  Vec3 beta = Vec3::Zero();
  double sigma = 0.0, delta = 0.0;
  const double* length = g.pulleys ? g.free_length.data() : g.l.data();  // over a pulley: s_i
  for (Eigen::Index i = 0; i < g.W6.cols(); ++i) {
    const double alpha = c(i) / length[i];
    const Vec6 w = g.W6.col(i);
    const Vec3 b = g.b.col(i), u = g.u.col(i);
    const double own = gram == Gram::Passive ? g.k(i) : gram == Gram::Unit ? 1.0 : 0.0;
    const Vec6 gw = (own - alpha) * w;
    G.col(0) += gw(0) * w;  // G(r, j) += gw_j w_r for r >= j (and a few entries above, unused)
    G.col(1) += gw(1) * w;
    G.col(2).tail<4>() += gw(2) * w.tail<4>();
    G.col(3).tail<4>() += gw(3) * w.tail<4>();
    G.col(4).tail<2>() += gw(4) * w.tail<2>();
    G.col(5).tail<2>() += gw(5) * w.tail<2>();
    S.noalias() += b * (alpha * b + c(i) * u).transpose();
    beta += alpha * b;
    sigma += alpha;
    delta += alpha * b.squaredNorm() + c(i) * u.dot(b);
  }
  K = G.selfadjointView<Eigen::Lower>();
  const Mat3 B = skew(beta);
  K.topLeftCorner<3, 3>().diagonal().array() += sigma;
  K.topRightCorner<3, 3>() -= B;
  K.bottomLeftCorner<3, 3>() += B;
  K.bottomRightCorner<3, 3>() -= S;
  K.bottomRightCorner<3, 3>().diagonal().array() += delta;
  if (g.pulleys) add_swivel_terms(g, c, K);
}

}  // namespace

void active_stiffness(const Geometry& g, const Eigen::Ref<const VecX>& tensions, Mat6& K_a) {
  stiffness_sum(g, tensions, Gram::None, K_a);
}

void cable_stiffness(const Geometry& g, const Eigen::Ref<const VecX>& tensions, Mat6& K) {
  stiffness_sum(g, tensions, Gram::Passive, K);
}

void length_hessian(const Geometry& g, const Eigen::Ref<const VecX>& r, Mat6& H) {
  stiffness_sum(g, r, Gram::Unit, H);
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
  Mat6 Kc, Kg;
  cable_stiffness(g, tensions, Kc);
  gravity_stiffness(robot, g, Kg);
  reduce_to_pattern(robot.pattern(), Kc + Kg, K);
}

}  // namespace cdpr
