// The closed loop of the seed's Fig. 3: the controller (controller.hpp: PD plus dynamic
// feedforward, then the tension distribution) drives the torque-controlled winches of the plant
// (plant.hpp). Control tick k (rate f_c, period T = 1 / f_c): the controller reads the encoders
// (or the true pose) and returns motor torques, which are held, with the external wrench, over
// the T / dt integration steps of the tick.
// The desired trajectory arrives sampled at the ticks: pose (pattern coordinates), twist and
// twist rate in screw form (pattern rows of [v; w] and [a; alpha]).
#pragma once
#include <cmath>
#include <functional>

#include "cdpr/sim/controller.hpp"
#include "cdpr/sim/plant.hpp"

namespace cdpr {

// External wrench on the platform (6-D, at P, in F_b).
struct ExternalWrench {
  enum class Kind { None, Constant, Step, WaterJet, Function };
  static constexpr int kKindCount = 5;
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
// "none", "constant", "step", "water_jet", "function".
const char* to_string(ExternalWrench::Kind kind);
bool external_wrench_kind_from_string(const char* name, ExternalWrench::Kind& out);

// Faults injected into a run, per cable (empty vectors: none). Times in s; +inf: never.
//   snap_time     the cable snaps: from then on it carries no tension (Plant::set_cable_snapped)
//   freeze_start, freeze_end   the encoder of the winch freezes over [start, end): the controller
//                 reads the unstrained length of the tick before and a zero drum rate
struct SimulationFaults {
  VecX snap_time, freeze_start, freeze_end;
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
  SimulationFaults faults;
};

// Logs at the control ticks (column k = tick k), and the run's status. Every loop (Simulation::run,
// run_mujoco_loop) keeps them with the same bookkeeping, the record_* calls of each tick.
struct SimulationLog {
  SimulationLog(int n, int m, int ticks);
  VecX time;
  MatX pose, pose_desired, pose_measured;  // n x ticks
  MatX tensions, tensions_cmd, motor_torque;   // m x ticks
  MatX l0;           // m x ticks: the unstrained lengths (the plant's, at the drums)
  MatX l0_measured;  // m x ticks: what the encoders read of them (a frozen encoder holds its reading)
  Eigen::MatrixXi slack;                    // m x ticks, 1 where a cable is slack
  // m x ticks, 1 where the motor could not give the commanded torque: beyond its torque limit
  // (saturated), or held back by its speed limit (speed_limited).
  Eigen::MatrixXi saturated, speed_limited;
  Eigen::VectorXi tda_status;               // Status as int
  Eigen::VectorXi fk_failed_at;             // ticks: 1 where encoder forward geometry failed
  int tda_infeasible = 0, tda_failed = 0, slack_ticks = 0, fk_failed = 0, saturated_ticks = 0;
  double largest_stable_dt = 0.0;           // when run() refused an unstable dt: the largest stable one
  Status status = Status::InvalidInput;     // what run() returned
  const char* message = "not run";          // why run() did not return Ok ("" when it did)

  // Whether the log was built for n coordinates, m cables and `ticks` ticks.
  bool fits(int n, int m, Eigen::Index ticks) const;
  // Zeroes the counts, before the first tick.
  void start();
  // Tick k as the controller saw it: the time, the true and desired poses, the unstrained lengths
  // (the plant's, l0) and what the encoders read (in.l0), the controller's output and status
  // (counted: infeasible ticks, other failures, forward geometry failures).
  void record_controller(Eigen::Index k, double time, const VecX& l0, const ControllerInput& in,
                         const ControllerOutput& out, Status st);
  // Tick k's motor torques as applied, and the motors that could not give the command: beyond
  // the torque limit (|command| > torque_limit), or held back by the speed limit.
  void record_motors(Eigen::Index k, const WinchParameters& winch, const VecX& commanded, const VecX& applied);
  // Tick k's cable tensions, and the slack cables (tension <= 0).
  void record_tensions(Eigen::Index k, const Eigen::Ref<const VecX>& tensions);
  // Ends the run with `st`, `why` the message: returns st.
  Status finish(Status st, const char* why);
};
// (Inline: each loop calls these every tick.)
inline void SimulationLog::start() {
  tda_infeasible = tda_failed = slack_ticks = fk_failed = saturated_ticks = 0;
  status = Status::InvalidInput;
  message = "not finished";
}

__attribute__((always_inline)) inline void SimulationLog::record_controller(Eigen::Index k, double t, const VecX& l0_plant, const ControllerInput& in,
                                      const ControllerOutput& out, Status st) {
  if (st == Status::Infeasible) ++tda_infeasible;
  else if (st != Status::Ok) ++tda_failed;  // the previous command is kept
  if (out.fk_failed) ++fk_failed;
  fk_failed_at(k) = out.fk_failed ? 1 : 0;
  tda_status(k) = static_cast<int>(st);
  time(k) = t;
  pose.col(k) = in.pose;
  pose_desired.col(k) = in.pose_d;
  pose_measured.col(k) = out.pose_measured;
  tensions_cmd.col(k) = out.tensions;
  l0.col(k) = l0_plant;
  l0_measured.col(k) = in.l0;
}

inline void SimulationLog::record_motors(Eigen::Index k, const WinchParameters& winch, const VecX& commanded,
                                  const VecX& applied) {
  bool any = false;
  for (Eigen::Index i = 0; i < applied.size(); ++i) {
    const bool beyond = std::fabs(commanded(i)) > winch.torque_limit;
    saturated(i, k) = beyond ? 1 : 0;
    // the speed limit took torque away that the torque limit left
    speed_limited(i, k) = applied(i) != saturated_torque(commanded(i), winch.torque_limit) ? 1 : 0;
    any = any || beyond;
  }
  saturated_ticks += any ? 1 : 0;
  motor_torque.col(k) = applied;
}

inline void SimulationLog::record_tensions(Eigen::Index k, const Eigen::Ref<const VecX>& t) {
  bool any = false;
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    tensions(i, k) = t(i);
    slack(i, k) = t(i) <= 0.0 ? 1 : 0;
    any = any || t(i) <= 0.0;
  }
  slack_ticks += any ? 1 : 0;
}

inline Status SimulationLog::finish(Status st, const char* why) {
  status = st;
  message = why;
  return st;
}

// Every log, count and the status equal (the messages as text).
bool operator==(const SimulationLog& a, const SimulationLog& b);
inline bool operator!=(const SimulationLog& a, const SimulationLog& b) { return !(a == b); }

class Simulation {
 public:
  // Set-up only: throws std::invalid_argument for bad settings (check_settings), naming them.
  Simulation(const Robot& robot, const SimulationSettings& settings);
  // Runs the loop over the ticks of the trajectory (pose_d: n x ticks, twist_d, twist_rate_d:
  // n x ticks). Initial state: at rest at pose_d(0), the cables carrying the TDA's tensions for
  // the external wrench at t = 0, so that the plant starts in equilibrium; the controller does not
  // know that wrench, so its first commands are the no-load tensions and the platform yields
  // until the PD takes the load (a start-up transient).
  // InvalidInput for sizes, non-finite numbers, dt or rate out of range, rate * dt not a whole
  // fraction, faults of the wrong size; Singular/Infeasible if the initial tensions cannot be
  // found; NotConverged if the state stops being finite. log.message says why.
  // (Ref: a Map of a caller's buffer, e.g. a C-ordered (ticks, n) array, is read in place.)
  using Columns = Eigen::Ref<const MatX>;
  Status run(const Columns& pose_d, const Columns& twist_d, const Columns& twist_rate_d, const ExternalWrench& w_e,
             SimulationLog& log);
  const VecX& state() const { return x_; }
  Plant& plant() { return plant_; }

 private:
  const Robot& robot_;
  SimulationSettings s_;
  Plant plant_;
  PlantStepper stepper_;
  Controller controller_;
  ControllerInput in_;
  ControllerOutput out_;
  VecX x_;
  VecX l0_, applied_;  // the plant's unstrained lengths and applied motor torques at a tick
  VecX l0_frozen_;     // what a frozen encoder keeps reading
};

// The settings' own checks, before anything is built from them: throws std::invalid_argument
// naming the field when dt and the control rate do not give a whole number of steps per tick,
// the damping ratio is negative, the gains are not one finite gain >= 0 per coordinate, or the
// faults are not one time per cable. Set-up only.
void check_settings(const Robot& robot, const SimulationSettings& settings);
// The checks every loop makes before its first tick (Simulation::run, run_mujoco_loop): nullptr,
// or why the settings (check_settings but the gains, which the controller checks), the
// trajectory or the log are invalid input.
const char* check_run(const Robot& robot, const SimulationSettings& settings, const Simulation::Columns& pose_d,
                      const Simulation::Columns& twist_d, const Simulation::Columns& twist_rate_d,
                      const SimulationLog& log);
// Calls settings.progress after tick k (of ticks) when one is due: every progress_every ticks,
// and after the last.
void report_progress(const SimulationSettings& settings, Eigen::Index k, Eigen::Index ticks);

// The check of the plant's step (step_stability.hpp) at rest at the trajectory's last, middle
// and first poses (the cables carrying the TDA's tensions, the motors holding them; a pose where
// a cable carries less than 1 % of the largest limit is not checked): nullptr, or
// why dt is unstable (log.largest_stable_dt then gives the largest stable step). Leaves x at
// rest at the first pose. Set-up only (allocates).
const char* check_step(Plant& plant, TensionDistribution& tda, const SimulationSettings& settings,
                       const Simulation::Columns& pose_d, const ExternalWrench& w_e, VecX& x, SimulationLog& log);

// The simulator's start: x at rest at `pose` (pattern coordinates), its cables carrying the
// tensions the TDA gives for the external wrench at t = 0 (also written to `tensions`), so that
// the plant starts in equilibrium. Set-up only (allocates); InvalidInput, Singular or Infeasible
// when those tensions cannot be found.
Status start_at_rest(Plant& plant, TensionDistribution& tda, TdaMethod method, const TdaSettings& settings,
                     const VecN& pose, const ExternalWrench& w_e, VecX& x, VecX& tensions);
// Why start_at_rest returned `st`, for a log ("" when Ok).
const char* start_message(Status st);

// start_at_rest for a plant outside the built-in loop (the MuJoCo loop's caller builds its model
// from it): the tensions the start state holds and the unstrained lengths l0_ref that give them.
struct RestStart {
  explicit RestStart(int m) : tensions(VecX::Zero(m)), l0_ref(VecX::Zero(m)) {}
  Status status = Status::InvalidInput;
  VecX tensions, l0_ref;
  const char* message = "not computed";
};
// The start state at `pose` for the settings' method and the external wrench at t = 0 (the
// robot's winches, any damping). Set-up only (allocates).
RestStart rest_start(const Robot& robot, const SimulationSettings& settings, const VecN& pose,
                     const ExternalWrench& w_e);

// settle(): the platform at rest with the winches locked.
struct SettleSettings {
  double duration = 5.0;       // simulated time, s (> 0)
  double dt = 0.0;             // RK4 step, s; 0: chosen (kSettleStep, or half the largest stable step)
  double damping_ratio = 0.5;  // zeta of every cable (>= 0)
};
constexpr double kSettleStep = 2.5e-4;  // the step settle() takes when it is stable

struct SettleResult {
  explicit SettleResult(int n) : pose(VecN::Zero(n)) {}
  Status status = Status::InvalidInput;
  VecN pose;                       // the pose at the end (pattern coordinates)
  double dt = 0.0;                 // the step taken
  double largest_stable_dt = 0.0;  // at the start, when the step given was unstable (else 0)
  const char* message = kNoMessage;
};

// Settles the plant with the winches locked at the unstrained lengths that give `tensions` at
// `pose`, under the constant external wrench w_e (pattern coordinates), for settings.duration
// seconds with cable damping ratio settings.damping_ratio (it changes how fast the platform comes
// to rest, not where: the step is checked at the start, step_stability.hpp). Ok; InvalidInput
// (sizes, non-finite or out-of-range settings, or a step given that is unstable at the start:
// result.largest_stable_dt says how small it must be); Singular (a zero-length cable);
// NotConverged (the state stopped being finite). Set-up only (allocates).
Status settle(const Robot& robot, const VecN& pose, const VecX& tensions, const VecN& w_e,
              const SettleSettings& settings, SettleResult& result);

}  // namespace cdpr
