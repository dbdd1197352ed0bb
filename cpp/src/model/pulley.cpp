#include "cdpr/model/pulley.hpp"

#include <cmath>

namespace cdpr {

namespace {

// The smallest distance (m) from the swivel axis, and the smallest free length, that still give
// a direction: the zero-length rule of the point exit (kinematics/geometry.cpp).
constexpr double kSmallestDistance = 1e-12;

// beta in (0, 2 pi) from its sine and cosine by the half angle, with one arc tangent of an
// argument in [-1, 1] (half the cost of atan2): tan(beta / 2) = sin / (1 + cos) where cos >= 0
// (beta / 2 within pi / 4 of 0 or of pi), cot(beta / 2) = sin / (1 - cos) where cos < 0.
double wrap_angle(double sin_b, double cos_b) {
  if (cos_b >= 0.0) {
    const double half = std::atan(sin_b / (1.0 + cos_b));
    return sin_b > 0.0 ? 2.0 * half : 2.0 * M_PI + 2.0 * half;
  }
  return M_PI - 2.0 * std::atan(sin_b / (1.0 - cos_b));
}

}  // namespace

Status route_over_pulley(const Vec3& a, const Vec3& e, double r, const Vec3& anchor, PulleyRoute& route) {
  const Vec3 d = anchor - a;
  const double z = d.dot(e);
  const Vec3 radial = d - z * e;  // B's offset from the axis
  const double h = radial.norm();
  if (!(h > kSmallestDistance)) {
    route.message = kAnchorOnSwivelAxisMessage;
    return Status::Singular;
  }
  // s^2 = (h - r)^2 + z^2 - r^2, written without the cancellation of the two r^2.
  const double s2 = h * (h - 2.0 * r) + z * z;
  if (!(s2 > kSmallestDistance * kSmallestDistance)) {
    route.message = kAnchorInsidePulleyMessage;
    return Status::Singular;
  }
  const double s = std::sqrt(s2);
  const double x = h - r;  // B's coordinate along n, from the centre
  const double inv_D2 = 1.0 / (s2 + r * r), inv_h = 1.0 / h, inv_s = 1.0 / s;
  const double sin_b = (z * r + x * s) * inv_D2;
  const double cos_b = (z * s - x * r) * inv_D2;
  const Vec3 n = radial * inv_h;
  route.swivel_direction = n;
  route.plane_normal = e.cross(n);
  route.wrap_angle = wrap_angle(sin_b, cos_b);
  route.u = -(sin_b * n + cos_b * e);
  route.tangent_point = a + r * (1.0 - cos_b) * n + r * sin_b * e;
  route.free_length = s;
  route.length = r * route.wrap_angle + s;
  route.swivel_term = sin_b * inv_h - inv_s;
  route.message = kNoMessage;
  return Status::Ok;
}

double swivel_angle(const Vec3& e, const Vec3& n) {
  const Vec3 base = std::fabs(e.x()) > 0.9 ? Vec3::UnitY() : Vec3::UnitX();
  const Vec3 reference = (base - base.dot(e) * e).normalized();
  return std::atan2(n.dot(e.cross(reference)), n.dot(reference));
}

}  // namespace cdpr
