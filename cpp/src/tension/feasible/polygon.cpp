#include "cdpr/tension/feasible/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdpr/tension/tension_limits.hpp"
#include "feasible_input.hpp"

namespace cdpr {

namespace {

// Area and area centroid of the points (px(j), py(j)), j < k, counter-clockwise: shoelace
// formula over every edge, the closing edge included, in coordinates relative to p_0 (less
// cancellation); a segment gives its midpoint, a point itself.
template <typename PX, typename PY>
void area_centroid(const PX& px, const PY& py, int k, double& area, double& cx, double& cy) {
  area = 0.0;
  cx = cy = 0.0;
  if (k <= 0) return;
  const double x0 = px(0), y0 = py(0);
  if (k == 1) {
    cx = x0;
    cy = y0;
    return;
  }
  if (k == 2) {
    cx = 0.5 * (x0 + px(1));
    cy = 0.5 * (y0 + py(1));
    return;
  }
  double a2 = 0.0, sx = 0.0, sy = 0.0;
  double rx = 0.0, ry = 0.0;  // vertex j relative to p_0 (j = 0: zero)
  for (int j = 0; j < k; ++j) {
    const int n = j + 1 < k ? j + 1 : 0;
    const double qx = px(n) - x0, qy = py(n) - y0;
    const double cr = rx * qy - ry * qx;
    a2 += cr;
    sx += cr * (rx + qx);
    sy += cr * (ry + qy);
    rx = qx;
    ry = qy;
  }
  area = 0.5 * a2;
  if (a2 != 0.0) {
    cx = x0 + sx / (3.0 * a2);
    cy = y0 + sy / (3.0 * a2);
  } else {
    cx = 0.5 * (x0 + px(k / 2));
    cy = 0.5 * (y0 + py(k / 2));
  }
}

}  // namespace

FeasiblePolygon::FeasiblePolygon(int m)
    : vertices(Eigen::Matrix2Xd::Zero(2, 2 * std::max(m, 1))),
      cables(Eigen::Matrix2Xi::Zero(2, 2 * std::max(m, 1))),
      bounds(Eigen::Matrix2Xi::Zero(2, 2 * std::max(m, 1))),
      tensions(MatX::Zero(std::max(m, 0), 2 * std::max(m, 1))),
      barycenter_tensions(VecX::Zero(std::max(m, 0))) {}

PolygonSolver::PolygonSolver(int m)
    : m_(std::max(m, 0)),
      cap_(2 * std::max(m, 1) + 8),
      ax_(2 * std::max(m, 1)),
      ay_(2 * std::max(m, 1)),
      b_(2 * std::max(m, 1)),
      lo_(std::max(m, 0)),
      hi_(std::max(m, 0)),
      s_(2 * std::max(m, 1) + 8) {
  for (Poly& q : buf_) {
    q.v.assign(2 * cap_, Vertex{0.0, 0.0, 0, 0, 0, 1});
    q.k = 0;
  }
  exact_.v.assign(2 * std::max(m, 1), Vertex{0.0, 0.0, 0, 0, 0, 0});
  edges_.assign(2 * cap_, 0);
  last_edges_.assign(2 * std::max(m, 1), 0);
}

bool PolygonSolver::from_edges(const int* edges, int k) {
  const int n_constraints = 2 * m_;
  if (k < 3 || k > n_constraints) return false;
  int first = 0;
  for (int j = 0; j < k; ++j) {
    if (edges[j] < 0 || edges[j] >= n_constraints) return false;
    for (int i = 0; i < j; ++i)
      if (edges[i] == edges[j]) return false;  // each constraint gives at most one edge
    if (edges[j] < edges[first]) first = j;
  }
  // 100 x the tolerance, and never below the clipping's own rounding (the coordinates are of
  // the order of the tension scale), so that a zero tolerance does not accept a cycle the
  // clipping would cut differently.
  const double margin = 100.0 * tol_ + 4096.0 * std::numeric_limits<double>::epsilon() * scale_;
  Vertex* v = exact_.v.data();
  for (int j = 0; j < k; ++j) {
    // Vertex j: the incoming edge's line meets the outgoing edge's (cycle started at `first`).
    const int c1 = edges[(first + j + k - 1) % k], c2 = edges[(first + j) % k];
    const double a1x = ax_[c1], a1y = ay_[c1], a2x = ax_[c2], a2y = ay_[c2];
    const double det = a1x * a2y - a1y * a2x;
    // Far from parallel: |sin| of the angle between the lines above 1e-6.
    if (!(std::fabs(det) > 1e-6 * std::sqrt((a1x * a1x + a1y * a1y) * (a2x * a2x + a2y * a2y)))) return false;
    const double x = (b_[c1] * a2y - b_[c2] * a1y) / det, y = (a1x * b_[c2] - a2x * b_[c1]) / det;
    // Every other constraint's violation below -margin: branch-free passes over the 2m
    // constraints (an even count), two at a time, the vertex's own two masked out.
    using A2 = Eigen::Array2d;
    double* sv = s_.data();
    for (int c = 0; c < n_constraints; c += 2)
      Eigen::Map<A2>(sv + c) = Eigen::Map<const A2>(ax_.data() + c) * x + Eigen::Map<const A2>(ay_.data() + c) * y -
                               Eigen::Map<const A2>(b_.data() + c);
    sv[c1] = sv[c2] = -std::numeric_limits<double>::infinity();
    A2 worst = Eigen::Map<const A2>(sv);
    for (int c = 2; c < n_constraints; c += 2) worst = worst.max(Eigen::Map<const A2>(sv + c));
    if (!(worst.maxCoeff() < -margin)) return false;
    v[j] = Vertex{x, y, c1, c2, c2, 0};
  }
  double a2 = 0.0;
  for (int j = 0; j < k; ++j) {
    const Vertex &p = v[j > 0 ? j - 1 : k - 1], &q = v[j], &r = v[j + 1 < k ? j + 1 : 0];
    const double dx = r.x - p.x, dy = r.y - p.y, ex = q.x - p.x, ey = q.y - p.y;
    const double cr = dx * ey - dy * ex;  // |cr| / |d|: the distance of q from the chord p r
    if (!(cr * cr > margin * margin * (dx * dx + dy * dy))) return false;
    a2 += q.x * r.y - q.y * r.x;
  }
  if (!(a2 > 0.0)) return false;  // counter-clockwise
  exact_.k = k;
  return true;
}

bool PolygonSolver::removable(const Poly& q, int i) const {
  const int k = q.k;
  const Vertex* v = q.v.data();
  const int pr = i > 0 ? i - 1 : k - 1, nx = i + 1 < k ? i + 1 : 0;
  const double ux = v[pr].x, uy = v[pr].y, vx = v[i].x, vy = v[i].y;
  const double dx = v[nx].x - ux, dy = v[nx].y - uy;
  const double ex = vx - ux, ey = vy - uy;
  const double len2 = dx * dx + dy * dy;
  // Quick rejection without a division or square root: the distance to the segment is at least
  // the distance to its line, |d x e| / |d|. far2_ = (tol_ + 256 eps M)^2 (M bounds every
  // coordinate) exceeds the rounding of both this bound and the exact distance below, so the
  // rejection never disagrees with the exact test.
  const double cr = dx * ey - dy * ex;
  if (cr * cr > far2_ * len2) return false;
  // Exact distance from v to the segment [u, w].
  double t = len2 > 0.0 ? (ex * dx + ey * dy) / len2 : 0.0;
  t = std::min(1.0, std::max(0.0, t));
  const double rx = vx - (ux + t * dx), ry = vy - (uy + t * dy);
  return std::sqrt(rx * rx + ry * ry) <= tol_;
}

void PolygonSolver::remove_vertex(Poly& q, int i) const {
  const int k = q.k;
  Vertex* v = q.v.data();
  const int prev = i > 0 ? i - 1 : k - 1, next = i + 1 < k ? i + 1 : 0;
  // The merged edge prev -> next follows the edge of the longer remaining piece.
  const double ax = v[i].x - v[prev].x, ay = v[i].y - v[prev].y;
  const double bx = v[i].x - v[next].x, by = v[i].y - v[next].y;
  if (std::sqrt(ax * ax + ay * ay) < std::sqrt(bx * bx + by * by)) v[prev].edge = v[i].edge;
  // Both neighbours get a new neighbour: cleanup must look at them again.
  v[prev].dirty = 1;
  v[next].dirty = 1;
  for (int j = i; j + 1 < k; ++j) v[j] = v[j + 1];
  q.k = k - 1;
}

void PolygonSolver::cleanup(Poly& q) const {
  // Drop vertices within tol_ of the segment joining their neighbours (duplicates, collinear
  // vertices, slivers): moves the boundary by at most tol_ (N, as |N d| = |d|). Repeated passes
  // until nothing changes; a vertex whose two neighbours are the same as when it last passed the
  // test (dirty == 0) would pass it again, so it is skipped (same result, fewer tests).
  Vertex* v = q.v.data();
  bool changed = true;
  while (changed && q.k >= 3) {
    changed = false;
    int i = 0;
    while (i < q.k && q.k >= 3) {
      if (!v[i].dirty) {
        ++i;
      } else if (removable(q, i)) {
        remove_vertex(q, i);
        changed = true;
      } else {
        v[i].dirty = 0;
        ++i;
      }
    }
  }
  if (q.k == 2) {
    const double dx = v[0].x - v[1].x, dy = v[0].y - v[1].y;
    if (std::sqrt(dx * dx + dy * dy) <= tol_) q.k = 1;
  }
}

bool PolygonSolver::clip_one(int c, double relax) {
  Poly& in = buf_[cur_];
  Poly& out = buf_[1 - cur_];
  const int n = in.k;
  if (n == 0) return true;
  const double ax = ax_[c], ay = ay_[c], bc = b_[c], tol = tol_;
  const Vertex* iv = in.v.data();
  double* s = s_.data();
  int n_out = 0;
  for (int j = 0; j < n; ++j) {
    s[j] = (ax * iv[j].x + ay * iv[j].y) - bc - relax;
    n_out += s[j] > tol;
  }
  if (n_out == 0) return true;  // every vertex inside or on the line: unchanged
  if (n_out == n) {
    in.k = 0;
    return true;
  }
  // At most two records per input vertex, and out.v holds 2 * cap_ >= 2 n: no check inside the
  // loop; more than cap_ vertices is the breakdown.
  Vertex* ov = out.v.data();
  int o = 0;
  for (int j = 0; j < n; ++j) {
    const int q = j + 1 < n ? j + 1 : 0;
    const double sp = s[j], sq = s[q];
    const Vertex& P = iv[j];
    if (sp <= tol) {  // P kept
      if (sq > tol) {
        ov[o] = P;
        ov[o].dirty = 1;
        if (sp < -tol) {  // strictly in -> out: the crossing starts an edge on line c
          const double r = sp / (sp - sq);
          ov[o + 1] = Vertex{P.x + r * (iv[q].x - P.x), P.y + r * (iv[q].y - P.y), P.edge, c, c, 1};
          o += 2;
        } else {  // P on the line: the edge on line c starts at P
          ov[o].edge = c;
          o += 1;
        }
      } else {
        // Kept with both neighbours kept: same neighbours as before, so clean if it was.
        ov[o] = P;
        if (s[j > 0 ? j - 1 : n - 1] > tol) ov[o].dirty = 1;
        o += 1;
      }
    } else if (sq < -tol) {  // strictly out -> in: the crossing ends the edge on line c
      const double r = sp / (sp - sq);
      ov[o] = Vertex{P.x + r * (iv[q].x - P.x), P.y + r * (iv[q].y - P.y), c, P.edge, P.edge, 1};
      o += 1;
    }
  }
  if (o > cap_) return false;
  out.k = o;
  cur_ = 1 - cur_;
  cleanup(out);
  return true;
}

void PolygonSolver::set_quick_rejection() {
  const double far = tol_ + 256.0 * std::numeric_limits<double>::epsilon() * coord_bound_;
  far2_ = far * far;
}

bool PolygonSolver::clip_all(double relax) {
  // Start square: interval arithmetic on lam_j = N_j^T (t - t0) over the (relaxed) tension box,
  // widened by a margin far above the tolerance so that no bound line touches it.
  double lo[2] = {0.0, 0.0}, hi[2] = {0.0, 0.0};
  for (int j = 0; j < 2; ++j) {
    const double* a = j == 0 ? ax_.data() : ay_.data();
    for (int i = 0; i < m_; ++i) {
      const double n = a[2 * i + 1];
      const double x = n * (lo_[i] - relax), y = n * (hi_[i] + relax);
      lo[j] += std::min(x, y);
      hi[j] += std::max(x, y);
    }
  }
  const double margin = 0.5 * std::max(hi[0] - lo[0], hi[1] - lo[1]) + 1e-2 * scale_ + relax;
  for (int j = 0; j < 2; ++j) {
    lo[j] -= margin;
    hi[j] += margin;
  }
  // Every vertex lies in the start square (intersections are convex combinations of vertices).
  coord_bound_ = std::max(std::max(std::fabs(lo[0]), std::fabs(hi[0])), std::max(std::fabs(lo[1]), std::fabs(hi[1])));
  set_quick_rejection();
  cur_ = 0;
  Poly& q = buf_[0];
  q.k = 4;
  const double xs[4] = {lo[0], hi[0], hi[0], lo[0]}, ys[4] = {lo[1], lo[1], hi[1], hi[1]};
  for (int j = 0; j < 4; ++j) {
    // Edges bottom, right, top, left; tags (incoming side, outgoing side); a square's corners
    // are far from their neighbours' segment, so clean.
    q.v[j] = Vertex{xs[j], ys[j], -1 - (j + 3) % 4, -1 - j, -1 - j, 0};
  }
  for (int c = 0; c < 2 * m_; ++c) {
    if (!clip_one(c, relax)) return false;
    if (buf_[cur_].k == 0) break;
  }
  return true;
}

// The problem's arrays, as plain pointers: at these sizes, Eigen's per-expression overhead is a
// sizeable part of the call.
struct PolygonSolver::CableArrays {
  CableArrays(const VecX& t0_, const MatX& N, const VecX& t_min_, const VecX& t_max_)
      : t0(t0_.data()), n0(N.data()), n1(N.data() + N.rows()), t_min(t_min_.data()), t_max(t_max_.data()) {}
  // Cable i's tension at lam = (x, y), and the same clamped into its limits.
  double tension(int i, double x, double y) const { return t0[i] + (n0[i] * x + n1[i] * y); }
  double clamped_tension(int i, double x, double y) const {
    return std::min(std::max(tension(i, x, y), t_min[i]), t_max[i]);
  }
  const double *t0, *n0, *n1;  // t0 and N's two columns
  const double *t_min, *t_max;
};

// One code path for every cable count: a copy with m fixed at compile time pays off only for
// that one count (ROWC's eight), never for the other robots (cpp/bench, docs/benchmarks.md).
Status PolygonSolver::compute(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max,
                              FeasiblePolygon& out) {
  clear_result(out);
  out.message = "invalid input: t0, N, the limits or the result do not have the solver's sizes (N: m x 2)";
  if (!sizes_fit(t0, N, t_min, t_max, out)) return Status::InvalidInput;
  out.barycenter_tensions.setZero();
  out.message = kToleranceSettingMessage;
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) return Status::InvalidInput;
  const CableArrays cables(t0, N, t_min, t_max);
  if (const char* fault = load_constraints(cables, tension_scale(t_min, t_max))) {
    out.message = fault;
    return Status::InvalidInput;
  }
  // The last call's polygon structure, else clipping (file comment).
  bool exact = reused_ = from_edges(last_edges_.data(), last_count_);
  last_count_ = 0;
  out.message = "not converged: the polygon clipping broke down (more vertices than its capacity)";
  if (!exact && !clip_all(0.0)) return Status::NotConverged;
  if (!exact && buf_[cur_].k == 0) {
    // Empty: Infeasible, unless a relaxation within the tolerance leaves a point (the verdict, file
    // comment); that relaxed set is then the output.
    if (!relaxed_within_tolerance(cables, out)) return Status::Infeasible;
  } else if (!exact && buf_[cur_].k >= 3) {
    exact = exact_from_clipped();
  }
  return write_result(exact, cables, out);
}

void PolygonSolver::clear_result(FeasiblePolygon& out) {
  out.shape = PolygonShape::Empty;
  out.count = 0;
  out.area = 0.0;
  reused_ = false;
  out.barycenter.setZero();
}

bool PolygonSolver::sizes_fit(const VecX& t0, const MatX& N, const VecX& t_min, const VecX& t_max,
                              const FeasiblePolygon& out) const {
  const int m = m_;
  return m >= 2 && t0.size() == m && N.rows() == m && N.cols() == 2 && t_min.size() == m && t_max.size() == m &&
         out.tensions.rows() == m && out.tensions.cols() == 2 * m && out.vertices.cols() == 2 * m &&
         out.cables.cols() == 2 * m && out.bounds.cols() == 2 * m && out.barycenter_tensions.size() == m;
}

const char* PolygonSolver::load_constraints(const CableArrays& c, double limits) {
  // One pass over the cables: finiteness, t_min <= t_max, N^T N = I, scale, constraint rows.
  double g00 = 0.0, g01 = 0.0, g11 = 0.0, scale = limits;
  double nan_probe = 0.0;  // x - x is 0 for a finite x, NaN for an infinite or NaN one
  bool disordered = false;
  for (int i = 0; i < m_; ++i) {
    const double a = c.t0[i], n0 = c.n0[i], n1 = c.n1[i], lo = c.t_min[i], hi = c.t_max[i];
    nan_probe += ((a - a) + (n0 - n0)) + ((n1 - n1) + (lo - lo)) + (hi - hi);
    disordered |= !(lo <= hi);
    g00 += n0 * n0;
    g01 += n0 * n1;
    g11 += n1 * n1;
    scale = std::max(scale, std::fabs(a));
    lo_[i] = lo - a;
    hi_[i] = hi - a;
    ax_[2 * i] = -n0;  // Min: -N_i lam <= -(t_min,i - t0,i)
    ay_[2 * i] = -n1;
    b_[2 * i] = -lo_[i];
    ax_[2 * i + 1] = n0;  // Max: N_i lam <= t_max,i - t0,i
    ay_[2 * i + 1] = n1;
    b_[2 * i + 1] = hi_[i];
  }
  if (!(nan_probe == 0.0)) return "invalid input: t0, N or a tension limit is not finite";
  if (disordered) return kLimitsDisorderedMessage;
  if (std::fabs(g00 - 1.0) > kOrthonormalTolerance || std::fabs(g11 - 1.0) > kOrthonormalTolerance ||
      std::fabs(g01) > kOrthonormalTolerance)
    return kNotOrthonormalMessage;
  scale_ = scale;             // >= 1: the size of the coordinates, for rounding margins
  tol_ = tolerance * limits;  // the verdict's tolerance: relative to tension_scale(t_min, t_max)
  return nullptr;
}

bool PolygonSolver::relaxed_within_tolerance(const CableArrays& c, FeasiblePolygon& out) {
  bool found = false;
  const double v = least_relaxation(found);
  if (!found || !(v <= tol_)) {
    write_least_violating(found, c, out);
    return false;
  }
  set_quick_rejection();
  cleanup(buf_[cur_]);
  return true;
}

double PolygonSolver::least_relaxation(bool& found) {
  // Bisection, with a much finer tolerance than the verdict's: its answer is only as good as its
  // emptiness test. lam = 0 bounds v* above, and the tolerance follows the tensions' magnitude
  // there, which that bound also bounds.
  const double v_hi = violation_at_zero(lo_.data(), hi_.data(), m_);
  const double tol_saved = tol_, fine = least_violation_resolution(scale_, v_hi);
  tol_ = fine;
  const double v = least_violation(v_hi, fine, [&](double relax) { return clip_all(relax) && buf_[cur_].k > 0; });
  found = clip_all(v) && buf_[cur_].k > 0;
  tol_ = tol_saved;
  return v;
}

void PolygonSolver::write_least_violating(bool found, const CableArrays& c, FeasiblePolygon& out) const {
  double lx = 0.0, ly = 0.0, area = 0.0;
  if (found) {
    const Vertex* v = buf_[cur_].v.data();
    area_centroid([v](int j) { return v[j].x; }, [v](int j) { return v[j].y; }, buf_[cur_].k, area, lx, ly);
  }
  out.barycenter << lx, ly;
  double* bt = out.barycenter_tensions.data();
  for (int i = 0; i < m_; ++i) bt[i] = c.tension(i, lx, ly);
  out.message = kLeastViolatingLamMessage;
}

bool PolygonSolver::exact_from_clipped() {
  const Vertex* c = buf_[cur_].v.data();
  for (int j = 0; j < buf_[cur_].k; ++j) edges_[j] = c[j].edge;
  return from_edges(edges_.data(), buf_[cur_].k);
}

Status PolygonSolver::write_result(bool exact, const CableArrays& c, FeasiblePolygon& out) {
  const Vertex* v = exact ? exact_.v.data() : buf_[cur_].v.data();
  const int k = exact ? exact_.k : buf_[cur_].k;
  out.message = "not converged: the polygon clipping broke down (a vertex without tags, or too many)";
  if (k > out.capacity()) return Status::NotConverged;
  if (exact) {  // the structure the next call tries first
    for (int j = 0; j < k; ++j) last_edges_[j] = v[j].edge;
    last_count_ = k;
  }
  for (int j = 0; j < k; ++j) {
    if (v[j].tag0 < 0 || v[j].tag1 < 0 || (k >= 3 && v[j].edge < 0)) return Status::NotConverged;
  }
  write_vertices(v, k, lowest_vertex(v, k), c, out);
  write_barycenter(c, out);
  out.message = kNoMessage;
  return Status::Ok;
}

int PolygonSolver::lowest_vertex(const Vertex* v, int k) const {
  int start = 0;
  for (int j = 1; j < k; ++j) {
    const double dy = v[j].y - v[start].y;
    if (dy < -tol_ || (dy <= tol_ && v[j].x < v[start].x)) start = j;
  }
  return start;
}

void PolygonSolver::write_vertices(const Vertex* v, int k, int start, const CableArrays& c,
                                   FeasiblePolygon& out) const {
  const int m = m_;
  double* vert = out.vertices.data();
  int* cab = out.cables.data();
  int* bnd = out.bounds.data();
  double* t = out.tensions.data();  // column idx at t + idx * m (m rows)
  int src = start, prev = start > 0 ? start - 1 : k - 1;
  for (int idx = 0; idx < k; ++idx, t += m) {
    const double x = v[src].x, y = v[src].y;
    vert[2 * idx] = x;
    vert[2 * idx + 1] = y;
    // Polygon: (incoming edge, outgoing edge); segment or point: the creating pair. Ids >= 0.
    const int c0 = k >= 3 ? v[prev].edge : v[src].tag0;
    const int c1 = k >= 3 ? v[src].edge : v[src].tag1;
    cab[2 * idx] = c0 >> 1;
    bnd[2 * idx] = c0 & 1;
    cab[2 * idx + 1] = c1 >> 1;
    bnd[2 * idx + 1] = c1 & 1;
    for (int i = 0; i < m; ++i) t[i] = c.clamped_tension(i, x, y);
    prev = src;
    src = src + 1 < k ? src + 1 : 0;
  }
  out.count = k;
  out.shape = k == 1 ? PolygonShape::Point : k == 2 ? PolygonShape::Segment : PolygonShape::Polygon;
}

void PolygonSolver::write_barycenter(const CableArrays& c, FeasiblePolygon& out) const {
  const double* vert = out.vertices.data();
  double bx = 0.0, by = 0.0;
  area_centroid([vert](int j) { return vert[2 * j]; }, [vert](int j) { return vert[2 * j + 1]; }, out.count,
                out.area, bx, by);
  out.barycenter << bx, by;
  double* bt = out.barycenter_tensions.data();
  for (int i = 0; i < m_; ++i) bt[i] = c.clamped_tension(i, bx, by);
}

}  // namespace cdpr
