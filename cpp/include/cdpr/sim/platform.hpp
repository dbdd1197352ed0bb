// Rigid-platform dynamics (Newton-Euler about the reference point P, centre of mass offset
// c = R c^p, inertia I_c = R I^p R^T at the centre of mass; everything in F_b).
//
// With the twist [v; w] of P (v: velocity of P, w: angular velocity) and the total wrench
// w_tot = [F; M_P] = W t + w_e + w_g (moments about P):
//     M(X) [a; alpha] + b(X, w) = w_tot
//     M = [[ m I,      -m [c]x            ],
//          [ m [c]x,    I_c - m [c]x [c]x ]]
//     b = [ m w x (w x c) ;  w x (I_c w) + m c x (w x (w x c)) ]
// (a = dv/dt, alpha = dw/dt). For the point-mass patterns (3T, 2T) only the translational block
// is used. The same M and b give the controller's feedforward M(X) Xdd_d + C(X, Xd_d) Xd_d.
#pragma once
#include "cdpr/model/robot.hpp"

namespace cdpr {

// M(X) (6 x 6) at orientation R.
void platform_mass_matrix(const Robot& robot, const Mat3& R, Mat6& M);
// b(X, w) (6): the velocity-dependent (Coriolis / centripetal) wrench at orientation R.
void platform_bias(const Robot& robot, const Mat3& R, const Vec3& w, Vec6& b);
// M(X) [a; alpha] + b(X, w) without forming M: Newton-Euler at the centre of mass moved to P,
// F = m (a + alpha x c + w x (w x c)), M_P = I_c alpha + w x (I_c w) + c x F (also b: a = alpha = 0).
Vec6 platform_wrench(const Robot& robot, const Mat3& R, const Vec3& a, const Vec3& alpha, const Vec3& w);
// The same with every vector in F_p (c = c^p, I_c = I^p): what the plant integrates in.
Vec6 platform_wrench_in_platform_frame(const Robot& robot, const Vec3& a, const Vec3& alpha, const Vec3& w);
// Kinetic energy 1/2 m |v_c|^2 + 1/2 w^T I_c w, v_c = v + w x c.
double platform_kinetic_energy(const Robot& robot, const Mat3& R, const Vec3& v, const Vec3& w);

}  // namespace cdpr
