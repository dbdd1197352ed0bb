#include "cdpr/sim/mujoco_loop.hpp"

#include <cmath>

namespace cdpr {

Status run_mujoco_loop(const Robot& robot, const SimulationSettings& s, const MujocoPlant& mj, const VecX& l0_ref,
                       const VecX& tensions0, const Simulation::Columns& pose_d, const Simulation::Columns& twist_d,
                       const Simulation::Columns& twist_rate_d, const ExternalWrench& w_e, SimulationLog& log) {
  const int m = robot.n_cables();
  const auto ticks = pose_d.cols();
  const double T = 1.0 / s.control_rate;
  const int steps = static_cast<int>(std::lround(T / s.dt));
  auto invalid = [&](const char* why) {
    log.message = why;
    return Status::InvalidInput;
  };
  if (!mj.step || !mj.forward || !mj.error || !mj.model || !mj.data || !mj.qpos || !mj.qvel || !mj.xpos || !mj.xmat ||
      !mj.ten_length || !mj.ten_velocity || !mj.tendon_stiffness || !mj.tendon_damping || !mj.xfrc_applied ||
      (!mj.winches_locked && !mj.ctrl))
    return invalid("invalid input: the MuJoCo plant is missing a function or an array");
  if (const char* why = check_run(robot, s, pose_d, twist_d, twist_rate_d, log)) return invalid(why);
  if (l0_ref.size() != m || tensions0.size() != m || !all_finite(l0_ref) || !all_finite(tensions0))
    return invalid("invalid input: l0_ref and tensions0 need one finite value per cable");

  // Set-up: the controller, and a plant for the winches' torque rules only.
  Controller controller(robot, s.controller, s.method, s.tda, T);
  ControllerInput in(robot);
  ControllerOutput out(robot);
  const Plant winches(robot, PlantParameters{});
  const WinchParameters& winch = robot.winch();
  const double r = winch.drum_radius, G = winch.gear_ratio;
  const int nw = mj.winches_locked ? 0 : m;  // carriage coordinates come first in qpos and qvel
  const MotionPattern pattern = robot.pattern();
  const bool free_joint = pattern == MotionPattern::Spatial3R3T;
  const int nq = nw + (free_joint ? 7 : robot.dof());
  const bool com_offset = robot.com().any();
  VecX x = VecX::Zero(winches.state_size());  // the plant's state [p, q, v, w, theta, theta_dot]
  VecX applied = VecX::Zero(m), stiffness(m), damping(m);
  const VecX l0_ref_tendon = l0_ref.array() + mj.carriage_offset;  // the tendons' spring length
  controller.reset(pose_d.col(0), tensions0);
  log.tda_infeasible = log.tda_failed = log.slack_ticks = log.fk_failed = log.saturated_ticks = 0;

  for (Eigen::Index k = 0; k < ticks; ++k) {
    const double time = k * T;
    // mj_step leaves the derived quantities (xmat, tendon lengths and velocities) at its last
    // stage: recompute them at the state it reached.
    if (mj.forward(mj.model, mj.data) != 0) {
      log.message = mj.error();
      return Status::NotConverged;
    }
    for (int i = 0; i < m; ++i) {
      const double s_i = nw ? mj.qpos[i] : 0.0;
      in.l0(i) = l0_ref(i) - s_i;
      stiffness(i) = robot.ES()(i) / (in.l0(i) + robot.l_extra()(i));  // k_i = E S / (l0_i + l_extra,i)
      damping(i) = 2.0 * s.plant.damping_ratio * std::sqrt(stiffness(i) * robot.mass());  // c_i = 2 zeta sqrt(k_i m)
      mj.tendon_stiffness[i] = stiffness(i);
      mj.tendon_damping[i] = damping(i);
      in.theta_dot(i) = nw ? mj.qvel[i] / r : 0.0;
      x(13 + i) = nw ? s_i / r : 0.0;
    }
    x.tail(m) = in.theta_dot;
    // The platform's pose from its body's frame, its twist from the joints' velocities.
    const Mat3 R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mj.xmat);  // orthonormal
    const Eigen::Quaterniond q(R);
    x.segment<3>(0) = Eigen::Map<const Vec3>(mj.xpos);
    x.segment<4>(3) << q.w(), q.x(), q.y(), q.z();
    Vec6 twist;
    if (free_joint) {
      twist.head<3>() = Eigen::Map<const Vec3>(mj.qvel + nw);
      twist.tail<3>() = R * Eigen::Map<const Vec3>(mj.qvel + nw + 3);  // MuJoCo's angular velocity is in the body frame
    } else {
      twist = screw_from_coordinates(pattern, Eigen::Map<const VecX>(mj.qvel + nw, robot.dof()));
    }
    x.segment<6>(7) = twist;
    in.pose = coordinates_from_pose(pattern, Pose{x.segment<3>(0), R});
    in.twist = coordinates_from_screw(pattern, twist);
    in.pose_d = pose_d.col(k);
    in.twist_d = twist_d.col(k);
    in.twist_rate_d = twist_rate_d.col(k);
    const Status st = controller.update(in, out);
    if (st == Status::Infeasible) ++log.tda_infeasible;
    else if (st != Status::Ok) ++log.tda_failed;  // the previous command is kept
    if (out.fk_failed) ++log.fk_failed;
    log.fk_failed_at(k) = out.fk_failed ? 1 : 0;
    winches.applied_torques(x, out.tau, applied);
    bool any_saturated = false, any_slack = false;
    for (int i = 0; i < m; ++i) {
      const double command = out.tau(i);
      const bool beyond = std::fabs(command) > winch.torque_limit;  // the simulator's rules (simulation.cpp)
      const double held = beyond ? std::copysign(winch.torque_limit, command) : command;
      log.saturated(i, k) = beyond ? 1 : 0;
      log.speed_limited(i, k) = applied(i) != held ? 1 : 0;
      any_saturated = any_saturated || beyond;
      // The cable's tension as MuJoCo applies it: the dead-band spring plus the damper.
      const double stretch = std::max(0.0, mj.ten_length[i] - l0_ref_tendon(i));
      const double t = stretch > 0.0 ? std::max(0.0, stiffness(i) * stretch + damping(i) * mj.ten_velocity[i]) : 0.0;
      log.tensions(i, k) = t;
      log.slack(i, k) = t <= 0.0 ? 1 : 0;
      any_slack = any_slack || t <= 0.0;
    }
    log.saturated_ticks += any_saturated ? 1 : 0;
    log.slack_ticks += any_slack ? 1 : 0;
    log.time(k) = time;
    log.pose.col(k) = in.pose;
    log.pose_desired.col(k) = in.pose_d;
    log.pose_measured.col(k) = out.pose_measured;
    log.tensions_cmd.col(k) = out.tensions;
    log.l0.col(k) = in.l0;
    log.l0_measured.col(k) = in.l0;  // (no encoder faults with MuJoCo)
    log.motor_torque.col(k) = applied;
    log.tda_status(k) = static_cast<int>(st);
    // The external wrench (at P, held over the tick), applied by MuJoCo at the centre of mass.
    const Mat3 Rq = rotation_from_quaternion(x(3), x(4), x(5), x(6));
    Vec6 we = w_e.at(time, x, Rq);
    if (com_offset) we.tail<3>() -= (R * robot.com()).cross(we.head<3>());  // moment about the centre of mass
    Eigen::Map<Vec6>(mj.xfrc_applied) = we;
    for (int i = 0; i < nw; ++i) mj.ctrl[i] = G * applied(i) / r;  // the motor force on the carriage
    for (int step = 0; step < steps; ++step)
      if (mj.step(mj.model, mj.data) != 0) {
        log.message = mj.error();
        return Status::NotConverged;
      }
    for (int i = 0; i < nq; ++i)
      if (!std::isfinite(mj.qpos[i])) {
        log.message = "not converged: MuJoCo's state stopped being finite";
        return Status::NotConverged;
      }
    report_progress(s, k, ticks);
  }
  log.message = kNoMessage;
  return Status::Ok;
}

}  // namespace cdpr
