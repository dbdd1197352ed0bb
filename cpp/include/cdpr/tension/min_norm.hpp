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
    const Eigen::Index n = W.rows();
    if (n < 1 || n > kMaxDof) return Status::InvalidInput;
    n_ = static_cast<int>(n);
    // G = W W^T, lower triangle, then its Cholesky factor in place (n <= 6: written out)
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j <= i; ++j) L_[i][j] = W.row(i).dot(W.row(j));
    double lmax = 0.0, lmin = INFINITY;
    for (int j = 0; j < n_; ++j) {
      double d = L_[j][j];
      for (int k = 0; k < j; ++k) d -= L_[j][k] * L_[j][k];
      const double ljj = d > 0.0 ? std::sqrt(d) : 0.0;
      L_[j][j] = ljj;
      lmax = std::fmax(lmax, ljj);
      lmin = std::fmin(lmin, ljj);
      if (ljj == 0.0) break;
      for (int i = j + 1; i < n_; ++i) {
        double s = L_[i][j];
        for (int k = 0; k < j; ++k) s -= L_[i][k] * L_[j][k];
        L_[i][j] = s / ljj;
      }
    }
    well_ = lmin >= kWellConditioned * lmax;
    return lmax > 0.0 && lmin > rank_tolerance * lmax ? Status::Ok : Status::Singular;
  }
  bool well_conditioned() const { return well_; }

  // out = t + W^T (W W^T)^-1 (f - W t), after factor(W) returned Ok. out may alias t.
  void project(const MatX& W, const VecN& f, const VecX& t, VecX& out) const {
    double y[kMaxDof];
    for (int i = 0; i < n_; ++i) y[i] = f(i) - W.row(i).dot(t);
    for (int i = 0; i < n_; ++i) {  // L z = y, then L^T y = z
      for (int k = 0; k < i; ++k) y[i] -= L_[i][k] * y[k];
      y[i] /= L_[i][i];
    }
    for (int i = n_ - 1; i >= 0; --i) {
      for (int k = i + 1; k < n_; ++k) y[i] -= L_[k][i] * y[k];
      y[i] /= L_[i][i];
    }
    if (&out != &t) out = t;
    for (int i = 0; i < n_; ++i) out.noalias() += y[i] * W.row(i).transpose();
  }

 private:
  int n_ = 0;
  bool well_ = false;
  double L_[kMaxDof][kMaxDof] = {};
};

}  // namespace cdpr
