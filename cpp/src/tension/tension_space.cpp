#include "cdpr/tension/tension_space.hpp"

#include <algorithm>
#include <cmath>

namespace cdpr {

namespace {

// The Gram-Schmidt step of every basis here: a (len entries) minus its projections on the first
// `count` columns of B (unit columns, `ld` apart), twice (the second pass re-orthogonalises).
void orthogonalise(double* a, int len, const double* B, int ld, int count) {
  for (int pass = 0; pass < 2; ++pass)
    for (int c = 0; c < count; ++c) {
      const double* bc = B + c * ld;
      double d = 0.0;
      for (int i = 0; i < len; ++i) d += bc[i] * a[i];
      for (int i = 0; i < len; ++i) a[i] -= d * bc[i];
    }
}

// The basis rule (header) after orthogonalise: a / |a| becomes column `taken` of B, unless
// |a| < 1e-6 (a direction the columns already taken span).
bool take_if_independent(const double* a, int len, double* B, int ld, int& taken) {
  double nn = 0.0;
  for (int i = 0; i < len; ++i) nn += a[i] * a[i];
  const double norm = std::sqrt(nn);
  if (norm < 1e-6) return false;
  for (int i = 0; i < len; ++i) B[i + taken * ld] = a[i] / norm;
  ++taken;
  return true;
}

}  // namespace

TensionSpaceSolver::TensionSpaceSolver(int n, int m)
    : n_(n),
      m_(m),
      A_(m, n),
      V_(MatX::Zero(m, n)),
      tau_(VecN::Zero(n)),
      Q1_(m, n),
      v_(m),
      y_(n),
      Z_(MatX::Zero(m, std::max(m - n, 0))),
      G_(MatX::Zero(std::max(m - n, 0), std::max(m - n, 0))),
      a_(VecX::Zero(std::max(m - n, 0))) {}

bool TensionSpaceSolver::block_elimination(const MatX& W, const VecN& f, TensionSpace& out) {
  const int n = n_, r = m_ - n;
  if (n > 6 || r < 1) return false;
  // W = [W_B W_F] with W_B the first n columns (padded to 6 x 6 with the identity):
  //   Z = [-W_B^-1 W_F; I_r] spans null(W),  t_p = [W_B^-1 f; 0] solves W t = f.
  Mat6 B = Mat6::Identity();
  B.topLeftCorner(n, n) = W.leftCols(n);
  lu_.compute(B);
  // Only a well-conditioned W_B: the errors grow with its condition, the QR's with W's. The
  // padding's pivots are 1 (it is decoupled, so never pivoted in): W_B's own are the first n.
  double pmin = lu_.pivot(0), pmax = pmin;
  for (int k = 1; k < n; ++k) {
    pmin = std::min(pmin, lu_.pivot(k));  // std::min, max: inlined (fmin and fmax are libm calls)
    pmax = std::max(pmax, lu_.pivot(k));
  }
  if (!(pmin > block_pivot_ratio * pmax)) return false;
  // Plain loops on column-major storage below: at these sizes (m ~ 8, r ~ 2) Eigen's dynamic
  // block expressions cost more than their arithmetic.
  const int m = m_;
  double* Z = Z_.data();  // column j at Z + j m
  Vec6 rhs = Vec6::Zero();
  for (int j = 0; j < r; ++j) {
    rhs.head(n) = W.col(n + j);
    const Vec6 x = lu_.solve(rhs);
    double* z = Z + j * m;
    for (int i = 0; i < n; ++i) z[i] = -x(i);
    for (int i = n; i < m; ++i) z[i] = i == n + j ? 1.0 : 0.0;
  }
  rhs.head(n) = f;
  const Vec6 x = lu_.solve(rhs);
  // Z -> an orthonormal basis Q of null(W) (Gram-Schmidt, twice), in place.
  for (int j = 0; j < r; ++j) {
    double* zj = Z + j * m;
    orthogonalise(zj, m, Z, m, j);
    double nn = 0.0;
    for (int i = 0; i < m; ++i) nn += zj[i] * zj[i];
    const double inv = 1.0 / std::sqrt(nn);  // |z_j| >= 1: z_j contains e_{n+j}
    for (int i = 0; i < m; ++i) zj[i] *= inv;
  }
  // The basis rule (header) in Q's coordinates: P e_j = Q a_j with a_j = Q^T e_j (row j of Q),
  // and Q preserves inner products, so Gram-Schmidt runs on the r-vectors a_j; N = Q G.
  double* G = G_.data();  // column c at G + c r
  double* a = a_.data();
  int taken = 0;
  for (int j = 0; j < m && taken < r; ++j) {
    for (int k = 0; k < r; ++k) a[k] = Z[j + k * m];
    orthogonalise(a, r, G, r, taken);
    take_if_independent(a, r, G, r, taken);
  }
  if (taken < r) return false;
  double* N = out.N.data();
  for (int c = 0; c < r; ++c)
    for (int i = 0; i < m; ++i) {
      double s = 0.0;
      for (int k = 0; k < r; ++k) s += Z[i + k * m] * G[k + c * r];
      N[i + c * m] = s;
    }
  // t0 = t_p - Q (Q^T t_p), the minimum-norm solution; t_p is zero below row n.
  for (int k = 0; k < r; ++k) {
    double d = 0.0;
    for (int i = 0; i < n; ++i) d += Z[i + k * m] * x(i);
    a[k] = d;
  }
  double* t0 = out.t0.data();
  for (int i = 0; i < m; ++i) {
    double s = i < n ? x(i) : 0.0;
    for (int k = 0; k < r; ++k) s -= Z[i + k * m] * a[k];
    t0[i] = s;
  }
  out.rank = n;
  return true;
}

Status TensionSpaceSolver::compute(const MatX& W, const VecN& f, TensionSpace& out) {
  const int r = m_ - n_;
  if (W.rows() != n_ || W.cols() != m_ || f.size() != n_ || out.t0.size() != m_ || out.N.rows() != m_ ||
      out.N.cols() != r || !all_finite(W) || !all_finite(f))
    return Status::InvalidInput;
  // One code path for every n and m: a copy with the sizes fixed at compile time pays off only
  // for that one robot (ROWC's 6 x 8), never for the others (cpp/bench, docs/benchmarks.md).
  if (block_elimination(W, f, out)) return Status::Ok;
  A_ = W.transpose();
  // Householder QR, W^T = H_0 ... H_{n-1} R: H_k zeroes column k below the diagonal.
  double* a = A_.data();
  double* V = V_.data();
  double rmax = 0.0;
  for (int k = 0; k < n_; ++k) {
    double* ak = a + k * m_;
    double* vk = V + k * m_;
    double norm2 = 0.0;
    for (int i = k; i < m_; ++i) norm2 += ak[i] * ak[i];
    const double norm = std::sqrt(norm2);
    const double alpha = ak[k] > 0.0 ? -norm : norm;  // R_kk; the sign avoids cancellation in v_k
    for (int i = k; i < m_; ++i) vk[i] = ak[i];
    vk[k] -= alpha;
    const double vv = norm2 - 2.0 * alpha * ak[k] + alpha * alpha;  // |v_k|^2
    tau_(k) = vv > 0.0 ? 2.0 / vv : 0.0;
    ak[k] = alpha;
    for (int j = k + 1; j < n_; ++j) {
      double* aj = a + j * m_;
      double s = 0.0;
      for (int i = k; i < m_; ++i) s += vk[i] * aj[i];
      s *= tau_(k);
      for (int i = k; i < m_; ++i) aj[i] -= s * vk[i];
    }
    rmax = std::max(rmax, std::fabs(alpha));
  }
  out.rank = 0;
  for (int k = 0; k < n_; ++k)
    if (std::fabs(A_(k, k)) > rank_tolerance * rmax) ++out.rank;
  if (!(rmax > 0.0) || out.rank < n_) {
    out.t0.setZero();
    out.N.setZero();
    return Status::Singular;
  }
  // Q1 = H_0 ... H_{n-1} [I_n; 0], accumulated backwards (columns j < k are still e_j there).
  Q1_.setIdentity();
  double* q = Q1_.data();
  for (int k = n_ - 1; k >= 0; --k) {
    const double* vk = V + k * m_;
    for (int j = k; j < n_; ++j) {
      double* qj = q + j * m_;
      double s = 0.0;
      for (int i = k; i < m_; ++i) s += vk[i] * qj[i];
      s *= tau_(k);
      for (int i = k; i < m_; ++i) qj[i] -= s * vk[i];
    }
  }
  // t0 = Q1 y with R^T y = f: the minimum-norm solution, as it lies in range(W^T) = range(Q1).
  for (int i = 0; i < n_; ++i) {
    double s = f(i);
    for (int k = 0; k < i; ++k) s -= A_(k, i) * y_(k);
    y_(i) = s / A_(i, i);
  }
  out.t0.noalias() = Q1_ * y_;
  // The basis rule (header) on the projections (I - Q1 Q1^T) e_j onto null(W).
  int taken = 0;
  for (int j = 0; j < m_ && taken < r; ++j) {
    for (int i = 0; i < m_; ++i) {
      double s = 0.0;
      for (int c = 0; c < n_; ++c) s += Q1_(i, c) * Q1_(j, c);
      v_(i) = (i == j ? 1.0 : 0.0) - s;
    }
    orthogonalise(v_.data(), m_, out.N.data(), m_, taken);
    take_if_independent(v_.data(), m_, out.N.data(), m_, taken);
  }
  return taken == r ? Status::Ok : Status::Singular;
}

}  // namespace cdpr
