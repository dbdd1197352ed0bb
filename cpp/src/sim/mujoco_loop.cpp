#include "cdpr/sim/mujoco_loop.hpp"

#include <cmath>

#include "cdpr/kinematics/geometry.hpp"
#include "cdpr/sim/cable_law.hpp"

namespace cdpr {

namespace {

bool complete(const MujocoPlant& mj) {
  return mj.step && mj.forward && mj.error && mj.model && mj.data && mj.qpos.data && mj.qvel.data && mj.xpos.data &&
         mj.xmat.data && mj.ten_length.data && mj.ten_velocity.data && mj.tendon_stiffness.data &&
         mj.tendon_damping.data && mj.xfrc_applied.data && (mj.winches_locked || mj.ctrl.data);
}

// Whether the arrays have the lengths the robot's model has (mujoco_loop.hpp, MujocoPlant).
bool fits(const Robot& robot, const MujocoPlant& mj) {
  const Eigen::Index m = robot.n_cables(), carriages = mj.winches_locked ? 0 : m;
  const bool free_joint = robot.pattern() == MotionPattern::Spatial3R3T;
  const Eigen::Index pulleys = (robot.pulley_radius().array() > 0.0).count();
  return mj.qpos.size >= carriages + (free_joint ? 7 : robot.dof()) + pulleys &&
         mj.swivel_spring.size == pulleys && (pulleys == 0 || mj.swivel_spring.data) &&
         mj.qvel.size >= carriages + (free_joint ? 6 : robot.dof()) && mj.xpos.size == 3 && mj.xmat.size == 9 &&
         mj.xfrc_applied.size == 6 && mj.ten_length.size == m && mj.ten_velocity.size == m &&
         mj.tendon_stiffness.size == m && mj.tendon_damping.size == m && mj.ctrl.size == carriages;
}

// MuJoCo's error handler set to the plant's trap while it lives, the previous one restored after.
class ErrorTrap {
 public:
  explicit ErrorTrap(const MujocoPlant& mj) : handler_(mj.trap ? mj.error_handler : nullptr) {
    if (!handler_) return;
    previous_ = *handler_;
    *handler_ = mj.trap;
  }
  ~ErrorTrap() {
    if (handler_) *handler_ = previous_;
  }
  ErrorTrap(const ErrorTrap&) = delete;
  ErrorTrap& operator=(const ErrorTrap&) = delete;

 private:
  void (**handler_)(const char*);
  void (*previous_)(const char*) = nullptr;
};

// The platform's pose and twist from MuJoCo's state into the plant's state x [p, q, v, w, ...]
// (its pose from the body's frame, its twist from the joints' velocities); returns R.
Mat3 read_platform(const Robot& robot, const MujocoPlant& mj, int carriages, VecX& x) {
  const Mat3 R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(mj.xmat.data);  // orthonormal
  const Eigen::Quaterniond q(R);
  x.segment<3>(0) = Eigen::Map<const Vec3>(mj.xpos.data);
  x.segment<4>(3) << q.w(), q.x(), q.y(), q.z();
  if (robot.pattern() == MotionPattern::Spatial3R3T) {  // a free joint
    x.segment<3>(7) = Eigen::Map<const Vec3>(mj.qvel.data + carriages);
    x.segment<3>(10) = R * Eigen::Map<const Vec3>(mj.qvel.data + carriages + 3);  // MuJoCo's w is in the body frame
  } else {
    x.segment<6>(7) = screw_from_coordinates(robot.pattern(), Eigen::Map<const VecX>(mj.qvel.data + carriages, robot.dof()));
  }
  return R;
}

// Each pulley's hinge spring angle set to the pulley's swivel angle at the platform's pose (the
// anchor in its plane), taken within half a turn of the hinge's angle (MuJoCo's hinge angle is
// not wrapped to (-pi, pi]). At a singular route (an anchor on an axis or inside a pulley circle)
// the springs keep their angles.
void hold_pulleys(const Robot& robot, const MujocoPlant& mj, int nq, const Pose& pose, Geometry& geometry,
                  VecX& swivel, VecX& wrap) {
  if (update_geometry(robot, pose, geometry) != Status::Ok) return;
  pulley_angles(robot, geometry, swivel, wrap);
  Eigen::Index j = 0;
  for (int i = 0; i < robot.n_cables(); ++i) {
    if (!(robot.pulley_radius()(i) > 0.0)) continue;
    const double angle = mj.qpos[nq + j];
    mj.swivel_spring[j] = angle + std::remainder(swivel(i) - angle, 2.0 * M_PI);
    ++j;
  }
}

}  // namespace

Status run_mujoco_loop(const Robot& robot, const SimulationSettings& s, const MujocoPlant& mj, const VecX& l0_ref,
                       const VecX& tensions0, const Simulation::Columns& pose_d, const Simulation::Columns& twist_d,
                       const Simulation::Columns& twist_rate_d, const ExternalWrench& w_e, SimulationLog& log) {
  const int m = robot.n_cables();
  const auto ticks = pose_d.cols();
  const double T = 1.0 / s.control_rate;
  const int steps = static_cast<int>(std::lround(T / s.dt));
  log.start();
  if (!complete(mj)) return log.finish(Status::InvalidInput, "invalid input: the MuJoCo plant is missing a function or an array");
  if (!fits(robot, mj))
    return log.finish(Status::InvalidInput,
                      "invalid input: the MuJoCo model's arrays do not fit the robot's cables and pattern (qpos and qvel "
                      "need the carriages' and the platform's coordinates, and qpos the pulleys' after them; "
                      "ten_length, ten_velocity, tendon_stiffness and tendon_damping one entry per cable; ctrl one "
                      "per carriage; swivel_spring one per pulley; xpos, xmat and xfrc_applied 3, 9 and 6)");
  if (const char* why = check_run(robot, s, pose_d, twist_d, twist_rate_d, log))
    return log.finish(Status::InvalidInput, why);
  if (l0_ref.size() != m || tensions0.size() != m || !all_finite(l0_ref) || !all_finite(tensions0))
    return log.finish(Status::InvalidInput, "invalid input: l0_ref and tensions0 need one finite value per cable");

  // Set-up: the controller and the buffers.
  Controller controller(robot, s.controller, s.method, s.tda, T);
  ControllerInput in(robot);
  ControllerOutput out(robot);
  const WinchParameters& winch = robot.winch();
  const double r = winch.drum_radius, G = winch.gear_ratio;
  const int nw = mj.winches_locked ? 0 : m;  // carriage coordinates come first in qpos and qvel
  const int nq = nw + (robot.pattern() == MotionPattern::Spatial3R3T ? 7 : robot.dof());
  VecX x = VecX::Zero(13 + 2 * m);  // the plant's state [p, q, v, w, theta, theta_dot]
  VecX applied = VecX::Zero(m), tensions(m);
  Eigen::Map<VecX> stiffness(mj.tendon_stiffness.data, m), damping(mj.tendon_damping.data, m);
  const Eigen::Map<const VecX> ten_length(mj.ten_length.data, m), ten_velocity(mj.ten_velocity.data, m);
  const VecX l0_ref_tendon = l0_ref.array() + mj.carriage_offset;  // the tendons' spring length
  Geometry geometry(robot);  // at MuJoCo's platform pose, for the pulleys' swivel angles
  VecX swivel(m), wrap(m);
  controller.reset(pose_d.col(0), tensions0);
  const ErrorTrap trap(mj);

  for (Eigen::Index k = 0; k < ticks; ++k) {
    const double time = k * T;
    // mj_step leaves the derived quantities (xmat, tendon lengths and velocities) at its last
    // stage: recompute them at the state it reached.
    if (mj.forward(mj.model, mj.data) != 0) return log.finish(Status::NotConverged, mj.error());
    for (int i = 0; i < m; ++i) {
      const double s_i = nw ? mj.qpos[i] : 0.0;
      in.l0(i) = l0_ref(i) - s_i;
      in.theta_dot(i) = nw ? mj.qvel[i] / r : 0.0;
      x(13 + i) = s_i / r;
    }
    x.tail(m) = in.theta_dot;
    cable_stiffness(robot, in.l0, stiffness);
    cable_damping(robot, s.plant.damping_ratio, stiffness, damping);
    const Mat3 R = read_platform(robot, mj, nw, x);
    in.pose = coordinates_from_pose(robot.pattern(), Pose{x.segment<3>(0), R});
    in.twist = coordinates_from_screw(robot.pattern(), x.segment<6>(7));
    if (mj.swivel_spring.size) hold_pulleys(robot, mj, nq, Pose{x.segment<3>(0), R}, geometry, swivel, wrap);
    in.pose_d = pose_d.col(k);
    in.twist_d = twist_d.col(k);
    in.twist_rate_d = twist_rate_d.col(k);
    const Status st = controller.update(in, out);
    log.record_controller(k, time, in.l0, in, out, st);  // (no encoder faults with MuJoCo)
    applied_torques(winch, out.tau, x.tail(m), applied);
    log.record_motors(k, winch, out.tau, applied);
    // The cables' tensions as MuJoCo applies them (the dead-band spring plus the damper): the
    // tendon's elongation is its length beyond its spring length, the carriage's travel included.
    for (int i = 0; i < m; ++i)
      tensions(i) = cable_tension(stiffness(i), damping(i), ten_length(i) - l0_ref_tendon(i), ten_velocity(i));
    log.record_tensions(k, tensions);
    // The external wrench (at P, held over the tick), applied by MuJoCo at the centre of mass.
    const Mat3 Rq = rotation_from_quaternion(x(3), x(4), x(5), x(6));
    Vec6 we = w_e.at(time, x, Rq);
    if (robot.com().any()) we.tail<3>() -= (R * robot.com()).cross(we.head<3>());  // moment about the centre of mass
    Eigen::Map<Vec6>(mj.xfrc_applied.data) = we;
    for (int i = 0; i < nw; ++i) mj.ctrl[i] = G * applied(i) / r;  // the motor force on the carriage
    for (int step = 0; step < steps; ++step)
      if (mj.step(mj.model, mj.data) != 0) return log.finish(Status::NotConverged, mj.error());
    for (int i = 0; i < nq; ++i)
      if (!std::isfinite(mj.qpos[i]))
        return log.finish(Status::NotConverged, "not converged: MuJoCo's state stopped being finite");
    report_progress(s, k, ticks);
  }
  return log.finish(Status::Ok, kNoMessage);
}

}  // namespace cdpr
