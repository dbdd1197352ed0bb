// The simulated robot (the plant): rigid platform + elastic cables + winches, integrated with a
// fixed step. Allocation-free after construction.
//
// State x (size 13 + 2m), all in F_b:
//   x[0:3]   p          position of P
//   x[3:7]   q          orientation as a unit quaternion (w, x, y, z), R = R(q)
//   x[7:10]  v          velocity of P
//   x[10:13] w          angular velocity
//   x[13:13+m]          theta_i, drum angle of winch i (rad; positive winds the cable in)
//   x[13+m:13+2m]       theta_dot_i
// Unstrained length l0_i = l0_ref_i - r theta_i (r: drum radius; l0_ref set at construction).
//
// Cables: the law of cable_law.hpp (springs k_i = E S / (l0_i + l_extra,i), dampers
// c_i = 2 zeta sqrt(k_i m), a dead band) with elongation e_i = l_i - l0_i and
//     de_i/dt = dl_i/dt + r theta_dot_i,  dl_i/dt = -w_i^T [v; w]  (w_i the wrench matrix column).
// Winch i (drum side, J = J_drum + G^2 J_rotor, G the gear ratio):
//     J theta_ddot = G tau_i - r t_i - b theta_dot - tau_c tanh(theta_dot / omega_c)
// tau_i is the motor torque after saturation (|tau| <= torque_limit) and the speed limit (no
// torque that would speed the motor up beyond speed_limit): the winch rules below, which every
// plant applies. Locked winches: theta_dot = 0.
// Platform: platform.hpp, with w_tot = W t + w_e + w_g. Point-mass patterns: w and q are frozen.
#pragma once
#include <cmath>
#include <limits>

#include "cdpr/kinematics/cable_kernel.hpp"
#include "cdpr/kinematics/geometry.hpp"
#include "cdpr/core/enum_names.hpp"
#include "cdpr/sim/platform.hpp"

namespace cdpr {

// The motor's torque limit: the command clamped to +-limit, and none for a non-finite command.
// Branch-free, so that the loops over the winches vectorise.
inline double saturated_torque(double tau, double limit) {
  double t = tau < -limit ? -limit : tau;
  t = t > limit ? limit : t;
  return std::fabs(tau) <= std::numeric_limits<double>::max() ? t : 0.0;
}

// The motor's speed limit: no torque that would speed up a motor turning at or beyond
// speed_limit (theta_dot: the drum's rate, G theta_dot the motor's).
inline double speed_limited_torque(double tau, double theta_dot, const WinchParameters& w) {
  const bool speeding_up = (std::fabs(w.gear_ratio * theta_dot) >= w.speed_limit) & (tau * theta_dot > 0.0);
  return speeding_up ? 0.0 : tau;
}

// Both rules, per winch: the torques the motors apply for the commands tau at the drum rates
// theta_dot (m each; a wrong-sized command gives no torque). Allocation-free for an applied of
// size m.
void applied_torques(const WinchParameters& w, const VecX& tau, const Eigen::Ref<const VecX>& theta_dot,
                     VecX& applied);

// The winches are the robot's (Robot::winch(), winch.hpp).
struct PlantParameters {
  double damping_ratio = 0.0;  // zeta of every cable
  bool winches_locked = false;
};

class Plant {
 public:
  // Keeps a reference to robot (it must outlive the plant). Set-up only: throws
  // std::invalid_argument for a negative or non-finite damping ratio, a winch without inertia
  // (unless locked), or a mass matrix that is not positive definite on the pattern's coordinates.
  // l0_ref defaults to the cable lengths at the home pose.
  Plant(const Robot& robot, const PlantParameters& parameters);

  int state_size() const { return 13 + 2 * robot_.n_cables(); }
  // A state at rest at `pose` (pattern coordinates) whose cables carry `tensions` there:
  // l0_ref_i = (E S l_i - t_i l_extra,i) / (E S + t_i), so that k_i (l_i - l0_i) = t_i; theta = 0.
  // InvalidInput for sizes or non-finite values, Singular for a zero-length cable.
  Status initial_state(const VecN& pose, const VecX& tensions, VecX& x);
  // The motor torques (m, before saturation) for the evaluations that follow, saturated once: a
  // wrong-sized or non-finite command gives no torque. (The speed limit depends on the state and
  // applies in each evaluation.)
  void set_command(const VecX& tau);
  // dx/dt at x for the last command and an external wrench w_e (6, at P).
  void derivatives(const VecX& x, const Vec6& w_e, VecX& dx);
  // set_command(tau), then derivatives(x, w_e, dx).
  void derivatives(const VecX& x, const VecX& tau, const Vec6& w_e, VecX& dx);
  // Cable tensions, unstrained lengths and the applied (saturated) motor torques at x.
  void cable_tensions(const VecX& x, VecX& t);
  // The tensions of the last derivatives() call (padded to an even count: read the first m).
  const Eigen::ArrayXd& last_tensions() const { return cables_.t; }
  void unstrained_lengths(const VecX& x, VecX& l0) const;
  void applied_torques(const VecX& x, const VecX& tau, VecX& applied) const;
  // Pose of x in the pattern's coordinates (and the full Pose).
  Pose pose(const VecX& x) const;
  // Total energy: platform kinetic + gravity potential + cable elastic + winch kinetic.
  double energy(const VecX& x);
  // The tension at which the motors saturate: G torque_limit / r.
  double max_motor_tension() const { return max_tension(robot_.winch()); }

  const Robot& robot() const { return robot_; }
  const PlantParameters& parameters() const { return p_; }
  const VecX& l0_ref() const { return l0_ref_; }
  // Cuts cable i (a snapped cable carries no tension from now on) or mends it; initial_state mends
  // every cable. Ignored for i outside 0..m-1.
  void set_cable_snapped(int i, bool snapped);
  bool cable_snapped(int i) const { return cables_.ES(i) == 0.0 && robot_.ES()(i) != 0.0; }
  // Sets the reference unstrained lengths directly (e.g. long enough for every cable to be slack).
  // InvalidInput for a wrong size or a non-finite or non-positive length. Default at construction:
  // the cable lengths at the home pose (every cable just taut, zero tension).
  Status set_l0_ref(const VecX& l0_ref);
  // 1 for the screw coordinates [dp; dphi] the pattern moves, 0 for the frozen ones (their
  // accelerations are zero, and a frozen component of w does not rotate q).
  const Vec6& coordinate_mask() const { return mask_; }
  // J = J_drum + G^2 J_rotor (kg m^2, at the drum).
  double winch_inertia() const { return J_; }

 private:
  const Robot& robot_;
  PlantParameters p_;
  VecX l0_ref_;
  Geometry g_;       // set-up only (initial_state)
  double J_ = 0.0;   // winch inertia at the drum
  Vec6 mask_;       // 1 for the pattern's screw coordinates, 0 for the frozen ones
  Mat6 M_inv_p_;           // (M^p)^-1, the frozen coordinates masked (constructor)
  double damping_factor_;  // 2 zeta sqrt(m): c_i = damping_factor sqrt(k_i)
  // Updates cables_.l, l0, t at state x, whose rotation is R (tensions with damping from the
  // velocities in x), and returns the cables' wrench W t at P. The hot path of the simulator:
  // no Geometry, no W matrix.
  Vec6 evaluate_cables(const VecX& x, const Mat3& R);
  // The lengths, u_i and b_i x u_i of cables i and i + 1 over their pulleys, in place of the
  // point-exit values the cable kernel gave.
  void route_over_pulleys(int i, CablePair& cp) const;
  VecX command_;  // the motor torques, saturated (set_command)
  // buffers
  struct Cables {  // one array entry per cable, padded to an even count (plant.cpp)
    Eigen::ArrayXd ax, ay, az, bpx, bpy, bpz, ES, l_extra;  // a_i, b_i^p, E S, l_extra (constant)
    Eigen::ArrayXd compliance;                               // 1 / frame_stiffness_i (constant)
    Eigen::ArrayXd l0_ref, theta, theta_dot;                 // copies of l0_ref_ and the state
    Eigen::ArrayXd l, l0, t;                                 // results
  } cables_;
};

enum class Integrator { Rk4, SemiImplicitEuler };
constexpr int kIntegratorCount = 2;
// "rk4", "semi_implicit_euler".
const char* to_string(Integrator integrator);
bool integrator_from_string(const char* name, Integrator& out);

// One fixed step of the plant with constant tau and w_e over the step. After the step the
// quaternion is renormalised. Allocation-free (buffers in the stepper).
class PlantStepper {
 public:
  explicit PlantStepper(Plant& plant);
  void step(Integrator method, double dt, const VecX& tau, const Vec6& w_e, VecX& x);
  // The cable tensions at the state the last step started from (its first evaluation computed
  // them): what Plant::cable_tensions gives there, without evaluating the cables again.
  const VecX& start_tensions() const { return t_start_; }

 private:
  Plant& plant_;
  VecX k1_, k2_, k3_, k4_, tmp_, t_start_;
};

}  // namespace cdpr
