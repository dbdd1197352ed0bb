// Feasible sets of the tension space for redundancy r = 1 (a segment) and r >= 3 (a polytope):
//   F = { lam in R^r : t_min <= t0 + N lam <= t_max },  N (m x r) with orthonormal columns
// (conventions.md, "Tension space"; r = 2 is polygon.hpp). A bound counts as met within
// tolerance * scale, scale = tension_scale(t_min, t_max) = max(1 N, |t_min|_inf, |t_max|_inf)
// (tension_limits.hpp); lam is in newtons since N is orthonormal.
//
// Verdict (the rule every TDA shares, tda.hpp): Ok when some lam violates no limit by more than
// tolerance * scale, i.e. when the least violation v* = min_lam max_i max(t_min,i - t_i,
// t_i - t_max,i) is <= tolerance * scale; Infeasible otherwise. When the exact set is empty but
// v* is within that tolerance, the set reported is the smallest uniformly relaxed one (bounds
// widened by v*: a point or a sliver, found by the bisection below), its tensions clamped.
//
// r = 1 (SegmentSolver): cable i with N_i != 0 limits lam to the interval between
// (t_min,i - t0,i) / N_i and (t_max,i - t0,i) / N_i; F is the intersection of these intervals, O(m).
// A zero row keeps F whole or empties it.
//
// r >= 3 (PolytopeSolver): the vertices by walking the edges from a first vertex (PolytopeSolver::walk)
// when the set is simple, otherwise by combinations, which the first vertex also comes from: Every choice of r distinct cables
// whose rows of N are linearly independent (Gauss-Jordan with full pivoting, relative pivot
// threshold kRankRatio = 1e-9, polytope.cpp), and of a bound for each (2^r choices, one
// inverse), gives a candidate lam; it is a vertex when every cable's tension is within the
// limits (to the tolerance). Cost O(C(m, r) 2^r m). A vertex
// where more than r bounds are active (degenerate: several hyperplanes through it, t_min = t_max)
// is produced by several combinations; it is kept once (merged within the tolerance). Vertex
// order: cable combinations in lexicographic order, then bound patterns in binary order (bit k
// set = the k-th cable of the combination at its max), so the result is reproducible.
//
// Centroid (any r <= 4): the centroid of F in its own affine hull, i.e. the volume centroid of a
// full-dimensional F, and for a flat F (t_min = t_max on a cable, bounds that pin lam to a
// facet, an edge or a point) the centroid of that facet, edge (midpoint) or point, as
// conventions.md does for r = 2; its dimension and k-volume are reported with it. Computed from
// the half-spaces themselves (Lasserre's recursion), not from the vertices' combinatorics: for a
// k-dimensional face G with apex o (the mean of the vertices near it) and each half-space whose
// hyperplane cuts G's hull in a facet H,
//     vol(G) = sum_H  h_H vol(H) / k,
//     c(G)   = sum_H  (h_H vol(H) / k) (o + k / (k + 1) (c(H) - o)) / vol(G),
// h_H the signed distance from o to H's hyperplane (the pyramid over H with apex o), down to
// segments, whose ends are the tightest of all the half-spaces along the line. Three rules keep
// it continuous where the vertices cluster (near-symmetric poses: bounds that nearly coincide,
// vertices 1e-6 N apart) and exact where they coincide:
//  - a facet's half-spaces are the others less its own (c_l - c_H, e_l - e_H), equal on its
//    hyperplane, so that two facets meet along one computed hyperplane, each one's part the
//    other's complement even where the two are nearly parallel;
//  - every half-space is relaxed by a distinct, generic kTieBreak * tolerance * scale * w (w in
//    [1, 2)), so that no two coincide and no three share a line (a tie would count a facet twice
//    or not at all);
//  - the vertices only choose the apexes and which hyperplanes to try (those within
//    kPruneDistance * scale of one of the face's vertices), which an ill-conditioned vertex
//    cannot mislead.
// (These tolerances are defined, with why each has its value, in polytope.cpp.)
// Deterministic, allocation-free. r = 1: the midpoint.
// r > 4 is not supported (InvalidInput, "polytope_capacity"): the vertex enumeration alone
// grows as C(m, r) 2^r and the buffers are sized for it.
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "cdpr/tension/feasible/polygon.hpp"
#include "cdpr/core/status.hpp"
#include "cdpr/core/types.hpp"
#include "cdpr/tension/tension_limits.hpp"

namespace cdpr {

// ---- r = 1 -------------------------------------------------------------------------------------
struct FeasibleSegment {
  explicit FeasibleSegment(int m);
  PolygonShape shape = PolygonShape::Empty;  // Empty, Point (lam_lo == lam_hi) or Segment
  double lam_lo = 0.0, lam_hi = 0.0;
  int cable_lo = -1, bound_lo = 0;  // the cable and bound (Bound as int) limiting lam at lam_lo
  int cable_hi = -1, bound_hi = 0;  // ... and at lam_hi
  VecX tensions_lo, tensions_hi;    // t0 + N lam at both ends (clamped into the limits), m
  double midpoint = 0.0;            // (lam_lo + lam_hi) / 2; when Infeasible: the least-violating lam
  VecX midpoint_tensions;           // m; clamped when Ok, the least-violating tensions when Infeasible
  const char* message = kNoMessage;  // why the last compute was not Ok (status.hpp)
  bool is_empty() const { return shape == PolygonShape::Empty; }
};

class SegmentSolver {
 public:
  explicit SegmentSolver(int m);
  // Ok (segment or point; the verdict of the file comment), Infeasible (empty: midpoint
  // minimises the largest bound violation, by bisection on a uniform relaxation of every bound,
  // to ~1e-13 * scale), InvalidInput (sizes: t0, t_min, t_max m, N m x 1, out built for m;
  // non-finite; t_min > t_max; |N^T N - 1| > 1e-6; tolerance < 0). Allocation-free.
  Status compute(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max, FeasibleSegment& out);
  double tolerance = kFeasibilityTolerance;  // on tension bounds (N), relative to tension_scale(t_min, t_max)

 private:
  // Intersection [lo, hi] of the intervals with every bound relaxed by relax (N); false when a
  // zero row violates its limits by more than relax + tol. Also reports the limiting constraints.
  bool interval(double relax, double tol, double& lo, double& hi, int& c_lo, int& c_hi) const;
  int m_;
  VecX n_, lo_, hi_;  // N's column, t_min - t0, t_max - t0
};

// ---- r >= 3 (works for 1 <= r <= 4) -------------------------------------------------------------
constexpr int kMaxPolytopeRedundancy = 4;
constexpr int kMaxPolytopeCapacity = 100000;

// Vertex capacity for m cables and redundancy r: C(m, r) 2^r (one candidate per combination of
// r cables and bounds), or 0 when unsupported (r < 1, r > 4, r > m or a capacity above
// kMaxPolytopeCapacity).
int polytope_capacity(int m, int r);

struct FeasiblePolytope {
  FeasiblePolytope(int m, int r);  // buffers of polytope_capacity(m, r) vertices
  int r;
  int count = 0;            // number of distinct vertices (0 when empty)
  int dimension = -1;       // affine dimension of the set: 0 a point ... r full; -1 when empty
  double volume = 0.0;      // its dimension-dimensional volume (N^dimension; 1 for a point)
  MatX vertices;            // r x capacity: lam of vertex k in column k, k < count
  Eigen::MatrixXi cables;   // r x capacity: the r cables whose bounds define vertex k
  Eigen::MatrixXi bounds;   // r x capacity: their bounds (Bound as int)
  MatX tensions;            // m x capacity: t0 + N lam_k (clamped into the limits)
  VecX centroid;            // r: the centroid (file comment); least-violating lam when Infeasible
  VecX centroid_tensions;   // m: clamped when Ok, the least-violating tensions when Infeasible
  const char* message = kNoMessage;  // why the last compute was not Ok (status.hpp)
  bool walked = false;      // the vertices came from the edge walk (false: from every combination)
  bool is_empty() const { return count == 0; }
  int capacity() const { return static_cast<int>(vertices.cols()); }
};

class PolytopeSolver {
 public:
  PolytopeSolver(int m, int r);
  // False when (m, r) is unsupported (polytope_capacity(m, r) == 0); compute then returns InvalidInput.
  bool valid() const { return capacity_ > 0; }
  // Ok (the verdict of the file comment: at least one vertex, possibly of the least relaxed set),
  // Infeasible (empty; centroid = the centroid of the smallest non-empty uniformly relaxed set,
  // found by bisection to ~1e-13 * scale: a least-violating lam), InvalidInput (unsupported
  // sizes, wrong sizes, non-finite, t_min > t_max, |N^T N - I| > 1e-6, tolerance < 0).
  // Allocation-free.
  Status compute(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max, FeasiblePolytope& out);
  double tolerance = kFeasibilityTolerance;  // on tension bounds (N), relative to tension_scale(t_min, t_max)
  // Walk the edges (walk()) where the set allows; false: try every combination of cables and
  // bounds (the reference the walk is tested against).
  bool walk_edges = true;

 private:
  using Basis = double[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];  // rows: orthonormal directions
  // Enumerates the vertices of the set relaxed by relax into out (stop_at_first: only tells
  // whether one exists). Returns the number of vertices stored.
  int enumerate(const MatX& N, double relax, bool stop_at_first, FeasiblePolytope& out);
  // The vertices of the set (relax 0) by walking its edges from a first vertex: from each vertex,
  // along every edge (a direction keeping r - 1 of its active bounds, of rank r - 1, and every
  // other active bound) to the first bound met (a ratio test), each vertex kept once (a hash of
  // its active bounds). Degenerate vertices (more than r active bounds) are walked through.
  // Returns the number of vertices, in the enumeration's order; 0 when the set is empty; -1 for
  // what it leaves to enumerate: r < 3, a flat set (a cable at both bounds), more than 32
  // cables, more than r + 4 bounds at one vertex, a row of N below kRankRatio (1e-9) of the
  // largest, two vertices with the same active bounds (bounds within the tolerance of parallel to
  // an edge).
  int walk(const MatX& N, FeasiblePolytope& out);
  // walk()'s stages, in order, and their parts (polytope.cpp).
  struct ActiveBounds;  // a vertex's active bounds: their ids and outward normals
  // r_, which the stages may take to be 3 or 4 (walk() returns before them otherwise).
  int walk_redundancy() const;
  int walk_cables() const;
  // The vertices reached from out's first vertex along the edges, breadth first (each one's
  // active bounds in walk_active_, the bound it was reached by in order_), or -1 for what the
  // walk leaves to enumerate. Sets column_ and row_max2_ for the stages below.
  int walk_from_first_vertex(const MatX& N, FeasiblePolytope& out);
  // Walks every edge of vertex v but the one back where it was reached from, storing the
  // vertices found (count grows); false for what the walk leaves to enumerate.
  bool walk_edges_of(const MatX& N, int v, int& count, FeasiblePolytope& out);
  // The outward normals of the bounds in set (bit 2 i + bound); false for more than
  // r + kMaxExtraActive of them, a row of N below kRankRatio of the largest, or fewer than r.
  bool active_normals(const MatX& N, std::uint64_t set, ActiveBounds& active) const;
  // The edge keeping the picked r - 1 active bounds: its unit direction d and the sign (+1, -1)
  // that keeps every active bound and leaves at least one; 0 when there is none. kept: the bounds
  // it keeps (bit j for active.code[j]), which name the edge.
  int edge_sign(const ActiveBounds& active, const int* pick, double* d, std::uint32_t& kept) const;
  // At a simple vertex reached through bound arrived (-1: the first vertex), whether the edge
  // leaving that bound (the one not picked) is the one back.
  bool leads_back(const ActiveBounds& active, const int* pick, int arrived) const;
  // From vertex v (lam; t - t0 in g_) along sign * d to the first bound met, and arrive() there;
  // false for an unbounded edge, a point that round-off put outside the set, or what arrive() refuses.
  bool follow_edge(int v, const double* lam, int sign, const double* d, int& count, FeasiblePolytope& out);
  // The first bound not in active met from t (t - t0) moving at rates (per unit step), with its
  // slack and |rate| (rate 0: none is met); -1 if none.
  int ratio_test(std::uint64_t active, const double* t, const double* rates, double& slack, double& rate) const;
  // The point next with active bounds set, reached through bound entering: a new vertex (stored
  // as vertex count), or one found already, which must lie within the tolerance of it (else two
  // vertices share their active bounds: false); false also when no room is left.
  bool arrive(std::uint64_t set, const double* next, int entering, int& count, FeasiblePolytope& out);
  // The bounds active at ts = t - t0 (within the tolerance), bit 2 i + bound; 0 when a tension
  // is outside its limits or a cable has both bounds active (a flat set).
  std::uint64_t bounds_at(const double* ts) const;
  // ts = N lam (by column_), and bounds_at(ts).
  std::uint64_t active_bounds(const double* lam, double* ts) const;
  // Empties the hash set of active bounds (a new stamp; the slots are not cleared).
  void forget_vertices();
  // The vertex stored under key in the hash set, or -1 after storing index under it.
  int remember_vertex(std::uint64_t key, int index);
  // Each vertex's cables and bounds (defining_bounds) and its lam solved from them
  // (resolve_vertex); false when one is refused.
  bool label_vertices(const MatX& N, int count, FeasiblePolytope& out);
  // Vertex v's cables and bounds: the first r independent ones of its active bounds, by cable
  // (greedily: the first combination the enumeration finds it by; simple: r active bounds, all
  // taken); false if fewer than r.
  bool defining_bounds(const MatX& N, int v, bool simple, FeasiblePolytope& out) const;
  // Vertex v solved from its cables and bounds as the enumeration solves it (the walk's point
  // carries the round-off of every step to it); false, as not a vertex by the enumeration's
  // rule, when their rows are dependent or another tension leaves its limits there.
  bool resolve_vertex(const MatX& N, int v, FeasiblePolytope& out) const;
  // The enumeration's order (cable combinations in lexicographic order, then bound patterns in
  // binary order), so that both searches give the same result.
  void order_like_enumeration(int count, FeasiblePolytope& out);
  // Moves vertex order_[v] to position v for every v < count, in place, cycle by cycle (order_
  // is consumed).
  void permute_vertices(int count, FeasiblePolytope& out);
  // Fills out's tensions (clamped), dimension, volume, centroid and centroid_tensions (clamped
  // when clamp) from its count vertices, those of the set relaxed by relax.
  void finish(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max, double relax, bool clamp,
              FeasiblePolytope& out);
  // Orthonormal basis (rows of q, at most max_dim) of the directions of the affine hull of the
  // vertices idx[0..n): pivoted Gram-Schmidt from vertex idx[0], each step taking the vertex
  // farthest from the span so far, stopping when that distance is <= tol_. Returns the dimension.
  int affine_basis(const FeasiblePolytope& out, const int* idx, int n, int max_dim, Basis& q);
  // The half-spaces of the set relaxed by relax: unit normals (unit_, by constraint 2 i + bound)
  // and, relaxed by the tie-break too, level 0 of the recursion in the set's coordinates (apex
  // o, directions q); for a flat set (dimension < r) without the bounds active on all its
  // vertices. Returns their number.
  int set_up_constraints(const MatX& N, double relax, const FeasiblePolytope& out, int dimension, const double* o,
                         const Basis& q);
  // e - c . lam for constraint c's unrelaxed unit half-space: lam's distance inside it.
  double slack(int c, const double* lam) const;
  // k-volume and centroid (into c) of the k-dimensional face (k >= 2) with apex o, directions q's first k
  // rows, half-spaces v + g . y <= 0 in its coordinates y (clip(level, 0 .. clips), g of unit
  // length or zero) and vertices vertex_set(level) (file comment).
  double face_moments(const FeasiblePolytope& out, int level, int k, int clips, const double* o, const Basis& q,
                      double* c);
  // face_moments for k = 2: area and area centroid of the 2-face.
  double polygon_moments(int level, int clips, const double* o, const Basis& q, double* c);
  // Whether constraint c's hyperplane is near a vertex of the set.
  bool meets(int c, const std::uint64_t* set) const;
  // Half-space xl of a face as a half-space w on the face's facet xj (k gradient entries, value).
  static void facet_half_space(const double* xl, const double* xj, int k, double* w);
  // The largest distance from o to a vertex.
  double extent(const FeasiblePolytope& out, const double* o) const;
  // Centroid (into c) and volume of a point (o, 1), a segment (the midpoint of its extreme
  // vertices along q[0], its length) or a tiny set of higher dimension (the vertex mean o,
  // reported with volume 0).
  double extremes(const FeasiblePolytope& out, const double* o, const Basis& q, int dimension, double* c) const;
  // Orthonormal rows p[0 .. k - 1) of R^k orthogonal to the unit vector g; returns how many.
  static int orthogonal_complement(const double* g, int k, Basis& p);
  // Divides the half-space x (k gradient entries, then its value) by |g| = sqrt(g2), if not zero.
  static void normalise(double* x, int k, double g2);
  double* clip(int level, int l) { return clips_.data() + (static_cast<std::size_t>(level) * 2 * m_ + l) * (r_ + 1); }
  const double* clip(int level, int l) const {
    return clips_.data() + (static_cast<std::size_t>(level) * 2 * m_ + l) * (r_ + 1);
  }
  int* clip_id(int level) { return clip_ids_.data() + static_cast<std::size_t>(level) * 2 * m_; }
  const int* clip_id(int level) const { return clip_ids_.data() + static_cast<std::size_t>(level) * 2 * m_; }
  std::uint64_t* vertex_set(int level) { return vertex_sets_.data() + static_cast<std::size_t>(level) * words_; }

  int m_, r_, capacity_;
  VecX lo_, hi_;
  Eigen::VectorXi degenerate_;  // 1 when vertex k has more than r active bounds
  double scale_ = 1.0, tol_ = 0.0, prune_tol_ = 0.0;
  int words_ = 0;                      // 64-bit words of a vertex set (finish(): count bits)
  std::vector<std::uint64_t> vertex_sets_;  // (r + 2) x words: per level, the face's vertices
  std::vector<std::uint64_t> near_;    // 2 m x words: per constraint, the vertices near its hyperplane
  MatX residual_;                      // r x capacity: affine_basis's residuals
  std::vector<double> unit_;           // 2 m x (r + 1): the unit half-spaces, by constraint
  std::vector<double> clips_;          // (r + 1) x 2 m x (r + 1): per level, the half-spaces
  std::vector<int> clip_ids_;          // (r + 1) x 2 m: per level, each half-space's constraint
  std::vector<double> shift_;          // 2 m: level 0's tie-break relaxation, in the set's coordinates
  std::vector<int> relevant_;          // 2 m: polygon_moments' half-spaces near the face
  std::vector<int> order_;             // capacity: walk's arrivals and sort
  std::vector<std::uint64_t> rank_;    // capacity: walk's sort keys
  std::vector<std::uint64_t> seen_key_, walk_active_;  // walk's hash set, and each vertex's active bounds
  std::vector<std::uint32_t> seen_stamp_;              // the call that filled each slot of the hash set
  std::vector<int> seen_index_;                        // the vertex each slot holds
  std::uint32_t stamp_ = 0;
  std::uint32_t slot_mask_ = 0;                        // the hash set's slots less one (a power of 2)
  const double* column_[kMaxPolytopeRedundancy] = {};  // walk: N's columns (column-major: contiguous)
  double row_max2_ = 0.0;                              // walk: the largest squared row of N
  std::vector<double> g_;              // m x r: walk's tensions, neighbour tensions and rates
};

}  // namespace cdpr
