#include "cdpr/kinematics/geometry.hpp"

#include "cdpr/kinematics/cable_kernel.hpp"

namespace cdpr {

Geometry::Geometry(const Robot& robot) {
  const int m = robot.n_cables(), n = robot.dof();
  b.setZero(3, m);
  L.setZero(3, m);
  l.setZero(m);
  u.setZero(3, m);
  k.setZero(m);
  W6.setZero(6, m);
  W.setZero(n, m);
  wg6.setZero();
  wg.setZero(n);
  tangent_points = robot.exit_points();  // constant without pulleys, as the zero swivel directions
  swivel_direction.setZero(3, m);
  if (!robot.has_pulleys()) return;
  pulleys = true;
  free_length.setZero(m);
  wrap_angle.setZero(m);
  plane_normal.setZero(3, m);
  swivel_term.setZero(m);
}

namespace {

// Replaces the point-exit values of each cable that runs over a pulley by its route's
// (model/pulley.hpp); the others keep them, with s_i = l_i. Singular, with the route's message,
// if a route does not exist (that cable keeps its point-exit values: finite, but not the robot's).
Status route_over_pulleys(const Robot& robot, Geometry& g) {
  Status status = Status::Ok;
  const VecX& radius = robot.pulley_radius();
  PulleyRoute route;
  for (Eigen::Index i = 0; i < g.l.size(); ++i) {
    if (!(radius(i) > 0.0)) {
      g.free_length(i) = g.l(i);
      continue;
    }
    const Vec3 a = robot.exit_points().col(i);
    const Vec3 B = a - g.L.col(i);  // p + b_i
    if (route_over_pulley(a, robot.pulley_axis().col(i), radius(i), B, route) != Status::Ok) {
      status = Status::Singular;
      g.message = route.message;
      continue;
    }
    g.tangent_points.col(i) = route.tangent_point;
    g.L.col(i) = route.tangent_point - B;
    g.l(i) = route.length;
    g.u.col(i) = route.u;
    g.k(i) = robot.ES()(i) / (route.length + robot.l_extra()(i));
    g.W6.col(i).head<3>() = route.u;
    g.W6.col(i).tail<3>() = g.b.col(i).cross(route.u);
    g.free_length(i) = route.free_length;
    g.wrap_angle(i) = route.wrap_angle;
    g.swivel_direction.col(i) = route.swivel_direction;
    g.plane_normal.col(i) = route.plane_normal;
    g.swivel_term(i) = route.swivel_term;
  }
  return status;
}

}  // namespace

Status update_geometry(const Robot& robot, const Pose& pose, Geometry& g) {
  if (!all_finite(pose.p) || !all_finite(pose.R)) return Status::InvalidInput;
  const int m = robot.n_cables(), n = robot.dof();
  const auto& idx = screw_indices(robot.pattern());
  g.pose = pose;
  g.message = kNoMessage;
  Status status = Status::Ok;
  // Two cables at a time (cable_kernel.hpp; an odd count repeats its last cable in the second
  // lane and stores one), read from and written to the column-major storage entry by entry.
  using A2 = CableLanes;
  const CableFrame frame(pose.R, pose.p(0), pose.p(1), pose.p(2));
  const double* bp = robot.anchor_points().data();
  const double* ap = robot.exit_points().data();
  const double *ES = robot.ES().data(), *l_extra = robot.l_extra().data();
  double *b = g.b.data(), *L = g.L.data(), *u = g.u.data(), *w = g.W6.data(), *lo = g.l.data(), *ko = g.k.data();
  for (int i = 0; i < m; i += 2) {
    const int j = i + 1 < m ? i + 1 : i;  // the second lane's cable
    auto pair = [&](const double* v, int stride, int r) { return A2(v[stride * i + r], v[stride * j + r]); };
    const CablePair cp = cable_pair(frame, pair(ap, 3, 0), pair(ap, 3, 1), pair(ap, 3, 2), pair(bp, 3, 0),
                                    pair(bp, 3, 1), pair(bp, 3, 2), [&](const A2& l, A2& inv) {
                                      if (!(l(0) > 1e-12) || !(l(1) > 1e-12)) {  // a zero-length cable: no direction
                                        status = Status::Singular;
                                        if (!(l(0) > 1e-12)) inv(0) = 0.0;
                                        if (!(l(1) > 1e-12)) inv(1) = 0.0;
                                      }
                                    });
    const A2 k = pair(ES, 1, 0) / (cp.l + pair(l_extra, 1, 0));  // k_i = E S / (l_i + l_extra,i)
    const int lanes = j > i ? 2 : 1;
    for (int lane = 0; lane < lanes; ++lane) {
      const int c = i + lane;
      double *bc = b + 3 * c, *Lc = L + 3 * c, *uc = u + 3 * c, *wc = w + 6 * c;
      bc[0] = cp.b0(lane), bc[1] = cp.b1(lane), bc[2] = cp.b2(lane);
      Lc[0] = cp.L0(lane), Lc[1] = cp.L1(lane), Lc[2] = cp.L2(lane);
      uc[0] = wc[0] = cp.u0(lane), uc[1] = wc[1] = cp.u1(lane), uc[2] = wc[2] = cp.u2(lane);  // W column [u_i; b_i x u_i]
      wc[3] = cp.c0(lane), wc[4] = cp.c1(lane), wc[5] = cp.c2(lane);
      lo[c] = cp.l(lane);
      ko[c] = k(lane);
    }
  }
  if (status == Status::Singular) g.message = kZeroLengthCableMessage;
  if (g.pulleys && status == Status::Ok) status = route_over_pulleys(robot, g);
  if (robot.has_frame_compliance()) {  // the frame's spring in series: k_i / (1 + k_i / frame_stiffness_i)
    const VecX& compliance = robot.frame_compliance();
    for (int i = 0; i < m; ++i) g.k(i) = series_stiffness(g.k(i), compliance(i));
  }
  const Vec3 mg = robot.mass() * robot.gravity();
  g.wg6.head<3>() = mg;                                                   // w_g = [m g; c x m g]
  g.wg6.tail<3>() = (pose.R * robot.com()).cross(mg);
  // A pose far beyond double range (|p| ~ 1e155 m and more) overflows l_i = |L_i| to inf, and
  // u_i = L_i / l_i to 0: finite numbers that mean nothing. Such a pose is not a valid input.
  if (!all_finite(g.l) || !all_finite(g.wg6)) status = Status::InvalidInput;
  if (n == 6) {  // 3R3T: every row, one contiguous copy
    g.W = g.W6;
    g.wg = g.wg6;
    return status;
  }
  for (int r = 0; r < n; ++r) {
    g.W.row(r) = g.W6.row(idx[r]);
    g.wg(r) = g.wg6(idx[r]);
  }
  return status;
}

Status check_geometry(const Robot& robot, const Geometry& g) {
  const int m = robot.n_cables(), n = robot.dof();
  if (g.W.rows() != n || g.W.cols() != m || g.wg.size() != n || g.W6.cols() != m || g.l.size() != m ||
      !all_finite(g.W) || !all_finite(g.wg) || !all_finite(g.l))
    return Status::InvalidInput;
  return g.l.minCoeff() > 1e-12 && g.message[0] == '\0' ? Status::Ok : Status::Singular;
}

const char* geometry_message(const Robot& robot, const VecN& q, const Geometry& g, Status status) {
  if (status == Status::Ok) return kNoMessage;
  if (status == Status::Singular) return g.message[0] ? g.message : kZeroLengthCableMessage;
  if (q.size() != robot.dof()) return "invalid input: the pose needs one value per coordinate of the pattern";
  if (!all_finite(q)) return "invalid input: the pose has a non-finite coordinate";
  return "invalid input: the pose is so far away that the cable lengths overflow (coordinates beyond 1e150 m)";
}

void pulley_angles(const Robot& robot, const Geometry& g, VecX& swivel, VecX& wrap) {
  const int m = robot.n_cables();
  swivel.setZero(m);
  wrap.setZero(m);
  if (!g.pulleys) return;
  for (int i = 0; i < m; ++i) {
    if (!(robot.pulley_radius()(i) > 0.0)) continue;
    swivel(i) = swivel_angle(robot.pulley_axis().col(i), g.swivel_direction.col(i));
    wrap(i) = g.wrap_angle(i);
  }
}

Status update_geometry(const Robot& robot, const VecN& q, Geometry& g) {
  if (q.size() != robot.dof() || !all_finite(q)) return Status::InvalidInput;
  return update_geometry(robot, pose_from_coordinates(robot.pattern(), q), g);
}

}  // namespace cdpr
