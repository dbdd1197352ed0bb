// LU factorisation with partial pivoting of a 6 x 6 matrix, P A = L U, written out for the fixed
// size: Eigen's PartialPivLU runs its generic kernel even at fixed size, about 1.6k instructions
// per factorisation, and the SOTDA and forward-geometry loops factorise several 6 x 6 matrices
// per control tick. Header-only, allocation-free.
#pragma once
#include <cmath>
#include <utility>

#include "cdpr/types.hpp"

namespace cdpr {

class Lu6 {
 public:
  // Factorises A. Afterwards min_pivot() / max_pivot() are the smallest / largest |U_kk|; a
  // caller decides from them whether A is singular (a zero pivot leaves the factors unusable).
  void compute(const Mat6& A) {
    double a[6][6];  // row-major local copy: no aliasing with members, rows swap as blocks
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) a[i][j] = A(i, j);
    for (int k = 0; k < 6; ++k) {
      int p = k;  // the row of the largest |entry| in column k, at or below the diagonal
      double best = std::fabs(a[k][k]);
      for (int i = k + 1; i < 6; ++i) {
        const double v = std::fabs(a[i][k]);
        if (v > best) {
          best = v;
          p = i;
        }
      }
      perm_[k] = p;
      if (p != k)
        for (int j = 0; j < 6; ++j) std::swap(a[k][j], a[p][j]);
      if (a[k][k] == 0.0) continue;  // singular: min_pivot() is 0
      const double inv = 1.0 / a[k][k];
      for (int i = k + 1; i < 6; ++i) {
        const double l = a[i][k] * inv;  // L below the diagonal
        a[i][k] = l;
        for (int j = k + 1; j < 6; ++j) a[i][j] -= l * a[k][j];  // trailing update
      }
    }
    min_pivot_ = max_pivot_ = std::fabs(a[0][0]);
    for (int k = 1; k < 6; ++k) {
      min_pivot_ = std::fmin(min_pivot_, std::fabs(a[k][k]));
      max_pivot_ = std::fmax(max_pivot_, std::fabs(a[k][k]));
    }
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) lu_(i, j) = a[i][j];
  }

  // x with A x = b.
  Vec6 solve(const Vec6& b) const {
    Vec6 x = b;
    for (int k = 0; k < 6; ++k) std::swap(x(k), x(perm_[k]));  // P b
    for (int i = 1; i < 6; ++i)                                 // L y = P b (unit diagonal)
      for (int k = 0; k < i; ++k) x(i) -= lu_(i, k) * x(k);
    for (int i = 5; i >= 0; --i) {                              // U x = y
      for (int k = i + 1; k < 6; ++k) x(i) -= lu_(i, k) * x(k);
      x(i) /= lu_(i, i);
    }
    return x;
  }

  // y with A^T y = b: U^T z = b, L^T w = z, y = P^T w.
  Vec6 solve_transposed(const Vec6& b) const {
    Vec6 y = b;
    for (int i = 0; i < 6; ++i) {
      for (int k = 0; k < i; ++k) y(i) -= lu_(k, i) * y(k);
      y(i) /= lu_(i, i);
    }
    for (int i = 4; i >= 0; --i)
      for (int k = i + 1; k < 6; ++k) y(i) -= lu_(k, i) * y(k);
    for (int k = 5; k >= 0; --k) std::swap(y(k), y(perm_[k]));
    return y;
  }

  double min_pivot() const { return min_pivot_; }
  double max_pivot() const { return max_pivot_; }

 private:
  Mat6 lu_ = Mat6::Identity();
  int perm_[6] = {0, 1, 2, 3, 4, 5};  // row k was swapped with row perm_[k] at step k
  double min_pivot_ = 1.0, max_pivot_ = 1.0;
};

}  // namespace cdpr
