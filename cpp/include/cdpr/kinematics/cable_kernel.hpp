// The cable kernel: b_i, L_i, l_i, u_i and b_i x u_i of two cables at a time (conventions.md,
// "Cables" and "Statics"), in SIMD registers. The one place these formulas are written: the
// geometry at a pose (update_geometry) and the plant's cable forces (sim/plant.cpp) both run it,
// each loading its own storage (a robot's 3 x m columns, the plant's padded per-cable arrays).
// Two lanes because at m ~ 8 cables Eigen's per-column block expressions cost more than the
// arithmetic they hold.
#pragma once
#include "cdpr/core/types.hpp"

namespace cdpr {

using CableLanes = Eigen::Array2d;  // one value for each of two cables

// The platform's rotation R and position p, broadcast to both lanes.
struct CableFrame {
  CableFrame(const Mat3& R, double px, double py, double pz)
      : R00(R(0, 0)), R01(R(0, 1)), R02(R(0, 2)), R10(R(1, 0)), R11(R(1, 1)), R12(R(1, 2)), R20(R(2, 0)),
        R21(R(2, 1)), R22(R(2, 2)), p0(px), p1(py), p2(pz) {}
  CableLanes R00, R01, R02, R10, R11, R12, R20, R21, R22, p0, p1, p2;
};

struct CablePair {
  CableLanes b0, b1, b2;  // b_i = R b_i^p
  CableLanes L0, L1, L2;  // L_i = a_i - p - b_i
  CableLanes l;           // l_i = |L_i|
  CableLanes u0, u1, u2;  // u_i = L_i / l_i
  CableLanes c0, c1, c2;  // c_i = b_i x u_i, the moment row of W's column [u_i; b_i x u_i]
};

// Two cables with exit points a = (ax, ay, az) and anchors b^p = (bx, by, bz). u_i is L_i times
// 1 / max(l_i, 1e-12); fix_inverse(l, inv) may change that factor first (the geometry gives a
// zero-length cable no direction, the plant keeps it: such a cable is slack there).
template <typename FixInverse>
inline CablePair cable_pair(const CableFrame& f, const CableLanes& ax, const CableLanes& ay, const CableLanes& az,
                            const CableLanes& bx, const CableLanes& by, const CableLanes& bz,
                            FixInverse&& fix_inverse) {
  CablePair c;
  c.b0 = f.R00 * bx + f.R01 * by + f.R02 * bz;  // b_i = R b_i^p
  c.b1 = f.R10 * bx + f.R11 * by + f.R12 * bz;
  c.b2 = f.R20 * bx + f.R21 * by + f.R22 * bz;
  c.L0 = ax - f.p0 - c.b0;  // L_i = a_i - p - b_i
  c.L1 = ay - f.p1 - c.b1;
  c.L2 = az - f.p2 - c.b2;
  c.l = (c.L0 * c.L0 + c.L1 * c.L1 + c.L2 * c.L2).sqrt();  // l_i = |L_i|
  CableLanes inv = c.l.max(1e-12).inverse();
  fix_inverse(c.l, inv);
  c.u0 = c.L0 * inv;  // u_i = L_i / l_i
  c.u1 = c.L1 * inv;
  c.u2 = c.L2 * inv;
  c.c0 = c.b1 * c.u2 - c.b2 * c.u1;  // b_i x u_i
  c.c1 = c.b2 * c.u0 - c.b0 * c.u2;
  c.c2 = c.b0 * c.u1 - c.b1 * c.u0;
  return c;
}

}  // namespace cdpr
