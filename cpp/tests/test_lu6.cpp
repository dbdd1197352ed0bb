// Lu6 (the fixed-size 6 x 6 LU) against Eigen's PartialPivLU and the residual A x - b.
#include <random>

#include "cdpr/core/lu6.hpp"
#include "harness.hpp"

using namespace cdpr;

TEST_CASE("lu6: solves and transposed solves match Eigen, singular matrices show a zero pivot") {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst = 0.0, worst_t = 0.0, worst_res = 0.0;
  Lu6 lu;
  for (int trial = 0; trial < 500; ++trial) {
    Mat6 A;
    for (int i = 0; i < 36; ++i) A(i) = U(rng) * (trial % 5 == 0 ? 1e4 : 1.0);  // some stiffness-scaled
    if (trial % 7 == 0) A.row(trial % 6).swap(A.row((trial + 3) % 6));
    Vec6 b;
    for (int i = 0; i < 6; ++i) b(i) = U(rng);
    lu.compute(A);
    const Eigen::PartialPivLU<Mat6> ref(A);
    const Mat6 At = A.transpose();
    const Eigen::PartialPivLU<Mat6> ref_t(At);
    const Vec6 x = lu.solve(b), y = lu.solve_transposed(b);
    const double scale = 1.0 + ref.solve(b).norm();
    worst = std::fmax(worst, (x - ref.solve(b)).norm() / scale);
    worst_t = std::fmax(worst_t, (y - ref_t.solve(b)).norm() / (1.0 + ref_t.solve(b).norm()));
    worst_res = std::fmax(worst_res, (A * x - b).norm() / (A.norm() * x.norm() + b.norm()));
  }
  std::printf("  lu6 vs Eigen: solve %.2e, transposed %.2e (relative), residual %.2e\n", worst, worst_t, worst_res);
  CHECK(worst < 1e-9);
  CHECK(worst_t < 1e-9);
  CHECK(worst_res < 1e-14);
  Mat6 S = Mat6::Identity();
  S.col(4) = S.col(1) + 2.0 * S.col(3);  // rank 5
  lu.compute(S);
  CHECK(lu.min_pivot() < 1e-15 * lu.max_pivot());
  lu.compute(Mat6::Zero());
  CHECK(lu.min_pivot() == 0.0);
}
