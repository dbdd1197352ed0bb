// Robot: the immutable description of a cable-driven parallel robot (Pinocchio's "Model").
// Everything that changes with the pose lives in Geometry (geometry.hpp), never here.
#pragma once
#include <string>

#include "cdpr/core/pose.hpp"
#include "cdpr/core/types.hpp"
#include "cdpr/model/motion_pattern.hpp"
#include "cdpr/model/winch.hpp"

namespace cdpr {

// The principal moments of a symmetric inertia, ascending.
Vec3 principal_moments(const Mat3& inertia);
// What is wrong with a platform inertia (at the centre of mass) for the pattern, or nullptr: a
// 3R3T platform needs positive principal moments with the largest at most the sum of the other
// two, as every rigid body's; a 1R2T platform a moment Iyy > 0; a point mass none.
const char* inertia_error(MotionPattern pattern, const Mat3& inertia);

// A cable of stiffness k in series with a frame of compliance c = 1 / k_frame: k / (1 + k c)
// (exactly k for a rigid frame, c = 0). For doubles or Eigen arrays.
template <typename T, typename C>
auto series_stiffness(const T& k, const C& compliance) {
  return k / (1.0 + k * compliance);
}

// Plain data as a robot file holds it (per-cable vectors already expanded).
struct RobotDescription {
  std::string name;
  MotionPattern pattern = MotionPattern::Spatial3R3T;
  Mat3X exit_points;    // a_i in F_b, 3 x m
  Mat3X anchor_points;  // b_i^p in F_p, 3 x m (zero for point-mass patterns)
  VecX t_min, t_max;    // tension limits (N), m each
  VecX ES;              // axial stiffness E S of each cable (N)
  VecX l_extra;         // extra length from drum to exit point (m), m each
  // Swivelling pulleys (kinematics/pulley.hpp): radius r_p,i (m, 0 for a point exit) and swivel
  // axis e_i in F_b (3 x m, normalised by Robot; unused where the radius is 0). Both may be left
  // empty: every cable then leaves from its exit point.
  VecX pulley_radius;
  Mat3X pulley_axis;
  // The frame's stiffness at each exit point along the cable (N/m), in series with the cable:
  // k_i = 1 / (1 / k_cable,i + 1 / frame_stiffness_i). +inf, or left empty, for a rigid frame.
  VecX frame_stiffness;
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
  const VecX& pulley_radius() const { return d_.pulley_radius; }
  const Mat3X& pulley_axis() const { return d_.pulley_axis; }
  // Whether any cable runs over a pulley (a radius > 0); without one, the point-exit model.
  bool has_pulleys() const { return has_pulleys_; }
  const VecX& frame_stiffness() const { return d_.frame_stiffness; }
  // 1 / frame_stiffness_i (m/N; 0 for a rigid frame), and whether any is > 0.
  const VecX& frame_compliance() const { return frame_compliance_; }
  bool has_frame_compliance() const { return has_frame_compliance_; }
  double mass() const { return d_.mass; }
  const Vec3& com() const { return d_.com; }
  const Mat3& inertia() const { return d_.inertia; }
  const Vec3& gravity() const { return d_.gravity; }
  const VecN& home_pose() const { return d_.home_pose; }
  const WinchParameters& winch() const { return d_.winch; }

 private:
  // Checks the pulley fields (sizes, finite, radius >= 0, a nonzero axis, in the plane for planar
  // patterns), normalises the axes and sets has_pulleys_; empty fields become point exits.
  void check_pulleys(Eigen::Index m);

  // Checks frame_stiffness (size, > 0, +inf for rigid; empty becomes rigid) and sets the compliance.
  void check_frame_stiffness(Eigen::Index m);

  RobotDescription d_;
  bool has_pulleys_ = false;
  VecX frame_compliance_;
  bool has_frame_compliance_ = false;
};

}  // namespace cdpr
