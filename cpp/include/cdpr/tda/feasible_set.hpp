// The feasible set at a pose, whole, for any redundancy r <= 4: the tension space t = t0 + N lam,
// the vertices of {lam : t_min <= t0 + N lam <= t_max} with their tensions and the cables at their
// bounds, the barycenter, and the polygon's shape and area (r = 2) or the polytope's dimension and
// volume (r = 3, 4). Analysis and set-up code: it allocates its answer (the real-time path is
// TensionDistribution, whose solvers keep the same set in their own buffers).
#pragma once
#include <limits>

#include "cdpr/model/robot.hpp"
#include "cdpr/tension/feasible/polygon.hpp"
#include "cdpr/core/status.hpp"
#include "cdpr/core/types.hpp"

namespace cdpr {

struct FeasibleSet {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Ok; Infeasible (empty: no vertices; barycenter_tensions are the least-violating tensions);
  // Singular (a cable of zero length, or W rank deficient: no vertices, t0 and N zero, the
  // barycenter NaN); InvalidInput (a pose or wrench of the wrong size or not finite, r > 4).
  Status status = Status::InvalidInput;
  const char* message = "not computed";  // why the status is not Ok (status.hpp)
  VecX t0;                     // m: the minimum-norm tensions W^+ f
  MatX N;                      // m x r: the orthonormal null-space basis (conventions.md)
  VecX f;                      // n: -(w_e + w_g), the wrench the cables balance
  MatX vertices;               // r x k: lam of vertex j in column j (r = 2: counter-clockwise)
  MatX vertex_tensions;        // m x k: t0 + N lam_j (clamped into the limits)
  Eigen::MatrixXi active;      // r x k: the cables (0-based) at a bound at vertex j
  Eigen::MatrixXi bounds;      // r x k: their bounds (0 t_min, 1 t_max)
  VecX barycenter;             // r: the centroid of the set in its own hull (NaN when singular)
  VecX barycenter_tensions;    // m: t0 + N barycenter (the least-violating tensions when empty)
  PolygonShape shape = PolygonShape::Empty;  // r = 1 and 2 (Point, Segment or Polygon); else Empty
  double area = kNaN;          // r = 2: the polygon's area (N^2)
  int dimension = -1;          // the set's affine dimension (-1 when empty or singular)
  double volume = kNaN;        // r = 3, 4 when Ok: its dimension-dimensional volume (N^dimension)
};

// The feasible set of `robot` at `pose` (n pattern coordinates) under the external wrench `w_e`
// (n values); gravity is added from the robot. Never throws: the status says what went wrong.
FeasibleSet feasible_set(const Robot& robot, const VecX& pose, const VecX& w_e);

}  // namespace cdpr
