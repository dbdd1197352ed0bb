// SOTDA on ROWC at X0 against the independent reference numbers (tests/data/rowc_x0.json, the
// same values as below), the real-time rule against "optimal" and a brute-force grid, and the
// allocation-free guarantee.
#include <cmath>
#include <random>
#include <string>

#include "alloc_counter.hpp"
#include "cdpr/tda/sotda.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;

namespace {
VecN rowc_we() {
  VecN we = VecN::Zero(6);
  we(1) = 50.0;
  return we;
}
}  // namespace

TEST_CASE("sotda: ROWC at X0 reproduces the reference SO and barycenter tensions") {
  const Robot robot(cdpr_test::rowc_description());
  SotdaSolver solver(robot);
  SotdaResult res(6, 8, 2, solver.capacity());
  SotdaSettings s;
  CHECK(solver.solve(robot.home_pose(), rowc_we(), s, res) == Status::Ok);
  // Reference (rowc_x0.json): sotda_vertices_tensions, barycenter_tensions, dpy values.
  const double so_ref[8] = {174.1556316760752, 52.370266096799575, 61.23932478643718, 200.00000000000003,
                            200.0, 61.239324786437024, 52.37026609679989, 174.15563167607522};
  const double bary_ref[8] = {154.67184690797268, 32.88648132869722, 36.0476013921092, 174.80827660567218,
                              174.808276605672, 36.04760139210916, 32.88648132869738, 154.67184690797285};
  for (int i = 0; i < 8; ++i) {
    CHECK_NEAR(res.tensions_so(i), so_ref[i], 1e-7);
    CHECK_NEAR(res.tensions_bary(i), bary_ref[i], 1e-7);
    CHECK_NEAR(res.tensions_is(i), bary_ref[i], 1e-7);  // nu = 0
  }
  CHECK_NEAR(res.directional_displacement_so, 0.01553818023322838, 1e-12);
  CHECK_NEAR(res.directional_displacement_bary, 0.01606586736459821, 1e-12);
  CHECK_NEAR(res.tensions_so(3), 200.0, 1e-9);  // cables 4 and 5 at t_max
  CHECK_NEAR(res.tensions_so(4), 200.0, 1e-9);
  CHECK(!res.fallback_used);
  CHECK(res.residual < 1e-9);
  // nu = 1 gives the SO solution, nu = 0.5 the midpoint in lam.
  s.nu = 0.5;
  solver.solve(robot.home_pose(), rowc_we(), s, res);
  CHECK(((res.tensions_is - 0.5 * (res.tensions_so + res.tensions_bary)).cwiseAbs().maxCoeff()) < 1e-9);
}

TEST_CASE("sotda: optimal <= vertices <= barycenter, and optimal beats a brute-force grid") {
  const Robot robot(cdpr_test::rowc_description());
  SotdaSolver solver(robot, 200 * 200);
  SotdaResult res(6, 8, 2, solver.capacity());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.2, 0.1);
    VecN we = VecN::Zero(6);
    we(0) = 10 * U(rng);
    we(1) = 50 * U(rng);
    we(2) = 10 * U(rng);
    SotdaSettings s;
    s.direction = Vec3(U(rng), U(rng), U(rng));
    const Status st = solver.solve(q, we, s, res);
    if (st != Status::Ok) continue;
    const double vertices = std::fabs(res.directional_displacement_so), bary = std::fabs(res.directional_displacement_bary);
    s.mode = SotdaMode::Optimal;
    CHECK(solver.solve(q, we, s, res) == Status::Ok);
    const double optimal = std::fabs(res.directional_displacement_so);
    s.mode = SotdaMode::Grid;
    s.grid = 200;
    CHECK(solver.solve(q, we, s, res) == Status::Ok);
    const double grid = std::fabs(res.directional_displacement_so);
    CHECK(res.count > 100);
    CHECK(optimal <= vertices + 1e-15);
    CHECK(optimal <= grid + 1e-15);
    CHECK(optimal <= bary + 1e-15);
  }
}

TEST_CASE("sotda: bad settings, infeasible limits, allocation-free") {
  const Robot robot(cdpr_test::rowc_description());
  SotdaSolver solver(robot);
  SotdaResult res(6, 8, 2, solver.capacity());
  SotdaSettings s;
  s.nu = 1.5;
  CHECK(solver.solve(robot.home_pose(), rowc_we(), s, res) == Status::InvalidInput);
  CHECK(std::string(res.message).find("nu") != std::string::npos);
  s.nu = 0.9;
  s.direction = Vec3(0.0, std::nan(""), 0.0);
  CHECK(solver.solve(robot.home_pose(), rowc_we(), s, res) == Status::InvalidInput);
  CHECK(std::string(res.message).find("direction") != std::string::npos);
  s.direction = Vec3::UnitY();
  s.mode = SotdaMode::Grid;
  s.grid = 1000;
  CHECK(solver.solve(robot.home_pose(), rowc_we(), s, res) == Status::InvalidInput);
  s.mode = SotdaMode::Vertices;
  VecN huge = rowc_we();
  huge(1) = 5000.0;  // no tension set within 10..200 N can hold that
  CHECK(solver.solve(robot.home_pose(), huge, s, res) == Status::Infeasible);
  CHECK(res.tensions_is.allFinite());
  CHECK(std::string(res.message).rfind("infeasible", 0) == 0);
  for (SotdaMode mode : {SotdaMode::Vertices, SotdaMode::AllVertices, SotdaMode::Grid, SotdaMode::Optimal}) {
    s.mode = mode;
    s.grid = 30;
    solver.solve(robot.home_pose(), rowc_we(), s, res);
    cdpr_test::AllocationScope scope;
    CHECK(solver.solve(robot.home_pose(), rowc_we(), s, res) == Status::Ok);
    CHECK(scope.count() == 0);
  }
}

TEST_CASE("sotda: the default direction is dw_e's force, else the pattern's axis (planar robots)") {
  // A planar robot moves in x-z: d = y_b would have no component there (InvalidInput).
  const Robot robot(cdpr_test::planar4_description());
  SotdaSolver solver(robot);
  SotdaResult res(3, 4, 1, solver.capacity());
  SotdaSettings s;
  VecN we = VecN::Zero(3);
  we << 3.0, -4.0, 0.5;  // [fx, fz, m_y]
  CHECK(solver.solve(robot.home_pose(), we, s, res) == Status::Ok);
  CHECK(std::string(res.message).empty());
  CHECK_NEAR(res.direction.x(), 0.6, 1e-15);  // (3, 0, -4) / 5
  CHECK_NEAR(res.direction.y(), 0.0, 0.0);
  CHECK_NEAR(res.direction.z(), -0.8, 1e-15);
  // d^T dp of the SO solution along that d, recomputed from its dX: dX = [dx, dz, dtheta].
  CHECK_NEAR(res.directional_displacement_so, 0.6 * res.displacement_so(0) - 0.8 * res.displacement_so(1), 1e-15);
  // No force at all (a pure moment): the pattern's default axis, x_b.
  we << 0.0, 0.0, 0.5;
  CHECK(solver.solve(robot.home_pose(), we, s, res) == Status::Ok);
  CHECK(res.direction == default_direction(MotionPattern::Planar1R2T));
  CHECK(res.direction == Vec3::UnitX());
  // A given direction out of the plane is still an error, with a reason.
  s.direction = Vec3::UnitY();
  CHECK(solver.solve(robot.home_pose(), we, s, res) == Status::InvalidInput);
  CHECK(std::string(res.message).find("direction") != std::string::npos);
  // ROWC: w_e along y gives d = y_b, the seed's choice.
  const Robot rowc(cdpr_test::rowc_description());
  SotdaSolver rowc_solver(rowc);
  SotdaResult r6(6, 8, 2, rowc_solver.capacity());
  CHECK(rowc_solver.solve(rowc.home_pose(), rowc_we(), SotdaSettings{}, r6) == Status::Ok);
  CHECK(r6.direction == Vec3::UnitY());
}
