// Robots used by the C++ tests, built from literal numbers (ROWC: the shipped file's, cpp/examples/rowc.hpp).
#pragma once
#include <random>

#include "cdpr/model/robot.hpp"
#include "../examples/rowc.hpp"

namespace cdpr_test {

// ROWC: the examples' description (cpp/examples/rowc.hpp), so that the C++ code has one copy.
inline cdpr::RobotDescription rowc_description() { return cdpr_examples::rowc_description(); }

// ROWC with an offset centre of mass and per-cable extra lengths, so K_g and l_extra are exercised.
inline cdpr::RobotDescription rowc_offset_description() {
  cdpr::RobotDescription d = rowc_description();
  d.com = cdpr::Vec3(0.02, -0.01, 0.03);
  d.l_extra = cdpr::VecX::LinSpaced(8, 0.0, 0.7);
  d.ES = cdpr::VecX::LinSpaced(8, 5e4, 7e4);
  return d;
}

// The shipped rowc_pulleys: ROWC over 20 mm pulleys with vertical swivel axes (+z).
inline cdpr::RobotDescription rowc_pulleys_description() {
  cdpr::RobotDescription d = rowc_description();
  d.name = "rowc_pulleys";
  d.pulley_radius = cdpr::VecX::Constant(8, 0.02);
  d.pulley_axis = cdpr::Mat3X::Zero(3, 8);
  d.pulley_axis.row(2).setOnes();
  return d;
}

// A planar (1R2T, x-z plane) 4-cable robot with an offset centre of mass (in plane).
inline cdpr::RobotDescription planar4_description() {
  using namespace cdpr;
  RobotDescription d;
  d.name = "planar4";
  d.pattern = MotionPattern::Planar1R2T;
  d.exit_points.resize(3, 4);
  d.exit_points << 0.0, 3.0, 3.0, 0.0,  //
    0.0, 0.0, 0.0, 0.0,        //
      1.5, 1.5, 0.0, 0.0;
  d.anchor_points.resize(3, 4);
  d.anchor_points << -0.1, 0.1, 0.1, -0.1,  //
    0.0, 0.0, 0.0, 0.0,          //
      0.15, 0.15, -0.15, -0.15;
  d.t_min = VecX::Constant(4, 10.0);
  d.t_max = VecX::Constant(4, 200.0);
  d.ES = VecX::Constant(4, 6e4);
  d.l_extra = VecX::Zero(4);
  d.mass = 3.0;
  d.com = Vec3(0.01, 0.0, -0.02);
  d.inertia = Vec3(0.025, 0.0325, 0.0125).asDiagonal();
  d.home_pose.resize(3);
  d.home_pose << 1.5, 0.7, 0.0;
  return d;
}

inline cdpr::VecN random_pose_near(const cdpr::VecN& home, std::mt19937& rng, double dp, double da) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  cdpr::VecN q = home;
  for (int i = 0; i < q.size(); ++i) q(i) += (i < 3 ? dp : da) * U(rng);
  return q;
}

}  // namespace cdpr_test
