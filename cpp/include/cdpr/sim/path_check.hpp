// The check of a desired trajectory before a run (Python: cdpr.check_path, and simulate before
// it starts): at samples every `period` seconds (a whole number of ticks, at least one) and at the
// last tick, the tensions that hold the platform on the path,
//     W t + w_e + w_g = M a + b   (the desired motion's dynamics, platform.hpp),
// must exist within [t_min, t_max] (the minimum-norm QP, an exact feasibility test; the
// barycenter for a robot without redundancy) and within what the winches give,
// min(t_max, G torque_limit / r). The external wrench is evaluated at each sample's time and
// state [p, q, v, w, 0, 0] (once for none and constant ones). Set-up only (allocates).
#pragma once
#include "cdpr/sim/simulation.hpp"

namespace cdpr {

struct PathCheck {
  Eigen::VectorXi ticks;           // the samples' ticks (indices into the trajectory)
  VecX time;                       // their times (s)
  Eigen::VectorXi infeasible;      // 1 where no tensions within [t_min, t_max] hold the platform
  Eigen::VectorXi beyond_winches;  // 1 where they exist, but not within what the winches give
  int stride = 1;                  // ticks between samples
  int first_infeasible = -1;       // the first infeasible sample (-1: none)
  const char* first_message = kNoMessage;  // the tension distribution's message there
  double winch_tension = 0.0;      // G torque_limit / r (N)
  Status status = Status::InvalidInput;
  const char* message = "not checked";  // why status is not Ok
};

// Checks the trajectory sampled at the ticks `time` (evenly spaced, s; its poses, twists and
// twist rates as Simulation::run takes them) for the external wrench w_e. Ok; InvalidInput for
// sizes, non-finite values, a period that is not > 0, or an external wrench that is not finite at
// a sample (message says which).
Status check_path(const Robot& robot, const VecX& time, const Simulation::Columns& pose_d,
                  const Simulation::Columns& twist_d, const Simulation::Columns& twist_rate_d,
                  const ExternalWrench& w_e, double period, PathCheck& out);

}  // namespace cdpr
