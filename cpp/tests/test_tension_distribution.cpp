// The real-time entry point: every method on ROWC poses and wrenches, checked for equilibrium and
// limits on every Ok result, never Ok when infeasible, and allocation-free for every method.
#include <random>

#include "alloc_counter.hpp"
#include "cdpr/tda/tension_distribution.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;

TEST_CASE("tension distribution: every method, Ok results in equilibrium and within limits") {
  const Robot robot(cdpr_test::rowc_description());
  TensionDistribution tda(robot);
  TdaSettings settings;
  TdaResult res(8);
  Geometry g(robot);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int ok_count[kTdaMethodCount] = {0};
  for (int k = 0; k < 60; ++k) {
    const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.3, 0.1);
    VecN we(6);
    for (int i = 0; i < 6; ++i) we(i) = (i < 3 ? 60.0 : 3.0) * U(rng);
    update_geometry(robot, q, g);
    const VecN f = -(we + g.wg);
    for (int mi = 0; mi < kTdaMethodCount; ++mi) {
      const auto method = static_cast<TdaMethod>(mi);
      const Status st = tda.solve(method, q, we, settings, res);
      CHECK(res.tensions.allFinite());
      const double rel = (g.W * res.tensions - VecX(f)).norm() / std::max(1.0, f.norm());
      if (st == Status::Ok) {
        ++ok_count[mi];
        CHECK(rel < 1e-9);
        CHECK((res.tensions - robot.t_min()).minCoeff() >= -1e-9);
        CHECK((robot.t_max() - res.tensions).minCoeff() >= -1e-9);
        CHECK(res.bound_violation <= 1e-9);
      }
      CHECK(std::fabs(res.residual - (g.W * res.tensions - VecX(f)).norm()) < 1e-9);
    }
    // Every exact method agrees on feasibility with the barycenter (the polygon).
    const bool feasible = tda.solve(TdaMethod::Barycenter, q, we, settings, res) == Status::Ok;
    for (TdaMethod m : {TdaMethod::Qp, TdaMethod::Lp, TdaMethod::OptimallySafe, TdaMethod::Sotda})
      CHECK((tda.solve(m, q, we, settings, res) == Status::Ok) == feasible);
  }
  for (int mi = 0; mi < kTdaMethodCount; ++mi) {
    if (ok_count[mi] == 0) std::printf("    method %s never Ok\n", to_string(static_cast<TdaMethod>(mi)));
    CHECK(ok_count[mi] > 0);
  }
}

TEST_CASE("tension distribution: infeasible and bad input, allocation-free for every method") {
  const Robot robot(cdpr_test::rowc_description());
  TensionDistribution tda(robot);
  TdaSettings settings;
  TdaResult res(8);
  VecN we = VecN::Zero(6);
  we(1) = 50.0;
  for (int mi = 0; mi < kTdaMethodCount; ++mi) {
    const auto method = static_cast<TdaMethod>(mi);
    tda.solve(method, robot.home_pose(), we, settings, res);
    {
      cdpr_test::AllocationScope scope;
      tda.solve(method, robot.home_pose(), we, settings, res);
      if (scope.count() != 0) std::printf("    %s allocated %zu times\n", to_string(method), scope.count());
      CHECK(scope.count() == 0);
    }
    VecN huge = we;
    huge(1) = 4000.0;
    CHECK(tda.solve(method, robot.home_pose(), huge, settings, res) != Status::Ok);
    VecN bad = robot.home_pose();
    bad(2) = std::nan("");
    CHECK(tda.solve(method, bad, we, settings, res) == Status::InvalidInput);
    VecN short_w = VecN::Zero(3);
    CHECK(tda.solve(method, robot.home_pose(), short_w, settings, res) == Status::InvalidInput);
  }
  // A good solve followed by a bad one: the bad one returns zeros, never the previous tensions.
  for (int mi = 0; mi < kTdaMethodCount; ++mi) {
    const auto method = static_cast<TdaMethod>(mi);
    CHECK(tda.solve(method, robot.home_pose(), we, settings, res) == Status::Ok);
    VecN on_exit(6);
    on_exit << 3.0 - 0.1, 0.14 + 0.05, 1.5 + 0.15, 0, 0, 0;  // anchor 1 on exit point 1
    CHECK(tda.solve(method, on_exit, we, settings, res) == Status::Singular);
    CHECK(res.tensions.cwiseAbs().maxCoeff() == 0.0);
    CHECK(tda.solve(method, robot.home_pose(), we, settings, res) == Status::Ok);
    VecN nan_pose = robot.home_pose();
    nan_pose(0) = std::nan("");
    CHECK(tda.solve(method, nan_pose, we, settings, res) == Status::InvalidInput);
    CHECK(res.tensions.cwiseAbs().maxCoeff() == 0.0);
  }
  settings.sotda.grid = 1000;
  settings.sotda.mode = SotdaMode::Grid;
  CHECK(tda.solve(TdaMethod::Sotda, robot.home_pose(), we, settings, res) == Status::InvalidInput);
  CHECK(res.tensions.cwiseAbs().maxCoeff() == 0.0 && tda.sotda().tensions_so.cwiseAbs().maxCoeff() == 0.0);
  TdaMethod m;
  CHECK(tda_method_from_string("optimally_safe", m) && m == TdaMethod::OptimallySafe);
  CHECK(!tda_method_from_string("nope", m));
}

TEST_CASE("tension distribution: a given geometry gives the pose call's tensions; wrong geometry is named") {
  const Robot robot(cdpr_test::rowc_offset_description());
  TensionDistribution tda(robot);
  TdaSettings settings;
  settings.sotda.nu = 0.7;
  TdaResult from_pose(8), from_geometry(8);
  Geometry g(robot);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.3, 0.1);
    VecN we(6);
    for (int i = 0; i < 6; ++i) we(i) = (i < 3 ? 40.0 : 2.0) * U(rng);
    CHECK(update_geometry(robot, q, g) == Status::Ok);
    for (int mi = 0; mi < kTdaMethodCount; ++mi) {
      const auto method = static_cast<TdaMethod>(mi);
      const Status a = tda.solve(method, q, we, settings, from_pose);
      cdpr_test::AllocationScope scope;
      const Status b = tda.solve(method, g, we, settings, from_geometry);
      CHECK(scope.count() == 0);
      CHECK(a == b);
      worst = std::fmax(worst, (from_pose.tensions - from_geometry.tensions).cwiseAbs().maxCoeff());
    }
  }
  CHECK(worst == 0.0);  // the same computation on the same numbers
  // A geometry of another robot (3 cables) or with a NaN is InvalidInput, tensions zero.
  RobotDescription d = cdpr_test::rowc_description();
  d.pattern = MotionPattern::Point3T;
  d.exit_points = d.exit_points.leftCols(3).eval();
  d.anchor_points = Mat3X::Zero(3, 3);
  d.t_min = d.t_min.head(3).eval();
  d.t_max = d.t_max.head(3).eval();
  d.ES = d.ES.head(3).eval();
  d.l_extra = d.l_extra.head(3).eval();
  d.inertia.setZero();
  d.home_pose = d.home_pose.head(3).eval();
  const Robot other(d);
  Geometry g_other(other);
  update_geometry(other, other.home_pose(), g_other);
  const VecN we = VecN::Zero(6);
  CHECK(tda.solve(TdaMethod::Sotda, g_other, we, settings, from_geometry) == Status::InvalidInput);
  CHECK(from_geometry.tensions.norm() == 0.0);
  update_geometry(robot, robot.home_pose(), g);
  g.W(0, 0) = std::nan("");
  for (int mi = 0; mi < kTdaMethodCount; ++mi)
    CHECK(tda.solve(static_cast<TdaMethod>(mi), g, we, settings, from_geometry) == Status::InvalidInput);
  CHECK(from_geometry.tensions.norm() == 0.0);
}
