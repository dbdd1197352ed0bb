// Robot: the immutable description of a cable-driven parallel robot (Pinocchio's "Model").
// Everything that changes with the pose lives in Geometry (geometry.hpp), never here.
#pragma once
#include <array>
#include <string>

#include "cdpr/pose.hpp"
#include "cdpr/types.hpp"
#include "cdpr/winch.hpp"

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

// Plain data as a robot file holds it (per-cable vectors already expanded).
struct RobotDescription {
  std::string name;
  MotionPattern pattern = MotionPattern::Spatial3R3T;
  Mat3X exit_points;    // a_i in F_b, 3 x m
  Mat3X anchor_points;  // b_i^p in F_p, 3 x m (zero for point-mass patterns)
  VecX t_min, t_max;    // tension limits (N), m each
  VecX ES;              // axial stiffness E S of each cable (N)
  VecX l_extra;         // extra length from drum to exit point (m), m each
  double mass = 0.0;    // platform mass (kg)
  Vec3 com = Vec3::Zero();          // centre of mass c^p in F_p (m)
  Mat3 inertia = Mat3::Zero();      // inertia at the centre of mass, in F_p (kg m^2)
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);
  VecN home_pose;       // in the pattern's coordinates
  WinchParameters winch;  // every cable's winch and motor (default: ROWC's, winch.hpp)
};

// The validated, immutable model. Construction checks the description and throws
// std::invalid_argument with a one-line message naming the field and the reason (set-up only).
// Fields are named as in a robot file (docs/robot-files.md): "platform.mass", "cables[2].t_min"
// (0-based, as the file's list), "winch.drum_radius", so that a file and Robot.from_arrays report
// the same problem the same way.
class Robot {
 public:
  explicit Robot(RobotDescription description);

  const RobotDescription& description() const { return d_; }
  const std::string& name() const { return d_.name; }
  MotionPattern pattern() const { return d_.pattern; }
  int n_cables() const { return static_cast<int>(d_.exit_points.cols()); }
  int dof() const { return cdpr::dof(d_.pattern); }
  int redundancy() const { return n_cables() - dof(); }
  const Mat3X& exit_points() const { return d_.exit_points; }
  const Mat3X& anchor_points() const { return d_.anchor_points; }
  const VecX& t_min() const { return d_.t_min; }
  const VecX& t_max() const { return d_.t_max; }
  const VecX& ES() const { return d_.ES; }
  const VecX& l_extra() const { return d_.l_extra; }
  double mass() const { return d_.mass; }
  const Vec3& com() const { return d_.com; }
  const Mat3& inertia() const { return d_.inertia; }
  const Vec3& gravity() const { return d_.gravity; }
  const VecN& home_pose() const { return d_.home_pose; }
  const WinchParameters& winch() const { return d_.winch; }

 private:
  RobotDescription d_;
};

}  // namespace cdpr
