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

TEST_CASE("controller: feedforward tick equals the TDA of M a_d + b, encoders see the pose, no allocation") {
  const Robot robot(cdpr_test::rowc_offset_description());
  const int m = robot.n_cables();
  ControllerSettings cs;
  cs.kp = VecN::Constant(6, 1000.0);
  cs.kd = VecN::Constant(6, 50.0);
  cs.feedback = Feedback::TruePose;
  TdaSettings tda;
  const WinchParameters winch;
  Controller controller(robot, cs, TdaMethod::Qp, tda, winch, 1e-3);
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
  Controller encoders(robot, cs, TdaMethod::Sotda, tda, winch, 1e-3);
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
    Controller c(robot, bad, TdaMethod::Qp, tda, winch, 1e-3);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  CHECK(threw);
}

TEST_CASE("controller: the encoder twist is the time derivative of forward geometry's fit") {
  // Stretched cables: the encoder lengths fit no pose exactly (residual r != 0), which is where
  // the Newton matrix H = W W^T + sum_i r_i A_i and W W^T differ. The oracle: central
  // differences of converged fits at l0 -/+ h dl0/dt, the rotation through log(R+ R-^T).
  const Robot robot(cdpr_test::rowc_description());
  const int m = robot.n_cables();
  ControllerSettings cs;
  cs.kp = VecN::Constant(6, 1000.0);
  cs.kd = VecN::Constant(6, 50.0);
  const WinchParameters winch;
  TdaSettings tda;
  VecN q = robot.home_pose();
  q(0) += 0.2;
  q(5) += 0.1;
  Geometry g(robot);
  update_geometry(robot, q, g);
  VecX stretch(m), theta_dot(m);
  for (int i = 0; i < m; ++i) {
    stretch(i) = 0.002 + 0.0005 * i;             // 2 to 5.5 mm
    theta_dot(i) = std::sin(1.7 * i + 0.3);      // rad/s at the drum
  }
  const VecX l0 = g.l - stretch;
  const VecX l0_dot = -winch.drum_radius * theta_dot;
  ForwardGeometry fk(robot);
  ForwardGeometrySettings fs;
  fs.tolerance = 1e-14;
  ForwardGeometryResult plus, minus;
  const double h = 1e-5;
  // (a fit of stretched lengths reports NotConverged: its residual is about the stretch)
  CHECK(fk.solve(VecX(l0 + h * l0_dot), q, fs, plus) == Status::NotConverged);
  const Pose P_plus = fk.geometry().pose;
  CHECK(fk.solve(VecX(l0 - h * l0_dot), q, fs, minus) == Status::NotConverged);
  const Pose P_minus = fk.geometry().pose;
  Vec6 fd;
  fd << (P_plus.p - P_minus.p) / (2 * h), log_so3(P_plus.R * P_minus.R.transpose()) / (2 * h);
  // The fit's velocity by the Gauss-Newton matrix alone, for contrast.
  CHECK(fk.solve(l0, q, fs, plus) == Status::NotConverged);
  const Geometry& gf = fk.geometry();
  const Mat6 WWt = gf.W6 * gf.W6.transpose();
  const Vec6 gauss_newton = -WWt.lu().solve(gf.W6 * l0_dot);
  Controller controller(robot, cs, TdaMethod::Barycenter, tda, winch, 1e-3);
  controller.reset(q, VecX::Constant(m, 50.0));
  ControllerInput in(robot);
  ControllerOutput out(robot);
  in.l0 = l0;
  in.theta_dot = theta_dot;
  in.pose_d = q;
  CHECK(controller.update(in, out) != Status::InvalidInput);  // (the TDA's status is not the point)
  CHECK(!out.fk_failed);
  const double error = (Vec6(out.twist_measured) - fd).norm() / fd.norm();
  const double gn_error = (gauss_newton - fd).norm() / fd.norm();
  CHECK(error < 1e-5);
  CHECK(gn_error > 100.0 * error);  // the test tells the two apart
  std::printf("  encoder twist vs differences of the fit: %.2e relative (W W^T alone: %.2e)\n", error, gn_error);
}
