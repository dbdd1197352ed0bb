// Geometry at a pose (Pinocchio's "Data"): cable vectors, lengths, unit vectors, the wrench
// matrix W and the gravity wrench (conventions.md, "Cables" and "Statics"; the formulas are the
// cable kernel's, cable_kernel.hpp). Forward geometry is forward_geometry.hpp. All buffers are
// sized once for a robot; the update functions never allocate.
#pragma once
#include "cdpr/core/status.hpp"
#include "cdpr/model/pulley.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr {

struct Geometry {
  explicit Geometry(const Robot& robot);

  Pose pose;
  Mat3X b;   // b_i = R b_i^p (from P to B_i, in F_b)
  Mat3X L;   // L_i = a_i - p - b_i (over a pulley: T_i - p - b_i, the free segment)
  VecX l;    // l_i = |L_i| (over a pulley: r_p,i beta_i + |L_i|, measured from A_i)
  Mat3X u;   // u_i = L_i / |L_i| (from B_i towards A_i, or towards T_i)
  VecX k;    // cable stiffness k_i = E S / (l_i + l_extra,i), in series with the frame's (robot.hpp)
  Mat6X W6;  // spatial wrench matrix, column i = [u_i; b_i x u_i] (moments about P)
  MatX W;    // the rows of W6 of the motion pattern's coordinates: n x m
  Vec6 wg6;  // gravity wrench [m g; c x m g], c = R c^p
  VecN wg;   // its pattern rows
  // Over swivelling pulleys (robot.has_pulleys(); empty otherwise but tangent_points and
  // swivel_direction), per cable
  // (model/pulley.hpp), for a cable without a pulley: T_i = a_i, |L_i|, zero angles and directions.
  bool pulleys = false;
  Mat3X tangent_points;     // T_i (a_i without pulleys)
  VecX free_length;         // s_i = |T_i B_i|
  VecX wrap_angle;          // beta_i (rad)
  Mat3X swivel_direction;   // n_i
  Mat3X plane_normal;       // q_i = e_i x n_i
  VecX swivel_term;         // kappa_i = sin beta_i / h_i - 1 / s_i (1/m): the stiffness's swivel term
  // Why the last update returned Singular (a static line; "" otherwise).
  const char* message = kNoMessage;
};

// Inverse geometry at q (the pattern's coordinates). Returns InvalidInput for a wrong size, a
// non-finite coordinate or a pose so far away that the lengths overflow, Singular if a cable has
// zero length (its direction is undefined).
Status update_geometry(const Robot& robot, const VecN& q, Geometry& geometry);
// Why update_geometry(robot, q, geometry) returned `status`, one line naming the problem ("" for
// Ok; a static string): for Singular, geometry.message.
const char* geometry_message(const Robot& robot, const VecN& q, const Geometry& geometry, Status status);
// The line for a zero-length cable (model/pulley.hpp has the pulleys' singular lines).
inline constexpr const char* kZeroLengthCableMessage = "singular: a cable has zero length at this pose (no direction)";
// The same at a pose given as position and rotation (for 3R3T, any rotation matrix).
Status update_geometry(const Robot& robot, const Pose& pose, Geometry& geometry);
// Whether a geometry computed elsewhere can be used for robot: InvalidInput if its sizes are not
// robot's or W, w_g are not finite, Singular for a zero-length cable or a singular pulley route
// (geometry.message says which), Ok otherwise.
Status check_geometry(const Robot& robot, const Geometry& geometry);

// The swivel angles gamma_i and wrap angles beta_i (rad) of the geometry's pulleys
// (model/pulley.hpp); zero for a cable without a pulley, and for every cable of a robot without.
void pulley_angles(const Robot& robot, const Geometry& geometry, VecX& swivel, VecX& wrap);

}  // namespace cdpr
