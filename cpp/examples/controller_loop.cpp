// A robot controller's loop with the C++ core: every 1 ms, read the winch encoders, call
// cdpr::Controller (forward geometry, PD plus dynamic feedforward, SOTDA), send motor torques.
// Here the "robot" is the core's own plant (cdpr::Plant), holding ROWC's home pose while a 30 N
// push along y arrives at t = 0.2 s; on hardware, the two plant lines are the drive interface.
//   cdpr_example_controller_loop [ROBOT.yaml]
#include <cstdio>
#include <stdexcept>

#include "cdpr/sim/controller.hpp"
#include "cdpr/sim/plant.hpp"
#ifdef CDPR_ROBOT_FILE  // built with cdpr::robot_files (yaml-cpp): the robot from its file
#include "cdpr/model/robot_file.hpp"
#else
#include "rowc.hpp"
#endif

int main(int argc, char** argv) {
  // ROWC: 8 cables, 3 kg platform, E S = 60 kN, here with t_max = 150 N. From the shipped robot
  // file (src/cdpr/model/models/rowc.yaml) where the robot-file reader is built, else from
  // rowc.hpp next to this file (the same numbers, written out).
#ifdef CDPR_ROBOT_FILE
  cdpr::RobotDescription d;
  try {
    d = cdpr::read_robot_file(argc > 1 ? argv[1] : CDPR_ROBOT_FILE);
  } catch (const std::invalid_argument& e) {  // set-up: a bad file is reported, naming the field
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
#else
  (void)argc;
  (void)argv;
  cdpr::RobotDescription d = cdpr_examples::rowc_description();
#endif
  d.t_max = cdpr::VecX::Constant(8, 150.0);
  const cdpr::Robot robot(d);  // validated once; throws std::invalid_argument naming a bad field

  // Set-up (allocates): gains for 25 rad/s translations, 75 rad/s rotations; SOTDA at nu = 0.9.
  cdpr::ControllerSettings cs;
  cs.kp.resize(6);
  cs.kd.resize(6);
  for (int r = 0; r < 3; ++r) {
    cs.kp(r) = d.mass * 25.0 * 25.0;
    cs.kd(r) = 2.0 * d.mass * 25.0;
    cs.kp(3 + r) = d.inertia(r, r) * 75.0 * 75.0;
    cs.kd(3 + r) = 2.0 * d.inertia(r, r) * 75.0;
  }
  cdpr::TdaSettings tda;
  tda.sotda.nu = 0.9;
  tda.sotda.small_wrench = cdpr::VecN::Zero(6);
  tda.sotda.small_wrench(1) = 1.0;  // stiffest against a push along y
  const double T = 1e-3, dt = 2.5e-4;
  cdpr::PlantParameters pp;
  pp.damping_ratio = 0.05;
  cdpr::Controller controller(robot, cs, cdpr::TdaMethod::Sotda, tda, T);
  cdpr::ControllerInput in(robot);
  cdpr::ControllerOutput out(robot);

  cdpr::Plant plant(robot, pp);  // the simulated robot
  cdpr::PlantStepper stepper(plant);
  // Start at rest at the home pose, the cables holding the TDA's tensions for no push.
  cdpr::TdaResult start(8);
  controller.tension_distribution().solve(cdpr::TdaMethod::Sotda, robot.home_pose(), cdpr::VecN::Zero(6), tda, start);
  cdpr::VecX x;
  plant.initial_state(robot.home_pose(), start.tensions, x);
  controller.reset(robot.home_pose(), start.tensions);
  in.pose_d = robot.home_pose();
  in.twist_d.setZero();
  in.twist_rate_d.setZero();

  // The real-time loop: no allocation, no exception, a status per tick.
  int infeasible = 0;
  for (int k = 0; k < 1000; ++k) {
    plant.unstrained_lengths(x, in.l0);  // encoders: l0 = l0_ref - r theta
    in.theta_dot = x.tail(8);            // drum rates
    const cdpr::Status st = controller.update(in, out);
    if (st == cdpr::Status::Infeasible) ++infeasible;
    cdpr::Vec6 push = cdpr::Vec6::Zero();
    if (k * T >= 0.2) push(1) = 30.0;
    for (int s = 0; s < 4; ++s) stepper.step(cdpr::Integrator::Rk4, dt, out.tau, push, x);
  }
  const cdpr::Pose P = plant.pose(x);
  std::printf("after 1 s: y displaced %.6f mm by the 30 N push (measured %.6f mm), tensions %.1f..%.1f N, "
              "%d infeasible ticks\n",
              1e3 * (P.p.y() - robot.home_pose()(1)), 1e3 * (out.pose_measured(1) - robot.home_pose()(1)),
              out.tensions.minCoeff(), out.tensions.maxCoeff(), infeasible);
  return 0;
}
