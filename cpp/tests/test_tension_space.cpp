// t0 = W^+ f and the canonical null-space basis N against an SVD-based pseudo-inverse and the
// basis rule of tension_space.hpp, computed here independently.
#include <random>

#include "alloc_counter.hpp"
#include "cdpr/tension/tension_space.hpp"
#include "harness.hpp"

using namespace cdpr;

TEST_CASE("tension space: t0 is the SVD pseudo-inverse solution, N orthonormal and canonical") {
  std::mt19937 rng(11);
  std::normal_distribution<double> G;
  for (int n : {2, 3, 6}) {
    for (int r : {1, 2, 3}) {
      const int m = n + r;
      TensionSpaceSolver solver(n, m), qr_only(n, m);
      qr_only.block_pivot_ratio = 2.0;  // never met: always the Householder QR
      TensionSpace ts{VecX(m), MatX(m, r), 0}, ts_qr{VecX(m), MatX(m, r), 0};
      for (int k = 0; k < 30; ++k) {
        MatX W(n, m);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < m; ++j) W(i, j) = G(rng);
        // Some cases with a singular or ill-conditioned first n columns (the QR fallback).
        if (k % 5 == 1) W.col(n - 1) = W.col(0);
        if (k % 5 == 2) W.col(0) *= 1e-5;
        VecN f(n);
        for (int i = 0; i < n; ++i) f(i) = 10.0 * G(rng);
        CHECK(solver.compute(W, f, ts) == Status::Ok);
        CHECK(ts.rank == n);
        Eigen::JacobiSVD<MatX> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const VecX t0_ref = svd.solve(VecX(f));
        CHECK((ts.t0 - t0_ref).norm() < 1e-10 * (1.0 + t0_ref.norm()));
        CHECK((W * ts.N).norm() < 1e-12);
        CHECK((ts.N.transpose() * ts.N - MatX::Identity(r, r)).norm() < 1e-12);
        // The basis depends only on null(W): the same from a different factorisation (SVD's V2),
        // by the rule "Gram-Schmidt on the projections of e_1, e_2, ...".
        const MatX V2 = svd.matrixV().rightCols(r);
        const MatX P = V2 * V2.transpose();
        MatX Nref(m, 0);
        for (int j = 0; j < m && Nref.cols() < r; ++j) {
          VecX v = P.col(j);
          if (Nref.cols() > 0) v -= Nref * (Nref.transpose() * v);
          if (v.norm() < 1e-6) continue;
          Nref.conservativeResize(m, Nref.cols() + 1);
          Nref.col(Nref.cols() - 1) = v.normalized();
        }
        CHECK((ts.N - Nref).norm() < 1e-9);
        // Block elimination and QR agree.
        CHECK(qr_only.compute(W, f, ts_qr) == Status::Ok);
        CHECK((ts_qr.N - ts.N).norm() < 1e-11);
        CHECK((ts_qr.t0 - ts.t0).norm() < 1e-11 * (1.0 + ts.t0.norm()));
        // Scaling a row of W (same null space) gives the same N.
        MatX W2 = W;
        W2.row(0) *= 3.0;
        TensionSpace ts2{VecX(m), MatX(m, r), 0};
        solver.compute(W2, f, ts2);
        CHECK((ts2.N - ts.N).norm() < 1e-9);
      }
    }
  }
}

TEST_CASE("tension space: singular W, bad sizes and NaN are reported, no allocation") {
  TensionSpaceSolver solver(3, 5);
  TensionSpace ts{VecX(5), MatX(5, 2), 0};
  MatX W(3, 5);
  W << 1, 0, 0, 1, 1,  //
      0, 1, 0, 1, -1,  //
      1, 1, 0, 2, 0;   // row 3 = row 1 + row 2
  VecN f(3);
  f << 1, 2, 3;
  CHECK(solver.compute(W, f, ts) == Status::Singular);
  CHECK(ts.rank == 2);
  W(2, 2) = 1.0;
  {
    solver.compute(W, f, ts);
    cdpr_test::AllocationScope scope;
    CHECK(solver.compute(W, f, ts) == Status::Ok);
    CHECK(scope.count() == 0);
  }
  VecN f_bad(2);
  f_bad << 1, 2;
  CHECK(solver.compute(W, f_bad, ts) == Status::InvalidInput);
  W(0, 0) = std::nan("");
  CHECK(solver.compute(W, f, ts) == Status::InvalidInput);
}
