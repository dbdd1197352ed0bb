// The workspace evaluator: its margin is the optimally-safe LP's for each wrench (the smallest
// over a set), its load quantities are SOTDA's, every evaluate() call is allocation-free, and bad
// input gets a named status.
#include <cmath>
#include <cstdio>

#include "alloc_counter.hpp"
#include "cdpr/tda/tension_distribution.hpp"
#include "cdpr/workspace/workspace.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;

TEST_CASE("workspace: the margin is the smallest optimally-safe margin over the wrench set") {
  const Robot robot(cdpr_test::rowc_description());
  WorkspaceEvaluator ws(robot);
  TensionDistribution tda(robot);
  TdaSettings tda_settings;
  TdaResult res(8);
  MatX wrenches = MatX::Zero(6, 3);
  wrenches(1, 0) = 12.5;
  wrenches(1, 1) = 50.0;
  wrenches(0, 2) = -20.0;
  const VecN load = wrenches.col(0);
  WorkspaceSettings settings;
  settings.sotda = settings.closure = settings.set_size = settings.stiffness = true;
  WorkspacePoint point;
  for (double x : {0.4, 1.0, 1.5, 2.2, 2.8}) {
    VecN pose = robot.home_pose();
    pose(0) = x;
    CHECK(ws.evaluate(pose, wrenches, load, settings, point) == Status::Ok);
    double smallest = INFINITY;
    int limiting = -1;
    for (int j = 0; j < 3; ++j) {
      tda.solve(TdaMethod::OptimallySafe, pose, VecN(wrenches.col(j)), tda_settings, res);
      if (tda.optimally_safe_solver().margin() < smallest) {
        smallest = tda.optimally_safe_solver().margin();
        limiting = j;
      }
    }
    CHECK_NEAR(point.margin, smallest, 1e-12 * 200.0);
    CHECK(point.limiting_wrench == limiting);
    CHECK(point.feasible == (smallest >= -1e-9 * 200.0));
    if (tda.solve(TdaMethod::Sotda, pose, load, tda_settings, res) == Status::Ok) {
      CHECK(point.directional_displacement_so == tda.sotda().directional_displacement_so);
      CHECK(point.directional_displacement_bary == tda.sotda().directional_displacement_bary);
    }
    CHECK(point.closure > 0.0 && point.closure <= 1.0);  // ROWC is fully constrained at these poses
  }
}

TEST_CASE("workspace: evaluate() is allocation-free; bad input is named") {
  const Robot robot(cdpr_test::rowc_description());
  WorkspaceEvaluator ws(robot);
  MatX wrenches = MatX::Zero(6, 2);
  wrenches(1, 1) = 12.5;
  const VecN load = wrenches.col(1);
  WorkspaceSettings settings;
  settings.sotda = settings.closure = settings.set_size = settings.stiffness = settings.rule_gap = true;
  WorkspacePoint point;
  ws.evaluate(robot.home_pose(), wrenches, load, settings, point);
  {
    cdpr_test::AllocationScope scope;
    for (double x : {0.2, 1.5, 2.9, 10.0}) {
      VecN pose = robot.home_pose();
      pose(0) = x;
      ws.evaluate(pose, wrenches, load, settings, point);
    }
    if (scope.count() != 0) std::printf("    evaluate allocated %zu times\n", scope.count());
    CHECK(scope.count() == 0);
  }
  VecN bad = robot.home_pose();
  bad(2) = std::nan("");
  CHECK(ws.evaluate(bad, wrenches, load, settings, point) == Status::InvalidInput);
  CHECK(point.message[0] != '\0' && !point.feasible);
  MatX short_set = MatX::Zero(3, 1);
  CHECK(ws.evaluate(robot.home_pose(), short_set, load, settings, point) == Status::InvalidInput);
  MatX nan_set = wrenches;
  nan_set(0, 0) = std::nan("");
  CHECK(ws.evaluate(robot.home_pose(), nan_set, load, settings, point) == Status::InvalidInput);
  VecN at_exit = robot.home_pose();  // platform anchor on an exit point: a zero-length cable
  at_exit.head(3) = robot.exit_points().col(0) - robot.anchor_points().col(0);
  CHECK(ws.evaluate(at_exit, wrenches, load, settings, point) == Status::Singular);
  CHECK(std::isnan(point.margin) && !point.feasible);
}
