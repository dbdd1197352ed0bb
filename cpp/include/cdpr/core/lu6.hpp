// LU factorisation with partial pivoting of a 6 x 6 matrix, P A = L U, written out for the fixed
// size: Eigen's PartialPivLU runs its generic kernel even at fixed size, and the SOTDA and
// forward-geometry loops factorise several 6 x 6 matrices per control tick (docs/benchmarks.md). Header-only, allocation-free.
#pragma once
#include <cmath>
#include <utility>

#include "cdpr/core/types.hpp"

namespace cdpr {

class Lu6 {
 public:
  // Factorises A. Afterwards min_pivot() / max_pivot() are the smallest / largest |U_kk|; a
  // caller decides from them whether A is singular (a zero pivot leaves the factors unusable).
  void compute(const Mat6& A) {
    // U is kept row-major with whole rows updated: the entries left of the diagonal of every row
    // still to be eliminated are exactly zero, so updating all six columns changes nothing
    // there, and a fixed six-wide row operation compiles to three SIMD operations where a
    // row remainder of varying length did not. L lives apart and swaps with its rows.
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        u_[i][j] = A(i, j);
        l_[i][j] = 0.0;
      }
    for (int k = 0; k < 6; ++k) {
      int p = k;  // the row of the largest |entry| in column k, at or below the diagonal
      double best = std::fabs(u_[k][k]);
      for (int i = k + 1; i < 6; ++i) {
        const double v = std::fabs(u_[i][k]);
        if (v > best) {
          best = v;
          p = i;
        }
      }
      perm_[k] = p;
      if (p != k)
        for (int j = 0; j < 6; ++j) {
          std::swap(u_[k][j], u_[p][j]);
          std::swap(l_[k][j], l_[p][j]);
        }
      if (u_[k][k] == 0.0) continue;  // singular: min_pivot() is 0
      const double inv = 1.0 / u_[k][k];
      for (int i = k + 1; i < 6; ++i) {
        const double l = u_[i][k] * inv;  // L below the diagonal
        l_[i][k] = l;
        for (int j = 0; j < 6; ++j) u_[i][j] -= l * u_[k][j];  // trailing update (zeros left of k)
        u_[i][k] = 0.0;
      }
    }
    min_pivot_ = max_pivot_ = std::fabs(u_[0][0]);
    for (int k = 1; k < 6; ++k) {
      const double d = std::fabs(u_[k][k]);
      min_pivot_ = d < min_pivot_ ? d : min_pivot_;
      max_pivot_ = d > max_pivot_ ? d : max_pivot_;
    }
  }

  // x with A x = b.
  Vec6 solve(const Vec6& b) const {
    Vec6 x = b;
    for (int k = 0; k < 6; ++k) std::swap(x(k), x(perm_[k]));  // P b
    for (int i = 1; i < 6; ++i)                                 // L y = P b (unit diagonal)
      for (int k = 0; k < i; ++k) x(i) -= l_[i][k] * x(k);
    for (int i = 5; i >= 0; --i) {                              // U x = y
      for (int k = i + 1; k < 6; ++k) x(i) -= u_[i][k] * x(k);
      x(i) /= u_[i][i];
    }
    return x;
  }

  // y with A^T y = b: U^T z = b, L^T w = z, y = P^T w.
  Vec6 solve_transposed(const Vec6& b) const {
    Vec6 y = b;
    for (int i = 0; i < 6; ++i) {
      for (int k = 0; k < i; ++k) y(i) -= u_[k][i] * y(k);
      y(i) /= u_[i][i];
    }
    for (int i = 4; i >= 0; --i)
      for (int k = i + 1; k < 6; ++k) y(i) -= l_[k][i] * y(k);
    for (int k = 5; k >= 0; --k) std::swap(y(k), y(perm_[k]));
    return y;
  }

  double pivot(int k) const { return std::fabs(u_[k][k]); }  // |U_kk|
  double min_pivot() const { return min_pivot_; }
  double max_pivot() const { return max_pivot_; }

 private:
  alignas(16) double u_[6][6] = {{1, 0, 0, 0, 0, 0}, {0, 1, 0, 0, 0, 0}, {0, 0, 1, 0, 0, 0},
                                 {0, 0, 0, 1, 0, 0}, {0, 0, 0, 0, 1, 0}, {0, 0, 0, 0, 0, 1}};  // U, row-major
  alignas(16) double l_[6][6] = {};  // L below the diagonal (unit diagonal implied), row-major
  int perm_[6] = {0, 1, 2, 3, 4, 5};  // row k was swapped with row perm_[k] at step k
  double min_pivot_ = 1.0, max_pivot_ = 1.0;
};

}  // namespace cdpr
