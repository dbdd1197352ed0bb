// Stiffness K = dw_e/dX = -d(W t)/dX = K_p + K_a (+ K_g), conventions.md "Stiffness".
// K is not symmetric in general: solve with LU, never assume symmetry.
// Every function works on spatial 6 x 6 matrices; reduce_to_pattern() selects the pattern's rows
// and columns. A Geometry must be up to date for the pose. None of these allocate.
#pragma once
#include "cdpr/kinematics/geometry.hpp"

namespace cdpr {

// K_p = sum_i k_i w_i w_i^T, w_i = [u_i; b_i x u_i]   (passive part, cable elasticity)
void passive_stiffness(const Geometry& g, Mat6& K_p);

// The active stiffness per unit tension of cable i (K_a is linear in t):
//   A_i = (1 / l_i) G_i^T P_i G_i - [[0, 0], [0, [u_i]x [b_i]x]],  P_i = I - u_i u_i^T, G_i = [I, -[b_i]x]
// Over a pulley (model/pulley.hpp), 1 / s_i for 1 / l_i plus the swivel term kappa_i g_i g_i^T,
// g_i = G_i^T q_i = [q_i; b_i x q_i].
void active_stiffness_of_cable(const Geometry& g, int i, Mat6& A_i);

// K_a = sum_i t_i A_i   (active part, from the tensions; any weights: SOTDA's K_j = sum_i N_ij A_i,
// forward geometry's Newton term sum_i r_i A_i). Summed in closed form, no A_i formed.
void active_stiffness(const Geometry& g, const Eigen::Ref<const VecX>& tensions, Mat6& K_a);

// K_p + K_a in one pass (the cables' part of K).
void cable_stiffness(const Geometry& g, const Eigen::Ref<const VecX>& tensions, Mat6& K);

// W W^T + sum_i r_i A_i: the Hessian of 1/2 |l(X) - lengths|^2 with residuals r = l(X) - lengths
// (J = dl/dX = -W^T, and A_i = d^2 l_i / dX^2): forward geometry's Newton matrix, in one pass.
void length_hessian(const Geometry& g, const Eigen::Ref<const VecX>& r, Mat6& H);

// K_g = -[[0, 0], [0, [m g]x [c]x]], c = R c^p   (gravity acting at an offset centre of mass)
void gravity_stiffness(const Robot& robot, const Geometry& g, Mat6& K_g);

// K = K_p + K_a + K_g in the motion pattern's coordinates (n x n).
void stiffness(const Robot& robot, const Geometry& g, const VecX& tensions, MatN& K);

// The pattern's rows and columns of a spatial 6 x 6 matrix.
void reduce_to_pattern(MotionPattern pattern, const Mat6& K6, MatN& K);

}  // namespace cdpr
