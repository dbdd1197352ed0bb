// The feasible polygon of redundancy r = 2 (conventions.md, "Tension space"):
//   P = { lam in R^2 : t_min <= t0 + N lam <= t_max },  N (m x 2) with orthonormal columns.
// Cable i gives two half-planes, bound Min: N_i lam >= t_min,i - t0,i and bound Max:
// N_i lam <= t_max,i - t0,i; P is their intersection, a convex polygon (possibly empty, a single
// point or a segment).
//
// Method (incremental clipping, O(m^2)): start from a square that contains P with a margin (box
// from interval arithmetic on lam = N^T (t - t0), t in the tension box, exact for orthonormal N),
// then clip it by the 2m half-planes in order (cable 0 Min, cable 0 Max, cable 1 Min, ...) with
// Sutherland-Hodgman on a convex polygon, O(current vertex count) per half-plane. Each edge
// carries the constraint whose line it lies on, each vertex the two constraints that cut it, so
// the result is tagged without any search. A vertex is "on" a line when its violation is within
// tolerance * scale (scale = tension_scale(t_min, t_max) = max(1 N, |t_min|_inf, |t_max|_inf),
// tension_limits.hpp: the tolerance of the verdict below); "on"
// vertices are kept without creating an intersection, so several lines through one vertex,
// coincident and parallel lines give no duplicate. After each clip a vertex closer than that
// tolerance (in lam, which is in newtons since N is orthonormal) to the segment joining its two
// neighbours is removed: this merges coincident vertices, drops collinear ones and lets a
// polygon collapse to a segment or a point. A zero row N_i = 0 needs no special case: its
// violation is the same at every vertex, so it keeps all of them or none.
//
// Previous structure first: a control loop asks for nearly the same polygon every tick, so
// compute first tries the last polygon's cycle of edge constraints. Each vertex is then the
// intersection of its two edge lines, and the cycle is accepted when every vertex meets every
// other constraint with a margin (100 x the tolerance, and at least 4096 eps x the size of the
// coordinates, max(scale, |t0|_inf)),
// consecutive lines are far from
// parallel, no vertex is near its neighbours' chord and the area is positive: such vertices
// are vertices of P joined by P's edges, so they are all of P's vertices, and the clipping
// would find the same cycle. Otherwise (a change of structure, a near-degeneracy) the polygon
// is clipped as above. Either way a polygon whose cycle passes that test is output from the
// line intersections with its cycle started at the lowest constraint id, so the result does
// not depend on the previous call.
//
// Output order: counter-clockwise, starting at the vertex of lowest lam_2, ties (within the
// tolerance) broken by lowest lam_1. For a polygon, vertex k is tagged (incoming edge's
// constraint, outgoing edge's constraint); for a segment or a point, each vertex carries the two
// constraints whose intersection created it (two lines through it, not parallel unless the set
// is a single point on coincident lines). Barycenter: area centroid by the shoelace formula over
// every edge (the closing edge included); segment midpoint; the point itself.
//
// Verdict (the rule every TDA shares, tda.hpp): Ok when some lam violates no limit by more than
// tolerance * scale. The clipping keeps only such vertices, so a non-empty result is Ok; when it
// is empty, the least violation v* (min over lam of the largest bound violation) is found by
// bisection on a uniform relaxation of every bound, and v* <= tolerance * scale is still Ok: the
// polygon reported is then the least relaxed set (bounds widened by v*), merged at the tolerance
// (usually a point), its tensions clamped. Three bound lines that almost meet are the typical
// case: Ok for every exact method or for none.
//
// Accuracy: for inputs without near-coincidences, the tagged cables sit at their tagged bounds
// and every tension is within the limits to rounding (~1e-16 * scale). Lines that nearly meet
// (within tolerance * scale) give merged vertices, which meet their tags and the limits only to
// tolerance * scale; the reported tensions are clamped into the limits in every case.
#pragma once
#include <Eigen/Dense>
#include <vector>

#include "cdpr/core/status.hpp"
#include "cdpr/core/types.hpp"
#include "cdpr/tension/tension_limits.hpp"

namespace cdpr {

enum class Bound : int { Min = 0, Max = 1 };
enum class PolygonShape { Empty, Point, Segment, Polygon };

inline const char* to_string(PolygonShape s) {
  switch (s) {
    case PolygonShape::Empty: return "empty";
    case PolygonShape::Point: return "point";
    case PolygonShape::Segment: return "segment";
    case PolygonShape::Polygon: return "polygon";
  }
  return "empty";
}

// Result of PolygonSolver::compute; every buffer is sized for m cables at construction
// (capacity 2m vertices: each of the 2m half-planes gives at most one edge of a convex polygon).
struct FeasiblePolygon {
  explicit FeasiblePolygon(int m);
  PolygonShape shape = PolygonShape::Empty;
  int count = 0;                // number of vertices (0 empty, 1 point, 2 segment, >= 3 polygon)
  Eigen::Matrix2Xd vertices;    // lam of vertex k in column k (counter-clockwise), k < count
  Eigen::Matrix2Xi cables;      // the two cables (0-based) whose bound lines meet at vertex k
  Eigen::Matrix2Xi bounds;      // their bounds (Bound as int: 0 min, 1 max)
  MatX tensions;                // m x capacity: t0 + N lam_k in column k (clamped into the limits)
  double area = 0.0;
  Eigen::Vector2d barycenter = Eigen::Vector2d::Zero();  // lam
  // t0 + N barycenter, clamped into the limits when Ok. When Infeasible: the tensions of the
  // least-violating lam (see PolygonSolver::compute), not clamped.
  VecX barycenter_tensions;
  const char* message = kNoMessage;  // why the last compute was not Ok (status.hpp)
  bool is_empty() const { return count == 0; }
  int capacity() const { return static_cast<int>(vertices.cols()); }
};

class PolygonSolver {
 public:
  explicit PolygonSolver(int m);
  // Computes the feasible polygon (see the file comment). Returns
  //  - Ok: shape Point, Segment or Polygon; every reported tension is within the limits (the
  //    clamp into the limits moves a value by at most tolerance * scale);
  //  - Infeasible (the verdict of the file comment): shape Empty, count 0; barycenter is then a
  //    lam that minimises the largest bound violation max_i max(t_min,i - t_i, t_i - t_max,i) (to
  //    ~1e-13 * scale: bisection on a uniform relaxation of all bounds, the centroid of the
  //    smallest non-empty relaxed set) and barycenter_tensions its tensions;
  //  - InvalidInput: wrong sizes (t0, t_min, t_max: m; N: m x 2; out built for m), non-finite
  //    numbers, t_min > t_max, tolerance < 0, or N's columns not orthonormal (|N^T N - I| > 1e-6);
  //  - NotConverged: internal numerical breakdown (more vertices than the capacity); not expected.
  // Allocation-free.
  Status compute(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max, FeasiblePolygon& out);
  double tolerance = kFeasibilityTolerance;  // on tension bounds (N), relative to tension_scale(t_min, t_max)
  // Whether the last compute took the previous polygon's structure (no clipping). The result is
  // the same either way; this is for benchmarks and tests.
  bool reused_structure() const { return reused_; }

  // Constraint id c = 2 * cable + bound (Bound as int); negative ids are the start box's sides.
  static int constraint_id(int cable, Bound b) { return 2 * cable + static_cast<int>(b); }

 private:
  // Working polygon in plain storage (sized at construction): the clipping loop runs on a
  // handful of vertices, where Eigen's per-expression overhead on 2-vectors and dynamic blocks
  // dominated the arithmetic; one record per vertex makes a copy two 16-byte moves.
  struct Vertex {
    double x, y;         // position (lam)
    int tag0, tag1;      // the two constraints that created the vertex
    int edge;            // constraint of the edge from this vertex to the next
    int dirty;           // 1: not yet checked by cleanup with its current neighbours
  };
  struct Poly {
    std::vector<Vertex> v;  // 2 * cap_ records: one clipping pass writes at most 2 per input vertex
    int k = 0;
  };
  struct CableArrays;  // t0, N's columns and the limits as plain arrays (polygon.cpp)

  // compute()'s stages, in order.
  // The result of no polygon (shape Empty, nothing counted, barycenter 0).
  void clear_result(FeasiblePolygon& out);
  // Whether t0, N, the limits and out have the sizes this solver was built for (N: m x 2).
  bool sizes_fit(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max,
                 const FeasiblePolygon& out) const;
  // The constraint rows (ax_, ay_, b_), lo_, hi_, scale_ and tol_ from the inputs (limits: their
  // tension_scale), checked in the same pass: the message of what is wrong with them, or nullptr.
  const char* load_constraints(const CableArrays& c, double limits);
  // An empty clipped polygon: whether the least uniform relaxation v* of every bound that leaves
  // a point is within tol_ (then that relaxed set, cleaned up, is the polygon); otherwise out gets
  // the least-violating lam and its tensions, and false is returned.
  bool relaxed_within_tolerance(const CableArrays& c, FeasiblePolygon& out);
  // v* by bisection (found: whether the set relaxed by it is non-empty; it is then in buf_[cur_]).
  double least_relaxation(bool& found);
  // The least-violating lam (the centroid of the least relaxed set, when found) and its tensions.
  void write_least_violating(bool found, const CableArrays& c, FeasiblePolygon& out) const;
  // The clipped polygon from its edge cycle's line intersections (from_edges): whether it passes.
  bool exact_from_clipped();
  // The polygon (exact_ when exact, else the clipped one) into out: Ok, or NotConverged when it
  // has more vertices than out holds or a vertex without tags.
  Status write_result(bool exact, const CableArrays& c, FeasiblePolygon& out);
  // The deterministic first vertex: lowest lam_2, ties within tol_ broken by lowest lam_1.
  int lowest_vertex(const Vertex* v, int k) const;
  // The k vertices from v[start] on into out, each with its two constraints and clamped tensions.
  void write_vertices(const Vertex* v, int k, int start, const CableArrays& c, FeasiblePolygon& out) const;
  // out's area, barycenter and barycenter_tensions (clamped) from its vertices.
  void write_barycenter(const CableArrays& c, FeasiblePolygon& out) const;

  // Clips the polygon by all 2m half-planes relaxed by `relax` (N); returns false on breakdown.
  bool clip_all(double relax);
  // Clips cur_ by constraint c (a . lam <= b + relax); returns false on breakdown.
  bool clip_one(int c, double relax);
  void cleanup(Poly& q) const;
  // far2_ from tol_ and coord_bound_ (see removable).
  void set_quick_rejection();
  // Vertices of the cycle of edge constraints edges[0..k) (edge j from vertex j to j + 1) into
  // exact_, rotated to start at the lowest id; false unless it is the feasible polygon with
  // margin (file comment).
  bool from_edges(const int* edges, int k);
  // True when vertex i is within tol_ of the segment joining its two neighbours.
  bool removable(const Poly& q, int i) const;
  void remove_vertex(Poly& q, int i) const;

  int m_;
  int cap_;                      // working capacity
  std::vector<double> ax_, ay_;  // a_c: outward normal of constraint c (tension per unit lam)
  std::vector<double> b_;        // a_c . lam <= b_c
  std::vector<double> lo_, hi_;  // t_min - t0, t_max - t0
  std::vector<double> s_;        // violations of the current polygon's vertices
  Poly buf_[2];
  Poly exact_;                   // the polygon from its edge cycle (from_edges)
  std::vector<int> edges_;       // the edge cycle of the clipped polygon
  std::vector<int> last_edges_;  // the last output polygon's edge cycle (last_count_ >= 3)
  int last_count_ = 0;
  bool reused_ = false;
  int cur_ = 0;
  double tol_ = 0.0;             // absolute tolerance (N)
  double far2_ = 0.0;            // cleanup's quick test: squared distance surely above tol_ (see removable)
  double coord_bound_ = 0.0;     // bound on every coordinate of the last clipping (its start square)
  double scale_ = 1.0;           // max(1 N, |t0|, |t_min|, |t_max|): the coordinates' size, for rounding margins
};

}  // namespace cdpr
