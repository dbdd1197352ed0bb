#include "cdpr/tension/feasible/polytope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/tension/tension_limits.hpp"

namespace cdpr {

namespace {

// |N^T N - I| <= 1e-6 entrywise, without temporaries.
bool orthonormal_columns(const MatX& N) {
  for (Eigen::Index a = 0; a < N.cols(); ++a)
    for (Eigen::Index b = a; b < N.cols(); ++b) {
      double g = 0.0;
      for (Eigen::Index i = 0; i < N.rows(); ++i) g += N(i, a) * N(i, b);
      if (std::fabs(g - (a == b ? 1.0 : 0.0)) > 1e-6) return false;
    }
  return true;
}

// What is wrong with inputs of the right sizes, or nullptr.
const char* input_error(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max, double tolerance) {
  if (!t0.allFinite() || !N.allFinite()) return "invalid input: t0 or N has a non-finite entry";
  if (!t_min.allFinite() || !t_max.allFinite()) return "invalid input: a tension limit is not finite";
  if (!(t_min.array() <= t_max.array()).all()) return "invalid input: t_min > t_max for a cable";
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) return "invalid input: tolerance must be finite and >= 0";
  if (!orthonormal_columns(N)) return "invalid input: N's columns are not orthonormal (|N^T N - I| > 1e-6)";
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

// The unit direction d orthogonal to the r - 1 rows u, v, w (r <= 4; the first r - 1 of them are
// used) of length r: the generalised cross product, d_a = (-1)^a det(the rows without column a),
// normalised. False when the rows are dependent (|d| <= 1e-9 times the product of their norms,
// which bounds |d|).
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
  if (!(length2 > 1e-18 * bound2) || !(bound2 > 0.0)) return false;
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
    // resolution).
    const double fine = 1e-13 * scale;
    const double v = least_violation(violation_at_zero(lo_, hi_, m), fine, [&](double relax) {
      return interval(relax, fine, l, h, cl, ch) && l <= h + fine;
    });
    double lam = 0.0;
    if (interval(v, fine, l, h, cl, ch)) lam = 0.5 * (l + h);
    out.midpoint = lam;
    out.midpoint_tensions = t0 + lam * N.col(0);
    out.message = "infeasible: no lam keeps every tension within its limits; least-violating tensions returned";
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

namespace {
constexpr int kMasksPerLevel = 3;  // bounds active on every vertex of the face, on some, scratch
}  // namespace

PolytopeSolver::PolytopeSolver(int m, int r)
    : m_(std::max(m, 0)),
      r_(r),
      capacity_(polytope_capacity(m, r)),
      lo_(m_),
      hi_(m_),
      degenerate_(Eigen::VectorXi::Zero(capacity_)) {
  if (capacity_ == 0) return;
  // The facet recursion needs the active sets from r = 3 on (a polygon is ordered by angle).
  words_ = r >= 3 ? (2 * m_ + 63) / 64 : 0;
  active_.assign(static_cast<std::size_t>(capacity_) * words_, 0);
  masks_.assign(static_cast<std::size_t>(r + 2) * kMasksPerLevel * words_, 0);
  face_.assign(static_cast<std::size_t>(r + 2) * capacity_, 0);
  residual_ = MatX::Zero(r, capacity_);
  plane_.assign(3 * static_cast<std::size_t>(capacity_), 0.0);
  g_.assign(static_cast<std::size_t>(m_) * r, 0.0);
  order_.assign(capacity_, 0);
  rank_.assign(capacity_, 0);
  int slots = 64;
  while (slots < 2 * capacity_ && slots < (1 << 16)) slots *= 2;
  seen_key_.assign(slots, 0);
  seen_index_.assign(slots, 0);
  walk_active_.assign(capacity_, 0);
  seen_stamp_.assign(slots, 0);
}

int PolytopeSolver::enumerate(const MatX& N, double relax, bool stop_at_first, FeasiblePolytope& out) {
  const int r = r_, m = m_;
  int idx[kMaxPolytopeRedundancy];
  for (int k = 0; k < r; ++k) idx[k] = k;
  double M[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy], Minv[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];
  double* G = g_.data();  // m x r, column-major: N M^-1, so t_i - t0_i = G_i rhs at the candidate
  int count = 0;
  for (;;) {
    for (int k = 0; k < r; ++k)
      for (int j = 0; j < r; ++j) M[k][j] = N(idx[k], j);
    if (invert_full_pivot(r, M, 1e-9, Minv)) {
      // One inverse per combination, then 2^r candidates of r x r and m x r products each (the
      // rows of the combination's cables reproduce their bounds).
      for (int j = 0; j < r; ++j)
        for (int i = 0; i < m; ++i) {
          double g = 0.0;
          for (int k = 0; k < r; ++k) g += N(i, k) * Minv[k][j];
          G[i + j * m] = g;
        }
      for (int mask = 0; mask < (1 << r); ++mask) {
        double rhs[kMaxPolytopeRedundancy];
        for (int k = 0; k < r; ++k) rhs[k] = (mask >> k) & 1 ? hi_(idx[k]) + relax : lo_(idx[k]) - relax;
        bool feasible = true;
        int active = 0;
        for (int i = 0; i < m && feasible; ++i) {
          double d = 0.0;  // t_i - t0_i
          for (int j = 0; j < r; ++j) d += G[i + j * m] * rhs[j];
          const double s_min = lo_(i) - relax - d, s_max = d - hi_(i) - relax;
          feasible = s_min <= tol_ && s_max <= tol_;
          active += (std::fabs(s_min) <= tol_) + (std::fabs(s_max) <= tol_);
        }
        if (!feasible) continue;
        double lam[kMaxPolytopeRedundancy];
        for (int a = 0; a < r; ++a) {
          lam[a] = 0.0;
          for (int k = 0; k < r; ++k) lam[a] += Minv[a][k] * rhs[k];
        }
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

int PolytopeSolver::walk(const MatX& N, FeasiblePolytope& out) {
  const int r = r_, m = m_;
  if (r < 3 || m > 32) return -1;  // active bounds as a 64-bit set: bit 2 i + bound
  if (enumerate(N, 0.0, true, out) == 0) return 0;  // a first vertex, by combinations
  const auto slots = static_cast<std::uint32_t>(seen_key_.size());
  if (++stamp_ == 0) {  // wrapped around: forget every stamp
    std::fill(seen_stamp_.begin(), seen_stamp_.end(), 0u);
    stamp_ = 1;
  }
  // The vertex already stored under key, or -1 after storing `index` under it.
  auto insert = [&](std::uint64_t key, int index) {
    for (auto h = static_cast<std::uint32_t>((key * 0x9E3779B97F4A7C15ull) >> 40) & (slots - 1);;
         h = (h + 1) & (slots - 1)) {
      if (seen_stamp_[h] != stamp_) {
        seen_stamp_[h] = stamp_;
        seen_key_[h] = key;
        seen_index_[h] = index;
        return -1;
      }
      if (seen_key_[h] == key) return seen_index_[h];
    }
  };
  // A row of N below the enumeration's pivot threshold (1e-9 of the largest row): a bound of that
  // cable hardly moves with lam, and the walk leaves such sets to the combinations.
  double row_max2 = 0.0;
  for (int i = 0; i < m; ++i) {
    double row2 = 0.0;
    for (int a = 0; a < r; ++a) row2 += N(i, a) * N(i, a);
    row_max2 = std::max(row_max2, row2);
  }
  // Whether the rows of N of r cables are independent by the enumeration's rule.
  auto independent_rows = [&](const int* cables) {
    double A[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];
    for (int k = 0; k < r; ++k)
      for (int a = 0; a < r; ++a) A[k][a] = N(cables[k], a);
    return invert_full_pivot(r, A, 1e-9, nullptr);
  };
  double* t = g_.data();          // m: t_i - t0_i = N_i lam at the vertex being left
  double* t_next = t + m;          // m: the same at a neighbour
  double* rates = t_next + m;      // m: N_i d along an edge (g_ holds m r >= 3 m entries for r >= 3)
  // The bounds active at tensions - t0 = ts (within the tolerance); 0 when they are outside the
  // limits or a cable has both bounds active (a flat set: left to the combinations).
  auto bounds_at = [&](const double* ts) {
    std::uint64_t set = 0;
    for (int i = 0; i < m; ++i) {
      const double d = ts[i];
      const bool at_min = std::fabs(lo_(i) - d) <= tol_, at_max = std::fabs(d - hi_(i)) <= tol_;
      if (lo_(i) - d > tol_ || d - hi_(i) > tol_ || (at_min && at_max)) return std::uint64_t{0};
      set |= (std::uint64_t{at_min} << (2 * i)) | (std::uint64_t{at_max} << (2 * i + 1));
    }
    return set;
  };
  const double* column[kMaxPolytopeRedundancy];  // N's columns (column-major: contiguous)
  for (int a = 0; a < r; ++a) column[a] = N.data() + static_cast<std::size_t>(a) * m;
  auto active_bounds = [&](const double* lam, double* ts) {
    for (int i = 0; i < m; ++i) ts[i] = lam[0] * column[0][i];
    for (int a = 1; a < r; ++a)
      for (int i = 0; i < m; ++i) ts[i] += lam[a] * column[a][i];
    return bounds_at(ts);
  };
  double lam[kMaxPolytopeRedundancy];
  for (int a = 0; a < r; ++a) lam[a] = out.vertices(a, 0);
  if ((walk_active_[0] = active_bounds(lam, t)) == 0) return -1;
  insert(walk_active_[0], 0);
  // The bound each vertex was reached by (-1: the first vertex). Only that edge is skipped: every
  // other one is walked, also where it leads to a vertex already found, since such an arrival
  // is the check that two vertices do not share their active bounds (see `seen` below).
  int* arrived = order_.data();
  arrived[0] = -1;
  int count = 1;
  constexpr int kMaxActive = kMaxPolytopeRedundancy + 4;  // more active bounds: left to the combinations
  for (int v = 0; v < count; ++v) {
    for (int a = 0; a < r; ++a) lam[a] = out.vertices(a, v);
    active_bounds(lam, t);
    // The active bounds' outward normals a_j (N_i at a maximum, -N_i at a minimum).
    int code[kMaxActive], ns = 0;
    double normal[kMaxActive][kMaxPolytopeRedundancy];
    for (std::uint64_t set = walk_active_[v]; set; set &= set - 1) {
      if (ns == r + 4) return -1;
      code[ns] = __builtin_ctzll(set);
      double row2 = 0.0;
      for (int a = 0; a < r; ++a) {
        normal[ns][a] = (code[ns] & 1 ? 1.0 : -1.0) * N(code[ns] >> 1, a);
        row2 += normal[ns][a] * normal[ns][a];
      }
      if (!(row2 > 1e-18 * row_max2)) return -1;  // a near-zero row (see row_max2)
      ++ns;
    }
    if (ns < r) return -1;  // fewer than r active bounds: not a vertex (a zero tolerance's round-off)
    // Each edge keeps r - 1 of the active bounds (a subset of rank r - 1) and every other active
    // bound; at a degenerate vertex several subsets give one edge, walked once (edges_seen).
    std::uint32_t edges_seen[64];
    int edges = 0;
    int pick[kMaxPolytopeRedundancy];
    for (int k = 0; k < r - 1; ++k) pick[k] = k;
    for (;;) {
      // The direction d orthogonal to the picked normals: their generalised cross product.
      double d[kMaxPolytopeRedundancy];
      const bool independent = null_direction(r, normal[pick[0]], normal[pick[r > 2 ? 1 : 0]],
                                              normal[pick[r > 3 ? 2 : 0]], d);
      // The sign that keeps every active bound (a_j d <= 0) and leaves at least one; the bounds
      // it keeps name the edge.
      int sign = 0;
      std::uint32_t kept = 0;
      if (independent) {
        bool plus = true, minus = true, moves = false;
        for (int j = 0; j < ns; ++j) {
          double ad = 0.0;
          for (int a = 0; a < r; ++a) ad += normal[j][a] * d[a];
          plus = plus && ad <= 1e-12;
          minus = minus && ad >= -1e-12;
          moves = moves || std::fabs(ad) > 1e-12;
          kept |= std::uint32_t{std::fabs(ad) <= 1e-12} << j;
        }
        sign = !moves ? 0 : plus ? 1 : minus ? -1 : 0;
      }
      for (int e = 0; e < edges && sign != 0; ++e) sign = edges_seen[e] == kept ? 0 : sign;
      // At a simple vertex the edge back along the bound it was reached by leads where it came from.
      if (sign != 0 && ns == r && arrived[v] >= 0) {
        int missing = r * (r - 1) / 2;
        for (int k = 0; k < r - 1; ++k) missing -= pick[k];
        sign = code[missing] == arrived[v] ? 0 : sign;
      }
      if (sign != 0) {
        edges_seen[edges++] = kept;
        // The ratio test: the first inactive bound met along the edge, the smallest slack / rate
        // (compared as slack_i rate_best < slack_best rate_i: one division in all).
        double slack = 1.0, rate = 0.0;  // the best so far: none (an infinite step)
        int entering = -1;
        for (int i = 0; i < m; ++i) rates[i] = sign * d[0] * column[0][i];  // N d, column by column
        for (int a = 1; a < r; ++a)
          for (int i = 0; i < m; ++i) rates[i] += sign * d[a] * column[a][i];
        for (int i = 0; i < m; ++i) {
          const double nd = rates[i];
          const int c = 2 * i + (nd > 0.0 ? 1 : 0);
          if (std::fabs(nd) <= 1e-12 || (walk_active_[v] >> c & 1)) continue;
          const double s_i = nd > 0.0 ? hi_(i) - t[i] : t[i] - lo_(i), r_i = std::fabs(nd);
          if (s_i * rate < slack * r_i) {
            slack = s_i;
            rate = r_i;
            entering = c;
          }
        }
        if (!(rate > 0.0)) return -1;  // unbounded: not a set of tensions within limits
        const double step = slack / rate;
        double next[kMaxPolytopeRedundancy];
        for (int a = 0; a < r; ++a) next[a] = lam[a] + step * sign * d[a];
        for (int i = 0; i < m; ++i) t_next[i] = t[i] + step * rates[i];
        const std::uint64_t set = bounds_at(t_next);
        if (set == 0) return -1;  // round-off left the set, or a flat set
        const int seen = insert(set, count);
        if (seen >= 0) {  // the same active bounds: the same vertex, or bounds so close to parallel
          double d2 = 0.0;  // that two vertices share them (then left to the combinations)
          for (int a = 0; a < r; ++a) d2 += (out.vertices(a, seen) - next[a]) * (out.vertices(a, seen) - next[a]);
          if (d2 > tol_ * tol_) return -1;
        } else {
          if (count >= capacity_ || 2 * static_cast<std::uint32_t>(count) >= slots) return -1;
          for (int a = 0; a < r; ++a) out.vertices(a, count) = next[a];
          arrived[count] = entering;
          walk_active_[count++] = set;
        }
      }
      // Next subset of r - 1 active bounds.
      int k = r - 2;
      while (k >= 0 && pick[k] == ns - (r - 1) + k) --k;
      if (k < 0) break;
      ++pick[k];
      for (int j = k + 1; j < r - 1; ++j) pick[j] = pick[j - 1] + 1;
    }
  }
  // Each vertex's cables and bounds: the first independent r of its active bounds (by cable,
  // greedily: the first combination the enumeration would have found it by).
  for (int v = 0; v < count; ++v) {
    double q[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];
    int k = 0;
    const bool simple = __builtin_popcountll(walk_active_[v]) == r;  // r active bounds at a vertex: independent
    for (std::uint64_t set = walk_active_[v]; set && k < r; set &= set - 1) {
      if (simple) {
        const int c = __builtin_ctzll(set);
        out.cables(k, v) = c >> 1;
        out.bounds(k, v) = c & 1;
        ++k;
        continue;
      }
      const int c = __builtin_ctzll(set);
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
      if (!(norm2 > 1e-18 * row2 && row2 > 0.0)) continue;
      const double inverse = 1.0 / std::sqrt(norm2);
      for (int a = 0; a < r; ++a) q[k][a] *= inverse;
      out.cables(k, v) = c >> 1;
      out.bounds(k, v) = c & 1;
      ++k;
    }
    int chosen[kMaxPolytopeRedundancy];
    for (int a = 0; a < k; ++a) chosen[a] = out.cables(a, v);
    if (k < r || !independent_rows(chosen)) return -1;  // not a vertex by the enumeration's rule
    degenerate_(v) = simple ? 0 : 1;
  }
  // The enumeration's order (cable combinations in lexicographic order, then bound patterns in
  // binary order), so that both paths give the same result.
  for (int v = 0; v < count; ++v) {
    std::uint64_t key = 0, mask = 0;
    for (int k = 0; k < r; ++k) key = (key << 8) | static_cast<std::uint64_t>(out.cables(k, v));
    for (int k = r - 1; k >= 0; --k) mask = (mask << 1) | static_cast<std::uint64_t>(out.bounds(k, v));
    rank_[v] = (key << kMaxPolytopeRedundancy) | mask;
    order_[v] = v;
  }
  std::sort(order_.begin(), order_.begin() + count, [&](int x, int y) { return rank_[x] < rank_[y]; });
  for (int v = 0; v < count; ++v) {  // position v takes vertex order_[v]: permuted cycle by cycle
    if (order_[v] < 0) continue;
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
      if (from == v) {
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
  return count;
}

void PolytopeSolver::mark_active(const MatX& N, double relax, const FeasiblePolytope& out) {
  const int r = r_;
  for (int v = 0; v < out.count; ++v) {
    std::uint64_t* a = active_.data() + static_cast<std::size_t>(v) * words_;
    for (int w = 0; w < words_; ++w) a[w] = 0;
    for (int i = 0; i < m_; ++i) {
      double d = 0.0;  // t_i - t0_i
      for (int j = 0; j < r; ++j) d += N(i, j) * out.vertices(j, v);
      if (std::fabs(lo_(i) - relax - d) <= tol_) a[(2 * i) >> 6] |= std::uint64_t{1} << ((2 * i) & 63);
      if (std::fabs(d - hi_(i) - relax) <= tol_) a[(2 * i + 1) >> 6] |= std::uint64_t{1} << ((2 * i + 1) & 63);
    }
  }
}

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

// A key that increases with the angle of (dx, dy) over [-pi / 2, 3 pi / 2) (no trigonometry):
// dy / (|dx| + |dy|) on the right half-plane, 2 minus it on the left.
double pseudo_angle(double dx, double dy) {
  const double p = dy / (std::fabs(dx) + std::fabs(dy));
  return dx >= 0.0 ? p : 2.0 - p;
}

}  // namespace

double PolytopeSolver::polygon_moments(const FeasiblePolytope& out, const int* face, int n, const double* o,
                                       const Basis& q, double* c) {
  // In the face's plane (coordinates along q[0], q[1] about the apex o): the vertices in angular
  // order, then the shoelace formula over every edge (conventions.md's area centroid).
  const int r = r_;
  const MatX& V = out.vertices;
  double* x = plane_.data();
  double* y = x + capacity_;
  double* key = y + capacity_;
  int* order = order_.data();
  for (int j = 0; j < n; ++j) {
    double u = 0.0, w = 0.0;
    for (int a = 0; a < r; ++a) {
      const double e = V(a, face[j]) - o[a];
      u += q[0][a] * e;
      w += q[1][a] * e;
    }
    x[j] = u;
    y[j] = w;
    key[j] = u == 0.0 && w == 0.0 ? -2.0 : pseudo_angle(u, w);
    // Insertion sort by the key (a face has few vertices).
    int i = j;
    while (i > 0 && key[order[i - 1]] > key[j]) {
      order[i] = order[i - 1];
      --i;
    }
    order[i] = j;
  }
  double a2 = 0.0, sx = 0.0, sy = 0.0;
  for (int j = 0; j < n; ++j) {
    const int p = order[j], nx = order[j + 1 < n ? j + 1 : 0];
    const double cr = x[p] * y[nx] - y[p] * x[nx];
    a2 += cr;
    sx += cr * (x[p] + x[nx]);
    sy += cr * (y[p] + y[nx]);
  }
  const double cu = a2 > 0.0 ? sx / (3.0 * a2) : 0.0, cv = a2 > 0.0 ? sy / (3.0 * a2) : 0.0;
  for (int a = 0; a < r; ++a) c[a] = o[a] + cu * q[0][a] + cv * q[1][a];
  return 0.5 * std::fabs(a2);
}

double PolytopeSolver::face_moments(const FeasiblePolytope& out, const MatX& N, int level, int k, int n, const Basis& q,
                                    double* c) {
  const int r = r_;
  const MatX& V = out.vertices;
  const int* face = face_.data() + static_cast<std::size_t>(level) * capacity_;
  double o[kMaxPolytopeRedundancy] = {0.0, 0.0, 0.0, 0.0};  // the apex: the mean of the vertices
  for (int j = 0; j < n; ++j)
    for (int a = 0; a < r; ++a) o[a] += V(a, face[j]);
  for (int a = 0; a < r; ++a) o[a] /= n;
  if (k == 0) {  // a point (vertices merged within the tolerance): their mean
    for (int a = 0; a < r; ++a) c[a] = o[a];
    return 1.0;
  }
  if (k == 1) {  // an edge: its two extreme vertices along its direction q[0]
    double lo = 0.0, hi = 0.0;
    int jlo = 0, jhi = 0;
    for (int j = 0; j < n; ++j) {
      double s = 0.0;
      for (int a = 0; a < r; ++a) s += q[0][a] * (V(a, face[j]) - o[a]);
      if (s < lo) { lo = s; jlo = j; }
      if (s > hi) { hi = s; jhi = j; }
    }
    for (int a = 0; a < r; ++a) c[a] = 0.5 * (V(a, face[jlo]) + V(a, face[jhi]));
    return hi - lo;
  }
  if (k == 2) return polygon_moments(out, face, n, o, q, c);
  // k >= 3: pyramids over the facets. Bounds active on every vertex of the face (they define its
  // affine hull) and on some. (The apex stays the mean, not a vertex: a pulling triangulation
  // skips the facets through its apex, and when a set is only resolved to the tolerance, a facet
  // missed near that vertex moves the centroid by far more than the tolerance.)
  std::uint64_t* all = masks_.data() + static_cast<std::size_t>(level) * kMasksPerLevel * words_;
  std::uint64_t* some = all + words_;
  std::uint64_t* sub = some + words_;
  for (int w = 0; w < words_; ++w) {
    all[w] = ~std::uint64_t{0};
    some[w] = 0;
  }
  for (int j = 0; j < n; ++j) {
    const std::uint64_t* a = active(face[j]);
    for (int w = 0; w < words_; ++w) {
      all[w] &= a[w];
      some[w] |= a[w];
    }
  }
  int* facet = face_.data() + static_cast<std::size_t>(level + 1) * capacity_;
  double volume = 0.0, moment[kMaxPolytopeRedundancy] = {0.0, 0.0, 0.0, 0.0};
  for (int w = 0; w < words_; ++w) {
    for (std::uint64_t bits = some[w] & ~all[w]; bits != 0; bits &= bits - 1) {
      const int b = 64 * w + __builtin_ctzll(bits);
      // The facet candidate: the face's vertices on bound b.
      int nf = 0;
      for (int j = 0; j < n; ++j)
        if (active(face[j])[b >> 6] >> (b & 63) & 1) facet[nf++] = face[j];
      if (nf < k) continue;  // k - 1 dimensions need k vertices
      // Each facet once: b must be the lowest bound active on all its vertices but not on the face.
      for (int x = 0; x < words_; ++x) sub[x] = ~all[x];
      for (int j = 0; j < nf; ++j)
        for (int x = 0; x < words_; ++x) sub[x] &= active(facet[j])[x];
      int lowest = -1;
      for (int x = 0; x < words_ && lowest < 0; ++x)
        if (sub[x]) lowest = 64 * x + __builtin_ctzll(sub[x]);
      if (lowest != b) continue;
      Basis qf;
      double e[kMaxPolytopeRedundancy], normal[kMaxPolytopeRedundancy], h2 = 0.0;
      for (int a = 0; a < r; ++a) e[a] = o[a] - V(a, facet[0]);
      if (simple_ && facet_basis(N, q, k, b >> 1, qf, normal)) {
        // h: the apex's distance to the facet's hull along the facet's normal in the face.
        double h = 0.0;
        for (int a = 0; a < r; ++a) h += normal[a] * e[a];
        h2 = h * h;
      } else {
        if (affine_basis(out, facet, nf, k - 1, qf) != k - 1) continue;  // a lower-dimensional face
        // h: distance from the apex to the facet's affine hull (in the face's own hull).
        for (int d = 0; d < k - 1; ++d) {
          double p = 0.0;
          for (int a = 0; a < r; ++a) p += qf[d][a] * e[a];
          for (int a = 0; a < r; ++a) e[a] -= p * qf[d][a];
        }
        for (int a = 0; a < r; ++a) h2 += e[a] * e[a];
      }
      double cf[kMaxPolytopeRedundancy];
      const double vf = face_moments(out, N, level + 1, k - 1, nf, qf, cf);
      // The pyramid over the facet with apex o: volume h vol / k, centroid o + k / (k + 1) (c_f - o).
      const double pv = std::sqrt(h2) * vf / k;
      volume += pv;
      for (int a = 0; a < r; ++a) moment[a] += pv * (o[a] + k / (k + 1.0) * (cf[a] - o[a]));
    }
  }
  for (int a = 0; a < r; ++a) c[a] = volume > 0.0 ? moment[a] / volume : o[a];
  return volume;
}

bool PolytopeSolver::facet_basis(const MatX& N, const Basis& q, int k, int cable, Basis& qf, double* normal) const {
  const int r = r_;
  // normal: N_cable projected on the face's directions q[0..k), normalised.
  double row2 = 0.0, length2 = 0.0;
  for (int a = 0; a < r; ++a) {
    normal[a] = 0.0;
    row2 += N(cable, a) * N(cable, a);
  }
  for (int d = 0; d < k; ++d) {
    double c = 0.0;
    for (int a = 0; a < r; ++a) c += q[d][a] * N(cable, a);
    for (int a = 0; a < r; ++a) normal[a] += c * q[d][a];
  }
  for (int a = 0; a < r; ++a) length2 += normal[a] * normal[a];
  if (!(length2 > 1e-18 * row2)) return false;  // the bound is parallel to the face
  const double unit = 1.0 / std::sqrt(length2);
  for (int a = 0; a < r; ++a) normal[a] *= unit;
  // The facet's directions: the face's, less their normal component, orthonormalised by pivoted
  // Gram-Schmidt (the k - 1 largest residuals; the one left out is the most aligned with normal).
  double y[kMaxPolytopeRedundancy][kMaxPolytopeRedundancy];
  for (int d = 0; d < k; ++d) {
    double c = 0.0;
    for (int a = 0; a < r; ++a) c += q[d][a] * normal[a];
    for (int a = 0; a < r; ++a) y[d][a] = q[d][a] - c * normal[a];
  }
  bool used[kMaxPolytopeRedundancy] = {false, false, false, false};
  for (int f = 0; f < k - 1; ++f) {
    int best = -1;
    double best2 = 1e-18;
    for (int d = 0; d < k; ++d) {
      if (used[d]) continue;
      double n2 = 0.0;
      for (int a = 0; a < r; ++a) n2 += y[d][a] * y[d][a];
      if (n2 > best2) {
        best2 = n2;
        best = d;
      }
    }
    if (best < 0) return false;
    used[best] = true;
    const double inverse = 1.0 / std::sqrt(best2);
    for (int a = 0; a < r; ++a) qf[f][a] = y[best][a] * inverse;
    for (int d = 0; d < k; ++d) {  // the others less their qf[f] component
      if (used[d]) continue;
      double c = 0.0;
      for (int a = 0; a < r; ++a) c += qf[f][a] * y[d][a];
      for (int a = 0; a < r; ++a) y[d][a] -= c * qf[f][a];
    }
  }
  return true;
}

void PolytopeSolver::finish(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max, double relax,
                            bool clamp, FeasiblePolytope& out) {
  const int r = r_, count = out.count;
  out.dimension = -1;
  out.volume = 0.0;
  out.centroid.setZero();
  if (count > 0) {
    int* all = face_.data();
    for (int v = 0; v < count; ++v) all[v] = v;
    Basis q;
    out.dimension = affine_basis(out, all, count, r, q);
    if (out.dimension >= 3 && out.walked && words_ == 1) {
      for (int v = 0; v < count; ++v) active_[v] = walk_active_[v];  // the walk's, same tolerance
    } else if (out.dimension >= 3) {
      mark_active(N, relax, out);
    }
    // Simple (r independent bounds at every vertex) and full-dimensional: every bound active on a
    // face's vertex cuts it in a facet whose directions follow from the bound's normal.
    simple_ = out.dimension == r;
    for (int v = 0; v < count && simple_; ++v) simple_ = degenerate_(v) == 0;
    double c[kMaxPolytopeRedundancy];
    out.volume = face_moments(out, N, 0, out.dimension, count, q, c);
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
  // as good as the emptiness test), then the centroid of the set relaxed by v*.
  const double tol_saved = tol_, fine = 1e-13 * scale;
  tol_ = fine;
  const double v = least_violation(violation_at_zero(lo_, hi_, m), fine,
                                   [&](double relax) { return enumerate(N, relax, true, out) > 0; });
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
  out.message = "infeasible: no lam keeps every tension within its limits; least-violating tensions returned";
  return Status::Infeasible;
}

}  // namespace cdpr
