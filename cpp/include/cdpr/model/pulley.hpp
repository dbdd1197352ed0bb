// A cable's route over its swivelling pulley (docs/theory.md, "Swivelling pulleys").
//
// The exit point A lies on the swivel axis (unit vector e, pointing the way the cable travels as
// it arrives from the winch) and on the pulley circle of radius r. The pulley plane holds the axis
// and the anchor B; n is the unit vector in that plane perpendicular to e, from the axis towards
// B, and q = e x n the plane's normal. The centre is C = A + r n. The cable arrives at A along e,
// wraps the angle beta and leaves at the tangent point T towards B:
//   T = A + r (1 - cos beta) n + r sin beta e,   l = r beta + |T B|,   u = (T - B) / |T - B|.
// In the plane's coordinates (x along n from C, y along e) B sits at (h - r, z), with
// h = |(B - A) - z e| and z = (B - A).e; the tangent from B touches the circle where
//   sin beta = (z r + (h - r) s) / D^2,  cos beta = (z s - (h - r) r) / D^2,
// s = |T B| = sqrt(h (h - 2 r) + z^2), D^2 = s^2 + r^2 (no trigonometry but one atan2 for beta).
// Moving B by dB turns u by du = -(m m^T / s + (sin beta / h) q q^T) dB, m = cos beta n - sin beta e
// (the in-plane normal of the free segment): the wrap turns it in the plane, the swivel about e.
// Against the point exit's (I - u u^T) / l this is (I - u u^T) / s + kappa q q^T with
// kappa = sin beta / h - 1 / s, the swivel term of the stiffness (kinematics/stiffness.cpp).
#pragma once
#include "cdpr/core/status.hpp"
#include "cdpr/core/types.hpp"

namespace cdpr {

// Why a route does not exist: B on the swivel axis leaves the pulley plane undefined; B inside
// (or on) the pulley circle has no tangent to leave along.
inline constexpr const char* kAnchorOnSwivelAxisMessage =
    "singular: a cable's anchor point is on its pulley's swivel axis (no swivel angle)";
inline constexpr const char* kAnchorInsidePulleyMessage =
    "singular: a cable's anchor point is inside its pulley circle (no tangent to leave along)";

struct PulleyRoute {
  Vec3 tangent_point = Vec3::Zero();     // T, where the cable leaves the pulley
  Vec3 u = Vec3::Zero();                 // (T - B) / |T - B|, the direction the cable pulls B
  Vec3 swivel_direction = Vec3::Zero();  // n: in the pulley plane, perpendicular to e, towards B
  Vec3 plane_normal = Vec3::Zero();      // q = e x n
  double length = 0.0;       // r beta + |T B| (m), from A
  double free_length = 0.0;  // s = |T B| (m)
  double wrap_angle = 0.0;   // beta in (0, 2 pi) (rad)
  double swivel_term = 0.0;  // kappa = sin beta / h - 1 / s (1/m)
  const char* message = kNoMessage;
};

// The route from exit point `a` over the pulley (unit `axis`, `radius` > 0) to the anchor point
// `anchor` (both in F_b). Ok, or Singular with route.message saying which singularity (the route's
// other fields are then not set). Never allocates.
Status route_over_pulley(const Vec3& a, const Vec3& axis, double radius, const Vec3& anchor, PulleyRoute& route);

// The swivel angle gamma (rad, in (-pi, pi]) of the pulley plane about its unit axis e: the angle
// of the swivel direction n from the reference direction, the unit projection onto the plane
// perpendicular to e of the base x axis (of the base y axis when |e_x| > 0.9), positive about e.
double swivel_angle(const Vec3& axis, const Vec3& swivel_direction);

}  // namespace cdpr
