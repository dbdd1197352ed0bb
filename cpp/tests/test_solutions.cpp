// The answers a caller keeps: feasible_set against the barycenter solver and against the bounds
// it names (each vertex's active cables on their bounds, every tension t0 + N lam within the
// limits); solve(..., TdaSolution&) against the real-time solve and the SOTDA details it trims;
// solve_path against pose-by-pose solves.
#include <cmath>
#include <random>

#include "cdpr/kinematics/geometry.hpp"
#include "cdpr/tda/feasible_set.hpp"
#include "cdpr/tda/solutions.hpp"
#include "harness.hpp"
#include "tda_redundant_robots.hpp"
#include "test_robots.hpp"

using namespace cdpr;

namespace {

// The vertices' own account of themselves: t = t0 + N lam, within the limits, with the r cables
// it names at the bounds it names (to the feasibility tolerance), and no two vertices alike.
void check_vertices(const Robot& robot, const FeasibleSet& fs) {
  const int m = robot.n_cables(), k = static_cast<int>(fs.vertices.cols());
  const double tol = 1e-7 * std::max(1.0, robot.t_max().maxCoeff());
  for (int v = 0; v < k; ++v) {
    const VecX t = fs.t0 + fs.N * fs.vertices.col(v);
    CHECK((t - fs.vertex_tensions.col(v)).cwiseAbs().maxCoeff() < tol);
    CHECK((t - robot.t_min()).minCoeff() > -tol);
    CHECK((robot.t_max() - t).minCoeff() > -tol);
    for (int j = 0; j < fs.active.rows(); ++j) {
      const int i = fs.active(j, v);
      CHECK(i >= 0 && i < m);
      const double bound = fs.bounds(j, v) == 0 ? robot.t_min()(i) : robot.t_max()(i);
      CHECK(std::fabs(t(i) - bound) < tol);
    }
  }
}

}  // namespace

TEST_CASE("feasible_set: the barycenter solver's set, each vertex on the bounds it names") {
  std::mt19937 rng(3);
  for (int extra = 0; extra <= 2; ++extra) {  // redundancy 2, 3, 4
    const Robot robot(extra == 0 ? cdpr_test::rowc_description() : cdpr_test::rowc_extra_cables_description(extra));
    const int n = robot.dof(), m = robot.n_cables(), r = m - n;
    BarycenterSolver bary(n, m);
    Geometry g(robot);
    TdaResult res(m);
    for (int trial = 0; trial < 15; ++trial) {
      const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.2, 0.05);
      VecN we = VecN::Zero(n);
      we(1) = 20.0 * trial;  // from feasible to empty
      const FeasibleSet fs = feasible_set(robot, VecX(q), VecX(we));
      update_geometry(robot, q, g);
      const VecN f = -(we + g.wg);
      const Status st = bary.solve(TdaProblem{g.W, f, robot.t_min(), robot.t_max()}, res);
      CHECK(fs.status == st);
      CHECK((fs.f - VecX(f)).cwiseAbs().maxCoeff() == 0.0);
      CHECK((fs.barycenter_tensions - res.tensions).cwiseAbs().maxCoeff() < 1e-9 * robot.t_max().maxCoeff());
      CHECK(fs.vertices.rows() == r && fs.vertices.cols() == bary.vertex_count());
      CHECK(fs.N.rows() == m && fs.N.cols() == r);
      CHECK((g.W * fs.N).cwiseAbs().maxCoeff() < 1e-9);           // N spans null(W)
      CHECK((g.W * fs.t0 - VecX(f)).cwiseAbs().maxCoeff() < 1e-9);  // t0 balances f
      check_vertices(robot, fs);
      if (st == Status::Ok) {
        CHECK(fs.dimension == r);  // these sets are full-dimensional
        CHECK(r == 2 ? fs.area > 0.0 && std::isnan(fs.volume) : fs.volume > 0.0 && std::isnan(fs.area));
      } else {
        CHECK(st == Status::Infeasible && fs.vertices.cols() == 0 && fs.dimension == -1);
      }
    }
  }
}

TEST_CASE("feasible_set: a singular pose and bad input are statuses with messages") {
  cdpr::RobotDescription d = cdpr_test::rowc_description();
  const Robot robot(d);
  VecX q = robot.home_pose();
  // P + b_1 onto the first exit point: cable 1 has zero length
  q.head<3>() = d.exit_points.col(0) - d.anchor_points.col(0);
  const FeasibleSet singular = feasible_set(robot, q, VecX::Zero(6));
  CHECK(singular.status == Status::Singular && singular.vertices.cols() == 0);
  CHECK(std::string(singular.message).find("zero length") != std::string::npos);
  CHECK(std::isnan(singular.barycenter(0)) && singular.barycenter_tensions.isZero());
  VecX bad = robot.home_pose();
  bad(2) = std::nan("");
  CHECK(feasible_set(robot, bad, VecX::Zero(6)).status == Status::InvalidInput);
  CHECK(std::string(feasible_set(robot, bad, VecX::Zero(6)).message).find("non-finite") != std::string::npos);
  CHECK(feasible_set(robot, robot.home_pose(), VecX::Zero(5)).status == Status::InvalidInput);
  CHECK(feasible_set(robot, VecX::Zero(7), VecX::Zero(6)).status == Status::InvalidInput);
}

TEST_CASE("solve into a TdaSolution: the real-time answer, with SOTDA's candidates trimmed") {
  const Robot robot(cdpr_test::rowc_description());
  TensionDistribution tda(robot);
  TdaSettings settings;
  settings.sotda.nu = 0.7;
  TdaResult res(8);
  VecN we = VecN::Zero(6);
  we(1) = 12.5;
  for (int mi = 0; mi < kTdaMethodCount; ++mi) {
    const auto method = static_cast<TdaMethod>(mi);
    TdaSolution kept;
    const Status st = solve(tda, method, robot.home_pose(), we, settings, kept);
    CHECK(kept.method == method && kept.result.status == st);
    CHECK(tda.solve(method, robot.home_pose(), we, settings, res) == st);
    CHECK((kept.result.tensions - res.tensions).cwiseAbs().maxCoeff() == 0.0);
    CHECK(kept.has_sotda == (method == TdaMethod::Sotda));
    CHECK(std::isnan(kept.margin) == (method != TdaMethod::OptimallySafe));
    if (!kept.has_sotda) continue;
    const SotdaResult& full = tda.sotda();
    const SotdaResult& s = kept.sotda;
    CHECK(s.count == full.count && s.count > 0 && s.candidate_points.cols() == s.count);
    CHECK((s.candidate_points - full.candidate_points.leftCols(s.count)).cwiseAbs().maxCoeff() == 0.0);
    CHECK((s.candidate_tensions - full.candidate_tensions.leftCols(s.count)).cwiseAbs().maxCoeff() == 0.0);
    CHECK((s.candidate_directional_displacements - full.candidate_directional_displacements.head(s.count)).cwiseAbs().maxCoeff() == 0.0);
    CHECK(s.directional_displacement_is == full.directional_displacement_is && s.directional_displacement_so == full.directional_displacement_so && s.chosen == full.chosen);
    CHECK((s.tensions_is - res.tensions).cwiseAbs().maxCoeff() == 0.0);
    CHECK((s.point_so - full.point_so).cwiseAbs().maxCoeff() == 0.0 && s.direction == full.direction);
    CHECK((s.small_wrench - full.small_wrench).cwiseAbs().maxCoeff() == 0.0);
  }
}

TEST_CASE("solve_path: pose-by-pose solves, messages once each, sizes checked") {
  const Robot robot(cdpr_test::rowc_description());
  TensionDistribution tda(robot);
  TdaSettings settings;
  const int N = 12;
  MatX poses(6, N), wrenches = MatX::Zero(6, N);
  for (int k = 0; k < N; ++k) {
    poses.col(k) = robot.home_pose();
    poses(0, k) += 0.05 * k;
    wrenches(1, k) = 40.0 * k;  // from feasible to empty
  }
  for (TdaMethod method : {TdaMethod::Barycenter, TdaMethod::Sotda, TdaMethod::Qp}) {
    PathSolution path;
    CHECK(solve_path(tda, method, poses, wrenches, settings, path) == Status::Ok);
    TdaResult res(8);
    int infeasible = 0;
    for (int k = 0; k < N; ++k) {
      const Status st = tda.solve(method, VecN(poses.col(k)), VecN(wrenches.col(k)), settings, res);
      CHECK(path.status[k] == st);
      infeasible += st == Status::Infeasible;
      CHECK((path.tensions.col(k) - res.tensions).cwiseAbs().maxCoeff() == 0.0);
      CHECK(path.residual(k) == res.residual && path.iterations(k) == res.iterations);
      CHECK(path.messages[path.message_index(k)] == res.message);
      CHECK(std::isnan(path.directional_displacement(k)) == (method != TdaMethod::Sotda));
      if (method == TdaMethod::Sotda) CHECK(path.directional_displacement(k) == tda.sotda().directional_displacement_is);
    }
    CHECK(infeasible > 0 && infeasible < N);
    CHECK(path.messages.size() == 2);  // "" and the infeasible one, each once
  }
  PathSolution bad;
  CHECK(solve_path(tda, TdaMethod::Qp, poses, wrenches.leftCols(3), settings, bad) == Status::InvalidInput);
  CHECK(bad.tensions.size() == 0);
}
