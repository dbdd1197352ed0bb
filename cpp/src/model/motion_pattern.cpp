#include "cdpr/model/motion_pattern.hpp"

#include <cmath>

namespace cdpr {

const char* to_string(MotionPattern pattern) {
  switch (pattern) {
    case MotionPattern::Spatial3R3T: return "3R3T";
    case MotionPattern::Planar1R2T: return "1R2T";
    case MotionPattern::Point3T: return "3T";
    case MotionPattern::Point2T: return "2T";
  }
  return "3R3T";
}

bool motion_pattern_from_string(const std::string& name, MotionPattern& out) {
  for (MotionPattern p : {MotionPattern::Spatial3R3T, MotionPattern::Planar1R2T, MotionPattern::Point3T,
                          MotionPattern::Point2T}) {
    if (name == to_string(p)) {
      out = p;
      return true;
    }
  }
  return false;
}

int dof(MotionPattern pattern) {
  switch (pattern) {
    case MotionPattern::Spatial3R3T: return 6;
    case MotionPattern::Planar1R2T: return 3;
    case MotionPattern::Point3T: return 3;
    case MotionPattern::Point2T: return 2;
  }
  return 6;
}

const std::array<int, 6>& screw_indices(MotionPattern pattern) {
  static const std::array<int, 6> spatial{0, 1, 2, 3, 4, 5};
  static const std::array<int, 6> planar{0, 2, 4, 0, 0, 0};
  static const std::array<int, 6> point3{0, 1, 2, 0, 0, 0};
  static const std::array<int, 6> point2{0, 2, 0, 0, 0, 0};
  switch (pattern) {
    case MotionPattern::Spatial3R3T: return spatial;
    case MotionPattern::Planar1R2T: return planar;
    case MotionPattern::Point3T: return point3;
    case MotionPattern::Point2T: return point2;
  }
  return spatial;
}

Vec6 pattern_mask(MotionPattern pattern) {
  Vec6 mask = Vec6::Zero();
  const auto& idx = screw_indices(pattern);
  for (int c = 0; c < dof(pattern); ++c) mask(idx[c]) = 1.0;
  return mask;
}

Vec3 default_direction(MotionPattern pattern) {
  const bool planar = pattern == MotionPattern::Planar1R2T || pattern == MotionPattern::Point2T;
  return planar ? Vec3::UnitX() : Vec3::UnitY();
}

void mask_frozen(const Vec6& mask, double diagonal, Mat6& A) {
  for (int c = 0; c < 6; ++c) {
    if (mask(c) != 0.0) continue;
    A.row(c).setZero();
    A.col(c).setZero();
    A(c, c) = diagonal;
  }
}

Vec6 screw_from_coordinates(MotionPattern pattern, const VecN& v) {
  Vec6 out = Vec6::Zero();
  const auto& idx = screw_indices(pattern);
  for (int c = 0; c < v.size(); ++c) out(idx[c]) = v(c);
  return out;
}

VecN coordinates_from_screw(MotionPattern pattern, const Vec6& v) {
  const int n = dof(pattern);
  const auto& idx = screw_indices(pattern);
  VecN out(n);
  for (int c = 0; c < n; ++c) out(c) = v(idx[c]);
  return out;
}

Pose pose_from_coordinates(MotionPattern pattern, const VecN& q) {
  Pose pose;
  switch (pattern) {
    case MotionPattern::Spatial3R3T:
      pose.p = q.head<3>();
      pose.R = rotation_from_rpy(q(3), q(4), q(5));
      break;
    case MotionPattern::Planar1R2T:
      pose.p = Vec3(q(0), 0.0, q(1));
      pose.R = rotation_from_rpy(0.0, q(2), 0.0);
      break;
    case MotionPattern::Point3T:
      pose.p = q.head<3>();
      break;
    case MotionPattern::Point2T:
      pose.p = Vec3(q(0), 0.0, q(1));
      break;
  }
  return pose;
}

VecN coordinates_from_pose(MotionPattern pattern, const Pose& pose) {
  VecN q(dof(pattern));
  switch (pattern) {
    case MotionPattern::Spatial3R3T:
      q.head<3>() = pose.p;
      q.tail<3>() = rpy_from_rotation(pose.R);
      break;
    case MotionPattern::Planar1R2T:  // R = Ry(theta): R(0,2) = sin(theta), R(0,0) = cos(theta)
      q << pose.p.x(), pose.p.z(), std::atan2(pose.R(0, 2), pose.R(0, 0));
      break;
    case MotionPattern::Point3T:
      q = pose.p;
      break;
    case MotionPattern::Point2T:
      q << pose.p.x(), pose.p.z();
      break;
  }
  return q;
}

}  // namespace cdpr
