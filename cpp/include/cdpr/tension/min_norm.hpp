// The point of {t : W t = f} nearest a given t (conventions.md, "Tension space"):
//     x = t + W^T (W W^T)^-1 (f - W t),
// by a Cholesky factorisation of the n x n Gram matrix W W^T = L L^T (n <= 6), without the
// orthonormal null-space basis: the closed-form family's whole cost (tda/closed_form.hpp,
// tda/puncture.hpp). t = 0 gives t0 = W^+ f, t = t_m Pott's closed form t0 + N N^T t_m.
//
// Rank: for W^T = Q R (the tension space's QR), W W^T = R^T R, so L = R^T up to signs and the
// rank rule is the QR's: rank(W) < n when some L_kk <= rank_tolerance * max_k L_kk. Accuracy: the
// normal equations square W's condition number, so factor() reports well_conditioned() false
// when min L_kk / max L_kk < kWellConditioned (cond(W) above 1e6) and a caller then takes the
// QR path (TensionSpaceSolver), whose error grows with cond(W) only. Allocation-free.
#pragma once
#include <algorithm>
#include <cmath>

#include "cdpr/core/status.hpp"
#include "cdpr/core/types.hpp"

namespace cdpr {

class MinNormProjector {
 public:
  static constexpr double kWellConditioned = 1e-6;  // min L_kk / max L_kk (= 1 / cond(W))
  double rank_tolerance = 1e-10;                    // as TensionSpaceSolver's

  // Factorises W W^T (W: n x m, n <= 6). Singular when rank(W) < n, InvalidInput for n > 6.
  Status factor(const MatX& W) {
    switch (W.rows()) {  // the size at compile time, so that the small loops unroll
      case 6: return factor_n<6>(W);
      case 5: return factor_n<5>(W);
      case 4: return factor_n<4>(W);
      case 3: return factor_n<3>(W);
      case 2: return factor_n<2>(W);
      case 1: return factor_n<1>(W);
      default: return Status::InvalidInput;
    }
  }
  bool well_conditioned() const { return well_; }

  // out = t + W^T (W W^T)^-1 (f - W t), after factor(W) returned Ok. out may alias t.
  void project(const MatX& W, const VecN& f, const VecX& t, VecX& out) const {
    switch (n_) {
      case 6: return project_n<6>(W, f, t, out);
      case 5: return project_n<5>(W, f, t, out);
      case 4: return project_n<4>(W, f, t, out);
      case 3: return project_n<3>(W, f, t, out);
      case 2: return project_n<2>(W, f, t, out);
      default: return project_n<1>(W, f, t, out);
    }
  }

 private:
  template <int N>
  Status factor_n(const MatX& W) {
    n_ = N;
    // G = W W^T = sum_c w_c w_c^T over W's contiguous columns (lower triangle), then its Cholesky
    // factor in place
    double G[N][N] = {};
    const double* w = W.data();
    for (Eigen::Index c = 0; c < W.cols(); ++c, w += N)
      for (int i = 0; i < N; ++i)
        for (int j = 0; j <= i; ++j) G[i][j] += w[i] * w[j];
    double lmax = 0.0, lmin = INFINITY;
    for (int j = 0; j < N; ++j) {
      double d = G[j][j];
      for (int k = 0; k < j; ++k) d -= L_[j][k] * L_[j][k];
      const double ljj = d > 0.0 ? std::sqrt(d) : 0.0;
      L_[j][j] = ljj;
      lmax = std::max(lmax, ljj);  // std::max, min: inlined (fmax and fmin are libm calls)
      lmin = std::min(lmin, ljj);
      if (ljj == 0.0) break;
      for (int i = j + 1; i < N; ++i) {
        double v = G[i][j];
        for (int k = 0; k < j; ++k) v -= L_[i][k] * L_[j][k];
        L_[i][j] = v / ljj;
      }
    }
    well_ = lmin >= kWellConditioned * lmax;
    return lmax > 0.0 && lmin > rank_tolerance * lmax ? Status::Ok : Status::Singular;
  }

  template <int N>
  void project_n(const MatX& W, const VecN& f, const VecX& t, VecX& out) const {
    double y[N];
    for (int i = 0; i < N; ++i) y[i] = f(i);
    const double* w = W.data();
    for (Eigen::Index c = 0; c < W.cols(); ++c, w += N)
      for (int i = 0; i < N; ++i) y[i] -= w[i] * t(c);
    for (int i = 0; i < N; ++i) {  // L z = y, then L^T y = z
      for (int k = 0; k < i; ++k) y[i] -= L_[i][k] * y[k];
      y[i] /= L_[i][i];
    }
    for (int i = N - 1; i >= 0; --i) {
      for (int k = i + 1; k < N; ++k) y[i] -= L_[k][i] * y[k];
      y[i] /= L_[i][i];
    }
    if (&out != &t) out = t;
    w = W.data();
    for (Eigen::Index c = 0; c < W.cols(); ++c, w += N) {
      double v = 0.0;
      for (int i = 0; i < N; ++i) v += w[i] * y[i];
      out(c) += v;
    }
  }

  int n_ = 0;
  bool well_ = false;
  double L_[kMaxDof][kMaxDof] = {};
};

}  // namespace cdpr
