#include "cdpr/tda/feasible_set.hpp"

#include <limits>

#include "cdpr/kinematics/geometry.hpp"
#include "cdpr/tda/barycenter.hpp"

namespace cdpr {

namespace {

// The vertices, their tensions and the cables at their bounds, copied from the solver's buffers.
void copy_vertices(const BarycenterSolver& solver, int m, int r, FeasibleSet& out) {
  const int k = solver.vertex_count();
  out.vertices.resize(r, k);
  out.vertex_tensions.resize(m, k);
  out.active.resize(r, k);
  out.bounds.resize(r, k);
  VecX lam(r);
  for (int v = 0; v < k; ++v) {
    solver.vertex(v, lam);
    out.vertices.col(v) = lam;
    for (int i = 0; i < m; ++i) out.vertex_tensions(i, v) = solver.vertex_tension(v, i);
  }
  if (r == 1) {
    const FeasibleSegment& s = solver.segment();
    for (int v = 0; v < k; ++v) {
      out.active(0, v) = v == 0 ? s.cable_lo : s.cable_hi;
      out.bounds(0, v) = v == 0 ? s.bound_lo : s.bound_hi;
    }
  } else if (r == 2) {
    out.active = solver.polygon().cables.leftCols(k);
    out.bounds = solver.polygon().bounds.leftCols(k);
  } else {
    if (k > 0) {  // r = 3, 4 (r = 0 has no vertices)
      out.active = solver.polytope().cables.leftCols(k);
      out.bounds = solver.polytope().bounds.leftCols(k);
    }
  }
}

// The shape, area, dimension and volume of the set the solver found.
void copy_measures(const BarycenterSolver& solver, int r, FeasibleSet& out) {
  if (r == 0) {
    out.dimension = out.status == Status::Ok ? 0 : -1;  // the unique solution, a point
  } else if (r == 1) {
    out.shape = solver.segment().shape;
    out.dimension = out.shape == PolygonShape::Segment ? 1 : out.shape == PolygonShape::Point ? 0 : -1;
  } else if (r == 2) {
    const FeasiblePolygon& p = solver.polygon();
    out.shape = p.shape;
    out.area = p.area;
    out.dimension = p.shape == PolygonShape::Polygon ? 2 : p.shape == PolygonShape::Segment ? 1
                    : p.shape == PolygonShape::Point ? 0 : -1;
  } else if (out.status == Status::Ok) {  // r = 3, 4
    out.dimension = solver.polytope().dimension;
    out.volume = solver.polytope().volume;
  }
}

}  // namespace

FeasibleSet feasible_set(const Robot& robot, const VecX& pose, const VecX& w_e) {
  const int n = robot.dof(), m = robot.n_cables(), r = std::max(robot.redundancy(), 0);
  FeasibleSet out;
  out.t0 = VecX::Zero(m);
  out.N = MatX::Zero(m, r);
  out.f = VecX::Zero(n);
  out.vertices.resize(r, 0);
  out.vertex_tensions.resize(m, 0);
  out.active.resize(r, 0);
  out.bounds.resize(r, 0);
  out.barycenter = VecX::Constant(r, std::numeric_limits<double>::quiet_NaN());
  out.barycenter_tensions = VecX::Zero(m);
  if (w_e.size() != n || !all_finite(w_e)) {
    out.message = w_e.size() != n ? "invalid input: w_e needs one value per coordinate of the pattern"
                                  : "invalid input: w_e has a non-finite entry";
    return out;
  }
  Geometry g(robot);
  const VecN q = pose.size() <= kMaxDof ? VecN(pose) : VecN();
  out.status = pose.size() <= kMaxDof ? update_geometry(robot, q, g) : Status::InvalidInput;
  if (out.status != Status::Ok) {
    out.message = geometry_message(robot, q, g, out.status);
    if (out.status == Status::Singular) out.f = -(VecN(w_e) + g.wg);  // complete but for that cable's direction
    return out;
  }
  const VecN f = -(VecN(w_e) + g.wg);
  out.f = f;
  BarycenterSolver solver(n, m);
  TdaResult result(m);
  out.status = solver.solve(TdaProblem{g.W, f, robot.t_min(), robot.t_max()}, result);
  out.message = out.status == Status::Ok ? kNoMessage : result.message[0] ? result.message : default_message(out.status);
  if (out.status == Status::InvalidInput) return out;
  out.t0 = solver.tension_space().t0;
  out.N = solver.tension_space().N;
  if (out.status == Status::Singular) return out;
  out.barycenter = solver.barycenter().head(r);
  out.barycenter_tensions = result.tensions;
  copy_vertices(solver, m, r, out);
  copy_measures(solver, r, out);
  return out;
}

}  // namespace cdpr
