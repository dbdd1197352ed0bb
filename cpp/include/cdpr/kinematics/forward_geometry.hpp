// Forward geometry: the pose whose cable lengths are given (conventions.md, "Cables"), by
// Newton's method on the length residual; its factorisation also gives the controller's
// measured twist. Allocation-free after construction.
#pragma once
#include "cdpr/core/lu6.hpp"
#include "cdpr/core/status.hpp"
#include "cdpr/kinematics/geometry.hpp"

namespace cdpr {

struct ForwardGeometrySettings {
  int max_iterations = 100;
  double tolerance = 1e-13;  // stop when the step is below this (m, rad)
};

struct ForwardGeometryResult {
  Status status = Status::InvalidInput;
  const char* message = "no solve yet";  // why the status is not Ok ("" when Ok; status.hpp)
  VecN pose;               // the pattern's coordinates
  int iterations = 0;
  double residual = 0.0;   // |l(pose) - lengths| (m)
};

// Forward geometry by Newton's method with Levenberg-Marquardt damping on the pose (least
// squares of the length residual), starting from a guess. The residual's Jacobian is
// dl/dX = -W^T (conventions' screw; orientation updated on SO(3)), its Hessian the per-cable
// active-stiffness matrices (geometry.cpp).
// Status: Ok when the step converged and the residual is below residual_tolerance,
// NotConverged otherwise (the pose is the best iterate), InvalidInput for bad sizes or numbers.
class ForwardGeometry {
 public:
  explicit ForwardGeometry(const Robot& robot);
  Status solve(const VecX& lengths, const VecN& guess, const ForwardGeometrySettings& settings,
               ForwardGeometryResult& result);
  // The same from a guess given as a pose (a pose of the robot's pattern: its frozen
  // coordinates stay as given), which saves the conversions in a loop that keeps poses.
  Status solve(const VecX& lengths, const Pose& guess, const ForwardGeometrySettings& settings,
               ForwardGeometryResult& result);
  double residual_tolerance = 1e-9;  // m; lengths that no pose reproduces better than this fail
  // The geometry at the last result's pose (valid after a solve that did not return InvalidInput).
  const Geometry& geometry() const { return geometry_; }
  // The LU of the Newton matrix H = W W^T + sum_i r_i A_i (6 x 6, frozen coordinates padded as
  // identity) at the start of the last solve's last step (within that step of the result), with
  // at most 1e-6 diag(W W^T) of Levenberg-Marquardt damping; valid after a solve that iterated
  // and whose matrix is not singular. At the fit W r = 0, so d(fit)/dt = -H^-1 W dl/dt for
  // lengths changing at dl/dt (the controller's measured twist).
  bool newton_valid() const { return newton_valid_; }
  const Lu6& newton_factorization() const { return lu_; }

 private:
  const Robot& robot_;
  Geometry geometry_, trial_;
  VecX r_, r_trial_;
  Mat6 H_;                        // Newton matrix, frozen coordinates padded (geometry.cpp)
  Lu6 lu_;
  bool newton_valid_ = false;     // lu_ holds what newton_factorization() promises
  Vec6 free_;                     // 1 for the pattern's screw coordinates
};

}  // namespace cdpr
