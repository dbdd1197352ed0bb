// ROWC with one or two extra top cables (9 cables: redundancy 3, 10 cables: redundancy 4), for
// the tests and measurements of the feasible polytope and its barycenter. Literal numbers; the
// extra cables leave the frame's top edges above the middle of the x = 3 m and x = 0 faces.
#pragma once
#include "test_robots.hpp"

namespace cdpr_test {

inline cdpr::RobotDescription rowc_extra_cables_description(int extra) {
  cdpr::RobotDescription d = rowc_description();
  const int m = 8 + extra;
  d.name = extra == 1 ? "rowc9" : "rowc10";
  cdpr::Mat3X a(3, m), b(3, m);
  a.leftCols(8) = d.exit_points;
  b.leftCols(8) = d.anchor_points;
  const double ax[2] = {3.0, 0.0}, bx[2] = {0.1, -0.1};
  for (int k = 0; k < extra; ++k) {
    a.col(8 + k) << ax[k], 0.35, 1.5;
    b.col(8 + k) << bx[k], 0.0, -0.15;
  }
  d.exit_points = a;
  d.anchor_points = b;
  d.t_min = cdpr::VecX::Constant(m, 5.0);
  d.t_max = cdpr::VecX::Constant(m, 300.0);
  d.ES = cdpr::VecX::Constant(m, 6e4);
  d.l_extra = cdpr::VecX::Zero(m);
  return d;
}

}  // namespace cdpr_test
