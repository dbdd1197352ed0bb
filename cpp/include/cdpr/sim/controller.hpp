// The controller of the seed's Fig. 3, one control tick at a time (Ruckig-style: input in,
// output out, a status back): the simulator's loop calls it, and so can any other plant (MuJoCo,
// a real robot). Allocation-free after construction, never throws in update().
//
// Control tick (period T):
//  1. measure: Encoders: X_m = forward geometry of the unstrained lengths l0 (cable stretch is
//     invisible, as on the prototype), and twist_m its time derivative: at the fit W r = 0
//     (r = l(X_m) - l0), so H twist_m = -W dl0/dt with dl0/dt = -r theta_dot and H = W W^T +
//     sum_i r_i A_i, forward geometry's Newton matrix (its factorisation is reused; W W^T when
//     the fit failed);
//     TruePose: the pose and twist given;
//  2. error: e = [p_d - p_m; log(R_d R_m^T)] (rotation vector), de = twist_d - twist_m, both in
//     the pattern's coordinates;
//  3. wrench the cables must produce besides gravity: w_c = M(X_m) [a_d; alpha_d]
//     + b(X_m, w_d) + Kp e + Kd de (platform.hpp), so W t = w_c - w_g;
//  4. TDA at X_m with the wrench -w_c standing for w_e (so f = -(w_e + w_g) = w_c - w_g; SOTDA
//     without its displacement diagnostics, SotdaSettings::displacements);
//     if it reports Infeasible the least-violating tensions are used; on any other failure the
//     previous command is kept;
//  5. motor torque tau_i = (r t_i + friction compensation) / G.
#pragma once
#include "cdpr/kinematics/forward_geometry.hpp"
#include "cdpr/tda/tension_distribution.hpp"

namespace cdpr {

enum class Feedback { Encoders, TruePose };

struct ControllerSettings {
  VecN kp, kd;                 // diagonal PD gains, pattern coordinates (n each)
  Feedback feedback = Feedback::Encoders;
  bool friction_compensation = false;
};

// One tick's measurements and reference (pattern coordinates; twists in screw form, the
// pattern rows of [v; w] and [a; alpha]).
struct ControllerInput {
  explicit ControllerInput(const Robot& robot);
  VecX l0, theta_dot;             // encoders: unstrained lengths (m) and drum rates (rad/s), m each
  VecN pose, twist;               // the true pose and twist (n each): read with Feedback::TruePose only
  VecN pose_d, twist_d, twist_rate_d;  // reference (n each)
};

struct ControllerOutput {
  explicit ControllerOutput(const Robot& robot);
  VecX tau;                       // motor torques (N m at the motor, before saturation), m
  VecX tensions;                  // the commanded tensions (m)
  VecN pose_measured;             // the pose the controller used (n)
  VecN twist_measured;            // the twist it used (n, screw coordinates [v; w] of the pattern)
  Status tda_status = Status::InvalidInput;
  const char* message = "no tick yet";  // why tda_status is not Ok: the TDA's message, or the bad input
  // Encoder forward geometry failed: its residual is above twice the stretch of every cable at
  // t_max (the fit can be no worse than the true pose, whose residual is the stretch).
  bool fk_failed = false;
};

class Controller {
 public:
  // Keeps a reference to robot (its winches give the torques, Robot::winch()). Throws
  // std::invalid_argument at set-up for gains of the wrong size or non-finite gains, or a control
  // period that is not positive.
  Controller(const Robot& robot, const ControllerSettings& settings, TdaMethod method, const TdaSettings& tda,
             double period);
  // Starts at a known pose with a known command (the first encoder tick iterates forward
  // geometry from it to convergence).
  void reset(const VecN& pose, const VecX& tensions);
  // One control tick. Returns InvalidInput for sizes or non-finite input (the previous command is
  // kept in out), otherwise the TDA's status (Infeasible: least-violating tensions applied).
  Status update(const ControllerInput& in, ControllerOutput& out);

  const Robot& robot() const { return robot_; }
  TensionDistribution& tension_distribution() { return tda_; }

 private:
  const Robot& robot_;
  ControllerSettings s_;
  TdaMethod method_;
  TdaSettings tda_settings_;
  double period_;
  TensionDistribution tda_;
  ForwardGeometry fk_;
  ForwardGeometrySettings fk_settings_;
  ForwardGeometryResult fk_result_;
  Geometry gm_;
  TdaResult tda_result_;
  VecX t_cmd_;
  VecN q_meas_, twist_prev_;
  Pose pose_meas_;  // q_meas_ as a pose
  Vec6 free_;  // 1 for the pattern's screw coordinates
  Lu6 fallback_lu_;  // W W^T for the measured twist when the fit failed
  VecX tmax_per_ES_;  // t_max,i / (E S)_i
  VecX zero_residual_;  // zeros (m): length_hessian then gives W W^T
};

}  // namespace cdpr
