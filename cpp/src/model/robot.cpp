#include "cdpr/model/robot.hpp"

#include "cdpr/model/pulley.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cdpr {

Vec3 principal_moments(const Mat3& inertia) {
  return Eigen::SelfAdjointEigenSolver<Mat3>(inertia, Eigen::EigenvaluesOnly).eigenvalues();
}

const char* inertia_error(MotionPattern pattern, const Mat3& inertia) {
  const Vec3 moments = principal_moments(inertia);
  if (pattern == MotionPattern::Planar1R2T)
    return inertia(1, 1) > 0.0 ? nullptr : "a 1R2T platform turns about y: its moment Iyy must be > 0";
  if (pattern != MotionPattern::Spatial3R3T) return nullptr;  // a point mass does not turn
  if (!(moments(0) > 0.0)) return "a 3R3T platform needs a positive definite inertia (no principal moment of zero)";
  // A rigid body's principal moments satisfy A + B >= C (I_z = sum m (x^2 + y^2) <= I_x + I_y);
  // 1e-9 of C for the round-off of a thin plate's A + B = C.
  if (moments(2) > (moments(0) + moments(1)) * (1.0 + 1e-9))
    return "the largest principal moment exceeds the sum of the other two, which no rigid body's does "
           "(the triangle inequality A + B >= C)";
  return nullptr;
}

namespace {

[[noreturn]] void invalid(const std::string& message) { throw std::invalid_argument(message); }

std::string cable_field(Eigen::Index i, const char* field) {
  return "cables[" + std::to_string(i) + "]" + (field[0] == ':' ? "" : ".") + field;
}

// A non-finite number as a message shows it: "nan" whatever its sign bit, "inf" or "-inf".
std::string non_finite(double x) { return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf"); }

// A per-cable quantity (a column per cable, or one entry per cable) must be finite.
template <typename Derived>
void require_finite_per_cable(const Eigen::MatrixBase<Derived>& x, const char* field) {
  const bool columns = x.rows() > 1 && x.cols() > 1;
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      if (!std::isfinite(x(i, j))) {
        std::ostringstream s;
        s << cable_field(columns || x.rows() == 1 ? j : i, field) << ": not a finite number (" << non_finite(x(i, j)) << ")";
        invalid(s.str());
      }
}

template <typename Derived>
void require_finite(const Eigen::MatrixBase<Derived>& x, const std::string& field) {
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      if (!std::isfinite(x(i, j))) {
        std::ostringstream s;
        s << field << ": not a finite number (" << non_finite(x(i, j)) << ")";
        invalid(s.str());
      }
}

void require_size(const VecX& v, Eigen::Index m, const std::string& field) {
  if (v.size() != m) {
    std::ostringstream s;
    s << field << ": expected " << m << " values (one per cable), got " << v.size();
    invalid(s.str());
  }
}

}  // namespace

void Robot::check_pulleys(Eigen::Index m) {
  if (d_.pulley_radius.size() == 0 && d_.pulley_axis.cols() == 0) {
    d_.pulley_radius.setZero(m);
    d_.pulley_axis.setZero(3, m);
    return;
  }
  require_size(d_.pulley_radius, m, "pulley.radius");
  if (d_.pulley_axis.cols() != m) {
    std::ostringstream s;
    s << "pulley.axis: expected " << m << " axes (one per cable), got " << d_.pulley_axis.cols();
    invalid(s.str());
  }
  require_finite_per_cable(d_.pulley_radius, "pulley.radius");
  require_finite_per_cable(d_.pulley_axis, "pulley.axis");
  const bool planar = d_.pattern == MotionPattern::Planar1R2T || d_.pattern == MotionPattern::Point2T;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double r = d_.pulley_radius(i);
    if (r < 0.0) invalid(cable_field(i, "pulley.radius") + ": must be >= 0 (m; 0 for a point exit)");
    if (r == 0.0) {  // a point exit: no axis
      d_.pulley_axis.col(i).setZero();
      continue;
    }
    const double norm = d_.pulley_axis.col(i).norm();
    if (!(norm > 0.0)) invalid(cable_field(i, "pulley.axis") + ": the zero vector gives no swivel axis");
    if (planar && d_.pulley_axis(1, i) != 0.0)
      invalid(cable_field(i, "pulley.axis") + ": a planar pattern (" + to_string(d_.pattern) +
              ") moves in the x-z plane; the swivel axis must have y = 0");
    // A unit axis (as a robot file written by cdpr holds it) is kept bit for bit: normalising it
    // again could move its last bit, and a saved robot would not read back equal.
    if (std::fabs(norm - 1.0) > 4.0 * std::numeric_limits<double>::epsilon()) d_.pulley_axis.col(i) /= norm;
    has_pulleys_ = true;
  }
}

void Robot::check_frame_stiffness(Eigen::Index m) {
  if (d_.frame_stiffness.size() == 0) d_.frame_stiffness.setConstant(m, std::numeric_limits<double>::infinity());
  require_size(d_.frame_stiffness, m, "frame_stiffness");
  frame_compliance_.resize(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const double k = d_.frame_stiffness(i);
    if (!(k > 0.0))  // NaN too
      invalid(cable_field(i, "frame_stiffness") + ": must be > 0 (N/m; .inf, or no key, for a rigid frame)");
    frame_compliance_(i) = 1.0 / k;  // 0 for +inf
    has_frame_compliance_ = has_frame_compliance_ || frame_compliance_(i) > 0.0;
  }
}

Robot::Robot(RobotDescription d) : d_(std::move(d)) {
  const Eigen::Index m = d_.exit_points.cols();
  const int n = cdpr::dof(d_.pattern);
  if (d_.anchor_points.cols() != m) {
    std::ostringstream s;
    s << "anchor_points: expected " << m << " points (one per exit point), got " << d_.anchor_points.cols();
    invalid(s.str());
  }
  if (m < n) {
    std::ostringstream s;
    s << "cables: " << m << " cables cannot control the " << n << " degrees of freedom of motion pattern "
      << to_string(d_.pattern) << " (need at least " << n << ")";
    invalid(s.str());
  }
  require_size(d_.t_min, m, "t_min");
  require_size(d_.t_max, m, "t_max");
  require_size(d_.ES, m, "ES");
  require_size(d_.l_extra, m, "l_extra");
  require_finite_per_cable(d_.exit_points, "exit_point");
  require_finite_per_cable(d_.anchor_points, "anchor_point");
  require_finite_per_cable(d_.t_min, "t_min");
  require_finite_per_cable(d_.t_max, "t_max");
  require_finite_per_cable(d_.ES, ": E S");
  require_finite_per_cable(d_.l_extra, "l_extra");
  check_pulleys(m);
  check_frame_stiffness(m);
  require_finite(d_.com, "platform.com");
  require_finite(d_.inertia, "platform.inertia");
  require_finite(d_.gravity, "gravity");
  if (d_.home_pose.size() != n) {
    std::ostringstream s;
    s << "home_pose: motion pattern " << to_string(d_.pattern) << " has " << n << " coordinates, got "
      << d_.home_pose.size();
    invalid(s.str());
  }
  require_finite(d_.home_pose, "home_pose");
  if (!std::isfinite(d_.mass) || d_.mass < 0.0) {
    std::ostringstream s;
    s << "platform.mass: must be a finite number >= 0 (kg), got " << d_.mass;
    invalid(s.str());
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    std::ostringstream s;
    if (d_.t_min(i) < 0.0) invalid(cable_field(i, "t_min") + ": must be >= 0 (cables can only pull)");
    if (d_.t_min(i) > d_.t_max(i)) {
      s << cable_field(i, "t_min") << ": t_min = " << d_.t_min(i) << " > t_max = " << d_.t_max(i);
      invalid(s.str());
    }
    if (d_.ES(i) <= 0.0) invalid(cable_field(i, ": E S must be > 0"));
    if (d_.l_extra(i) < 0.0) invalid(cable_field(i, "l_extra") + ": must be >= 0");
  }
  if (const char* why = winch_error(d_.winch)) invalid(why);
  if (!std::isfinite(d_.mass * d_.gravity.norm()) || !std::isfinite((d_.mass * d_.gravity).norm()))
    invalid("platform.mass: its weight, mass x gravity, overflows");
  // The gravity moment c x m g (the wrench w_g's moment part) must be finite too.
  if (!std::isfinite(d_.com.cross(d_.mass * d_.gravity).norm()) || !std::isfinite(d_.com.norm()))
    invalid("platform.com: overflows (|com| beyond 1e150 m, or the gravity moment com x mass x gravity)");
  const bool point_mass = d_.pattern == MotionPattern::Point3T || d_.pattern == MotionPattern::Point2T;
  if (point_mass)
    for (Eigen::Index i = 0; i < m; ++i)
      if (d_.anchor_points.col(i).cwiseAbs().maxCoeff() > 0.0)
        invalid(cable_field(i, "anchor_point") + ": a point-mass pattern (" + to_string(d_.pattern) +
                ") has every cable anchored at P; anchor points must be zero");
  if (d_.pattern == MotionPattern::Planar1R2T || d_.pattern == MotionPattern::Point2T) {
    for (Eigen::Index i = 0; i < m; ++i)
      if (d_.exit_points(1, i) != 0.0 || d_.anchor_points(1, i) != 0.0)
        invalid(cable_field(i, d_.exit_points(1, i) != 0.0 ? "exit_point" : "anchor_point") +
                ": a planar pattern (" + to_string(d_.pattern) + ") moves in the x-z plane; every point must have y = 0");
    if (d_.gravity.y() != 0.0) invalid("gravity: a planar pattern moves in the x-z plane; gravity must have y = 0");
    if (d_.com.y() != 0.0)
      invalid("platform.com: a planar pattern moves in the x-z plane; the centre of mass must have y = 0");
  }
  if (d_.inertia.cwiseAbs().maxCoeff() > 0.0 && (d_.inertia - d_.inertia.transpose()).cwiseAbs().maxCoeff() >
                                                     1e-12 * d_.inertia.cwiseAbs().maxCoeff())
    invalid("platform.inertia: must be symmetric");
  const Vec3 moments = principal_moments(d_.inertia);
  if (moments.minCoeff() < -1e-12 * std::fmax(d_.inertia.cwiseAbs().maxCoeff(), 1e-300))
    invalid("platform.inertia: must be positive semi-definite (an inertia has no negative principal moment)");
  if (const char* why = inertia_error(d_.pattern, d_.inertia)) {
    std::ostringstream s;
    s.precision(4);
    s << "platform.inertia: " << why << " (principal moments " << moments(0) << ", " << moments(1) << ", "
      << moments(2) << " kg m^2)";
    invalid(s.str());
  }
  const Pose home = pose_from_coordinates(d_.pattern, d_.home_pose);
  for (Eigen::Index i = 0; i < m && has_pulleys_; ++i) {
    if (!(d_.pulley_radius(i) > 0.0)) continue;
    PulleyRoute route;
    const Vec3 B = home.p + home.R * d_.anchor_points.col(i);
    if (route_over_pulley(d_.exit_points.col(i), d_.pulley_axis.col(i), d_.pulley_radius(i), B, route) != Status::Ok)
      invalid(cable_field(i, ": at the home pose, ") + route.message);
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    const double l = (d_.exit_points.col(i) - home.p - home.R * d_.anchor_points.col(i)).norm();
    if (!std::isfinite(l))
      invalid(cable_field(i, ": its length at the home pose overflows (coordinates beyond 1e150 m)"));
    if (l < 1e-9)
      invalid(cable_field(i, ": zero length at the home pose (exit point coincides with the anchor point)"));
  }
}

}  // namespace cdpr
