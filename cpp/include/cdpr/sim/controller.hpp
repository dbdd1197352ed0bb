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
#include "cdpr/core/enum_names.hpp"
#include "cdpr/tda/tension_distribution.hpp"

namespace cdpr {

enum class Feedback { Encoders, TruePose };
constexpr int kFeedbackCount = 2;
// "encoders", "true_pose".
const char* to_string(Feedback feedback);
bool feedback_from_string(const char* name, Feedback& out);

struct ControllerSettings {
  VecN kp, kd;                 // diagonal PD gains, pattern coordinates (n each, >= 0)
  Feedback feedback = Feedback::Encoders;
  bool friction_compensation = false;
};

// Throws std::invalid_argument unless kp and kd hold one finite gain >= 0 per coordinate of the
// robot, naming the field (`prefix` then kp or kd) and the coordinate (counted from 1).
void check_controller_settings(const Robot& robot, const ControllerSettings& settings, const char* prefix = "");

// How hard the D term works on a winch drum with encoder feedback: T lambda_max(D_drum) / J, T
// the control period, J = J_drum + G^2 J_rotor the drum-side winch inertia, and D_drum =
// r^2 A^T diag(kd) A with A = (W W^T)^-1 W at `pose`: a drum turn is read as a pose change
// through forward geometry, and the D term's wrench becomes tensions through W's pseudo-inverse.
// Above about 2 the discrete loop on the drum's inertia is unstable whatever the platform does (a
// velocity loop u = -c v held over a period T on an inertia J is unstable beyond c T / J = 2;
// holding their home pose, IPAnema shakes from 1.7 and ROWC from 2.4, where the encoders' view of
// the cables' stretch adds to it). +inf for a winch without inertia. Set-up only (allocates);
// throws std::invalid_argument for sizes, non-finite values, a control rate that is not > 0, or a
// singular pose.
double drum_loop_ratio(const Robot& robot, const VecN& kd, double control_rate, const VecN& pose);
// The most default_gains allows (ROWC's nominal gains give 0.97), and the most a run should take
// (Python's simulate refuses more unless told to run anyway).
constexpr double kDrumLoopLimit = 1.0;
constexpr double kDrumLoopUnstable = 1.5;

// The rule of default_gains: translations at `bandwidth` (rad/s), rotations at
// `rotation_bandwidth` (0: three times `bandwidth`, lowered as below), every axis with damping
// ratio `damping`, the drum loop judged at `control_rate` (Hz).
struct GainRule {
  double bandwidth = 25.0;
  double damping = 1.0;
  double rotation_bandwidth = 0.0;
  double control_rate = 1000.0;
};
// Each axis's moment below this (kg m^2) counts as this in the gains: a point mass's zero
// inertia still gets a rotational gain should its pattern have one.
constexpr double kGainInertiaFloor = 1e-6;

// Diagonal PD gains placing each axis at its bandwidth omega with damping ratio zeta on the rigid
// platform: kp = I omega^2, kd = 2 zeta I omega, I the mass (translations) or the principal
// moment of the inertia's diagonal (rotations), in the pattern's coordinates. With the default
// rotation bandwidth, the bandwidths are lowered (the rotations' first, down to `bandwidth`, then
// both together) until drum_loop_ratio at the home pose is at most kDrumLoopLimit: a small
// platform read through forward geometry from the encoders would otherwise drive its drums
// unstable (IPAnema's 0.12 m platform at 75 rad/s gives 6). Returns settings with kp and kd set
// (the rest default). Set-up only; throws std::invalid_argument for a bandwidth or control rate
// that is not > 0, a negative damping ratio or rotation bandwidth, or a singular home pose.
ControllerSettings default_gains(const Robot& robot, const GainRule& rule = {});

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
// Every field equal (vectors by value, the messages as text).
bool operator==(const ControllerOutput& a, const ControllerOutput& b);
inline bool operator!=(const ControllerOutput& a, const ControllerOutput& b) { return !(a == b); }

class Controller {
 public:
  // Keeps a reference to robot (its winches give the torques, Robot::winch()). Throws
  // std::invalid_argument at set-up for gains of the wrong size, non-finite or negative gains
  // (naming the coordinate), or a control period that is not positive.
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
  VecX tmax_stretch_per_metre_;  // t_max,i / (E S)_i (cable_law.hpp)
  VecX zero_residual_;  // zeros (m): length_hessian then gives W W^T
};

}  // namespace cdpr
