// ROWC as a RobotDescription in code, for the examples (and the C++ tests, cpp/tests/test_robots.hpp):
// the numbers of the shipped robot file src/cdpr/model/models/rowc.yaml, written out by hand (the
// core reads no files). 8 cables, 3R3T, a 3 kg platform, E S = 80 GPa x 0.75 mm^2 = 60 kN.
#pragma once
#include "cdpr/model/robot.hpp"

namespace cdpr_examples {

inline cdpr::RobotDescription rowc_description() {
  cdpr::RobotDescription d;
  d.name = "rowc";
  d.pattern = cdpr::MotionPattern::Spatial3R3T;
  // cables[i].exit_point, one column a cable (F_b, m)
  d.exit_points.resize(3, 8);
  d.exit_points << 3.0, 3.0, 3.0, 3.0, 0.0, 0.0, 0.0, 0.0,  //
      0.14, 0.56, 0.56, 0.14, 0.14, 0.56, 0.56, 0.14,        //
      1.5, 1.5, 0.0, 0.0, 0.0, 0.0, 1.5, 1.5;
  // cables[i].anchor_point (F_p, m)
  d.anchor_points.resize(3, 8);
  d.anchor_points << 0.1, 0.1, 0.1, 0.1, -0.1, -0.1, -0.1, -0.1,  //
      -0.05, 0.05, 0.05, -0.05, -0.05, 0.05, 0.05, -0.05,          //
      -0.15, -0.15, 0.15, 0.15, 0.15, 0.15, -0.15, -0.15;
  // defaults: t_min, t_max (N), E (Pa) x S (m^2)
  d.t_min = cdpr::VecX::Constant(8, 10.0);
  d.t_max = cdpr::VecX::Constant(8, 200.0);
  d.ES = cdpr::VecX::Constant(8, 80e9 * 0.75e-6);
  d.l_extra = cdpr::VecX::Zero(8);
  // platform: mass (kg), com at P, inertia's diagonal (kg m^2); gravity (m/s^2); home_pose
  d.mass = 3.0;
  d.com = cdpr::Vec3::Zero();
  d.inertia = cdpr::Vec3(0.025, 0.0325, 0.0125).asDiagonal();
  d.gravity = cdpr::Vec3(0.0, 0.0, -9.81);
  d.home_pose.resize(6);
  d.home_pose << 1.5, 0.35, 0.59, 0.0, 0.0, 0.0;
  return d;
}

}  // namespace cdpr_examples
