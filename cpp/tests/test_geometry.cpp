#include <random>

#include "alloc_counter.hpp"
#include "cdpr/kinematics/forward_geometry.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;

TEST_CASE("pose: rpy round trip and R = Rz Ry Rx") {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  for (int k = 0; k < 200; ++k) {
    const Vec3 a(U(rng), U(rng), U(rng));
    const Mat3 R = rotation_from_rpy(a(0), a(1), a(2));
    const Mat3 R_ref = (Eigen::AngleAxisd(a(2), Vec3::UnitZ()) * Eigen::AngleAxisd(a(1), Vec3::UnitY()) *
                        Eigen::AngleAxisd(a(0), Vec3::UnitX()))
                           .toRotationMatrix();
    CHECK((R - R_ref).norm() < 1e-14);
    CHECK((rpy_from_rotation(R) - a).norm() < 1e-12);
  }
}

TEST_CASE("pose: quaternion, exp and log of SO(3)") {
  std::mt19937 rng(2);
  std::normal_distribution<double> G;
  for (int k = 0; k < 200; ++k) {
    Eigen::Quaterniond q(G(rng), G(rng), G(rng), G(rng));
    q.normalize();
    CHECK((rotation_from_quaternion(q.w(), q.x(), q.y(), q.z()) - q.toRotationMatrix()).norm() < 1e-14);
    const double s = k % 2 ? 1.0 + 1e-3 * G(rng) : std::exp(3.0 * G(rng));  // off the unit sphere: R(q / |q|)
    CHECK((rotation_from_quaternion(s * q.w(), s * q.x(), s * q.y(), s * q.z()) - q.toRotationMatrix()).norm() < 1e-14);
    Vec3 w(G(rng), G(rng), G(rng));
    w *= (k % 4 == 0 ? 1e-9 : 3.0) / w.norm();  // tiny and large angles (< pi)
    const Mat3 R = exp_so3(w);
    CHECK((R - Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()).norm() < 1e-13);
    CHECK((log_so3(R) - w).norm() < 1e-9 * (1.0 + w.norm()));
  }
  CHECK(rotation_from_quaternion(0.0, 0.0, 0.0, 0.0) == Mat3::Identity());
  const Vec3 w_pi(0.0, M_PI, 0.0);  // angle exactly pi
  CHECK((exp_so3(log_so3(exp_so3(w_pi))) - exp_so3(w_pi)).norm() < 1e-9);
}

TEST_CASE("geometry: ROWC at X0 matches the conventions' formulas by hand") {
  const Robot robot(cdpr_test::rowc_description());
  Geometry g(robot);
  CHECK(update_geometry(robot, robot.home_pose(), g) == Status::Ok);
  // Cable 1: a = (3, 0.14, 1.5), b = (0.1, -0.05, -0.15), p = (1.5, 0.35, 0.59):
  // L = (1.4, -0.16, 1.06), l = sqrt(1.96 + 0.0256 + 1.1236).
  const double l1 = std::sqrt(1.96 + 0.0256 + 1.1236);
  CHECK_NEAR(g.l(0), l1, 1e-15);
  CHECK_NEAR(g.W(0, 0), 1.4 / l1, 1e-15);
  CHECK_NEAR(g.W(1, 0), -0.16 / l1, 1e-15);
  // moment b x u = (0.1, -0.05, -0.15) x (1.4, -0.16, 1.06) / l
  CHECK_NEAR(g.W(3, 0), (-0.05 * 1.06 - (-0.15) * (-0.16)) / l1, 1e-15);
  CHECK_NEAR(g.W(4, 0), (-0.15 * 1.4 - 0.1 * 1.06) / l1, 1e-15);
  CHECK_NEAR(g.W(5, 0), (0.1 * (-0.16) - (-0.05) * 1.4) / l1, 1e-15);
  CHECK_NEAR(g.wg(2), -3.0 * 9.81, 1e-12);
  CHECK_NEAR(g.k(0), 60000.0 / l1, 1e-9);
}

TEST_CASE("geometry: every cable's L, l, u, W column and k, for even and odd cable counts") {
  // update_geometry works two cables at a time (an odd count repeats its last cable): each cable
  // against the formulas written out with Eigen, at a rotated pose.
  cdpr::RobotDescription seven = cdpr_test::rowc_offset_description();
  for (Mat3X* points : {&seven.exit_points, &seven.anchor_points}) *points = points->leftCols(7).eval();
  for (VecX* values : {&seven.t_min, &seven.t_max, &seven.ES, &seven.l_extra}) *values = values->head(7).eval();
  for (const cdpr::RobotDescription& d : {cdpr_test::rowc_offset_description(), seven}) {
    const Robot robot(d);
    Geometry g(robot);
    VecN q = robot.home_pose();
    q << 1.3, 0.4, 0.7, 0.2, -0.1, 0.3;
    CHECK(update_geometry(robot, q, g) == Status::Ok);
    const Pose P = pose_from_coordinates(robot.pattern(), q);
    double worst = 0.0;
    for (int i = 0; i < robot.n_cables(); ++i) {
      const Vec3 b = P.R * robot.anchor_points().col(i);
      const Vec3 L = robot.exit_points().col(i) - P.p - b;
      const Vec3 u = L.normalized();
      worst = std::fmax(worst, (g.b.col(i) - b).norm() + (g.L.col(i) - L).norm() + std::fabs(g.l(i) - L.norm()) +
                                   (g.u.col(i) - u).norm() + (g.W6.col(i).head<3>() - u).norm() +
                                   (g.W6.col(i).tail<3>() - b.cross(u)).norm() +
                                   std::fabs(g.k(i) - robot.ES()(i) / (L.norm() + robot.l_extra()(i))) / g.k(i));
    }
    CHECK(worst < 1e-14);
    CHECK((g.W - g.W6).norm() == 0.0);  // 3R3T: every row
  }
}

TEST_CASE("geometry: update_geometry rejects bad input and a zero-length cable") {
  const Robot robot(cdpr_test::rowc_description());
  Geometry g(robot);
  VecN q = robot.home_pose();
  q(1) = std::nan("");
  CHECK(update_geometry(robot, q, g) == Status::InvalidInput);
  VecN short_q(3);
  short_q << 1, 2, 3;
  CHECK(update_geometry(robot, short_q, g) == Status::InvalidInput);
  // Put B_1 exactly on A_1: p = a_1 - b_1 with R = I.
  VecN on_exit(6);
  on_exit << 3.0 - 0.1, 0.14 + 0.05, 1.5 + 0.15, 0, 0, 0;
  CHECK(update_geometry(robot, on_exit, g) == Status::Singular);
  CHECK(g.W.allFinite());
  on_exit << 3.0 - 0.1, 0.56 - 0.05, 1.5 + 0.15, 0, 0, 0;  // B_2 on A_2 (the second of a pair)
  CHECK(update_geometry(robot, on_exit, g) == Status::Singular);
  CHECK(g.W.allFinite());
  CHECK(g.W.col(1).norm() == 0.0);
  Geometry healthy(robot);  // the pair's other cable is computed as usual
  CHECK(update_geometry(robot, on_exit, healthy) == Status::Singular);
  const Pose P = pose_from_coordinates(robot.pattern(), on_exit);
  const Vec3 L0 = robot.exit_points().col(0) - P.p - P.R * robot.anchor_points().col(0);
  CHECK((healthy.W6.col(0).head<3>() - L0.normalized()).norm() < 1e-15);
  CHECK(std::fabs(healthy.l(0) - L0.norm()) < 1e-15);
}

TEST_CASE("robot: validation names the field") {
  auto expect_error = [](cdpr::RobotDescription d, const char* fragment) {
    try {
      Robot r(std::move(d));
      CHECK(false && "no error");
    } catch (const std::invalid_argument& e) {
      const bool has = std::string(e.what()).find(fragment) != std::string::npos;
      if (!has) std::printf("    message was: %s\n", e.what());
      CHECK(has);
    }
  };
  auto d = cdpr_test::rowc_description();
  d.t_min(2) = 300.0;
  expect_error(d, "cables[2].t_min: t_min = 300 > t_max = 200");
  d = cdpr_test::rowc_description();
  d.t_min(0) = -1.0;
  expect_error(d, "cables[0].t_min: must be >= 0");
  d = cdpr_test::rowc_description();
  d.ES(4) = 0.0;
  expect_error(d, "cables[4]: E S must be > 0");
  d = cdpr_test::rowc_description();
  d.exit_points(1, 6) = std::nan("");
  expect_error(d, "cables[6].exit_point: not a finite number");
  d = cdpr_test::rowc_description();
  d.exit_points.conservativeResize(3, 5);
  d.anchor_points.conservativeResize(3, 5);
  d.t_min.conservativeResize(5);
  d.t_max.conservativeResize(5);
  d.ES.conservativeResize(5);
  d.l_extra.conservativeResize(5);
  expect_error(d, "5 cables cannot control the 6 degrees of freedom");
  d = cdpr_test::rowc_description();
  d.exit_points.col(0) = Vec3(1.5 + 0.1, 0.35 - 0.05, 0.59 - 0.15);
  expect_error(d, "cables[0]: zero length at the home pose");
  d = cdpr_test::rowc_description();
  d.mass = std::nan("");
  expect_error(d, "platform.mass: must be a finite number >= 0");
  d.mass = -1.0;
  expect_error(d, "platform.mass: must be a finite number >= 0");
  d = cdpr_test::rowc_description();
  d.winch.drum_radius = 0.0;
  expect_error(d, "winch.drum_radius: must be a finite number > 0");
  d = cdpr_test::rowc_description();
  d.winch.torque_limit = std::nan("");
  expect_error(d, "winch.torque_limit");
}

TEST_CASE("forward geometry: IK -> FK round trip to 1e-9 m, allocation-free") {
  for (auto desc : {cdpr_test::rowc_description(), cdpr_test::rowc_offset_description()}) {
    const Robot robot(desc);
    Geometry g(robot);
    ForwardGeometry fk(robot);
    ForwardGeometryResult res;
    ForwardGeometrySettings settings;
    std::mt19937 rng(3);
    for (int k = 0; k < 100; ++k) {
      const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.3, 0.3);
      CHECK(update_geometry(robot, q, g) == Status::Ok);
      const VecX lengths = g.l;
      const VecN guess = cdpr_test::random_pose_near(q, rng, 0.05, 0.05);
      cdpr_test::AllocationScope scope;
      const Status s = fk.solve(lengths, guess, settings, res);
      CHECK(scope.count() == 0);
      CHECK(s == Status::Ok);
      CHECK((res.pose.head<3>() - q.head<3>()).norm() < 1e-9);
      CHECK((res.pose.tail<3>() - q.tail<3>()).norm() < 1e-9);
    }
    VecX bad = VecX::Constant(8, 0.01);  // lengths no pose can give
    CHECK(fk.solve(bad, robot.home_pose(), settings, res) == Status::NotConverged);
    CHECK(res.pose.allFinite());
    bad(0) = std::nan("");
    CHECK(fk.solve(bad, robot.home_pose(), settings, res) == Status::InvalidInput);
  }
}

TEST_CASE("forward geometry: stretched (inconsistent) lengths give the least-squares pose quadratically") {
  // Encoder lengths miss the cable stretch t_i / k_i, so no pose fits them exactly. The fit is
  // checked by its first-order optimality, independent of the method: the gradient of
  // 1/2 |l(X) - lengths|^2 is -W r, r = l(X) - lengths (zero to the cost's round-off). Quadratic
  // convergence: two steps from a guess 1 mm / 1 mrad from the fit give it to ~1e-9.
  const Robot robot(cdpr_test::rowc_description());
  Geometry g(robot);
  ForwardGeometry fk(robot);
  ForwardGeometryResult res, res2;
  ForwardGeometrySettings settings, two;
  two.max_iterations = 2;
  std::mt19937 rng(5);
  double worst_grad = 0.0, worst_two = 0.0, min_residual = 1.0;
  for (int k = 0; k < 50; ++k) {
    const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.3, 0.2);
    CHECK(update_geometry(robot, q, g) == Status::Ok);
    VecX lengths = g.l;
    for (int i = 0; i < 8; ++i) lengths(i) -= (50.0 + 100.0 * (i % 3)) / g.k(i);  // 50..250 N of stretch
    const VecN guess = cdpr_test::random_pose_near(q, rng, 1e-3, 1e-3);
    fk.solve(lengths, guess, settings, res);
    CHECK(res.status == Status::NotConverged);  // the residual is not zero: a least-squares fit
    CHECK(res.residual > 1e-3);
    min_residual = std::fmin(min_residual, res.residual);
    CHECK(update_geometry(robot, res.pose, g) == Status::Ok);
    worst_grad = std::fmax(worst_grad, (g.W * (g.l - lengths)).norm());
    fk.solve(lengths, cdpr_test::random_pose_near(res.pose, rng, 1e-3, 1e-3), two, res2);
    worst_two = std::fmax(worst_two, (res2.pose - res.pose).cwiseAbs().maxCoeff());
  }
  std::printf("  stretched lengths: |W r| = %.2e at the fit (residual >= %.2e m); 2 steps from 1 mm off the fit: %.2e\n",
              worst_grad, min_residual, worst_two);
  CHECK(worst_grad < 1e-9);
  CHECK(worst_two < 1e-8);  // Gauss-Newton alone: ~1e-4 (a factor ~0.3 per step)
}

TEST_CASE("geometry: update_geometry allocates nothing") {
  const Robot robot(cdpr_test::rowc_description());
  Geometry g(robot);
  const VecN q = robot.home_pose();
  update_geometry(robot, q, g);
  cdpr_test::AllocationScope scope;
  for (int k = 0; k < 10; ++k) update_geometry(robot, q, g);
  CHECK(scope.count() == 0);
}
