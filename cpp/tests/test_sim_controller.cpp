// The controller on its own: one tick from the true pose with the feedforward only must ask the
// TDA for exactly M a_d + b - w_g (checked against the TDA called directly), the encoder path
// must measure the true pose from stretch-free lengths, update() never allocates, and bad input
// is InvalidInput with the previous command kept.
#include <cmath>

#include "alloc_counter.hpp"
#include "cdpr/sim/controller.hpp"
#include "cdpr/sim/platform.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;

namespace {
ControllerSettings pd_settings(int n) {  // the gains every test here uses
  ControllerSettings cs;
  cs.kp = VecN::Constant(n, 1000.0);
  cs.kd = VecN::Constant(n, 50.0);
  return cs;
}
}  // namespace

TEST_CASE("controller: feedforward tick equals the TDA of M a_d + b, encoders see the pose, no allocation") {
  const Robot robot(cdpr_test::rowc_offset_description());
  const int m = robot.n_cables();
  ControllerSettings cs = pd_settings(6);
  cs.feedback = Feedback::TruePose;
  TdaSettings tda;
  const WinchParameters& winch = robot.winch();
  Controller controller(robot, cs, TdaMethod::Qp, tda, 1e-3);
  ControllerInput in(robot);
  ControllerOutput out(robot);
  VecN q = robot.home_pose();
  q(0) += 0.1;
  q(4) += 0.05;
  in.pose = q;
  in.pose_d = q;  // no error: the PD contributes nothing
  in.twist << 0.1, 0.0, -0.05, 0.2, 0.1, -0.3;
  in.twist_d = in.twist;
  in.twist_rate_d << 0.5, -0.2, 0.1, 1.0, -2.0, 0.5;
  CHECK(controller.update(in, out) == Status::Ok);
  // Direct: w_c = M [a_d; alpha_d] + b(w_d), and the TDA with -w_c as the external wrench.
  const Pose P = pose_from_coordinates(robot.pattern(), q);
  Mat6 M;
  Vec6 b;
  platform_mass_matrix(robot, P.R, M);
  platform_bias(robot, P.R, in.twist_d.tail<3>(), b);
  const VecN w_c = M * in.twist_rate_d + b;
  TensionDistribution direct(robot);
  TdaResult expected(m);
  CHECK(direct.solve(TdaMethod::Qp, q, VecN(-w_c), tda, expected) == Status::Ok);
  CHECK((out.tensions - expected.tensions).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((out.tau - expected.tensions * (winch.drum_radius / winch.gear_ratio)).cwiseAbs().maxCoeff() < 1e-12);

  // Encoders with the true cable lengths (no stretch): forward geometry returns the pose.
  cs.feedback = Feedback::Encoders;
  Controller encoders(robot, cs, TdaMethod::Sotda, tda, 1e-3);
  encoders.reset(robot.home_pose(), VecX::Constant(m, 50.0));
  Geometry g(robot);
  update_geometry(robot, q, g);
  in.l0 = g.l;
  in.theta_dot.setZero();
  CHECK(encoders.update(in, out) == Status::Ok);
  CHECK((out.pose_measured - q).cwiseAbs().maxCoeff() < 1e-10);
  CHECK(!out.fk_failed);
  {
    cdpr_test::AllocationScope scope;
    for (int k = 0; k < 5; ++k) encoders.update(in, out);
    CHECK(scope.count() == 0);
  }
  // Bad input: InvalidInput, the command unchanged.
  const VecX before = out.tensions;
  in.l0(0) = std::nan("");
  CHECK(encoders.update(in, out) == Status::InvalidInput);
  CHECK((out.tensions - before).norm() == 0.0);
  bool threw = false;
  try {
    ControllerSettings bad = cs;
    bad.kp = VecN::Constant(3, 1.0);
    Controller c(robot, bad, TdaMethod::Qp, tda, 1e-3);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  CHECK(threw);
}

TEST_CASE("controller: the encoder twist is the time derivative of forward geometry's fit") {
  // Stretched cables: the encoder lengths fit no pose exactly (residual r != 0), which is where
  // the Newton matrix H = W W^T + sum_i r_i A_i and W W^T differ. The oracle: central
  // differences of converged fits at l0 -/+ h dl0/dt, the rotation through log(R+ R-^T). Every
  // pattern's robot and an odd cable count; the controller's second tick, a single Newton step
  // from the guess the first tick's twist predicts, as in the simulator.
  RobotDescription seven = cdpr_test::rowc_description();
  for (Mat3X* points : {&seven.exit_points, &seven.anchor_points}) *points = points->leftCols(7).eval();
  for (VecX* values : {&seven.t_min, &seven.t_max, &seven.ES, &seven.l_extra}) *values = values->head(7).eval();
  RobotDescription point = cdpr_test::rowc_description();
  point.pattern = MotionPattern::Point3T;
  point.anchor_points.setZero();
  point.home_pose = point.home_pose.head(3).eval();
  for (const RobotDescription& d : {cdpr_test::rowc_description(), seven, cdpr_test::planar4_description(), point}) {
    const Robot robot(d);
    const int m = robot.n_cables(), n = robot.dof();
    const ControllerSettings cs = pd_settings(n);
    const WinchParameters& winch = robot.winch();
    TdaSettings tda;
    VecN q = robot.home_pose();
    q(0) += 0.2;
    q(n - 1) += n == 6 ? 0.1 : 0.05;
    Geometry g(robot);
    CHECK(update_geometry(robot, q, g) == Status::Ok);
    VecX stretch(m), theta_dot(m);
    for (int i = 0; i < m; ++i) {
      stretch(i) = 0.002 + 0.0005 * i;         // 2 to 5.5 mm
      theta_dot(i) = std::sin(1.7 * i + 0.3);  // rad/s at the drum
    }
    const VecX l0_dot = -winch.drum_radius * theta_dot;
    const double T = 1e-3;
    const VecX l0_start = g.l - stretch, l0 = l0_start + T * l0_dot;  // the lengths of the first and second ticks
    ForwardGeometry fk(robot);
    ForwardGeometrySettings fs;
    fs.tolerance = 1e-14;
    ForwardGeometryResult result;
    const double h = 1e-5;
    fk.solve(VecX(l0 + h * l0_dot), q, fs, result);  // NotConverged: the residual is about the stretch
    const Pose P_plus = fk.geometry().pose;
    fk.solve(VecX(l0 - h * l0_dot), q, fs, result);
    const Pose P_minus = fk.geometry().pose;
    Vec6 fd6;
    fd6 << (P_plus.p - P_minus.p) / (2 * h), log_so3(P_plus.R * P_minus.R.transpose()) / (2 * h);
    const VecN fd = coordinates_from_screw(robot.pattern(), fd6);
    // The fit's velocity by the Gauss-Newton matrix alone, for contrast.
    fk.solve(l0, q, fs, result);
    const Geometry& gf = fk.geometry();
    Mat6 WWt = gf.W6 * gf.W6.transpose();
    const Vec6 free = pattern_mask(robot.pattern());
    mask_frozen(free, 1.0, WWt);
    const VecN gauss_newton = coordinates_from_screw(robot.pattern(), Vec6(-WWt.lu().solve((gf.W6 * l0_dot).cwiseProduct(free))));

    Controller controller(robot, cs, TdaMethod::Qp, tda, T);
    controller.reset(q, VecX::Constant(m, 50.0));
    ControllerInput in(robot);
    ControllerOutput out(robot);
    in.theta_dot = theta_dot;
    in.pose_d = q;
    for (const VecX* lengths : {&l0_start, &l0}) {  // the drums turn at theta_dot over the tick
      in.l0 = *lengths;
      CHECK(controller.update(in, out) != Status::InvalidInput);  // (the TDA's status is not the point)
      CHECK(!out.fk_failed);
    }
    const double error = (out.twist_measured - fd).norm() / fd.norm();
    const double gn_error = (gauss_newton - fd).norm() / fd.norm();
    CHECK(error < 5e-5);
    CHECK(gn_error > 100.0 * error);  // the test tells the two apart
    std::printf("  encoder twist (%s, %d cables) vs differences of the fit: %.2e relative (W W^T alone: %.2e)\n",
                to_string(robot.pattern()), m, error, gn_error);
  }
}

TEST_CASE("controller: a failed fit measures the least-squares twist of W W^T") {
  // Encoder lengths 0.3 m short of the pose's: no pose fits them within twice the stretch at
  // t_max, so the fit is flagged and the twist is -(W W^T)^-1 W dl0/dt at the measured pose.
  const Robot robot(cdpr_test::rowc_description());
  const int m = robot.n_cables();
  ControllerSettings cs = pd_settings(6);
  const WinchParameters& winch = robot.winch();
  Controller controller(robot, cs, TdaMethod::Barycenter, TdaSettings{}, 1e-3);
  controller.reset(robot.home_pose(), VecX::Constant(m, 50.0));
  Geometry g(robot);
  update_geometry(robot, robot.home_pose(), g);
  ControllerInput in(robot);
  ControllerOutput out(robot);
  in.l0 = g.l;
  for (int i = 0; i < m; ++i) {
    in.l0(i) -= i % 2 ? 0.3 : 0.0;
    in.theta_dot(i) = std::cos(0.9 * i);
  }
  in.pose_d = robot.home_pose();
  controller.update(in, out);
  CHECK(out.fk_failed);
  Geometry gm(robot);
  update_geometry(robot, out.pose_measured, gm);
  const Mat6 WWt = gm.W6 * gm.W6.transpose();
  const Vec6 expected = -WWt.lu().solve(gm.W6 * (-winch.drum_radius * in.theta_dot));
  CHECK((Vec6(out.twist_measured) - expected).norm() < 1e-9 * (1.0 + expected.norm()));
}
