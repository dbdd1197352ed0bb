#include "cdpr/sim/simulation.hpp"

#include "cdpr/sim/step_stability.hpp"
#include "cdpr/tension/tension_limits.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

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

const char* to_string(ExternalWrench::Kind kind) {
  switch (kind) {
    case ExternalWrench::Kind::None: return "none";
    case ExternalWrench::Kind::Constant: return "constant";
    case ExternalWrench::Kind::Step: return "step";
    case ExternalWrench::Kind::WaterJet: return "water_jet";
    case ExternalWrench::Kind::Function: return "function";
  }
  return "none";
}

bool external_wrench_kind_from_string(const char* name, ExternalWrench::Kind& out) {
  return enum_from_name<ExternalWrench::Kind, ExternalWrench::kKindCount>(name, out);
}

namespace {

const char* const kInvalidInput = "invalid input: ";

bool faults_fit(const SimulationFaults& faults, int m) {
  auto fits = [m](const VecX& v) { return v.size() == 0 || v.size() == m; };
  return fits(faults.snap_time) && fits(faults.freeze_start) && fits(faults.freeze_end) &&
         faults.freeze_start.size() == faults.freeze_end.size();
}

// nullptr, or why the settings are invalid input (check_settings' static part).
const char* settings_error(const Robot& robot, const SimulationSettings& s) {
  const double steps_real = 1.0 / (s.control_rate * s.dt);
  const long steps = std::isfinite(steps_real) ? std::lround(steps_real) : 0;
  if (!(s.dt > 0.0) || !(s.control_rate > 0.0) || !std::isfinite(s.dt) || !std::isfinite(s.control_rate) ||
      steps < 1 || std::fabs(steps_real - steps) > 1e-9 * steps)
    return "invalid input: dt: 1 / (control_rate dt) must be a whole number of integration steps per control tick, "
           "with dt and control_rate finite and > 0";
  if (!(s.plant.damping_ratio >= 0.0) || !std::isfinite(s.plant.damping_ratio))
    return "invalid input: plant.damping_ratio must be a finite number >= 0";
  if (!faults_fit(s.faults, robot.n_cables())) return "invalid input: faults need one time per cable (or none)";
  return nullptr;
}

}  // namespace

void check_settings(const Robot& robot, const SimulationSettings& settings) {
  if (const char* why = settings_error(robot, settings))
    throw std::invalid_argument(why + std::strlen(kInvalidInput));
  check_controller_settings(robot, settings.controller, "controller.");
}

const char* check_run(const Robot& robot, const SimulationSettings& s, const Simulation::Columns& pose_d,
                      const Simulation::Columns& twist_d, const Simulation::Columns& twist_rate_d,
                      const SimulationLog& log) {
  const int n = robot.dof(), m = robot.n_cables();
  const auto ticks = pose_d.cols();
  if (const char* why = settings_error(robot, s)) return why;
  if (ticks < 1) return "invalid input: the trajectory has no ticks";
  if (pose_d.rows() != n || twist_d.rows() != n || twist_rate_d.rows() != n || twist_d.cols() != ticks ||
      twist_rate_d.cols() != ticks)
    return "invalid input: the trajectory's poses, twists and twist rates need n rows and one column per tick";
  if (!pose_d.allFinite() || !twist_d.allFinite() || !twist_rate_d.allFinite())
    return "invalid input: the trajectory has a non-finite value";
  if (!log.fits(n, m, ticks)) return "invalid input: the log was not built for this robot and trajectory";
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
      motor_torque(MatX::Zero(m, ticks)),
      l0(MatX::Zero(m, ticks)),
      l0_measured(MatX::Zero(m, ticks)),
      slack(Eigen::MatrixXi::Zero(m, ticks)),
      saturated(Eigen::MatrixXi::Zero(m, ticks)),
      speed_limited(Eigen::MatrixXi::Zero(m, ticks)),
      tda_status(Eigen::VectorXi::Zero(ticks)),
      fk_failed_at(Eigen::VectorXi::Zero(ticks)) {}

bool SimulationLog::fits(int n, int m, Eigen::Index ticks) const {
  auto sized = [ticks](const auto& a, Eigen::Index rows) { return a.rows() == rows && a.cols() == ticks; };
  return time.size() == ticks && sized(pose, n) && sized(pose_desired, n) && sized(pose_measured, n) &&
         sized(tensions, m) && sized(tensions_cmd, m) && sized(motor_torque, m) && sized(l0, m) &&
         sized(l0_measured, m) && sized(slack, m) && sized(saturated, m) && sized(speed_limited, m) &&
         tda_status.size() == ticks && fk_failed_at.size() == ticks;
}

bool operator==(const SimulationLog& a, const SimulationLog& b) {
  auto same = [](const auto& u, const auto& v) { return u.rows() == v.rows() && u.cols() == v.cols() && u == v; };
  return same(a.time, b.time) && same(a.pose, b.pose) && same(a.pose_desired, b.pose_desired) &&
         same(a.pose_measured, b.pose_measured) && same(a.tensions, b.tensions) &&
         same(a.tensions_cmd, b.tensions_cmd) && same(a.motor_torque, b.motor_torque) && same(a.l0, b.l0) &&
         same(a.l0_measured, b.l0_measured) && same(a.slack, b.slack) && same(a.saturated, b.saturated) &&
         same(a.speed_limited, b.speed_limited) && same(a.tda_status, b.tda_status) &&
         same(a.fk_failed_at, b.fk_failed_at) && a.tda_infeasible == b.tda_infeasible &&
         a.tda_failed == b.tda_failed && a.slack_ticks == b.slack_ticks && a.fk_failed == b.fk_failed &&
         a.saturated_ticks == b.saturated_ticks && a.largest_stable_dt == b.largest_stable_dt &&
         a.status == b.status && std::strcmp(a.message, b.message) == 0;
}

namespace {

// The settings, checked (check_settings) before any member is built from them.
const SimulationSettings& checked(const Robot& robot, const SimulationSettings& settings) {
  check_settings(robot, settings);
  return settings;
}

// The faults due at `time`: cables snapped in the plant, frozen encoders' readings held in `in`
// (l0_frozen: what each encoder read last before its freeze).
void inject_faults(const SimulationFaults& faults, double time, Plant& plant, ControllerInput& in, VecX& l0_frozen) {
  const int m = static_cast<int>(in.l0.size());
  if (faults.snap_time.size() == m)
    for (int i = 0; i < m; ++i)
      if (time >= faults.snap_time(i) && !plant.cable_snapped(i)) plant.set_cable_snapped(i, true);
  if (faults.freeze_start.size() != m) return;
  for (int i = 0; i < m; ++i) {
    if (time >= faults.freeze_start(i) && time < faults.freeze_end(i)) {
      in.l0(i) = l0_frozen(i);  // the reading of the tick before the freeze, held
      in.theta_dot(i) = 0.0;
    } else {
      l0_frozen(i) = in.l0(i);
    }
  }
}

}  // namespace

Simulation::Simulation(const Robot& robot, const SimulationSettings& settings)
    : robot_(robot),
      s_(checked(robot, settings)),
      plant_(robot, settings.plant),
      stepper_(plant_),
      controller_(robot, settings.controller, settings.method, settings.tda, 1.0 / settings.control_rate),
      in_(robot),
      out_(robot),
      x_(VecX::Zero(13 + 2 * robot.n_cables())),
      l0_(VecX::Zero(robot.n_cables())),
      applied_(VecX::Zero(robot.n_cables())) {}

Status Simulation::run(const Columns& pose_d, const Columns& twist_d, const Columns& twist_rate_d,
                       const ExternalWrench& w_e, SimulationLog& log) {
  const int m = robot_.n_cables();
  const auto ticks = pose_d.cols();
  const MotionPattern pat = robot_.pattern();
  const double T = 1.0 / s_.control_rate;
  const int steps = static_cast<int>(std::lround(T / s_.dt));
  log.start();
  if (const char* why = check_run(robot_, s_, pose_d, twist_d, twist_rate_d, log))
    return log.finish(Status::InvalidInput, why);
  const VecN q0 = pose_d.col(0);
  VecX tensions0(m);
  if (const char* why = check_step(plant_, controller_.tension_distribution(), s_, pose_d, w_e, x_, log))
    return log.finish(Status::InvalidInput, why);
  Status st = start_at_rest(plant_, controller_.tension_distribution(), s_.method, s_.tda, q0, w_e, x_, tensions0);
  if (st != Status::Ok) return log.finish(st, start_message(st));
  controller_.reset(q0, tensions0);
  l0_frozen_.setZero(m);

  for (Eigen::Index k = 0; k < ticks; ++k) {
    const double time = k * T;
    // measurements and reference for the controller
    const Pose P_true = plant_.pose(x_);
    plant_.unstrained_lengths(x_, l0_);
    in_.l0 = l0_;
    in_.theta_dot = x_.segment(13 + m, m);
    inject_faults(s_.faults, time, plant_, in_, l0_frozen_);
    in_.pose = coordinates_from_pose(pat, P_true);
    Vec6 tw;
    tw << x_.segment<3>(7), x_.segment<3>(10);
    in_.twist = coordinates_from_screw(pat, tw);
    in_.pose_d = pose_d.col(k);
    in_.twist_d = twist_d.col(k);
    in_.twist_rate_d = twist_rate_d.col(k);
    st = controller_.update(in_, out_);
    log.record_controller(k, time, l0_, in_, out_, st);
    plant_.applied_torques(x_, out_.tau, applied_);
    log.record_motors(k, robot_.winch(), out_.tau, applied_);
    // integrate over the tick
    const Vec6 wext = w_e.at(time, x_, P_true.R);
    for (int sidx = 0; sidx < steps; ++sidx) {
      stepper_.step(s_.integrator, s_.dt, out_.tau, wext, x_);
      if (sidx == 0) log.record_tensions(k, stepper_.start_tensions());  // the tensions at this tick
    }
    if (!all_finite(x_))
      return log.finish(Status::NotConverged, "not converged: the state stopped being finite (the integration diverged)");
    report_progress(s_, k, ticks);
  }
  return log.finish(Status::Ok, kNoMessage);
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

const char* start_message(Status st) {
  switch (st) {
    case Status::Ok: return kNoMessage;
    case Status::Infeasible:
      return "infeasible: no tensions within [t_min, t_max] hold the platform at the trajectory's first pose under "
             "the external wrench at t = 0";
    case Status::Singular: return "singular: the trajectory's first pose is singular";
    default: return "invalid input: the start state cannot be computed";
  }
}

RestStart rest_start(const Robot& robot, const SimulationSettings& settings, const VecN& pose,
                     const ExternalWrench& w_e) {
  Plant plant(robot, PlantParameters{});
  TensionDistribution tda(robot);
  VecX x;
  RestStart start(robot.n_cables());
  start.status = start_at_rest(plant, tda, settings.method, settings.tda, pose, w_e, x, start.tensions);
  start.message = start_message(start.status);
  start.l0_ref = plant.l0_ref();
  return start;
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
