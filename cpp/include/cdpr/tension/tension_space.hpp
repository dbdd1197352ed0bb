// Tension space: every equilibrium tension set is t = t0 + N lam (conventions.md,
// "Tension space"): t0 = W^+ f, the minimum-norm particular solution, and N an orthonormal basis
// of null(W) (m x r, r = m - n).
//
// Deterministic basis rule: N's columns are the Gram-Schmidt orthonormalisation of the projections
// of e_1, e_2, ..., e_m onto null(W), taken in that order, skipping any whose part orthogonal to
// the columns already taken has norm below 1e-6. N therefore depends only on null(W), not on the
// factorisation, and the same W always gives the same N.
#pragma once
#include "cdpr/core/lu6.hpp"
#include "cdpr/core/status.hpp"
#include "cdpr/core/types.hpp"

namespace cdpr {

struct TensionSpace {
  VecX t0;             // W^+ f (m)
  MatX N;              // orthonormal null-space basis (m x r)
  int rank = 0;        // numerical rank of W
};

// Computes t0 and N by block elimination when the first n columns W_B of W are well conditioned
// (LU pivots within block_pivot_ratio: the usual case, and the cheaper one), else
// with a Householder QR of W^T (m x n): W^T = Q R, so W = R^T Q1^T with Q1 the first n columns
// of Q; t0 = Q1 R^-T f, and the projector onto null(W) is I - Q1 Q1^T. Both give the same t0
// and N (the basis rule makes N independent of the method) up to the rounding of the less
// accurate one (the QR's grows with W's condition, e.g. on badly scaled columns).
// Both are written out for the small sizes: Eigen's dynamic-size HouseholderQR spends most of
// its time there in overhead. Allocation-free after construction.
class TensionSpaceSolver {
 public:
  TensionSpaceSolver(int n, int m);
  // Singular if W has rank < n (some |R_kk| <= rank_tolerance * max_k |R_kk|: without column
  // pivoting, a row of W that depends on the previous ones gives R_kk = 0), InvalidInput
  // for wrong sizes or non-finite entries; Ok otherwise.
  Status compute(const MatX& W, const VecN& f, TensionSpace& out);
  double rank_tolerance = 1e-10;
  double block_pivot_ratio = 1e-2;  // block elimination when min |pivot| > this * max |pivot| of W_B

 private:
  // The fast path (file comment); false when W_B is ill-conditioned or n > 6.
  bool block_elimination(const MatX& W, const VecN& f, TensionSpace& out);
  int n_, m_;
  MatX A_;    // m x n: W^T, overwritten by R (upper triangle) during the factorisation
  MatX V_;    // m x n: the Householder vectors v_k (rows k..m-1 of column k)
  VecN tau_;  // H_k = I - tau_k v_k v_k^T
  MatX Q1_;   // m x n: the first n columns of Q = H_0 H_1 ... H_{n-1}
  VecX v_;
  VecN y_;
  Lu6 lu_;    // of W_B, padded to 6 x 6
  MatX Z_;    // m x r: null(W) basis from the block elimination, orthonormalised in place
  MatX G_;    // r x r: the basis rule's coordinates in Z_
  VecX a_;
};

}  // namespace cdpr
