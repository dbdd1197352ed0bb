#include "cdpr/sim/simulation.hpp"

#include <cmath>

namespace cdpr {

namespace {

// A pattern-coordinate vector (n) as a 6-D screw/wrench (zeros elsewhere), and back.
Vec6 expand(MotionPattern pattern, const VecN& v) {
  Vec6 out = Vec6::Zero();
  const auto& idx = screw_indices(pattern);
  for (int c = 0; c < v.size(); ++c) out(idx[c]) = v(c);
  return out;
}

VecN reduce(MotionPattern pattern, const Vec6& v) {
  const int n = dof(pattern);
  const auto& idx = screw_indices(pattern);
  VecN out(n);
  for (int c = 0; c < n; ++c) out(c) = v(idx[c]);
  return out;
}

}  // namespace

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

SimulationLog::SimulationLog(int n, int m, int ticks)
    : time(VecX::Zero(ticks)),
      pose(MatX::Zero(n, ticks)),
      pose_desired(MatX::Zero(n, ticks)),
      pose_measured(MatX::Zero(n, ticks)),
      tensions(MatX::Zero(m, ticks)),
      tensions_cmd(MatX::Zero(m, ticks)),
      l0(MatX::Zero(m, ticks)),
      motor_torque(MatX::Zero(m, ticks)),
      slack(Eigen::MatrixXi::Zero(m, ticks)),
      tda_status(Eigen::VectorXi::Zero(ticks)) {}

Simulation::Simulation(const Robot& robot, const SimulationSettings& settings)
    : robot_(robot),
      s_(settings),
      plant_(robot, settings.plant),
      stepper_(plant_),
      tda_(robot),
      fk_(robot),
      gm_(robot),
      tda_result_(robot.n_cables()),
      x_(VecX::Zero(13 + 2 * robot.n_cables())),
      tau_(VecX::Zero(robot.n_cables())),
      t_cmd_(VecX::Zero(robot.n_cables())),
      l0_(VecX::Zero(robot.n_cables())),
      ldot0_(VecX::Zero(robot.n_cables())),
      tmp_m_(VecX::Zero(robot.n_cables())),
      q_meas_(VecN::Zero(robot.dof())) {}

Status Simulation::run(const MatX& pose_d, const MatX& twist_d, const MatX& twist_rate_d, const ExternalWrench& w_e,
                       SimulationLog& log) {
  const int n = robot_.dof(), m = robot_.n_cables();
  const auto ticks = pose_d.cols();
  const MotionPattern pat = robot_.pattern();
  const double T = 1.0 / s_.control_rate;
  const double steps_real = T / s_.dt;
  const int steps = static_cast<int>(std::lround(steps_real));
  const ControllerSettings& c = s_.controller;
  if (ticks < 1 || pose_d.rows() != n || twist_d.rows() != n || twist_rate_d.rows() != n || twist_d.cols() != ticks ||
      twist_rate_d.cols() != ticks || !pose_d.allFinite() || !twist_d.allFinite() || !twist_rate_d.allFinite() ||
      !(s_.dt > 0.0) || !(s_.control_rate > 0.0) || steps < 1 || std::fabs(steps_real - steps) > 1e-9 * steps ||
      c.kp.size() != n || c.kd.size() != n || !c.kp.allFinite() || !c.kd.allFinite() || log.time.size() != ticks ||
      log.pose.rows() != n || log.tensions.rows() != m)
    return Status::InvalidInput;
  const WinchParameters& wp = s_.plant.winch;

  // Initial state: at rest at pose_d(0), holding the TDA's tensions for the wrench at t = 0.
  const VecN q0 = pose_d.col(0);
  const Pose P0 = pose_from_coordinates(pat, q0);
  plant_.initial_state(q0, VecX::Zero(m), x_);  // the rest state at q0, for a wrench that reads it
  const VecN we0 = reduce(pat, w_e.at(0.0, x_, P0.R));
  Status st = tda_.solve(s_.method, q0, we0, s_.tda, tda_result_);
  if (st != Status::Ok) return st;
  st = plant_.initial_state(q0, tda_result_.tensions, x_);
  if (st != Status::Ok) return st;
  t_cmd_ = tda_result_.tensions;
  q_meas_ = q0;
  twist_prev_.setZero(n);
  log.tda_infeasible = log.tda_failed = log.slack_ticks = log.fk_failed = 0;

  // Encoder lengths l0 are inconsistent by the cable stretch (a few mm), so forward geometry
  // converges to a least-squares pose with a non-zero residual, millimetres from the true pose.
  // The first tick starts from pose_d(0) and iterates to convergence; later ticks start from
  // the last measurement moved on by the last measured twist, and one Newton step (quadratic
  // convergence) reaches the fit: on the ROWC line under 30 N within 3e-9 m of a converged
  // solve at the worst tick (the start-up transient), far below an encoder's resolution. A
  // failure is a fit residual above 1 cm.
  ForwardGeometrySettings fk_settings;
  fk_settings.max_iterations = 100;
  fk_settings.tolerance = 1e-12;
  ForwardGeometryResult fk_result;
  Mat6 M;
  Vec6 b;
  for (Eigen::Index k = 0; k < ticks; ++k) {
    const double time = k * T;
    // 1. measurement
    const Pose P_true = plant_.pose(x_);
    VecN twist_m(n);
    plant_.unstrained_lengths(x_, l0_);
    const Geometry* g_meas = &gm_;  // the geometry at the measured pose
    if (c.feedback == Feedback::Encoders) {
      // Guess: the last measured pose moved on by the last measured twist over one tick, so that
      // the guess is within ~(acceleration) T^2 of the fit.
      Pose guess = pose_from_coordinates(pat, q_meas_);
      apply_screw(expand(pat, twist_prev_) * T, guess);
      fk_.solve(l0_, coordinates_from_pose(pat, guess), fk_settings, fk_result);
      fk_settings.max_iterations = 1;
      if (fk_result.status != Status::InvalidInput && fk_result.pose.allFinite()) {
        q_meas_ = fk_result.pose;
        g_meas = &fk_.geometry();  // forward geometry's last iterate: the geometry at q_meas_
      } else {
        update_geometry(robot_, q_meas_, gm_);
      }
      if (!(fk_result.residual < 1e-2)) ++log.fk_failed;
      // dl0/dt = -r theta_dot; dl/dt = -W^T twist  =>  twist = -(W W^T)^-1 W dl0/dt
      ldot0_ = -wp.drum_radius * x_.segment(13 + m, m);
      const MatX& W = g_meas->W;
      const MatN A = W.lazyProduct(W.transpose());  // lazy: too small for a blocked product
      const VecN Wl = W.lazyProduct(ldot0_);
      twist_m = -A.llt().solve(Wl);
      twist_prev_ = twist_m;
    } else {
      q_meas_ = coordinates_from_pose(pat, P_true);
      Vec6 tw;
      tw << x_.segment<3>(7), x_.segment<3>(10);
      twist_m = reduce(pat, tw);
      update_geometry(robot_, q_meas_, gm_);
    }
    const Pose P_m = pose_from_coordinates(pat, q_meas_);
    // 2. error (pattern coordinates)
    const VecN qd = pose_d.col(k);
    const Pose P_d = pose_from_coordinates(pat, qd);
    Vec6 e6;
    e6.head<3>() = P_d.p - P_m.p;
    e6.tail<3>() = log_so3(P_d.R * P_m.R.transpose());
    const VecN e = reduce(pat, e6);
    const VecN de = VecN(twist_d.col(k)) - twist_m;
    // 3. feedforward M [a_d; alpha_d] + b(w_d), plus PD
    platform_mass_matrix(robot_, P_m.R, M);
    const Vec6 w_d6 = expand(pat, VecN(twist_d.col(k)));
    platform_bias(robot_, P_m.R, w_d6.tail<3>(), b);
    const Vec6 ff6 = M * expand(pat, VecN(twist_rate_d.col(k))) + b;
    const VecN w_c = reduce(pat, ff6) + c.kp.cwiseProduct(e) + c.kd.cwiseProduct(de);
    // 4. tension distribution: -w_c stands for w_e, so that W t = w_c - w_g
    st = tda_.solve(s_.method, *g_meas, -w_c, s_.tda, tda_result_);
    if (st == Status::Ok) {
      t_cmd_ = tda_result_.tensions;
    } else if (st == Status::Infeasible) {
      t_cmd_ = tda_result_.tensions.cwiseMax(0.0);  // least-violating; a cable cannot push
      ++log.tda_infeasible;
    } else {
      ++log.tda_failed;  // keep the previous command
    }
    // 5. motor torques
    for (int i = 0; i < m; ++i) {
      double drum = wp.drum_radius * t_cmd_(i);
      if (c.friction_compensation) {
        const double rate = x_(13 + m + i);
        drum += wp.viscous_friction * rate + wp.coulomb_friction * std::tanh(rate / wp.coulomb_smoothing);
      }
      tau_(i) = drum / wp.gear_ratio;
    }
    // log the state at this tick
    log.time(k) = time;
    log.pose.col(k) = coordinates_from_pose(pat, P_true);
    log.pose_desired.col(k) = qd;
    log.pose_measured.col(k) = q_meas_;
    plant_.cable_tensions(x_, tmp_m_);
    log.tensions.col(k) = tmp_m_;
    log.tensions_cmd.col(k) = t_cmd_;
    log.l0.col(k) = l0_;
    plant_.applied_torques(x_, tau_, tmp_m_);
    log.motor_torque.col(k) = tmp_m_;
    bool any_slack = false;
    for (int i = 0; i < m; ++i) {
      log.slack(i, k) = log.tensions(i, k) <= 0.0 ? 1 : 0;
      any_slack = any_slack || log.slack(i, k);
    }
    log.slack_ticks += any_slack ? 1 : 0;
    log.tda_status(k) = static_cast<int>(st);
    // integrate over the tick
    const Vec6 wext = w_e.at(time, x_, P_true.R);
    for (int sidx = 0; sidx < steps; ++sidx) stepper_.step(s_.integrator, s_.dt, tau_, wext, x_);
    if (!x_.allFinite()) return Status::NotConverged;
    if (s_.progress && s_.progress_every > 0 && (k + 1) % s_.progress_every == 0)
      s_.progress(static_cast<double>(k + 1) / static_cast<double>(ticks));
  }
  if (s_.progress && (s_.progress_every <= 0 || ticks % s_.progress_every != 0)) s_.progress(1.0);
  return Status::Ok;
}

Status settle(const Robot& robot, const VecN& pose, const VecX& tensions, const VecN& w_e, double duration, double dt,
              double damping_ratio, VecN& settled) {
  if (pose.size() != robot.dof() || w_e.size() != robot.dof() || tensions.size() != robot.n_cables() ||
      !w_e.allFinite() || !(duration > 0.0) || !(dt > 0.0) || !(damping_ratio >= 0.0))
    return Status::InvalidInput;
  PlantParameters parameters;
  parameters.winches_locked = true;
  parameters.damping_ratio = damping_ratio;
  Plant plant(robot, parameters);
  PlantStepper stepper(plant);
  VecX x(plant.state_size());
  const Status st = plant.initial_state(pose, tensions, x);
  if (st != Status::Ok) return st;
  const Vec6 w = expand(robot.pattern(), w_e);
  const VecX tau = VecX::Zero(robot.n_cables());
  const long steps = std::lround(duration / dt);
  for (long k = 0; k < steps; ++k) stepper.step(Integrator::Rk4, dt, tau, w, x);
  if (!x.allFinite()) return Status::NotConverged;
  settled = coordinates_from_pose(robot.pattern(), plant.pose(x));
  return Status::Ok;
}

}  // namespace cdpr
