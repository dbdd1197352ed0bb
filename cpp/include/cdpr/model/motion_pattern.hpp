// Motion patterns: the platform's degrees of freedom, their coordinates within the spatial
// screws and wrenches, and the conversions between the two (part of the robot's model).
#pragma once
#include <array>
#include <string>

#include "cdpr/core/pose.hpp"
#include "cdpr/core/types.hpp"

namespace cdpr {

// The platform's degrees of freedom. Internally every computation is spatial (6-D screws and
// wrenches); a pattern selects the rows/columns of its own coordinates.
enum class MotionPattern {
  Spatial3R3T,  // n = 6, coordinates [x, y, z, phi, theta, psi]
  Planar1R2T,   // n = 3, coordinates [x, z, theta]: motion in the x-z plane, rotation about y
  Point3T,      // n = 3, coordinates [x, y, z]: a point mass, anchors at P
  Point2T,      // n = 2, coordinates [x, z]: a point mass in the x-z plane
};

// "3R3T", "1R2T", "3T", "2T".
const char* to_string(MotionPattern pattern);
// Parses a pattern name; returns false if it is none of the above.
bool motion_pattern_from_string(const std::string& name, MotionPattern& out);

// Number of degrees of freedom n of a pattern.
int dof(MotionPattern pattern);

// Indices, within a 6-D screw [dp; dphi] or wrench [f; m], of the pattern's coordinates
// (3R3T: 0..5, 1R2T: x, z, rot_y = {0, 2, 4}, 3T: {0, 1, 2}, 2T: {0, 2}). Entries past dof() are unused.
const std::array<int, 6>& screw_indices(MotionPattern pattern);

// 1 for the screw coordinates the pattern moves, 0 for the frozen ones.
Vec6 pattern_mask(MotionPattern pattern);
// The pattern's reference lateral axis in F_b, where a direction is needed and nothing gives one
// (SOTDA's d when dw_e has no force, a water jet's nozzle): y_b for 3R3T and 3T (the seed's
// water-jet axis), x_b for the planar patterns 1R2T and 2T (they move in the x-z plane).
Vec3 default_direction(MotionPattern pattern);
// A 6 x 6 matrix of screw coordinates reduced to a pattern without changing its size: the frozen
// coordinates' rows and columns become zero with `diagonal` on the diagonal (a scale like the
// matrix's for one to be solved, so that its solution is zero there; 0 for a term added to one).
void mask_frozen(const Vec6& mask, double diagonal, Mat6& A);

// A pattern-coordinate vector (size dof) as a 6-D screw or wrench (zeros elsewhere), and back.
Vec6 screw_from_coordinates(MotionPattern pattern, const VecN& v);
VecN coordinates_from_screw(MotionPattern pattern, const Vec6& v);

// Pose from the pattern's coordinates q (size dof) and back.
Pose pose_from_coordinates(MotionPattern pattern, const VecN& q);
VecN coordinates_from_pose(MotionPattern pattern, const Pose& pose);

}  // namespace cdpr
