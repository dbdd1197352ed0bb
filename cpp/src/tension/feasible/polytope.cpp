#include "cdpr/tension/feasible/polytope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/tension/tension_limits.hpp"
#include "feasible_input.hpp"

namespace cdpr {

namespace {

// ---- Tolerances --------------------------------------------------------------------------------

// Rows whose independence is below this ratio count as dependent: the relative pivot threshold of
// invert_full_pivot (the rank rule of a full-pivoting LU) and, squared, the edge walk's tests on
// squared norms (a near-zero row of N, dependent active normals, the direction of dependent
// normals), so that the walk and the enumeration agree on which bounds define a vertex. 1e-9: up
// to that condition number the inverse leaves a residual of about 1e9 eps = 2e-7 relative, and
// one step of refinement (refined_solution) about its square, far below the feasibility tolerance.
constexpr double kRankRatio = 1e-9;
constexpr double kRankRatio2 = kRankRatio * kRankRatio;  // 1e-18 exactly

// A vertex whose residual on its own bounds is below this fraction of the tolerance is not
// refined (refined_solution): the residual cannot move the verdict, and refining costs a second
// pair of r x r products.
constexpr double kRefineAbove = 1e-3;

// A slack whose rate of change along a unit edge direction is below this (N per N) is constant
// along the edge: the edge keeps that bound, or never meets it. The normals are rows of the
// orthonormal N (norms <= 1) and the direction a normalised cofactor vector, so a rate that is zero
// in exact arithmetic comes out at a few eps; 1e-12 is some 4500 eps, and a bound with that rate
// moves by at most the feasibility tolerance along an edge a thousand tension scales long.
constexpr double kZeroRate = 1e-12;

// The edge walk takes vertices with at most r + kMaxExtraActive active bounds and leaves the rest
// to the combinations: it tries every r - 1 of them, C(8, 3) = 56 at r = 4 (kMaxEdgesAtVertex).
constexpr int kMaxExtraActive = 4;
constexpr int kMaxActive = kMaxPolytopeRedundancy + kMaxExtraActive;

// Every half-space of the volume recursion is relaxed by kTieBreak * w_c (w_c in [1, 2),
// tie_weight) times the absolute tolerance, so that no two coincide and no three share a line (a
// tie would count a facet twice or not at all); finish() takes the relaxation's first-order effect
// off again. A tenth of the tolerance, 1e-10 of the tension scale: some 10^5 rounding errors of
// coordinates of that size, so that hyperplanes which coincide to rounding are told apart, while
// the relaxed set stays within the tolerance of the set.
constexpr double kTieBreak = 0.1;

// A half-space is tried as a facet of a face when its hyperplane passes within kPruneDistance
// times the tension scale of one of the face's vertices: far enough to hold every vertex of a
// facet whatever the round-off of an ill-conditioned vertex (2e-7 of the scale at kRankRatio's
// condition number), near enough to skip most bounds.
constexpr double kPruneDistance = 1e-6;

// Two unit gradients closer than this (an angle below 29 degrees) make a facet take the other
// half-space less its own (facet_half_space). Nearly parallel pairs are the ones that round-off
// would cut apart inconsistently; the difference form is exact for any pair (the two agree on the
// facet's hyperplane), so the threshold errs on the wide side.
constexpr double kNearGradient = 0.5;

// A set whose vertices all lie within kTinySet tolerances of their mean (the least-violating
// sliver of an infeasible set) gets that mean as its centroid: its half-spaces are known only to
// the tolerance, a thousandth of its size, so the volume recursion would say no more.
constexpr double kTinySet = 1e3;

// A half-space of the recursion has a unit gradient, or a zero one where it is parallel to the
// face (normalise leaves it so): a squared norm above this tells the first from the second.
constexpr double kUnitGradient2 = 0.5;

// orthogonal_complement takes an axis whose residual (less its components along g and the
// directions found so far) has a squared norm above this: anything less is rounding (an axis in
// that span). The k - 1 largest residuals of k unit axes are far larger.
constexpr double kComplementResidual2 = 1e-12;

// ---- Small helpers -----------------------------------------------------------------------------

// |N^T N - I| <= kOrthonormalTolerance entrywise, without temporaries.
bool orthonormal_columns(const MatX& N) {
  for (Eigen::Index a = 0; a < N.cols(); ++a)
    for (Eigen::Index b = a; b < N.cols(); ++b) {
      double g = 0.0;
      for (Eigen::Index i = 0; i < N.rows(); ++i) g += N(i, a) * N(i, b);
      if (std::fabs(g - (a == b ? 1.0 : 0.0)) > kOrthonormalTolerance) return false;
    }
  return true;
}

// What is wrong with inputs of the right sizes, or nullptr.
const char* input_error(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max, double tolerance) {
  if (!t0.allFinite() || !N.allFinite()) return "invalid input: t0 or N has a non-finite entry";
  if (!t_min.allFinite() || !t_max.allFinite()) return kLimitNotFiniteMessage;
  if (!(t_min.array() <= t_max.array()).all()) return kLimitsDisorderedMessage;
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) return kToleranceSettingMessage;
  if (!orthonormal_columns(N)) return kNotOrthonormalMessage;
  return nullptr;
}

// The inverse of the r x r matrix a (r <= 4; a is overwritten) by Gauss-Jordan elimination with
// full pivoting, into inv unless it is null (then only the verdict, by the same pivots). False
// when a pivot is not above threshold times the first (largest) one: the rank rule of a
// full-pivoting LU with that relative threshold.
bool invert_full_pivot(int r, double a[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy], double threshold,
                       double (*inv)[kMaxPolytopeRedundancy]) {
  int swapped[kMaxPolytopeRedundancy];
  if (inv)
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < r; ++j) inv[i][j] = i == j ? 1.0 : 0.0;
  double first = 0.0;
  for (int k = 0; k < r; ++k) {
    int p = k, q = k;
    double best = -1.0;
    for (int i = k; i < r; ++i)
      for (int j = k; j < r; ++j)
        if (std::fabs(a[i][j]) > best) {
          best = std::fabs(a[i][j]);
          p = i;
          q = j;
        }
    if (k == 0) first = best;
    if (!(best > threshold * first) || !(best > 0.0)) return false;
    for (int j = 0; j < r; ++j) std::swap(a[k][j], a[p][j]);
    if (inv)
      for (int j = 0; j < r; ++j) std::swap(inv[k][j], inv[p][j]);
    for (int i = 0; i < r; ++i) std::swap(a[i][k], a[i][q]);  // A Q: the unknowns k and q trade places
    swapped[k] = q;
    const double scale = 1.0 / a[k][k];
    for (int j = 0; j < r; ++j) a[k][j] *= scale;
    if (inv)
      for (int j = 0; j < r; ++j) inv[k][j] *= scale;
    for (int i = 0; i < r; ++i) {
      const double f = a[i][k];
      if (i == k || f == 0.0) continue;
      for (int j = k; j < r; ++j) a[i][j] -= f * a[k][j];  // columns j < k are already eliminated
      if (inv)
        for (int j = 0; j < r; ++j) inv[i][j] -= f * inv[k][j];
    }
  }
  if (inv)
    for (int k = r - 1; k >= 0; --k)  // A^-1 = Q (A Q)^-1: the unknowns back in their places
      if (swapped[k] != k)
        for (int j = 0; j < r; ++j) std::swap(inv[k][j], inv[swapped[k]][j]);
  return true;
}

// lam = M^-1 rhs for M = the rows of N of the r cables, Minv its inverse, with one step of
// iterative refinement where the residual is above tiny (a fraction of the tolerance): the
// inverse alone leaves a residual of about cond(M) eps, which would put an ill-conditioned vertex
// visibly off its own bounds.
void refined_solution(const MatX& N, int r, const int* cables, const double (*Minv)[kMaxPolytopeRedundancy],
                      const double* rhs, double tiny, double* lam) {
  double residual[kMaxPolytopeRedundancy], worst = 0.0;
  for (int a = 0; a < r; ++a) {
    lam[a] = 0.0;
    for (int k = 0; k < r; ++k) lam[a] += Minv[a][k] * rhs[k];
  }
  for (int k = 0; k < r; ++k) {
    residual[k] = rhs[k];
    for (int a = 0; a < r; ++a) residual[k] -= N(cables[k], a) * lam[a];
    worst = std::max(worst, std::fabs(residual[k]));
  }
  if (!(worst > tiny)) return;
  for (int a = 0; a < r; ++a)
    for (int k = 0; k < r; ++k) lam[a] += Minv[a][k] * residual[k];
}

// The unit direction d orthogonal to the r - 1 rows u, v, w (r <= 4; the first r - 1 of them are
// used) of length r: the generalised cross product, d_a = (-1)^a det(the rows without column a),
// normalised. False when the rows are dependent (|d| <= kRankRatio times the product of their
// norms, which bounds |d|).
bool null_direction(int r, const double* u, const double* v, const double* w, double* d) {
  auto norm2 = [r](const double* x) {
    double s = 0.0;
    for (int a = 0; a < r; ++a) s += x[a] * x[a];
    return s;
  };
  double bound2 = 1.0;
  if (r == 2) {
    d[0] = u[1];
    d[1] = -u[0];
    bound2 = norm2(u);
  } else if (r == 3) {
    d[0] = u[1] * v[2] - u[2] * v[1];
    d[1] = u[2] * v[0] - u[0] * v[2];
    d[2] = u[0] * v[1] - u[1] * v[0];
    bound2 = norm2(u) * norm2(v);
  } else {
    // 2 x 2 minors of v and w (columns a < b), then cofactor expansion along u
    const double m01 = v[0] * w[1] - v[1] * w[0], m02 = v[0] * w[2] - v[2] * w[0], m03 = v[0] * w[3] - v[3] * w[0];
    const double m12 = v[1] * w[2] - v[2] * w[1], m13 = v[1] * w[3] - v[3] * w[1], m23 = v[2] * w[3] - v[3] * w[2];
    d[0] = u[1] * m23 - u[2] * m13 + u[3] * m12;
    d[1] = -(u[0] * m23 - u[2] * m03 + u[3] * m02);
    d[2] = u[0] * m13 - u[1] * m03 + u[3] * m01;
    d[3] = -(u[0] * m12 - u[1] * m02 + u[2] * m01);
    bound2 = norm2(u) * norm2(v) * norm2(w);
  }
  const double length2 = norm2(d);
  if (!(length2 > kRankRatio2 * bound2) || !(bound2 > 0.0)) return false;
  const double unit = 1.0 / std::sqrt(length2);
  for (int a = 0; a < r; ++a) d[a] *= unit;
  return true;
}

}  // namespace

// ---- r = 1 -------------------------------------------------------------------------------------

FeasibleSegment::FeasibleSegment(int m)
    : tensions_lo(VecX::Zero(std::max(m, 0))),
      tensions_hi(VecX::Zero(std::max(m, 0))),
      midpoint_tensions(VecX::Zero(std::max(m, 0))) {}

SegmentSolver::SegmentSolver(int m) : m_(std::max(m, 0)), n_(m_), lo_(m_), hi_(m_) {}

bool SegmentSolver::interval(double relax, double tol, double& lo, double& hi, int& c_lo, int& c_hi) const {
  lo = -std::numeric_limits<double>::infinity();
  hi = std::numeric_limits<double>::infinity();
  c_lo = c_hi = -1;
  for (int i = 0; i < m_; ++i) {
    const double n = n_(i);
    if (n == 0.0) {  // t_i = t0_i whatever lam: in its limits or not
      if (lo_(i) > relax + tol || -hi_(i) > relax + tol) return false;
      continue;
    }
    const double from_min = (lo_(i) - relax) / n, from_max = (hi_(i) + relax) / n;
    const double lower = n > 0.0 ? from_min : from_max, upper = n > 0.0 ? from_max : from_min;
    if (lower > lo) {
      lo = lower;
      c_lo = 2 * i + (n > 0.0 ? 0 : 1);
    }
    if (upper < hi) {
      hi = upper;
      c_hi = 2 * i + (n > 0.0 ? 1 : 0);
    }
  }
  return c_lo >= 0 && c_hi >= 0;
}

Status SegmentSolver::compute(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max,
                              FeasibleSegment& out) {
  out.shape = PolygonShape::Empty;
  out.lam_lo = out.lam_hi = out.midpoint = 0.0;
  out.cable_lo = out.cable_hi = -1;
  const int m = m_;
  out.message = "invalid input: t0, N, the limits or the result do not have the solver's sizes (N: m x 1)";
  if (m < 1 || t0.size() != m || N.rows() != m || N.cols() != 1 || t_min.size() != m || t_max.size() != m ||
      out.tensions_lo.size() != m || out.tensions_hi.size() != m || out.midpoint_tensions.size() != m)
    return Status::InvalidInput;
  if ((out.message = input_error(t0, N, t_min, t_max, tolerance)) != nullptr) return Status::InvalidInput;
  const double scale = tension_scale(t_min, t_max);
  const double tol = tolerance * scale;
  for (int i = 0; i < m; ++i) {
    n_(i) = N(i, 0);
    lo_(i) = t_min(i) - t0(i);
    hi_(i) = t_max(i) - t0(i);
  }
  double lr, hr, l, h;
  int cl, ch;
  // The verdict (file comment): some lam within tol of every limit, i.e. the set relaxed by tol
  // is non-empty.
  if (!interval(tol, 0.0, lr, hr, cl, ch) || lr > hr) {
    // Least-violating lam: the midpoint of the least relaxed interval (a point to the bisection's
    // resolution, which follows the tensions' magnitude there: the violation at lam = 0 bounds it).
    const double v_hi = violation_at_zero(lo_, hi_, m);
    const double fine = least_violation_resolution(scale, v_hi);
    const double v = least_violation(v_hi, fine, [&](double relax) {
      return interval(relax, fine, l, h, cl, ch) && l <= h + fine;
    });
    double lam = 0.0;
    if (interval(v, fine, l, h, cl, ch)) lam = 0.5 * (l + h);
    out.midpoint = lam;
    out.midpoint_tensions = t0 + lam * N.col(0);
    out.message = kLeastViolatingLamMessage;
    return Status::Infeasible;
  }
  interval(0.0, tol, l, h, cl, ch);
  if (l <= h && h - l > tol) {
    out.shape = PolygonShape::Segment;
    out.lam_lo = l;
    out.lam_hi = h;
  } else {  // a point, possibly only within the tolerance (l slightly above h)
    const double p = l <= h ? 0.5 * (l + h) : std::min(hr, std::max(lr, 0.5 * (l + h)));
    out.shape = PolygonShape::Point;
    out.lam_lo = out.lam_hi = p;
  }
  out.cable_lo = cl / 2;
  out.bound_lo = cl % 2;
  out.cable_hi = ch / 2;
  out.bound_hi = ch % 2;
  out.midpoint = 0.5 * (out.lam_lo + out.lam_hi);
  out.tensions_lo = (t0 + out.lam_lo * N.col(0)).cwiseMax(t_min).cwiseMin(t_max);
  out.tensions_hi = (t0 + out.lam_hi * N.col(0)).cwiseMax(t_min).cwiseMin(t_max);
  out.midpoint_tensions = (t0 + out.midpoint * N.col(0)).cwiseMax(t_min).cwiseMin(t_max);
  out.message = kNoMessage;
  return Status::Ok;
}

// ---- r >= 3 ------------------------------------------------------------------------------------

int polytope_capacity(int m, int r) {
  if (r < 1 || r > kMaxPolytopeRedundancy || m < r) return 0;
  double c = 1.0;  // C(m, r), exact in double for these sizes
  for (int k = 1; k <= r; ++k) c = c * (m - r + k) / k;
  c = std::round(c) * static_cast<double>(1 << r);
  return c > kMaxPolytopeCapacity ? 0 : static_cast<int>(c);
}

FeasiblePolytope::FeasiblePolytope(int m, int r_)
    : r(r_),
      vertices(MatX::Zero(std::max(r_, 0), polytope_capacity(m, r_))),
      cables(Eigen::MatrixXi::Zero(std::max(r_, 0), polytope_capacity(m, r_))),
      bounds(Eigen::MatrixXi::Zero(std::max(r_, 0), polytope_capacity(m, r_))),
      tensions(MatX::Zero(std::max(m, 0), polytope_capacity(m, r_))),
      centroid(VecX::Zero(std::max(r_, 0))),
      centroid_tensions(VecX::Zero(std::max(m, 0))) {}

PolytopeSolver::PolytopeSolver(int m, int r)
    : m_(std::max(m, 0)),
      r_(r),
      capacity_(polytope_capacity(m, r)),
      lo_(m_),
      hi_(m_),
      degenerate_(Eigen::VectorXi::Zero(capacity_)) {
  if (capacity_ == 0) return;
  const int words = (capacity_ + 63) / 64;
  vertex_sets_.assign(static_cast<std::size_t>(r + 2) * words, 0);
  near_.assign(static_cast<std::size_t>(2 * m_) * words, 0);
  residual_ = MatX::Zero(r, capacity_);
  const auto half_spaces = static_cast<std::size_t>(2 * m_) * (r + 1);  // 2 m half-spaces of r + 1 numbers
  unit_.assign(half_spaces, 0.0);
  clips_.assign(static_cast<std::size_t>(r + 1) * half_spaces, 0.0);
  clip_ids_.assign(static_cast<std::size_t>(r + 1) * 2 * m_, 0);
  shift_.assign(static_cast<std::size_t>(2 * m_), 0.0);
  relevant_.assign(static_cast<std::size_t>(2 * m_), 0);
  g_.assign(static_cast<std::size_t>(m_) * r, 0.0);
  order_.assign(capacity_, 0);
  rank_.assign(capacity_, 0);
  int slots = 64;
  while (slots < 2 * capacity_ && slots < (1 << 16)) slots *= 2;
  slot_mask_ = static_cast<std::uint32_t>(slots - 1);
  seen_key_.assign(slots, 0);
  seen_index_.assign(slots, 0);
  walk_active_.assign(capacity_, 0);
  seen_stamp_.assign(slots, 0);
}

// ---- r >= 3: the vertices by every combination ---------------------------------------------------

int PolytopeSolver::enumerate(const MatX& N, double relax, bool stop_at_first, FeasiblePolytope& out) {
  const int r = r_, m = m_;
  int idx[kMaxPolytopeRedundancy];
  for (int k = 0; k < r; ++k) idx[k] = k;
  double M[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy], Minv[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];
  int count = 0;
  for (;;) {
    for (int k = 0; k < r; ++k)
      for (int j = 0; j < r; ++j) M[k][j] = N(idx[k], j);
    if (invert_full_pivot(r, M, kRankRatio, Minv)) {
      // One inverse per combination, then 2^r candidates of r x r and m x r products each.
      for (int mask = 0; mask < (1 << r); ++mask) {
        double rhs[kMaxPolytopeRedundancy], lam[kMaxPolytopeRedundancy];
        for (int k = 0; k < r; ++k) rhs[k] = (mask >> k) & 1 ? hi_(idx[k]) + relax : lo_(idx[k]) - relax;
        refined_solution(N, r, idx, Minv, rhs, kRefineAbove * tol_, lam);
        bool feasible = true;
        int active = 0;
        for (int i = 0; i < m && feasible; ++i) {
          double d = 0.0;  // t_i - t0_i
          for (int j = 0; j < r; ++j) d += N(i, j) * lam[j];
          const double s_min = lo_(i) - relax - d, s_max = d - hi_(i) - relax;
          feasible = s_min <= tol_ && s_max <= tol_;
          active += (std::fabs(s_min) <= tol_) + (std::fabs(s_max) <= tol_);
        }
        if (!feasible) continue;
        if (active > r) {  // degenerate: the same vertex may already be stored
          bool dup = false;
          for (int v = 0; v < count && !dup; ++v) {
            if (!degenerate_(v)) continue;
            double d2 = 0.0;
            for (int j = 0; j < r; ++j) d2 += (out.vertices(j, v) - lam[j]) * (out.vertices(j, v) - lam[j]);
            dup = d2 <= tol_ * tol_;
          }
          if (dup) continue;
        }
        if (count >= capacity_) return count;  // cannot happen: one slot per candidate
        for (int j = 0; j < r; ++j) {
          out.vertices(j, count) = lam[j];
          out.cables(j, count) = idx[j];
          out.bounds(j, count) = (mask >> j) & 1;
        }
        degenerate_(count) = active > r ? 1 : 0;
        ++count;
        if (stop_at_first) return count;
      }
    }
    // Next combination of r cables in lexicographic order.
    int k = r - 1;
    while (k >= 0 && idx[k] == m - r + k) --k;
    if (k < 0) break;
    ++idx[k];
    for (int j = k + 1; j < r; ++j) idx[j] = idx[j - 1] + 1;
  }
  return count;
}

// ---- r >= 3: the vertices by the edge walk -------------------------------------------------------

namespace {

// Each stage of the walk, and next_subset, is called from one place, most inside its loops: forced
// inline there, they compile as one body would (no calls, the loops' bounds seen whole).
#define CDPR_WALK_STAGE __attribute__((always_inline)) inline

// The walk holds a vertex's active bounds as a 64-bit set, bit 2 i + bound: at most 32 cables.
constexpr int kMaxWalkCables = 32;

// A vertex has at most kMaxActive active bounds (else it is left to the combinations), so at most
// C(kMaxActive, r - 1) edges: C(8, 3) = 56 at r = 4.
constexpr int kMaxEdgesAtVertex = 64;
static_assert(kMaxActive == 8 && kMaxPolytopeRedundancy == 4, "C(kMaxActive, r - 1) <= kMaxEdgesAtVertex");

// The hash set's slot of a key: Fibonacci hashing, the key times 2^64 over the golden ratio, its
// top bits (kHashShift leaves 24 of them, more than the slots' at most 16 bits).
constexpr std::uint64_t kFibonacciMultiplier = 0x9E3779B97F4A7C15ull;
constexpr int kHashShift = 40;

// The next k-subset pick[0 .. k) of 0 .. n - 1 in lexicographic order; false after the last.
CDPR_WALK_STAGE bool next_subset(int* pick, int k, int n) {
  int j = k - 1;
  while (j >= 0 && pick[j] == n - k + j) --j;
  if (j < 0) return false;
  ++pick[j];
  for (int l = j + 1; l < k; ++l) pick[l] = pick[l - 1] + 1;
  return true;
}

}  // namespace

CDPR_WALK_STAGE int PolytopeSolver::walk_redundancy() const {
  const int r = r_;
  // walk() returns -1 before any stage otherwise; said here, the loops over r may assume it.
  if (r < 3 || r > kMaxPolytopeRedundancy) __builtin_unreachable();
  return r;
}

CDPR_WALK_STAGE int PolytopeSolver::walk_cables() const {
  const int m = m_;
  if (m < 3 || m > kMaxWalkCables) __builtin_unreachable();  // as walk_redundancy(): r <= m <= 32
  return m;
}

// The active bounds of the vertex the walk is leaving.
struct PolytopeSolver::ActiveBounds {
  int count = 0;
  int code[kMaxActive];                               // bound 2 i + (1 at a maximum), increasing
  double normal[kMaxActive][kMaxPolytopeRedundancy];  // outward: N_i at a maximum, -N_i at a minimum
};

int PolytopeSolver::walk(const MatX& N, FeasiblePolytope& out) {
  if (r_ < 3 || m_ > kMaxWalkCables) return -1;
  if (enumerate(N, 0.0, true, out) == 0) return 0;  // a first vertex, by combinations
  const int count = walk_from_first_vertex(N, out);
  if (count < 0 || !label_vertices(N, count, out)) return -1;
  order_like_enumeration(count, out);
  return count;
}

CDPR_WALK_STAGE int PolytopeSolver::walk_from_first_vertex(const MatX& N, FeasiblePolytope& out) {
  const int r = walk_redundancy(), m = walk_cables();
  forget_vertices();
  // A row of N below the enumeration's pivot threshold (kRankRatio of the largest row): a bound of
  // that cable hardly moves with lam, and the walk leaves such sets to the combinations.
  double row_max2 = 0.0;
  for (int i = 0; i < m; ++i) {
    double row2 = 0.0;
    for (int a = 0; a < r; ++a) row2 += N(i, a) * N(i, a);
    row_max2 = std::max(row_max2, row2);
  }
  row_max2_ = row_max2;
  for (int a = 0; a < r; ++a) column_[a] = N.data() + static_cast<std::size_t>(a) * m;
  double lam[kMaxPolytopeRedundancy];
  for (int a = 0; a < r; ++a) lam[a] = out.vertices(a, 0);
  if ((walk_active_[0] = active_bounds(lam, g_.data())) == 0) return -1;
  remember_vertex(walk_active_[0], 0);
  // The bound each vertex was reached by (order_; -1: the first vertex). Only that edge is
  // skipped: every other one is walked, also where it leads to a vertex already found, since such
  // an arrival is the check that two vertices do not share their active bounds (arrive()).
  order_[0] = -1;
  int count = 1;
  for (int v = 0; v < count; ++v)  // breadth first: count grows as vertices are found
    if (!walk_edges_of(N, v, count, out)) return -1;
  return count;
}

CDPR_WALK_STAGE bool PolytopeSolver::walk_edges_of(const MatX& N, int v, int& count, FeasiblePolytope& out) {
  const int r = walk_redundancy();
  double lam[kMaxPolytopeRedundancy];
  for (int a = 0; a < r; ++a) lam[a] = out.vertices(a, v);
  active_bounds(lam, g_.data());  // t - t0 at the vertex, for the ratio tests
  ActiveBounds active;
  if (!active_normals(N, walk_active_[v], active)) return false;
  // Each edge keeps r - 1 of the active bounds (a subset of rank r - 1) and every other active
  // bound; at a degenerate vertex several subsets give one edge, walked once (edges_seen).
  std::uint32_t edges_seen[kMaxEdgesAtVertex];
  int edges = 0;
  int pick[kMaxPolytopeRedundancy];
  for (int k = 0; k < r - 1; ++k) pick[k] = k;
  const int ns = active.count, arrived = order_[v];
  do {
    double d[kMaxPolytopeRedundancy];
    std::uint32_t kept = 0;
    int sign = edge_sign(active, pick, d, kept);
    for (int e = 0; e < edges && sign != 0; ++e) sign = edges_seen[e] == kept ? 0 : sign;
    if (sign != 0 && leads_back(active, pick, arrived)) sign = 0;
    if (sign != 0) {
      edges_seen[edges++] = kept;
      if (!follow_edge(v, lam, sign, d, count, out)) return false;
    }
  } while (next_subset(pick, r - 1, ns));
  return true;
}

CDPR_WALK_STAGE bool PolytopeSolver::active_normals(const MatX& N, std::uint64_t set, ActiveBounds& active) const {
  const int r = walk_redundancy();
  int ns = 0;
  for (; set; set &= set - 1) {
    if (ns == r + kMaxExtraActive) return false;  // more: left to the combinations
    const int c = active.code[ns] = __builtin_ctzll(set);
    double* normal = active.normal[ns];
    double row2 = 0.0;
    for (int a = 0; a < r; ++a) {
      normal[a] = (c & 1 ? 1.0 : -1.0) * N(c >> 1, a);
      row2 += normal[a] * normal[a];
    }
    if (!(row2 > kRankRatio2 * row_max2_)) return false;  // a near-zero row (walk_from_first_vertex)
    ++ns;
  }
  active.count = ns;
  return ns >= r;  // fewer than r active bounds: not a vertex (a zero tolerance's round-off)
}

CDPR_WALK_STAGE int PolytopeSolver::edge_sign(const ActiveBounds& active, const int* pick, double* d,
                                              std::uint32_t& kept) const {
  const int r = walk_redundancy();
  // The direction d orthogonal to the picked normals: their generalised cross product.
  if (!null_direction(r, active.normal[pick[0]], active.normal[pick[r > 2 ? 1 : 0]],
                      active.normal[pick[r > 3 ? 2 : 0]], d))
    return 0;
  bool plus = true, minus = true, moves = false;
  const int ns = active.count;
  for (int j = 0; j < ns; ++j) {
    double ad = 0.0;
    for (int a = 0; a < r; ++a) ad += active.normal[j][a] * d[a];
    plus = plus && ad <= kZeroRate;
    minus = minus && ad >= -kZeroRate;
    moves = moves || std::fabs(ad) > kZeroRate;
    kept |= std::uint32_t{std::fabs(ad) <= kZeroRate} << j;
  }
  return !moves ? 0 : plus ? 1 : minus ? -1 : 0;
}

CDPR_WALK_STAGE bool PolytopeSolver::leads_back(const ActiveBounds& active, const int* pick, int arrived) const {
  const int r = walk_redundancy();
  if (active.count != r || arrived < 0) return false;
  int missing = r * (r - 1) / 2;  // 0 + 1 + ... + (r - 1), less the picked positions
  for (int k = 0; k < r - 1; ++k) missing -= pick[k];
  return active.code[missing] == arrived;
}

CDPR_WALK_STAGE bool PolytopeSolver::follow_edge(int v, const double* lam, int sign, const double* d, int& count,
                                                 FeasiblePolytope& out) {
  const int r = walk_redundancy(), m = walk_cables();
  const double* t = g_.data();  // t - t0 at vertex v
  double* t_next = g_.data() + m;
  double* rates = t_next + m;  // N d along the edge (g_ holds m r >= 3 m entries for r >= 3)
  const double* const* column = column_;
  for (int i = 0; i < m; ++i) rates[i] = sign * d[0] * column[0][i];  // column by column
  for (int a = 1; a < r; ++a)
    for (int i = 0; i < m; ++i) rates[i] += sign * d[a] * column[a][i];
  double slack, rate;
  const int entering = ratio_test(walk_active_[v], t, rates, slack, rate);
  if (!(rate > 0.0)) return false;  // unbounded: not a set of tensions within limits
  const double step = slack / rate;
  double next[kMaxPolytopeRedundancy];
  for (int a = 0; a < r; ++a) next[a] = lam[a] + step * sign * d[a];
  for (int i = 0; i < m; ++i) t_next[i] = t[i] + step * rates[i];
  const std::uint64_t set = bounds_at(t_next);
  if (set == 0) return false;  // round-off left the set, or a flat set
  return arrive(set, next, entering, count, out);
}

CDPR_WALK_STAGE int PolytopeSolver::ratio_test(std::uint64_t active, const double* t, const double* rates,
                                               double& slack, double& rate) const {
  // The smallest slack / rate, compared as slack_i rate_best < slack_best rate_i: no division.
  const int m = walk_cables();
  slack = 1.0;  // the best so far: none (an infinite step)
  rate = 0.0;
  int entering = -1;
  for (int i = 0; i < m; ++i) {
    const double nd = rates[i];
    const int c = 2 * i + (nd > 0.0 ? 1 : 0);
    if (std::fabs(nd) <= kZeroRate || (active >> c & 1)) continue;
    const double s_i = nd > 0.0 ? hi_(i) - t[i] : t[i] - lo_(i), r_i = std::fabs(nd);
    if (s_i * rate < slack * r_i) {
      slack = s_i;
      rate = r_i;
      entering = c;
    }
  }
  return entering;
}

CDPR_WALK_STAGE bool PolytopeSolver::arrive(std::uint64_t set, const double* next, int entering, int& count,
                                            FeasiblePolytope& out) {
  const int r = walk_redundancy();
  const int seen = remember_vertex(set, count);
  if (seen >= 0) {  // the same active bounds: the same vertex, or bounds so close to parallel
    double d2 = 0.0;  // that two vertices share them (then left to the combinations)
    for (int a = 0; a < r; ++a) d2 += (out.vertices(a, seen) - next[a]) * (out.vertices(a, seen) - next[a]);
    return !(d2 > tol_ * tol_);
  }
  if (count >= capacity_ || 2 * static_cast<std::uint32_t>(count) >= slot_mask_ + 1) return false;
  for (int a = 0; a < r; ++a) out.vertices(a, count) = next[a];
  order_[count] = entering;
  walk_active_[count++] = set;
  return true;
}

CDPR_WALK_STAGE std::uint64_t PolytopeSolver::bounds_at(const double* ts) const {
  const int m = walk_cables();
  std::uint64_t set = 0;
  for (int i = 0; i < m; ++i) {
    const double d = ts[i];
    const bool at_min = std::fabs(lo_(i) - d) <= tol_, at_max = std::fabs(d - hi_(i)) <= tol_;
    if (lo_(i) - d > tol_ || d - hi_(i) > tol_ || (at_min && at_max)) return 0;
    set |= (std::uint64_t{at_min} << (2 * i)) | (std::uint64_t{at_max} << (2 * i + 1));
  }
  return set;
}

CDPR_WALK_STAGE std::uint64_t PolytopeSolver::active_bounds(const double* lam, double* ts) const {
  const int r = walk_redundancy(), m = walk_cables();
  for (int i = 0; i < m; ++i) ts[i] = lam[0] * column_[0][i];
  for (int a = 1; a < r; ++a)
    for (int i = 0; i < m; ++i) ts[i] += lam[a] * column_[a][i];
  return bounds_at(ts);
}

CDPR_WALK_STAGE void PolytopeSolver::forget_vertices() {
  if (++stamp_ == 0) {  // wrapped around: forget every stamp
    std::fill(seen_stamp_.begin(), seen_stamp_.end(), 0u);
    stamp_ = 1;
  }
}

CDPR_WALK_STAGE int PolytopeSolver::remember_vertex(std::uint64_t key, int index) {
  // Open addressing with linear probing. At most half the slots are ever filled (arrive()).
  for (auto h = static_cast<std::uint32_t>((key * kFibonacciMultiplier) >> kHashShift) & slot_mask_;;
       h = (h + 1) & slot_mask_) {
    if (seen_stamp_[h] != stamp_) {
      seen_stamp_[h] = stamp_;
      seen_key_[h] = key;
      seen_index_[h] = index;
      return -1;
    }
    if (seen_key_[h] == key) return seen_index_[h];
  }
}

CDPR_WALK_STAGE bool PolytopeSolver::label_vertices(const MatX& N, int count, FeasiblePolytope& out) {
  const int r = walk_redundancy();
  for (int v = 0; v < count; ++v) {
    const bool simple = __builtin_popcountll(walk_active_[v]) == r;  // r active bounds at a vertex: independent
    if (!defining_bounds(N, v, simple, out) || !resolve_vertex(N, v, out)) return false;
    degenerate_(v) = simple ? 0 : 1;
  }
  return true;
}

CDPR_WALK_STAGE bool PolytopeSolver::defining_bounds(const MatX& N, int v, bool simple, FeasiblePolytope& out) const {
  const int r = walk_redundancy();
  double q[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];  // the chosen rows, orthonormalised
  int k = 0;
  for (std::uint64_t set = walk_active_[v]; set && k < r; set &= set - 1) {
    const int c = __builtin_ctzll(set);
    if (!simple) {  // greedy Gram-Schmidt: row c less its components along the rows chosen so far
      double norm2 = 0.0, row2 = 0.0;
      for (int a = 0; a < r; ++a) {
        q[k][a] = N(c >> 1, a);
        row2 += q[k][a] * q[k][a];
      }
      for (int j = 0; j < k; ++j) {
        double dot = 0.0;
        for (int a = 0; a < r; ++a) dot += q[j][a] * q[k][a];
        for (int a = 0; a < r; ++a) q[k][a] -= dot * q[j][a];
      }
      for (int a = 0; a < r; ++a) norm2 += q[k][a] * q[k][a];
      if (!(norm2 > kRankRatio2 * row2 && row2 > 0.0)) continue;  // dependent on the rows chosen
      const double inverse = 1.0 / std::sqrt(norm2);
      for (int a = 0; a < r; ++a) q[k][a] *= inverse;
    }
    out.cables(k, v) = c >> 1;
    out.bounds(k, v) = c & 1;
    ++k;
  }
  return k == r;
}

CDPR_WALK_STAGE bool PolytopeSolver::resolve_vertex(const MatX& N, int v, FeasiblePolytope& out) const {
  const int r = walk_redundancy(), m = walk_cables();
  int chosen[kMaxPolytopeRedundancy];
  double A[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy], Ainv[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];
  double rhs[kMaxPolytopeRedundancy], solved[kMaxPolytopeRedundancy];
  for (int e = 0; e < r; ++e) {
    chosen[e] = out.cables(e, v);
    rhs[e] = out.bounds(e, v) ? hi_(chosen[e]) : lo_(chosen[e]);
    for (int a = 0; a < r; ++a) A[e][a] = N(chosen[e], a);
  }
  if (!invert_full_pivot(r, A, kRankRatio, Ainv)) return false;
  refined_solution(N, r, chosen, Ainv, rhs, kRefineAbove * tol_, solved);
  for (int i = 0; i < m; ++i) {
    double d = 0.0;
    for (int a = 0; a < r; ++a) d += N(i, a) * solved[a];
    if (lo_(i) - d > tol_ || d - hi_(i) > tol_) return false;
  }
  for (int a = 0; a < r; ++a) out.vertices(a, v) = solved[a];
  return true;
}

CDPR_WALK_STAGE void PolytopeSolver::order_like_enumeration(int count, FeasiblePolytope& out) {
  const int r = walk_redundancy();
  for (int v = 0; v < count; ++v) {
    // Sort key: the cables (8 bits each, in order), then the bound pattern (bit k: cable k at its max).
    std::uint64_t key = 0, mask = 0;
    for (int k = 0; k < r; ++k) key = (key << 8) | static_cast<std::uint64_t>(out.cables(k, v));
    for (int k = r - 1; k >= 0; --k) mask = (mask << 1) | static_cast<std::uint64_t>(out.bounds(k, v));
    rank_[v] = (key << kMaxPolytopeRedundancy) | mask;
    order_[v] = v;
  }
  std::sort(order_.begin(), order_.begin() + count, [&](int x, int y) { return rank_[x] < rank_[y]; });
  permute_vertices(count, out);
}

CDPR_WALK_STAGE void PolytopeSolver::permute_vertices(int count, FeasiblePolytope& out) {
  const int r = walk_redundancy();
  for (int v = 0; v < count; ++v) {  // position v takes vertex order_[v]: permuted cycle by cycle
    if (order_[v] < 0) continue;     // placed already, by an earlier cycle
    double keep_lam[kMaxPolytopeRedundancy];
    int keep_cable[kMaxPolytopeRedundancy], keep_bound[kMaxPolytopeRedundancy];
    const int keep_degenerate = degenerate_(v);
    const std::uint64_t keep_active = walk_active_[v];
    for (int a = 0; a < r; ++a) {
      keep_lam[a] = out.vertices(a, v);
      keep_cable[a] = out.cables(a, v);
      keep_bound[a] = out.bounds(a, v);
    }
    for (int at = v;;) {
      const int from = order_[at];
      order_[at] = -1;
      if (from == v) {  // the cycle closes: the first position's vertex goes to its last
        for (int a = 0; a < r; ++a) {
          out.vertices(a, at) = keep_lam[a];
          out.cables(a, at) = keep_cable[a];
          out.bounds(a, at) = keep_bound[a];
        }
        degenerate_(at) = keep_degenerate;
        walk_active_[at] = keep_active;
        break;
      }
      out.vertices.col(at) = out.vertices.col(from);
      out.cables.col(at) = out.cables.col(from);
      out.bounds.col(at) = out.bounds.col(from);
      degenerate_(at) = degenerate_(from);
      walk_active_[at] = walk_active_[from];
      at = from;
    }
  }
}

#undef CDPR_WALK_STAGE

int PolytopeSolver::affine_basis(const FeasiblePolytope& out, const int* idx, int n, int max_dim, Basis& q) {
  const int r = r_;
  const MatX& V = out.vertices;
  for (int j = 0; j < n; ++j)
    for (int a = 0; a < r; ++a) residual_(a, j) = V(a, idx[j]) - V(a, idx[0]);
  int dim = 0;
  while (dim < max_dim) {
    int best = -1;
    double best2 = tol_ * tol_;
    for (int j = 1; j < n; ++j) {
      double d2 = 0.0;
      for (int a = 0; a < r; ++a) d2 += residual_(a, j) * residual_(a, j);
      if (d2 > best2) {
        best2 = d2;
        best = j;
      }
    }
    if (best < 0) break;
    const double inv = 1.0 / std::sqrt(best2);
    for (int a = 0; a < r; ++a) q[dim][a] = residual_(a, best) * inv;
    // Remove the new direction from every residual (twice: "twice is enough" for orthogonality).
    for (int pass = 0; pass < 2; ++pass)
      for (int j = 1; j < n; ++j) {
        double h = 0.0;
        for (int a = 0; a < r; ++a) h += q[dim][a] * residual_(a, j);
        for (int a = 0; a < r; ++a) residual_(a, j) -= h * q[dim][a];
      }
    ++dim;
  }
  return dim;
}

namespace {

// The weight w_c in [1, 2) by which constraint c's offset is relaxed (times kTieBreak * scale)
// in the volume recursion: a hash of c (splitmix64), so that no integer combination of a few
// weights cancels. A symmetric robot's coincident hyperplanes differ by such combinations
// (weights in arithmetic progression, or multiples of an irrational, would cancel exactly).
double tie_weight(int c) {
  std::uint64_t z = static_cast<std::uint64_t>(c + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return 1.0 + static_cast<double>(z >> 11) * 0x1.0p-53;
}

}  // namespace

double PolytopeSolver::slack(int c, const double* lam) const {
  const double* u = unit_.data() + static_cast<std::size_t>(c) * (r_ + 1);
  double s = u[r_];
  for (int a = 0; a < r_; ++a) s -= u[a] * lam[a];
  return s;
}

int PolytopeSolver::set_up_constraints(const MatX& N, double relax, const FeasiblePolytope& out, int dimension,
                                       const double* o, const Basis& q) {
  const int r = r_, stride = r + 1;
  const double tau = kTieBreak * tol_;
  double* X = clip(0, 0);
  int* id = clip_id(0);
  int count = 0;
  for (int i = 0; i < m_; ++i) {
    double row2 = 0.0;
    for (int a = 0; a < r; ++a) row2 += N(i, a) * N(i, a);
    if (!(row2 > 0.0)) continue;  // t_i = t0_i whatever lam: no facet (within its limits: the set has a vertex)
    const double inverse = 1.0 / std::sqrt(row2);
    for (int bound = 0; bound < 2; ++bound) {
      const int c = 2 * i + bound;
      double* u = unit_.data() + static_cast<std::size_t>(c) * stride;
      const double sign = bound ? 1.0 : -1.0;
      for (int a = 0; a < r; ++a) u[a] = sign * N(i, a) * inverse;
      u[r] = (bound ? hi_(i) + relax : relax - lo_(i)) * inverse;
      // The vertices near its hyperplane (facets are looked for near them). A flat set
      // (dimension < r) lies in the hyperplanes of the bounds active on all its vertices: they
      // bound no face of it and are left out.
      std::uint64_t* near = near_.data() + static_cast<std::size_t>(c) * words_;
      for (int w = 0; w < words_; ++w) near[w] = 0;
      bool everywhere = dimension < r;
      for (int v = 0; v < out.count; ++v) {
        const double s = std::fabs(slack(c, out.vertices.col(v).data()));
        everywhere = everywhere && s <= tol_;
        if (s <= prune_tol_) near[v >> 6] |= std::uint64_t{1} << (v & 63);
      }
      if (everywhere) continue;
      // In the set's coordinates y (lam = o + q^T y): v + g . y <= 0, g of unit length.
      double* x = X + static_cast<std::size_t>(count) * stride;
      double g2 = 0.0;
      x[dimension] = -(u[r] + tau * tie_weight(c));
      for (int a = 0; a < r; ++a) x[dimension] += u[a] * o[a];
      for (int d = 0; d < dimension; ++d) {
        x[d] = 0.0;
        for (int a = 0; a < r; ++a) x[d] += q[d][a] * u[a];
        g2 += x[d] * x[d];
      }
      normalise(x, dimension, g2);
      // The relaxation in the set's own coordinates (finish() removes its first-order effect).
      shift_[count] = g2 > 0.0 ? tau * tie_weight(c) / std::sqrt(g2) : 0.0;
      id[count++] = c;
    }
  }
  return count;
}

void PolytopeSolver::normalise(double* x, int k, double g2) {
  if (!(g2 > 0.0)) return;
  const double inverse = 1.0 / std::sqrt(g2);
  for (int d = 0; d <= k; ++d) x[d] *= inverse;
}

int PolytopeSolver::orthogonal_complement(const double* g, int k, Basis& p) {
  // Pivoted Gram-Schmidt of the coordinate axes less their component along the unit g: the k - 1
  // largest residuals (the axis left out is the one most aligned with g).
  double y[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];
  for (int d = 0; d < k; ++d)
    for (int e = 0; e < k; ++e) y[d][e] = (d == e ? 1.0 : 0.0) - g[d] * g[e];
  bool used[kMaxPolytopeRedundancy] = {false, false, false, false};
  int found = 0;
  for (; found < k - 1; ++found) {
    int best = -1;
    double best2 = kComplementResidual2;
    for (int d = 0; d < k; ++d) {
      if (used[d]) continue;
      double n2 = 0.0;
      for (int e = 0; e < k; ++e) n2 += y[d][e] * y[d][e];
      if (n2 > best2) {
        best2 = n2;
        best = d;
      }
    }
    if (best < 0) break;
    used[best] = true;
    const double inverse = 1.0 / std::sqrt(best2);
    for (int e = 0; e < k; ++e) p[found][e] = y[best][e] * inverse;
    for (int d = 0; d < k; ++d) {  // the others less their p[found] component
      if (used[d]) continue;
      double c = 0.0;
      for (int e = 0; e < k; ++e) c += p[found][e] * y[d][e];
      for (int e = 0; e < k; ++e) y[d][e] -= c * p[found][e];
    }
  }
  return found;
}

double PolytopeSolver::face_moments(const FeasiblePolytope& out, int level, int k, int clips, const double* o,
                                    const Basis& q, double* c) {
  if (k == 2) return polygon_moments(level, clips, o, q, c);
  const int r = r_, stride = r + 1;
  const MatX& V = out.vertices;
  const double* X = clip(level, 0);
  const int* id = clip_id(level);
  const std::uint64_t* face = vertex_set(level);
  std::uint64_t* facet = vertex_set(level + 1);
  double volume = 0.0, moment[kMaxPolytopeRedundancy] = {0.0, 0.0, 0.0, 0.0};
  for (int j = 0; j < clips; ++j) {
    const double* xj = X + static_cast<std::size_t>(j) * stride;  // v_j + g_j . y <= 0, |g_j| = 1
    double g2 = 0.0;
    for (int d = 0; d < k; ++d) g2 += xj[d] * xj[d];
    if (!(g2 > kUnitGradient2)) continue;  // parallel to the face (not normalised): bounds no facet of it
    // The facet's vertices (the face's near the unrelaxed hyperplane): none, no facet. Their
    // mean, projected on the hyperplane, is its apex. (A facet with fewer than k of them may still
    // be the tie-break's sliver at a degenerate vertex, which the sum needs to stay closed.)
    const std::uint64_t* near = near_.data() + static_cast<std::size_t>(id[j]) * words_;
    int nf = 0;
    double mean[kMaxPolytopeRedundancy] = {0.0, 0.0, 0.0, 0.0};
    for (int w = 0; w < words_; ++w) {
      facet[w] = face[w] & near[w];
      for (std::uint64_t bits = facet[w]; bits != 0; bits &= bits - 1) {
        const int v = 64 * w + __builtin_ctzll(bits);
        for (int a = 0; a < r; ++a) mean[a] += V(a, v);
        ++nf;
      }
    }
    if (nf == 0) continue;
    double y[kMaxPolytopeRedundancy], above = xj[k];
    for (int d = 0; d < k; ++d) {
      y[d] = 0.0;
      for (int a = 0; a < r; ++a) y[d] += q[d][a] * (mean[a] / nf - o[a]);
      above += xj[d] * y[d];
    }
    for (int d = 0; d < k; ++d) y[d] -= xj[d] * above / g2;
    double apex[kMaxPolytopeRedundancy];
    for (int a = 0; a < r; ++a) {
      apex[a] = o[a];
      for (int d = 0; d < k; ++d) apex[a] += y[d] * q[d][a];
    }
    Basis p, qf;
    if (orthogonal_complement(xj, k, p) != k - 1) continue;
    for (int f = 0; f < k - 1; ++f)
      for (int a = 0; a < r; ++a) {
        qf[f][a] = 0.0;
        for (int d = 0; d < k; ++d) qf[f][a] += p[f][d] * q[d][a];
      }
    // The facet's half-spaces in its coordinates z (y = y0 + p^T z): those near one of its
    // vertices (the others hold all of them, with room to spare, and so the whole facet).
    double* child = clip(level + 1, 0);
    int* child_id = clip_id(level + 1);
    int nc = 0;
    for (int l = 0; l < clips; ++l) {
      if (l == j || !meets(id[l], facet)) continue;
      double w[kMaxPolytopeRedundancy + 1];
      facet_half_space(X + static_cast<std::size_t>(l) * stride, xj, k, w);
      double* x = child + static_cast<std::size_t>(nc) * stride;
      double h2 = 0.0;
      x[k - 1] = w[k];
      for (int d = 0; d < k; ++d) x[k - 1] += w[d] * y[d];
      for (int f = 0; f < k - 1; ++f) {
        x[f] = 0.0;
        for (int d = 0; d < k; ++d) x[f] += p[f][d] * w[d];
        h2 += x[f] * x[f];
      }
      normalise(x, k - 1, h2);
      child_id[nc++] = id[l];
    }
    double cf[kMaxPolytopeRedundancy];
    const double vf = face_moments(out, level + 1, k - 1, nc, apex, qf, cf);
    // The pyramid over the facet with apex o: height h = -v_j (the apex's distance to the
    // hyperplane), volume h vf / k, centroid o + k / (k + 1) (cf - o).
    const double pv = -xj[k] / std::sqrt(g2) * vf / k;
    volume += pv;
    for (int a = 0; a < r; ++a) moment[a] += pv * (o[a] + k / (k + 1.0) * (cf[a] - o[a]));
    // The set itself, not the tie-break's relaxation of it: less the slab of width shift over each
    // facet (the first-order change of the volume and of its moment).
    if (level == 0) {
      volume -= shift_[j] * vf;
      for (int a = 0; a < r; ++a) moment[a] -= shift_[j] * vf * cf[a];
    }
  }
  for (int a = 0; a < r; ++a) c[a] = volume > 0.0 ? moment[a] / volume : o[a];
  return std::max(volume, 0.0);
}

void PolytopeSolver::facet_half_space(const double* xl, const double* xj, int k, double* w) {
  // Half-space l on facet j: l itself, or, where its gradient is near j's, l less j (equal on
  // the hyperplane). The two facets then cut each other along one computed hyperplane, each
  // one's part the other's complement, where a nearly parallel pair would otherwise split the
  // face by round-off (and l - j keeps the small difference that l alone would lose).
  double near2 = 0.0;
  for (int d = 0; d <= k; ++d) w[d] = xl[d] - xj[d];
  for (int d = 0; d < k; ++d) near2 += w[d] * w[d];
  if (!(near2 < kNearGradient * kNearGradient))
    for (int d = 0; d <= k; ++d) w[d] = xl[d];
}

bool PolytopeSolver::meets(int c, const std::uint64_t* set) const {
  const std::uint64_t* near = near_.data() + static_cast<std::size_t>(c) * words_;
  for (int w = 0; w < words_; ++w)
    if (near[w] & set[w]) return true;
  return false;
}

double PolytopeSolver::polygon_moments(int level, int clips, const double* o, const Basis& q, double* c) {
  // As face_moments with k = 2, in the face's coordinates y: each edge the line through the foot
  // of the apex's perpendicular, y0 = -v_j g_j, along e = g_j turned a quarter, cut by the other
  // half-spaces; only those near one of the face's vertices can cut it.
  const int r = r_, stride = r + 1;
  const double* X = clip(level, 0);
  const int* id = clip_id(level);
  const std::uint64_t* face = vertex_set(level);
  int* near = relevant_.data();
  int nr = 0;
  for (int l = 0; l < clips; ++l)
    if (meets(id[l], face)) near[nr++] = l;
  double area = 0.0, moment[2] = {0.0, 0.0};
  for (int a = 0; a < nr; ++a) {
    const int j = near[a];
    const double* xj = X + static_cast<std::size_t>(j) * stride;
    const double g2 = xj[0] * xj[0] + xj[1] * xj[1];
    if (!(g2 > kUnitGradient2)) continue;  // parallel to the face (not normalised): bounds no edge of it
    const double y0 = -xj[0] * xj[2] / g2, y1 = -xj[1] * xj[2] / g2, e0 = -xj[1], e1 = xj[0];
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    for (int b = 0; b < nr; ++b) {
      if (b == a) continue;
      double w[kMaxPolytopeRedundancy + 1];
      facet_half_space(X + static_cast<std::size_t>(near[b]) * stride, xj, 2, w);
      const double g = w[0] * e0 + w[1] * e1, v = w[2] + w[0] * y0 + w[1] * y1;
      if (g > 0.0) {
        hi = std::min(hi, -v / g);
      } else if (g < 0.0) {
        lo = std::max(lo, -v / g);
      } else if (v > 0.0) {
        hi = lo;  // parallel and violated: empty
      }
    }
    if (!(hi > lo) || !std::isfinite(hi - lo)) continue;
    const double length = (hi - lo) * std::sqrt(g2), mid = 0.5 * (lo + hi);
    const double cx = y0 + mid * e0, cy = y1 + mid * e1;  // the edge's midpoint
    // The triangle over the edge with apex o (y = 0): area h length / 2, centroid 2/3 of the
    // midpoint; at level 0 less the tie-break's strip (face_moments).
    const double triangle = -xj[2] / std::sqrt(g2) * length / 2.0, strip = level == 0 ? shift_[j] * length : 0.0;
    area += triangle - strip;
    moment[0] += (2.0 / 3.0 * triangle - strip) * cx;
    moment[1] += (2.0 / 3.0 * triangle - strip) * cy;
  }
  for (int d = 0; d < r; ++d) c[d] = o[d];
  if (area > 0.0)
    for (int d = 0; d < r; ++d) c[d] += (moment[0] * q[0][d] + moment[1] * q[1][d]) / area;
  return std::max(area, 0.0);
}

double PolytopeSolver::extent(const FeasiblePolytope& out, const double* o) const {
  double e2 = 0.0;
  for (int v = 0; v < out.count; ++v) {
    double d2 = 0.0;
    for (int a = 0; a < r_; ++a) d2 += (out.vertices(a, v) - o[a]) * (out.vertices(a, v) - o[a]);
    e2 = std::max(e2, d2);
  }
  return std::sqrt(e2);
}

double PolytopeSolver::extremes(const FeasiblePolytope& out, const double* o, const Basis& q, int dimension,
                                double* c) const {
  const int r = r_;
  for (int a = 0; a < r; ++a) c[a] = o[a];
  if (dimension == 0) return 1.0;
  // The extreme vertices along q[0]: a segment's ends, whose midpoint is its centroid.
  double lo = 0.0, hi = 0.0;
  int jlo = 0, jhi = 0;
  for (int v = 0; v < out.count; ++v) {
    double s = 0.0;
    for (int a = 0; a < r; ++a) s += q[0][a] * (out.vertices(a, v) - o[a]);
    if (s < lo) {
      lo = s;
      jlo = v;
    }
    if (s > hi) {
      hi = s;
      jhi = v;
    }
  }
  if (dimension == 1)
    for (int a = 0; a < r; ++a) c[a] = 0.5 * (out.vertices(a, jlo) + out.vertices(a, jhi));
  return dimension == 1 ? hi - lo : 0.0;
}

void PolytopeSolver::finish(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max, double relax,
                            bool clamp, FeasiblePolytope& out) {
  const int r = r_, count = out.count;
  out.dimension = -1;
  out.volume = 0.0;
  out.centroid.setZero();
  if (count > 0) {
    int* all = order_.data();
    double o[kMaxPolytopeRedundancy] = {0.0, 0.0, 0.0, 0.0};
    for (int v = 0; v < count; ++v) {
      all[v] = v;
      for (int a = 0; a < r; ++a) o[a] += out.vertices(a, v) / count;
    }
    Basis q;
    out.dimension = affine_basis(out, all, count, r, q);
    double c[kMaxPolytopeRedundancy];
    if (out.dimension <= 1 || extent(out, o) <= kTinySet * tol_) {
      // A point, a segment (its ends), or a set within kTinySet tolerances of a point, too small
      // for its half-spaces to say more than its vertices: their extremes or their mean.
      out.volume = extremes(out, o, q, out.dimension, c);
    } else {
      // Facets are looked for near the vertices (kPruneDistance).
      prune_tol_ = kPruneDistance * scale_;
      words_ = (count + 63) / 64;
      std::uint64_t* every = vertex_set(0);
      for (int w = 0; w < words_; ++w) every[w] = 0;
      for (int v = 0; v < count; ++v) every[v >> 6] |= std::uint64_t{1} << (v & 63);
      const int clips = set_up_constraints(N, relax, out, out.dimension, o, q);
      out.volume = face_moments(out, 0, out.dimension, clips, o, q, c);
    }
    for (int a = 0; a < r; ++a) out.centroid(a) = c[a];
  }
  for (int v = 0; v < count; ++v) {
    out.tensions.col(v) = t0;
    out.tensions.col(v).noalias() += N * out.vertices.col(v);
    out.tensions.col(v) = out.tensions.col(v).cwiseMax(t_min).cwiseMin(t_max);
  }
  out.centroid_tensions = t0;
  out.centroid_tensions.noalias() += N * out.centroid;
  if (clamp) out.centroid_tensions = out.centroid_tensions.cwiseMax(t_min).cwiseMin(t_max);
}

Status PolytopeSolver::compute(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max,
                               FeasiblePolytope& out) {
  out.count = 0;
  out.dimension = -1;
  out.volume = 0.0;
  out.walked = false;
  const int m = m_, r = r_;
  out.message = "invalid input: the polytope solver needs 1 <= r <= 4 and at most 100000 vertex candidates";
  if (!valid()) return Status::InvalidInput;
  out.message = "invalid input: t0, N, the limits or the result do not have the solver's sizes";
  if (out.r != r || out.capacity() != capacity_ || out.vertices.rows() != r || out.tensions.rows() != m ||
      out.centroid.size() != r || out.centroid_tensions.size() != m || t0.size() != m || N.rows() != m ||
      N.cols() != r || t_min.size() != m || t_max.size() != m)
    return Status::InvalidInput;
  out.centroid.setZero();
  out.centroid_tensions.setZero();
  if ((out.message = input_error(t0, N, t_min, t_max, tolerance)) != nullptr) return Status::InvalidInput;
  const double scale = tension_scale(t_min, t_max);
  scale_ = scale;
  tol_ = tolerance * scale;
  for (int i = 0; i < m; ++i) {
    lo_(i) = t_min(i) - t0(i);
    hi_(i) = t_max(i) - t0(i);
  }
  // Walking the edges from a first vertex finds a simple polytope's vertices at a fraction of the
  // cost of trying every combination; a degenerate set (more than r bounds at a vertex) is left
  // to the combinations.
  out.count = walk_edges ? walk(N, out) : -1;
  out.walked = out.count > 0;
  if (out.count < 0) out.count = enumerate(N, 0.0, false, out);
  if (out.count > 0) {
    finish(t0, N, t_min, t_max, 0.0, true, out);
    out.message = kNoMessage;
    return Status::Ok;
  }
  // Empty: the least uniform relaxation v* (bisection with a fine tolerance: the answer is only
  // as good as the emptiness test), then the centroid of the set relaxed by v*. The tolerance
  // follows the tensions' magnitude there, which the violation at lam = 0 bounds: a set far out of
  // reach (tensions of 1e6 N for limits of 500 N) is tested at its own round-off.
  const double v_hi = violation_at_zero(lo_, hi_, m);
  const double tol_saved = tol_, fine = least_violation_resolution(scale, v_hi);
  tol_ = fine;
  const double v = least_violation(v_hi, fine, [&](double relax) { return enumerate(N, relax, true, out) > 0; });
  out.count = enumerate(N, v, false, out);
  const bool ok = v <= tol_saved;  // the verdict (file comment)
  finish(t0, N, t_min, t_max, v, ok, out);
  tol_ = tol_saved;
  if (ok) {
    out.message = kNoMessage;
    return Status::Ok;
  }
  out.count = 0;
  out.dimension = -1;
  out.volume = 0.0;
  out.message = kLeastViolatingLamMessage;
  return Status::Infeasible;
}

}  // namespace cdpr
