#include "cdpr/sim/controller.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "cdpr/core/line_search.hpp"
#include "cdpr/kinematics/stiffness.hpp"
#include "cdpr/sim/cable_law.hpp"
#include "cdpr/sim/platform.hpp"

namespace cdpr {

const char* to_string(Feedback feedback) {
  switch (feedback) {
    case Feedback::Encoders: return "encoders";
    case Feedback::TruePose: return "true_pose";
  }
  return "encoders";
}

bool feedback_from_string(const char* name, Feedback& out) { return enum_from_name<Feedback, kFeedbackCount>(name, out); }

namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

// Throws naming `field` unless `gains` holds one finite gain >= 0 per coordinate of the robot.
void check_gains(const Robot& robot, const VecN& gains, const std::string& field) {
  if (gains.size() != robot.dof())
    throw std::invalid_argument(field + ": expected " + std::to_string(robot.dof()) + " gains (one per coordinate of " +
                                to_string(robot.pattern()) + "), got " + std::to_string(gains.size()));
  for (Eigen::Index i = 0; i < gains.size(); ++i)
    if (!std::isfinite(gains(i)))
      throw std::invalid_argument(field + ": gains must be finite, got " + number(gains(i)) + " for coordinate " +
                                  std::to_string(i + 1));
  Eigen::Index worst = 0;
  if (gains.size() > 0 && gains.minCoeff(&worst) < 0.0)
    throw std::invalid_argument(field + ": gains must be >= 0 (a negative gain pushes the platform away from its "
                                "reference), got " + number(gains(worst)) + " for coordinate " +
                                std::to_string(worst + 1));
}

}  // namespace

void check_controller_settings(const Robot& robot, const ControllerSettings& settings, const char* prefix) {
  check_gains(robot, settings.kp, std::string(prefix) + "kp");
  check_gains(robot, settings.kd, std::string(prefix) + "kd");
}

double drum_loop_ratio(const Robot& robot, const VecN& kd, double control_rate, const VecN& pose) {
  const int n = robot.dof();
  if (kd.size() != n || !all_finite(kd))
    throw std::invalid_argument("kd: expected " + std::to_string(n) + " finite gains");
  if (!(control_rate > 0.0) || !std::isfinite(control_rate))
    throw std::invalid_argument("control_rate: expected a finite number > 0 (Hz), got " + number(control_rate));
  Geometry g(robot);
  if (update_geometry(robot, pose, g) != Status::Ok)
    throw std::invalid_argument("pose: expected one finite pose of the robot's pattern away from a zero-length cable");
  const WinchParameters& w = robot.winch();
  const double J = w.drum_inertia + w.gear_ratio * w.gear_ratio * w.rotor_inertia;
  if (!(J > 0.0)) return std::numeric_limits<double>::infinity();
  const MatX WWt = g.W * g.W.transpose();
  const Eigen::LDLT<MatX> gram(WWt);
  if (gram.info() != Eigen::Success || !(gram.vectorD().cwiseAbs().minCoeff() > 1e-14 * WWt.diagonal().maxCoeff()))
    throw std::invalid_argument("pose: the wrench matrix is singular there (no drum loop ratio)");
  const MatX A = gram.solve(g.W);  // (W W^T)^-1 W: a drum length change as a pose change
  const MatX D = w.drum_radius * w.drum_radius * (A.transpose() * kd.asDiagonal() * A);
  const Eigen::SelfAdjointEigenSolver<MatX> eigen(D, Eigen::EigenvaluesOnly);
  return eigen.eigenvalues().maxCoeff() / (J * control_rate);
}

ControllerSettings default_gains(const Robot& robot, const GainRule& rule) {
  if (!(rule.bandwidth > 0.0) || !std::isfinite(rule.bandwidth))
    throw std::invalid_argument("bandwidth: expected a finite number > 0 (rad/s), got " + number(rule.bandwidth));
  if (!(rule.damping >= 0.0) || !std::isfinite(rule.damping))
    throw std::invalid_argument("damping: expected a finite damping ratio >= 0, got " + number(rule.damping));
  if (!(rule.rotation_bandwidth >= 0.0) || !std::isfinite(rule.rotation_bandwidth))
    throw std::invalid_argument("rotation_bandwidth: expected a finite number > 0 (rad/s), got " +
                                number(rule.rotation_bandwidth));
  if (!(rule.control_rate > 0.0) || !std::isfinite(rule.control_rate))
    throw std::invalid_argument("control_rate: expected a finite number > 0 (Hz), got " + number(rule.control_rate));
  const MotionPattern pattern = robot.pattern();
  const auto& rows = screw_indices(pattern);
  Vec6 inertia;
  inertia.head<3>().setConstant(robot.mass());
  inertia.tail<3>() = robot.inertia().diagonal().cwiseMax(kGainInertiaFloor);
  ControllerSettings s;
  auto set = [&](double omega_translation, double omega_rotation) {
    s.kp.resize(robot.dof());
    s.kd.resize(robot.dof());
    for (int c = 0; c < robot.dof(); ++c) {
      const double omega = rows[c] < 3 ? omega_translation : omega_rotation;
      s.kp(c) = inertia(rows[c]) * omega * omega;
      s.kd(c) = 2.0 * rule.damping * inertia(rows[c]) * omega;
    }
  };
  const double bw = rule.bandwidth;
  if (rule.rotation_bandwidth > 0.0) {
    set(bw, rule.rotation_bandwidth);
    return s;
  }
  auto ratio = [&](double omega_translation, double omega_rotation) {
    set(omega_translation, omega_rotation);
    return drum_loop_ratio(robot, s.kd, rule.control_rate, robot.home_pose());
  };
  if (ratio(bw, 3.0 * bw) <= kDrumLoopLimit) return s;  // set at 3 x bandwidth
  const double both = ratio(bw, bw);
  if (both > kDrumLoopLimit) {
    const double scale = kDrumLoopLimit / both;  // kd, and so the ratio, is linear in a common scale
    set(scale * bw, scale * bw);
    return s;
  }
  // The largest rotation bandwidth in [bw, 3 bw] within the limit (the ratio grows with it): the
  // least -omega at which the ratio holds.
  const double w_rot = -bisect_threshold(-3.0 * bw, -bw, 1e-3 * bw,
                                         [&](double minus_omega) { return ratio(bw, -minus_omega) <= kDrumLoopLimit; });
  set(bw, w_rot);
  return s;
}

ControllerInput::ControllerInput(const Robot& robot)
    : l0(VecX::Zero(robot.n_cables())),
      theta_dot(VecX::Zero(robot.n_cables())),
      pose(VecN::Zero(robot.dof())),
      twist(VecN::Zero(robot.dof())),
      pose_d(VecN::Zero(robot.dof())),
      twist_d(VecN::Zero(robot.dof())),
      twist_rate_d(VecN::Zero(robot.dof())) {}

ControllerOutput::ControllerOutput(const Robot& robot)
    : tau(VecX::Zero(robot.n_cables())),
      tensions(VecX::Zero(robot.n_cables())),
      pose_measured(VecN::Zero(robot.dof())),
      twist_measured(VecN::Zero(robot.dof())) {}

bool operator==(const ControllerOutput& a, const ControllerOutput& b) {
  auto same = [](const auto& u, const auto& v) { return u.size() == v.size() && u == v; };
  return same(a.tau, b.tau) && same(a.tensions, b.tensions) && same(a.pose_measured, b.pose_measured) &&
         same(a.twist_measured, b.twist_measured) && a.tda_status == b.tda_status && a.fk_failed == b.fk_failed &&
         std::strcmp(a.message, b.message) == 0;
}

Controller::Controller(const Robot& robot, const ControllerSettings& settings, TdaMethod method,
                       const TdaSettings& tda, double period)
    : robot_(robot),
      s_(settings),
      method_(method),
      tda_settings_(tda),
      period_(period),
      tda_(robot),
      fk_(robot),
      gm_(robot),
      tda_result_(robot.n_cables()),
      t_cmd_(VecX::Zero(robot.n_cables())),
      q_meas_(robot.home_pose()),
      twist_prev_(VecN::Zero(robot.dof())),
      free_(pattern_mask(robot.pattern())),
      tmax_stretch_per_metre_(robot.n_cables()),
      zero_residual_(VecX::Zero(robot.n_cables())) {
  check_controller_settings(robot, s_);
  for (int i = 0; i < robot.n_cables(); ++i)
    tmax_stretch_per_metre_(i) = cable_stretch_per_metre(robot.ES()(i), robot.t_max()(i));
  if (!(period > 0.0) || !std::isfinite(period))
    throw std::invalid_argument("Controller: the control period must be > 0");
  fk_settings_.tolerance = 1e-12;
  tda_settings_.sotda.displacements = false;  // the loop needs the tensions only
  reset(robot.home_pose(), VecX::Zero(robot.n_cables()));
}

void Controller::reset(const VecN& pose, const VecX& tensions) {
  if (pose.size() == robot_.dof() && all_finite(pose)) q_meas_ = pose;
  pose_meas_ = pose_from_coordinates(robot_.pattern(), q_meas_);
  if (tensions.size() == robot_.n_cables() && all_finite(tensions)) t_cmd_ = tensions;
  twist_prev_.setZero();
  // Encoder lengths l0 are inconsistent by the cable stretch (a few mm), so forward geometry
  // converges to a least-squares pose with a non-zero residual, millimetres from the true pose.
  // The first tick starts from the reset pose and iterates to convergence; later ticks start
  // from the last measurement moved on by the last measured twist, and one Newton step
  // (quadratic convergence) reaches the fit: on the ROWC line under 30 N within 3e-9 m of a
  // converged solve at the worst tick (the start-up transient), far below an encoder's
  // resolution.
  fk_settings_.max_iterations = 100;
}

Status Controller::update(const ControllerInput& in, ControllerOutput& out) {
  const int n = robot_.dof(), m = robot_.n_cables();
  const MotionPattern pat = robot_.pattern();
  const bool encoders = s_.feedback == Feedback::Encoders;
  const bool sizes = in.l0.size() == m && in.theta_dot.size() == m && in.pose.size() == n && in.twist.size() == n &&
                     in.pose_d.size() == n && in.twist_d.size() == n && in.twist_rate_d.size() == n &&
                     out.tau.size() == m && out.tensions.size() == m && out.pose_measured.size() == n &&
                     out.twist_measured.size() == n;
  if (!sizes || !all_finite(in.theta_dot) || !all_finite(in.pose_d) || !all_finite(in.twist_d) ||
      !all_finite(in.twist_rate_d) || (encoders && !all_finite(in.l0)) ||
      (!encoders && (!all_finite(in.pose) || !all_finite(in.twist)))) {
    out.message = !sizes ? "invalid input: a reading, the reference or the output has the wrong size"
                         : "invalid input: a reading or the reference is not finite";
    return out.tda_status = Status::InvalidInput;
  }
  const WinchParameters& wp = robot_.winch();

  // 1. measurement
  VecN twist_m(n);
  const Geometry* g_meas = &gm_;  // the geometry at the measured pose
  out.fk_failed = false;
  if (encoders) {
    // Guess: the last measured pose moved on by the last measured twist over one tick, so that
    // the guess is within ~(acceleration) T^2 of the fit.
    Pose guess = pose_meas_;
    apply_screw(screw_from_coordinates(pat, twist_prev_) * period_, guess);
    fk_.solve(in.l0, guess, fk_settings_, fk_result_);
    fk_settings_.max_iterations = 1;
    if (fk_result_.status != Status::InvalidInput && all_finite(fk_result_.pose)) {
      q_meas_ = fk_result_.pose;
      g_meas = &fk_.geometry();  // forward geometry's last iterate: the geometry at q_meas_
    } else {
      update_geometry(robot_, q_meas_, gm_);
    }
    // The fit's residual is at most the true pose's, |stretch| = |t_i / k_i|: a failure is a
    // residual above twice the stretch every cable would have at t_max.
    double stretch2 = 0.0;
    for (int i = 0; i < m; ++i) {
      const double stretch = cable_stretch(tmax_stretch_per_metre_(i), in.l0(i), robot_.l_extra()(i),
                                           robot_.t_max()(i) * robot_.frame_compliance()(i));
      stretch2 += stretch * stretch;
    }
    out.fk_failed = fk_result_.status == Status::InvalidInput || fk_result_.status == Status::Singular ||
                    !(fk_result_.residual <= 2.0 * std::sqrt(stretch2) + 1e-9);
    // The measured twist is the time derivative of the fit: H dX/dt = -W dl0/dt, dl0/dt =
    // -r theta_dot, with forward geometry's Newton matrix H = W W^T + sum_i r_i A_i (its last
    // factorisation, one step from the fit). When the fit failed (no factorisation, or a
    // residual too large for H to be trusted), the least-squares twist of W W^T at the
    // measured pose instead: positive definite whenever W has full rank.
    const Mat6X& W6 = g_meas->W6;
    Vec6 Wl = Vec6::Zero();
    for (int i = 0; i < m; ++i) Wl += (-wp.drum_radius * in.theta_dot(i)) * W6.col(i);  // W dl0/dt
    Wl = Wl.cwiseProduct(free_);
    Vec6 twist6;
    if (fk_.newton_valid() && !out.fk_failed) {
      twist6 = fk_.newton_factorization().solve(Wl);
    } else {
      Mat6 A;
      length_hessian(*g_meas, zero_residual_, A);  // W W^T + sum_i 0 A_i
      mask_frozen(free_, 1.0, A);
      fallback_lu_.compute(A);
      twist6 = fallback_lu_.min_pivot() > 1e-14 * fallback_lu_.max_pivot() ? fallback_lu_.solve(Wl) : Vec6::Zero();
    }
    twist_m = -coordinates_from_screw(pat, twist6);
    twist_prev_ = twist_m;
  } else {
    q_meas_ = in.pose;
    twist_m = in.twist;
    update_geometry(robot_, q_meas_, gm_);
  }
  pose_meas_ = g_meas->pose;  // = pose_from_coordinates(q_meas_), without the round trip
  // Re-projected onto SO(3) (unit quaternion): the next tick's guess composes rotations onto it,
  // and rounding would otherwise accumulate tick after tick.
  const Eigen::Vector4d q = quaternion_from_rotation(pose_meas_.R);
  pose_meas_.R = rotation_from_quaternion(q(0), q(1), q(2), q(3));
  const Pose& P_m = pose_meas_;
  // 2. error (pattern coordinates)
  const Pose P_d = pose_from_coordinates(pat, in.pose_d);
  Vec6 e6;
  e6.head<3>() = P_d.p - P_m.p;
  e6.tail<3>() = log_so3(P_d.R * P_m.R.transpose());
  const VecN e = coordinates_from_screw(pat, e6);
  const VecN de = in.twist_d - twist_m;
  // 3. feedforward M [a_d; alpha_d] + b(w_d), plus PD
  const Vec6 w_d6 = screw_from_coordinates(pat, in.twist_d), acc_d6 = screw_from_coordinates(pat, in.twist_rate_d);
  const Vec6 ff6 = platform_wrench(robot_, P_m.R, acc_d6.head<3>(), acc_d6.tail<3>(), w_d6.tail<3>());
  const VecN w_c = coordinates_from_screw(pat, ff6) + s_.kp.cwiseProduct(e) + s_.kd.cwiseProduct(de);
  // 4. tension distribution: -w_c stands for w_e, so that W t = w_c - w_g
  const Status st = tda_.solve(method_, *g_meas, -w_c, tda_settings_, tda_result_);
  if (st == Status::Ok)
    t_cmd_ = tda_result_.tensions;
  else if (st == Status::Infeasible)
    t_cmd_ = tda_result_.tensions.cwiseMax(0.0);  // least-violating; a cable cannot push
  // (any other failure keeps the previous command)
  // 5. motor torques
  for (int i = 0; i < m; ++i) {
    double drum = wp.drum_radius * t_cmd_(i);
    if (s_.friction_compensation) {
      const double rate = in.theta_dot(i);
      drum += wp.viscous_friction * rate + wp.coulomb_friction * std::tanh(rate / wp.coulomb_smoothing);
    }
    out.tau(i) = drum / wp.gear_ratio;
  }
  out.tensions = t_cmd_;
  out.pose_measured = q_meas_;
  out.twist_measured = twist_m;
  out.message = tda_result_.message;
  return out.tda_status = st;
}

}  // namespace cdpr
