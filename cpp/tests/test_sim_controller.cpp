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
