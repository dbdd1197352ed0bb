// TensionDistribution: the real-time entry point of the core. A pose and an external wrench in,
// cable tensions out, by any method; geometry, tension space and every solver's buffers are
// allocated once, at construction, so solve() never allocates and never throws.
//
//   cdpr::TensionDistribution tda(robot);
//   cdpr::TdaSettings settings;              // per-method settings, defaults as documented
//   settings.sotda.nu = 0.9;
//   cdpr::TdaResult result(robot.n_cables());
//   if (tda.solve(cdpr::TdaMethod::Sotda, pose, w_e, settings, result) == cdpr::Status::Ok) ...
//
// The problem solved is W t = f, f = -(w_e + w_g) (conventions.md), t_min <= t <= t_max from the
// robot. For SOTDA, result.tensions is the intermediate solution t_IS; sotda() holds the details.
#pragma once
#include "cdpr/tda/sotda.hpp"
#include "cdpr/tda/barycenter.hpp"
#include "cdpr/tda/closed_form.hpp"
#include "cdpr/tda/dykstra.hpp"
#include "cdpr/tda/gradient.hpp"
#include "cdpr/tda/lp.hpp"
#include "cdpr/tda/puncture.hpp"
#include "cdpr/tda/qp.hpp"

namespace cdpr {

enum class TdaMethod {
  Sotda,               // stiffness oriented (sotda.hpp)
  Barycenter,          // barycenter of the feasible set (tda/barycenter.hpp)
  Qp,                  // minimum 2-norm (tda/qp.hpp)
  Lp,                  // minimum 1-norm (tda/lp.hpp)
  OptimallySafe,       // max-min margin to the limits (tda/lp.hpp)
  Dykstra,             // alternating projections (tda/dykstra.hpp)
  Gradient,            // p-norm minimisation (tda/gradient.hpp)
  ClosedForm,          // Pott's closed form (tda/closed_form.hpp)
  ImprovedClosedForm,  // improved closed form (tda/closed_form.hpp)
  Puncture,            // puncture method (tda/puncture.hpp)
};
constexpr int kTdaMethodCount = 10;

// "sotda", "barycenter", "qp", "lp", "optimally_safe", "dykstra", "gradient", "closed_form",
// "improved_closed_form", "puncture".
const char* to_string(TdaMethod method);
bool tda_method_from_string(const char* name, TdaMethod& out);
// The member of TdaSettings a method reads ("sotda", "qp", "lp", "dykstra", "gradient",
// "puncture"), or "" for a method without settings (barycenter, closed_form,
// improved_closed_form). lp and optimally_safe share "lp".
const char* settings_group(TdaMethod method);

struct TdaSettings {
  SotdaSettings sotda;
  QpSettings qp;
  LpSettings lp;  // lp and optimally_safe
  DykstraSettings dykstra;
  GradientSettings gradient;
  PunctureSettings puncture;
};

class TensionDistribution {
 public:
  explicit TensionDistribution(const Robot& robot, int sotda_capacity = 2601);
  // InvalidInput for a bad pose or wrench (size, non-finite), Singular for a zero-length cable or
  // a rank-deficient W (tensions are then zero); otherwise the method's status (tda/tda.hpp).
  // Allocation-free.
  Status solve(TdaMethod method, const VecN& pose, const VecN& w_e, const TdaSettings& settings, TdaResult& out);
  // The same with the geometry at the pose already computed (update_geometry for this robot, e.g.
  // by forward geometry in a controller): InvalidInput if its sizes are not this robot's or its
  // numbers are not finite, Singular for a zero-length cable.
  Status solve(TdaMethod method, const Geometry& geometry, const VecN& w_e, const TdaSettings& settings,
               TdaResult& out);

  const Robot& robot() const { return robot_; }
  const SotdaSolver& sotda_solver() const { return sotda_; }
  const SotdaResult& sotda() const { return sotda_result_; }  // the last SOTDA solve
  const OptimallySafeSolver& optimally_safe_solver() const { return optimally_safe_; }

 private:
  const Robot& robot_;
  Geometry geometry_;  // the pose overload's geometry
  VecN f_;
  SotdaSolver sotda_;
  SotdaResult sotda_result_;
  BarycenterSolver barycenter_;
  QpSolver qp_;
  LpSolver lp_;
  OptimallySafeSolver optimally_safe_;
  DykstraSolver dykstra_;
  GradientSolver gradient_;
  ClosedFormSolver closed_form_;
  ImprovedClosedFormSolver improved_closed_form_;
  PunctureSolver puncture_;
};

}  // namespace cdpr
