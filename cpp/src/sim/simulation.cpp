#include "cdpr/sim/simulation.hpp"

#include "cdpr/sim/step_stability.hpp"
#include "cdpr/tension/tension_limits.hpp"

#include <cmath>

namespace cdpr {


Vec6 ExternalWrench::at(double time, const VecX& state, const Mat3& R) const {
  switch (kind) {
    case Kind::None: return Vec6::Zero();
    case Kind::Constant: return wrench;
    case Kind::Step: return time >= step_time ? wrench : Vec6::Zero();
    case Kind::WaterJet: {
      Vec6 w;
      w.head<3>() = magnitude * (R * axis.normalized());  // F = magnitude R axis
      w.tail<3>() = (R * point).cross(w.head<3>());       // moment about P
      return w;
    }
    case Kind::Function: return function ? function(time, state) : Vec6::Zero();
  }
  return Vec6::Zero();
}

const char* check_run(const Robot& robot, const SimulationSettings& s, const Simulation::Columns& pose_d,
                      const Simulation::Columns& twist_d, const Simulation::Columns& twist_rate_d,
                      const SimulationLog& log) {
  const int n = robot.dof(), m = robot.n_cables();
  const auto ticks = pose_d.cols();
  const double steps_real = 1.0 / (s.control_rate * s.dt);
  const long steps = std::lround(steps_real);
  if (ticks < 1) return "invalid input: the trajectory has no ticks";
  if (pose_d.rows() != n || twist_d.rows() != n || twist_rate_d.rows() != n || twist_d.cols() != ticks ||
      twist_rate_d.cols() != ticks)
    return "invalid input: the trajectory's poses, twists and twist rates need n rows and one column per tick";
  if (!pose_d.allFinite() || !twist_d.allFinite() || !twist_rate_d.allFinite())
    return "invalid input: the trajectory has a non-finite value";
  if (!(s.dt > 0.0) || !(s.control_rate > 0.0) || steps < 1 || std::fabs(steps_real - steps) > 1e-9 * steps)
    return "invalid input: dt and control_rate must be > 0 with 1 / (control_rate dt) a whole number";
  if (log.time.size() != ticks || log.pose.rows() != n || log.tensions.rows() != m || log.saturated.cols() != ticks)
    return "invalid input: the log was not built for this robot and trajectory";
  return nullptr;
}

void report_progress(const SimulationSettings& s, Eigen::Index k, Eigen::Index ticks) {
  if (!s.progress) return;
  const bool due = s.progress_every > 0 && (k + 1) % s.progress_every == 0;
  const bool last = k + 1 == ticks && !(s.progress_every > 0 && ticks % s.progress_every == 0);
  if (due || last) s.progress(static_cast<double>(k + 1) / static_cast<double>(ticks));
}

SimulationLog::SimulationLog(int n, int m, int ticks)
    : time(VecX::Zero(ticks)),
      pose(MatX::Zero(n, ticks)),
      pose_desired(MatX::Zero(n, ticks)),
      pose_measured(MatX::Zero(n, ticks)),
      tensions(MatX::Zero(m, ticks)),
      tensions_cmd(MatX::Zero(m, ticks)),
      l0(MatX::Zero(m, ticks)),
      l0_measured(MatX::Zero(m, ticks)),
      motor_torque(MatX::Zero(m, ticks)),
      slack(Eigen::MatrixXi::Zero(m, ticks)),
      saturated(Eigen::MatrixXi::Zero(m, ticks)),
      speed_limited(Eigen::MatrixXi::Zero(m, ticks)),
      tda_status(Eigen::VectorXi::Zero(ticks)),
      fk_failed_at(Eigen::VectorXi::Zero(ticks)) {}

Simulation::Simulation(const Robot& robot, const SimulationSettings& settings)
    : robot_(robot),
      s_(settings),
      plant_(robot, settings.plant),
      stepper_(plant_),
      controller_(robot, settings.controller, settings.method, settings.tda,
                  settings.control_rate > 0.0 ? 1.0 / settings.control_rate : 1.0),
      in_(robot),
      out_(robot),
      x_(VecX::Zero(13 + 2 * robot.n_cables())),
      tmp_m_(VecX::Zero(robot.n_cables())) {}

Status Simulation::run(const Columns& pose_d, const Columns& twist_d, const Columns& twist_rate_d,
                       const ExternalWrench& w_e, SimulationLog& log) {
  const int m = robot_.n_cables();
  const auto ticks = pose_d.cols();
  const MotionPattern pat = robot_.pattern();
  const double T = 1.0 / s_.control_rate;
  const int steps = static_cast<int>(std::lround(T / s_.dt));
  auto invalid = [&](const char* why) {
    log.message = why;
    return Status::InvalidInput;
  };
  const SimulationFaults& faults = s_.faults;
  auto fault_size_ok = [m](const VecX& v) { return v.size() == 0 || v.size() == m; };
  if (const char* why = check_run(robot_, s_, pose_d, twist_d, twist_rate_d, log)) return invalid(why);
  if (!fault_size_ok(faults.snap_time) || !fault_size_ok(faults.freeze_start) || !fault_size_ok(faults.freeze_end) ||
      faults.freeze_start.size() != faults.freeze_end.size())
    return invalid("invalid input: faults need one time per cable (or none)");

  const VecN q0 = pose_d.col(0);
  VecX tensions0(m);
  if (const char* why = check_step(plant_, controller_.tension_distribution(), s_, pose_d, w_e, x_, log)) {
    log.message = why;
    return Status::InvalidInput;
  }
  Status st = start_at_rest(plant_, controller_.tension_distribution(), s_.method, s_.tda, q0, w_e, x_, tensions0);
  if (st != Status::Ok) {
    log.message = st == Status::Infeasible ? "infeasible: no tensions within [t_min, t_max] hold the platform at the "
                                             "trajectory's first pose under the external wrench at t = 0"
                  : st == Status::Singular ? "singular: the trajectory's first pose is singular"
                                           : "invalid input: the start state cannot be computed";
    return st;
  }
  controller_.reset(q0, tensions0);
  log.tda_infeasible = log.tda_failed = log.slack_ticks = log.fk_failed = log.saturated_ticks = 0;
  const WinchParameters& winch = robot_.winch();
  const bool freezes = faults.freeze_start.size() == m;
  VecX l0_frozen = VecX::Zero(m);  // what a frozen encoder keeps reading

  for (Eigen::Index k = 0; k < ticks; ++k) {
    const double time = k * T;
    // measurements and reference for the controller
    const Pose P_true = plant_.pose(x_);
    if (faults.snap_time.size() == m)
      for (int i = 0; i < m; ++i)
        if (time >= faults.snap_time(i) && !plant_.cable_snapped(i)) plant_.set_cable_snapped(i, true);
    plant_.unstrained_lengths(x_, in_.l0);
    log.l0.col(k) = in_.l0;
    in_.theta_dot = x_.segment(13 + m, m);
    if (freezes)
      for (int i = 0; i < m; ++i) {
        if (time >= faults.freeze_start(i) && time < faults.freeze_end(i)) {
          in_.l0(i) = l0_frozen(i);  // the reading of the tick before the freeze, held
          in_.theta_dot(i) = 0.0;
        } else {
          l0_frozen(i) = in_.l0(i);
        }
      }
    in_.pose = coordinates_from_pose(pat, P_true);
    Vec6 tw;
    tw << x_.segment<3>(7), x_.segment<3>(10);
    in_.twist = coordinates_from_screw(pat, tw);
    in_.pose_d = pose_d.col(k);
    in_.twist_d = twist_d.col(k);
    in_.twist_rate_d = twist_rate_d.col(k);
    st = controller_.update(in_, out_);
    if (st == Status::Infeasible) ++log.tda_infeasible;
    else if (st != Status::Ok) ++log.tda_failed;  // the previous command is kept
    if (out_.fk_failed) ++log.fk_failed;
    log.fk_failed_at(k) = out_.fk_failed ? 1 : 0;
    // log the state at this tick
    log.time(k) = time;
    log.pose.col(k) = in_.pose;
    log.pose_desired.col(k) = in_.pose_d;
    log.pose_measured.col(k) = out_.pose_measured;
    log.tensions_cmd.col(k) = out_.tensions;
    log.l0_measured.col(k) = in_.l0;
    plant_.applied_torques(x_, out_.tau, tmp_m_);
    log.motor_torque.col(k) = tmp_m_;
    bool any_saturated = false;
    for (int i = 0; i < m; ++i) {
      const double command = out_.tau(i);
      const bool beyond = std::fabs(command) > winch.torque_limit;
      const double held = beyond ? std::copysign(winch.torque_limit, command) : command;
      log.saturated(i, k) = beyond ? 1 : 0;
      log.speed_limited(i, k) = tmp_m_(i) != held ? 1 : 0;  // the speed limit took the torque away
      any_saturated = any_saturated || beyond;
    }
    log.saturated_ticks += any_saturated ? 1 : 0;
    log.tda_status(k) = static_cast<int>(st);
    // integrate over the tick
    const Vec6 wext = w_e.at(time, x_, P_true.R);
    for (int sidx = 0; sidx < steps; ++sidx) {
      stepper_.step(s_.integrator, s_.dt, out_.tau, wext, x_);
      if (sidx == 0) log.tensions.col(k) = stepper_.start_tensions();  // the tensions at this tick
    }
    bool any_slack = false;
    for (int i = 0; i < m; ++i) {
      log.slack(i, k) = log.tensions(i, k) <= 0.0 ? 1 : 0;
      any_slack = any_slack || log.slack(i, k);
    }
    log.slack_ticks += any_slack ? 1 : 0;
    if (!all_finite(x_)) {
      log.message = "not converged: the state stopped being finite (the integration diverged)";
      return Status::NotConverged;
    }
    report_progress(s_, k, ticks);
  }
  log.message = kNoMessage;
  return Status::Ok;
}

const char* check_step(Plant& plant, TensionDistribution& tda, const SimulationSettings& s,
                       const Simulation::Columns& pose_d, const ExternalWrench& w_e, VecX& x, SimulationLog& log) {
  log.largest_stable_dt = 0.0;
  const Robot& robot = plant.robot();
  const WinchParameters& winch = robot.winch();
  const Eigen::Index ticks = pose_d.cols();
  VecX tensions(robot.n_cables());
  // At rest at the last, middle and first poses (where an unstable start would be wrong already),
  // with the motors holding those tensions; not where a cable carries less than 1 % of the
  // largest limit (the cable law's kink at zero tension, within the differences' reach there, has
  // no linearisation).
  const double slack = 1e-2 * tension_scale(robot.t_min(), robot.t_max());
  for (const Eigen::Index k : {ticks - 1, ticks / 2, Eigen::Index{0}}) {
    const VecN pose = pose_d.col(k);
    if (start_at_rest(plant, tda, s.method, s.tda, pose, w_e, x, tensions) != Status::Ok) continue;
    if (!(tensions.minCoeff() > slack)) continue;
    const VecX hold = tensions * (winch.drum_radius / winch.gear_ratio);
    const Vec6 w = w_e.at(k / s.control_rate, x, plant.pose(x).R);
    if (step_is_stable(plant, s.integrator, s.dt, hold, w, x)) continue;
    log.largest_stable_dt = largest_stable_step(plant, s.integrator, s.dt, hold, w, x);
    return "invalid input: the integration step dt is unstable for the robot's stiffest mode along the trajectory "
           "(the log's largest_stable_dt is the largest stable one there)";
  }
  return nullptr;
}

Status start_at_rest(Plant& plant, TensionDistribution& tda, TdaMethod method, const TdaSettings& settings,
                     const VecN& pose, const ExternalWrench& w_e, VecX& x, VecX& tensions) {
  const Robot& robot = plant.robot();
  Status st = plant.initial_state(pose, VecX::Zero(robot.n_cables()), x);  // the rest state, for a wrench that reads it
  if (st != Status::Ok) return st;
  const Mat3 R = pose_from_coordinates(robot.pattern(), pose).R;
  const VecN we0 = coordinates_from_screw(robot.pattern(), w_e.at(0.0, x, R));
  TdaResult initial(robot.n_cables());
  st = tda.solve(method, pose, we0, settings, initial);
  if (st != Status::Ok) return st;
  tensions = initial.tensions;
  return plant.initial_state(pose, tensions, x);
}

Status settle(const Robot& robot, const VecN& pose, const VecX& tensions, const VecN& w_e,
              const SettleSettings& settings, SettleResult& result) {
  result.dt = result.largest_stable_dt = 0.0;
  auto fail = [&](Status st, const char* why) {
    result.status = st;
    result.message = why;
    return st;
  };
  if (pose.size() != robot.dof() || w_e.size() != robot.dof() || tensions.size() != robot.n_cables() ||
      result.pose.size() != robot.dof())
    return fail(Status::InvalidInput, "invalid input: the pose, wrench or tensions do not have the robot's sizes");
  if (!all_finite(w_e) || !all_finite(tensions) || !all_finite(pose))
    return fail(Status::InvalidInput, "invalid input: the pose, wrench or tensions have a non-finite value");
  if (!(settings.duration > 0.0) || !std::isfinite(settings.duration) || !(settings.dt >= 0.0) ||
      !std::isfinite(settings.dt) || !(settings.damping_ratio >= 0.0) || !std::isfinite(settings.damping_ratio))
    return fail(Status::InvalidInput, "invalid input: duration must be > 0, dt >= 0 and damping_ratio >= 0");
  PlantParameters parameters;
  parameters.winches_locked = true;
  parameters.damping_ratio = settings.damping_ratio;
  Plant plant(robot, parameters);
  PlantStepper stepper(plant);
  VecX x(plant.state_size());
  const Status st = plant.initial_state(pose, tensions, x);
  if (st != Status::Ok)
    return fail(st, st == Status::Singular ? "singular: a cable has zero length at the pose"
                                           : "invalid input: the start state cannot be computed");
  const Vec6 w = screw_from_coordinates(robot.pattern(), w_e);
  const VecX tau = VecX::Zero(robot.n_cables());
  double dt = settings.dt > 0.0 ? settings.dt : kSettleStep;
  if (!step_is_stable(plant, Integrator::Rk4, dt, tau, w, x)) {
    result.largest_stable_dt = largest_stable_step(plant, Integrator::Rk4, dt, tau, w, x);
    if (settings.dt > 0.0 || result.largest_stable_dt == 0.0)
      return fail(Status::InvalidInput, "invalid input: the step is unstable for the robot's stiffest mode at the "
                                        "start (largest_stable_dt is the largest stable one)");
    dt = 0.5 * result.largest_stable_dt;
  }
  result.dt = dt;
  const long steps = std::max(1L, std::lround(settings.duration / dt));
  for (long k = 0; k < steps; ++k) stepper.step(Integrator::Rk4, dt, tau, w, x);
  if (!all_finite(x)) return fail(Status::NotConverged, "not converged: the motion did not stay finite");
  result.pose = coordinates_from_pose(robot.pattern(), plant.pose(x));
  result.status = Status::Ok;
  result.message = kNoMessage;
  return Status::Ok;
}

}  // namespace cdpr
