// Swivelling pulleys (model/pulley.hpp) against independent references: the tangent point found by
// bisection on the tangency condition, finite differences of the lengths (-W^T) and of the cable
// wrench (K), the point-exit limit r_p -> 0, forward geometry's round trip and the plant's wrench.
#include <cstdio>
#include <cstring>
#include <random>

#include "alloc_counter.hpp"
#include "cdpr/kinematics/forward_geometry.hpp"
#include "cdpr/kinematics/stiffness.hpp"
#include "cdpr/sim/plant.hpp"
#include "cdpr/tda/tension_distribution.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;

namespace {

// ROWC with a pulley of radius r at every exit point: the upper four with their axis up (the
// cable runs up a post from a winch at its foot), the lower four tilted, to exercise any axis.
RobotDescription rowc_pulley_description(double r) {
  RobotDescription d = cdpr_test::rowc_offset_description();
  d.pulley_radius = VecX::Constant(8, r);
  d.pulley_axis.resize(3, 8);
  for (int i = 0; i < 8; ++i)
    d.pulley_axis.col(i) = d.exit_points(2, i) > 1.0 ? Vec3(0.0, 0.0, 1.0) : Vec3(0.3, -0.2, 1.0).normalized();
  return d;
}

// The planar 4-cable robot with pulleys whose axes lie in the x-z plane.
RobotDescription planar_pulley_description(double r) {
  RobotDescription d = cdpr_test::planar4_description();
  d.pulley_radius = VecX::Constant(4, r);
  d.pulley_axis.resize(3, 4);
  d.pulley_axis << 0.0, 0.0, 1.0, -1.0,  //
      0.0, 0.0, 0.0, 0.0,               //
      1.0, 1.0, 0.0, 0.0;
  return d;
}

// The tangent point by bisection: T(phi) = C + r (-cos phi n + sin phi e) for the wrap phi in
// (0, 2 pi), where (B - T) . (T - C) = 0 and the cable leaves along its travel direction
// t(phi) = sin phi n + cos phi e, (B - T) . t > 0. A scan brackets the root; bisection refines it.
double wrap_by_bisection(const Vec3& a, const Vec3& e, double r, const Vec3& B) {
  const Vec3 radial = (B - a) - (B - a).dot(e) * e;
  const Vec3 n = radial.normalized(), C = a + r * n;
  auto T = [&](double phi) { return Vec3(C + r * (-std::cos(phi) * n + std::sin(phi) * e)); };
  auto f = [&](double phi) { return (B - T(phi)).dot(T(phi) - C); };
  auto forward = [&](double phi) { return (B - T(phi)).dot(std::sin(phi) * n + std::cos(phi) * e) > 0.0; };
  const int steps = 20000;
  for (int k = 0; k < steps; ++k) {
    double lo = 2.0 * M_PI * k / steps, hi = 2.0 * M_PI * (k + 1) / steps;
    if ((f(lo) > 0.0) == (f(hi) > 0.0) || !forward(0.5 * (lo + hi))) continue;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((f(lo) > 0.0) == (f(mid) > 0.0) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  return NAN;
}

Vec6 pulley_test_wrench(const Robot& robot, const Pose& pose, const Geometry& ref, const VecX& t_ref) {
  Geometry g(robot);
  update_geometry(robot, pose, g);
  const VecX t = t_ref + ref.k.cwiseProduct(g.l - ref.l);  // elastic cables, k_i frozen at the reference
  return g.W6 * t + g.wg6;
}

}  // namespace

TEST_CASE("pulley: the route matches the tangent point found by bisection (random axes, radii, anchors)") {
  std::mt19937 rng(3);
  std::normal_distribution<double> G;
  std::uniform_real_distribution<double> U(0.005, 0.3);
  double worst = 0.0;
  int checked = 0;
  for (int k = 0; k < 300; ++k) {
    const Vec3 a(G(rng), G(rng), G(rng)), e = Vec3(G(rng), G(rng), G(rng)).normalized();
    const double r = U(rng);
    const Vec3 B = a + Vec3(G(rng), G(rng), G(rng)) * (k % 3 == 0 ? 0.2 : 1.5);
    PulleyRoute route;
    if (route_over_pulley(a, e, r, B, route) != Status::Ok) {
      CHECK(std::strcmp(route.message, kAnchorInsidePulleyMessage) == 0);  // random anchors near a pulley fall inside it
      continue;
    }
    const double phi = wrap_by_bisection(a, e, r, B);
    const Vec3 n = route.swivel_direction, C = a + r * n;
    const Vec3 T = C + r * (-std::cos(phi) * n + std::sin(phi) * e);
    const double l = r * phi + (B - T).norm();
    const double err = std::max({std::fabs(route.wrap_angle - phi), (route.tangent_point - T).norm() / r,
                                 std::fabs(route.length - l), (route.u - (T - B).normalized()).norm()});
    worst = std::max(worst, err);
    CHECK(err < 1e-10);
    CHECK(std::fabs(route.u.norm() - 1.0) < 1e-14);
    CHECK(std::fabs(route.free_length - (B - route.tangent_point).norm()) < 1e-12 * (1.0 + route.free_length));
    ++checked;
  }
  CHECK(checked > 200);
  std::printf("  %d routes vs bisection: worst difference %.2e\n", checked, worst);
}

TEST_CASE("pulley: finite differences of the lengths give -W^T (3R3T and 1R2T with pulleys)") {
  std::mt19937 rng(5);
  for (const RobotDescription& d : {rowc_pulley_description(0.03), planar_pulley_description(0.05)}) {
    const Robot robot(d);
    const int m = robot.n_cables();
    Geometry g(robot), plus(robot), minus(robot);
    double worst = 0.0;
    for (int k = 0; k < 40; ++k) {
      const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.3, 0.4);
      CHECK(update_geometry(robot, q, g) == Status::Ok);
      const double h = 1e-6;
      for (int j = 0; j < 6; ++j) {
        Pose pp = g.pose, pm = g.pose;
        apply_screw(h * Vec6::Unit(j), pp);
        apply_screw(-h * Vec6::Unit(j), pm);
        update_geometry(robot, pp, plus);
        update_geometry(robot, pm, minus);
        const VecX dl = (plus.l - minus.l) / (2.0 * h);
        worst = std::max(worst, (dl + g.W6.row(j).transpose()).cwiseAbs().maxCoeff());
      }
      CHECK(g.wrap_angle.minCoeff() > 0.0);
      CHECK((g.l - (VecX(d.pulley_radius.cwiseProduct(g.wrap_angle)) + g.free_length)).norm() < 1e-14 * m);
    }
    std::printf("  %s: |dl/dX + W^T| <= %.2e\n", robot.name().c_str(), worst);
    CHECK(worst < 1e-8);  // central differences over 1e-6: h^2 l''' ~ 1e-12 plus 1e-16 / 1e-6 round-off
  }
}

TEST_CASE("pulley: K equals the finite-difference Jacobian of the cable wrench (3R3T, 1R2T, 3T)") {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> T(10.0, 200.0);
  RobotDescription point = cdpr_test::rowc_description();  // ROWC as a point mass (3T), over pulleys
  point.pattern = MotionPattern::Point3T;
  point.anchor_points.setZero();
  point.home_pose = point.home_pose.head(3);
  point.pulley_radius = VecX::Constant(8, 0.04);
  point.pulley_axis = Mat3X::Zero(3, 8);
  point.pulley_axis.row(2).setOnes();
  for (const RobotDescription& d : {rowc_pulley_description(0.03), planar_pulley_description(0.05), point}) {
    const Robot robot(d);
    const int m = robot.n_cables();
    Geometry g(robot);
    double worst = 0.0;
    for (int k = 0; k < 30; ++k) {
      CHECK(update_geometry(robot, cdpr_test::random_pose_near(robot.home_pose(), rng, 0.3, 0.4), g) == Status::Ok);
      VecX t(m);
      for (int i = 0; i < m; ++i) t(i) = T(rng);
      Mat6 Kc, Kg, K_fd;
      cable_stiffness(g, t, Kc);
      gravity_stiffness(robot, g, Kg);
      const double h = 1e-5;
      for (int j = 0; j < 6; ++j) {
        Pose pp = g.pose, pm = g.pose;
        apply_screw(h * Vec6::Unit(j), pp);
        apply_screw(-h * Vec6::Unit(j), pm);
        K_fd.col(j) = -(pulley_test_wrench(robot, pp, g, t) - pulley_test_wrench(robot, pm, g, t)) / (2.0 * h);
      }
      // The pattern's rows and columns: the frozen coordinates' differences are not K's.
      MatN K, K_fd_n;
      reduce_to_pattern(robot.pattern(), Kc + Kg, K);
      reduce_to_pattern(robot.pattern(), K_fd, K_fd_n);
      worst = std::max(worst, (K - K_fd_n).norm() / K_fd_n.norm());
      // The per-cable matrices sum to the closed form.
      Mat6 A, sum = Mat6::Zero(), Kp;
      for (int i = 0; i < m; ++i) {
        active_stiffness_of_cable(g, i, A);
        sum += t(i) * A;
      }
      passive_stiffness(g, Kp);
      CHECK((Kc - (Kp + sum)).norm() < 1e-13 * Kc.norm());
    }
    std::printf("  %s: |K - K_fd| / |K_fd| <= %.2e\n", robot.name().c_str(), worst);
    CHECK(worst < 1e-8);
  }
}

TEST_CASE("pulley: r_p -> 0 gives the point-exit model to 1e-12, and r_p = 0 is the point exit exactly") {
  const Robot point(cdpr_test::rowc_offset_description());
  RobotDescription tiny_d = rowc_pulley_description(1e-13), zero_d = rowc_pulley_description(0.0);
  const Robot tiny(tiny_d), zero(zero_d);
  CHECK(tiny.has_pulleys() && !zero.has_pulleys());
  Geometry gp(point), gt(tiny), gz(zero);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> T(10.0, 200.0);
  for (int k = 0; k < 20; ++k) {
    const VecN q = cdpr_test::random_pose_near(point.home_pose(), rng, 0.3, 0.4);
    update_geometry(point, q, gp);
    update_geometry(tiny, q, gt);
    update_geometry(zero, q, gz);
    VecX t(8);
    for (int i = 0; i < 8; ++i) t(i) = T(rng);
    MatN Kp, Kt, Kz;
    stiffness(point, gp, t, Kp);
    stiffness(tiny, gt, t, Kt);
    stiffness(zero, gz, t, Kz);
    CHECK((gt.l - gp.l).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((gt.W - gp.W).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((Mat6(Kt) - Mat6(Kp)).norm() < 1e-12 * Mat6(Kp).norm());
    CHECK(gz.l == gp.l && gz.W == gp.W && Mat6(Kz) == Mat6(Kp));
  }
}

TEST_CASE("pulley: an anchor on the swivel axis or inside the circle is Singular with its message") {
  PulleyRoute route;
  const Vec3 a(0.0, 0.0, 0.0), e(0.0, 0.0, 1.0);
  CHECK(route_over_pulley(a, e, 0.05, Vec3(0.0, 0.0, -1.0), route) == Status::Singular);
  CHECK(std::strcmp(route.message, kAnchorOnSwivelAxisMessage) == 0);
  CHECK(route_over_pulley(a, e, 0.05, Vec3(0.05, 0.0, 0.01), route) == Status::Singular);  // 0.01 from C
  CHECK(std::strcmp(route.message, kAnchorInsidePulleyMessage) == 0);
  CHECK(route_over_pulley(a, e, 0.05, Vec3(0.05, 0.0, 0.2), route) == Status::Ok);
  // Through the geometry and a solver: the status and the line, no NaN.
  RobotDescription d = rowc_pulley_description(0.03);
  const Robot robot(d);
  Geometry g(robot);
  VecN q = robot.home_pose();
  // Cable 1's anchor (0.1, -0.05, -0.15) on its vertical axis through (3, 0.14, 1.5).
  q.head<3>() = Vec3(3.0 - 0.1, 0.14 + 0.05, 1.0);
  CHECK(update_geometry(robot, q, g) == Status::Singular);
  CHECK(std::strcmp(g.message, kAnchorOnSwivelAxisMessage) == 0);
  CHECK(check_geometry(robot, g) == Status::Singular);
  CHECK(g.W.allFinite() && g.l.allFinite());
  TensionDistribution tda(robot);
  TdaResult out(robot.n_cables());
  CHECK(tda.solve(TdaMethod::Barycenter, q, VecN::Zero(6), TdaSettings(), out) == Status::Singular);
  CHECK(std::string(out.message) == kAnchorOnSwivelAxisMessage);
  CHECK(out.tensions.allFinite());
  // A radius < 0, a zero axis: the description is refused, naming the field.
  auto refused = [](RobotDescription bad, const std::string& field) {
    try {
      const Robot r(bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).rfind(field, 0) == 0;
    }
    return false;
  };
  RobotDescription bad = d;
  bad.pulley_radius(2) = -0.01;
  CHECK(refused(bad, "cables[2].pulley.radius"));
  bad = d;
  bad.pulley_axis.col(5).setZero();
  CHECK(refused(bad, "cables[5].pulley.axis"));
  RobotDescription planar = planar_pulley_description(0.05);
  planar.pulley_axis(1, 0) = 0.5;
  CHECK(refused(planar, "cables[0].pulley.axis"));
}

TEST_CASE("pulley: forward geometry recovers the pose from the wrapped lengths") {
  const Robot robot(rowc_pulley_description(0.03));
  ForwardGeometry fg(robot);
  ForwardGeometryResult res;
  Geometry g(robot);
  std::mt19937 rng(8);
  for (int k = 0; k < 20; ++k) {
    const VecN q = cdpr_test::random_pose_near(robot.home_pose(), rng, 0.25, 0.3);
    update_geometry(robot, q, g);
    CHECK(fg.solve(g.l, robot.home_pose(), ForwardGeometrySettings(), res) == Status::Ok);
    CHECK((res.pose - q).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("pulley: the plant pulls with the geometry's W t, and geometry, stiffness and solve allocate nothing") {
  const Robot robot(rowc_pulley_description(0.03));
  const VecX t = VecX::LinSpaced(8, 40.0, 120.0);
  Plant plant(robot, PlantParameters());
  VecX x, tc(8);
  CHECK(plant.initial_state(robot.home_pose(), t, x) == Status::Ok);
  plant.cable_tensions(x, tc);
  CHECK((tc - t).norm() < 1e-9);  // the plant's wrapped lengths equal the geometry's
  Geometry g(robot);
  update_geometry(robot, robot.home_pose(), g);
  VecX dx(plant.state_size());
  // The platform's acceleration from the plant's cable wrench vs from W t: zero together when
  // W t balances gravity, so compare the plant's cable wrench through a state derivative with a
  // gravity-only derivative instead: a = M^-1 (W t + w_g) checks u_i and b_i x u_i.
  Plant free(robot, PlantParameters());
  free.initial_state(robot.home_pose(), VecX::Zero(8), x);
  VecX dx0(plant.state_size());
  free.derivatives(x, VecX::Zero(8), Vec6::Zero(), dx0);
  plant.initial_state(robot.home_pose(), t, x);
  plant.derivatives(x, VecX::Zero(8), -(g.W6 * t), dx);  // an external wrench cancelling W t
  CHECK((dx.segment<6>(7) - dx0.segment<6>(7)).norm() < 1e-9);
  TensionDistribution tda(robot);
  TdaResult out(8);
  MatN K;
  cdpr_test::AllocationScope scope;
  update_geometry(robot, robot.home_pose(), g);
  stiffness(robot, g, t, K);
  tda.solve(TdaMethod::Barycenter, robot.home_pose(), VecN::Zero(6), TdaSettings(), out);
  CHECK(scope.count() == 0);
  CHECK(out.status == Status::Ok);
}
