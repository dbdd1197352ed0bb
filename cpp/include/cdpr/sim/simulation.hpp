// The closed loop of the seed's Fig. 3: a PD controller on the platform pose plus a dynamic
// feedforward give a wrench, the tension distribution turns it into cable tensions, the
// torque-controlled winches apply them to the plant (plant.hpp).
//
// Control tick k (rate f_c, period T = 1 / f_c; the plant is integrated with a fixed step dt,
// T / dt steps per tick, torques and the external wrench held over a tick):
//  1. measure: Encoders: X_m = forward geometry of the unstrained lengths l0(theta) (cable
//     stretch is invisible, as on the prototype), twist_m = -(W W^T)^-1 W dl0/dt; TruePose:
//     the plant's pose and twist;
//  2. error: e = [p_d - p_m; log(R_d R_m^T)] (rotation vector), de = twist_d - twist_m, both in
//     the pattern's coordinates;
//  3. wrench the cables must produce besides gravity: w_c = M(X_m) [a_d; alpha_d]
//     + b(X_m, w_d) + Kp e + Kd de (platform.hpp), so W t = w_c - w_g;
//  4. TDA at X_m with the wrench -w_c standing for w_e (so f = -(w_e + w_g) = w_c - w_g);
//     if it reports Infeasible the least-violating tensions are used and the event counted;
//     on any other failure the previous command is kept (also counted);
//  5. motor torque tau_i = (r t_i + friction compensation) / G.
// The desired trajectory arrives sampled at the ticks: pose (pattern coordinates), twist and
// twist rate in screw form (pattern rows of [v; w] and [a; alpha]).
#pragma once
#include <functional>

#include "cdpr/sim/plant.hpp"
#include "cdpr/tension_distribution.hpp"

namespace cdpr {

enum class Feedback { Encoders, TruePose };

struct ControllerSettings {
  VecN kp, kd;                 // diagonal PD gains, pattern coordinates (n each)
  Feedback feedback = Feedback::Encoders;
  bool friction_compensation = false;
};

// External wrench on the platform (6-D, at P, in F_b).
struct ExternalWrench {
  enum class Kind { None, Constant, Step, WaterJet, Function };
  Kind kind = Kind::None;
  Vec6 wrench = Vec6::Zero();  // Constant; Step: the value from step_time on
  double step_time = 0.0;
  // WaterJet: a force of `magnitude` along the nozzle axis fixed to the platform (F_p), applied
  // at `point` (F_p): F = magnitude R axis, moment (R point) x F.
  Vec3 axis = Vec3::UnitY();
  Vec3 point = Vec3::Zero();
  double magnitude = 12.5;
  std::function<Vec6(double, const VecX&)> function;  // Function(time, plant state), per tick
  Vec6 at(double time, const VecX& state, const Mat3& R) const;
};

struct SimulationSettings {
  double dt = 2.5e-4;
  double control_rate = 1000.0;
  Integrator integrator = Integrator::Rk4;
  PlantParameters plant;
  ControllerSettings controller;
  TdaMethod method = TdaMethod::Sotda;
  TdaSettings tda;
  // Called with the fraction of ticks done every `progress_every` ticks (for progress bars).
  std::function<void(double)> progress;
  int progress_every = 500;
};

// Logs at the control ticks (column k = tick k).
struct SimulationLog {
  SimulationLog(int n, int m, int ticks);
  VecX time;
  MatX pose, pose_desired, pose_measured;  // n x ticks
  MatX tensions, tensions_cmd, l0, motor_torque;  // m x ticks
  Eigen::MatrixXi slack;                    // m x ticks, 1 where a cable is slack
  Eigen::VectorXi tda_status;               // Status as int
  int tda_infeasible = 0, tda_failed = 0, slack_ticks = 0, fk_failed = 0;
};

class Simulation {
 public:
  Simulation(const Robot& robot, const SimulationSettings& settings);
  // Runs the loop over the ticks of the trajectory (pose_d: n x ticks, twist_d, twist_rate_d:
  // n x ticks). Initial state: at rest at pose_d(0), the cables carrying the TDA's tensions for
  // the external wrench at t = 0, so that the plant starts in equilibrium; the controller does not
  // know that wrench, so its first commands are the no-load tensions and the platform yields
  // until the PD takes the load (a start-up transient).
  // InvalidInput for sizes, non-finite numbers, dt or rate out of range, rate * dt not a whole
  // fraction; Singular/Infeasible if the initial tensions cannot be found.
  Status run(const MatX& pose_d, const MatX& twist_d, const MatX& twist_rate_d, const ExternalWrench& w_e,
             SimulationLog& log);
  const VecX& state() const { return x_; }
  Plant& plant() { return plant_; }

 private:
  const Robot& robot_;
  SimulationSettings s_;
  Plant plant_;
  PlantStepper stepper_;
  TensionDistribution tda_;
  ForwardGeometry fk_;
  Geometry gm_;
  TdaResult tda_result_;
  VecX x_, tau_, t_cmd_, l0_, ldot0_, tmp_m_;
  VecN q_meas_, twist_prev_;
};

// Settles the plant with the winches locked at the unstrained lengths that give `tensions` at
// `pose`, under the constant external wrench w_e (pattern coordinates), for `duration` seconds
// with cable damping ratio `damping_ratio`; writes the final pose (pattern coordinates).
Status settle(const Robot& robot, const VecN& pose, const VecX& tensions, const VecN& w_e, double duration,
              double dt, double damping_ratio, VecN& settled);

}  // namespace cdpr
