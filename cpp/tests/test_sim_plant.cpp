// Tests of the simulated plant (platform dynamics, elastic cables, winches, integrators).
#include <cmath>
#include <cstdio>
#include <random>

#include "alloc_counter.hpp"
#include "cdpr/kinematics/geometry.hpp"
#include "cdpr/sim/plant.hpp"
#include "cdpr/sim/platform.hpp"
#include "cdpr/sim/simulation.hpp"
#include "cdpr/kinematics/stiffness.hpp"
#include "cdpr/tension/tension_space.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;

namespace {

// Equilibrium tensions W t + w_g = 0 at `pose`: t = t0 + N lam with lam = N^T (100 1 - t0), the
// tension set in the equilibrium family closest to 100 N in every cable.
VecX plant_test_equilibrium_tensions(const Robot& robot, const VecN& pose) {
  Geometry g(robot);
  update_geometry(robot, pose, g);
  TensionSpaceSolver solver(robot.dof(), robot.n_cables());
  TensionSpace ts;
  ts.t0.setZero(robot.n_cables());
  ts.N.setZero(robot.n_cables(), robot.redundancy());
  const VecN f = -g.wg;
  CHECK(solver.compute(g.W, f, ts) == Status::Ok);
  const VecX lam = ts.N.transpose() * (VecX::Constant(robot.n_cables(), 100.0) - ts.t0);
  return ts.t0 + ts.N * lam;
}

Mat3 plant_test_random_rotation(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  return exp_so3(Vec3(U(rng), U(rng), U(rng)) * 1.5);
}

Vec3 plant_test_random_vec(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  return Vec3(U(rng), U(rng), U(rng)) * scale;
}

// Displacement screw [dp; dphi] from pose a to pose b (dphi = log(R_b R_a^T), F_b).
Vec6 plant_test_screw(const Pose& a, const Pose& b) {
  Vec6 d;
  d.head<3>() = b.p - a.p;
  d.tail<3>() = log_so3(b.R * a.R.transpose());
  return d;
}

// Applies a displacement to the pose stored in a plant state (p and quaternion).
void plant_test_displace(VecX& x, const Vec6& dX) {
  x.segment<3>(0) += dX.head<3>();
  const Eigen::Quaterniond q(x(3), x(4), x(5), x(6));
  const double a = dX.tail<3>().norm();
  const Eigen::Quaterniond dq(Eigen::AngleAxisd(a, a > 0 ? Vec3(dX.tail<3>() / a) : Vec3::UnitX()));
  const Eigen::Quaterniond qn = dq * q;
  x(3) = qn.w();
  x(4) = qn.x();
  x(5) = qn.y();
  x(6) = qn.z();
}

// A smooth (C3) ramp from 0 at s <= 0 to 1 at s >= 1.
double plant_test_smoothstep(double s) {
  if (s <= 0.0) return 0.0;
  if (s >= 1.0) return 1.0;
  return s * s * s * s * (35.0 - 84.0 * s + 70.0 * s * s - 20.0 * s * s * s);
}

}  // namespace

TEST_CASE("plant: mass matrix and bias match Newton-Euler about the centre of mass") {
  const Robot robot(cdpr_test::rowc_offset_description());
  std::mt19937 rng(7);
  const double m = robot.mass();
  double worst = 0.0, worst_power = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Mat3 R = plant_test_random_rotation(rng);
    const Vec3 v = plant_test_random_vec(rng, 0.5), w = plant_test_random_vec(rng, 3.0);
    const Vec3 a = plant_test_random_vec(rng, 2.0), alpha = plant_test_random_vec(rng, 20.0);
    Mat6 M;
    Vec6 b, acc;
    platform_mass_matrix(robot, R, M);
    platform_bias(robot, R, w, b);
    acc << a, alpha;
    const Vec6 wrench = M * acc + b;
    // Newton-Euler at the centre of mass, then the moment transported to P.
    const Vec3 c = R * robot.com();
    const Mat3 I_c = R * robot.inertia() * R.transpose();
    const Vec3 a_c = a + alpha.cross(c) + w.cross(w.cross(c));
    const Vec3 F = m * a_c;
    const Vec3 M_c = I_c * alpha + w.cross(I_c * w);
    const Vec3 M_P = M_c + c.cross(F);
    worst = std::fmax(worst, (wrench.head<3>() - F).norm() + (wrench.tail<3>() - M_P).norm());
    worst = std::fmax(worst, (platform_wrench(robot, R, a, alpha, w) - wrench).norm());  // the matrix-free form
    // Power balance: dT/dt = [v; w]^T (M acc + b), T by central differences along the motion.
    const double h = 1e-6;
    const double Tp = platform_kinetic_energy(robot, exp_so3(h * w) * R, v + h * a, w + h * alpha);
    const double Tm = platform_kinetic_energy(robot, exp_so3(-h * w) * R, v - h * a, w - h * alpha);
    Vec6 V;
    V << v, w;
    const double power = V.dot(wrench);
    worst_power = std::fmax(worst_power, std::fabs((Tp - Tm) / (2 * h) - power) / (1.0 + std::fabs(power)));
  }
  CHECK(worst < 1e-11);
  CHECK(worst_power < 1e-7);
  // M is symmetric positive definite.
  Mat6 M;
  platform_mass_matrix(robot, plant_test_random_rotation(rng), M);
  CHECK((M - M.transpose()).norm() < 1e-14);
  CHECK(Eigen::SelfAdjointEigenSolver<Mat6>(M).eigenvalues().minCoeff() > 0.0);
  std::printf("  platform: Newton-Euler mismatch %.2e, power-balance mismatch %.2e\n", worst, worst_power);
}

TEST_CASE("plant: equilibrium tensions give zero acceleration") {
  for (int variant = 0; variant < 2; ++variant) {
    const Robot robot(variant == 0 ? cdpr_test::rowc_description() : cdpr_test::rowc_offset_description());
    const int m = robot.n_cables();
    const VecX t = plant_test_equilibrium_tensions(robot, robot.home_pose());
    CHECK(t.minCoeff() > 10.0);
    for (int locked = 0; locked < 2; ++locked) {
      PlantParameters pp;
      pp.winches_locked = locked == 1;
      pp.damping_ratio = 0.05;
      Plant plant(robot, pp);
      VecX x;
      CHECK(plant.initial_state(robot.home_pose(), t, x) == Status::Ok);
      CHECK(x.size() == plant.state_size());
      VecX tc(m);
      plant.cable_tensions(x, tc);
      CHECK((tc - t).norm() < 1e-9);
      // Holding torque: G tau = r t  (unlocked winches then have zero acceleration too).
      const VecX tau = t * (robot.winch().drum_radius / robot.winch().gear_ratio);
      VecX dx(plant.state_size());
      plant.derivatives(x, tau, Vec6::Zero(), dx);
      CHECK(dx.segment<6>(7).norm() < 1e-9);
      CHECK(dx.head<7>().norm() == 0.0);
      // theta_ddot = (G tau - r t) / J: a tension round-off of ~1e-11 N (from l - l0 ~ 3 mm) is
      // amplified by r / J ~ 130, so the bound is relative to r t / J.
      CHECK(dx.tail(2 * m).norm() < 1e-12 * robot.winch().drum_radius * t.norm() / plant.winch_inertia());
      if (variant == 1 && locked == 0)
        std::printf("  equilibrium: |a| = %.2e, |theta_ddot| = %.2e rad/s^2\n", dx.segment<6>(7).norm(),
                    dx.tail(m).norm());
      // The pose round-trips.
      CHECK((coordinates_from_pose(robot.pattern(), plant.pose(x)) - robot.home_pose()).norm() < 1e-14);
    }
  }
  // Bad input.
  const Robot robot(cdpr_test::rowc_description());
  Plant plant(robot, PlantParameters());
  VecX x;
  CHECK(plant.initial_state(robot.home_pose(), VecX::Zero(3), x) == Status::InvalidInput);
  VecX bad = VecX::Constant(8, 50.0);
  bad(2) = NAN;
  CHECK(plant.initial_state(robot.home_pose(), bad, x) == Status::InvalidInput);
  CHECK(plant.set_l0_ref(VecX::Constant(8, -1.0)) == Status::InvalidInput);
}

TEST_CASE("plant: quaternion kinematics follow R <- exp([w dt]x) R") {
  const Robot robot(cdpr_test::rowc_offset_description());
  Plant plant(robot, PlantParameters());
  std::mt19937 rng(11);
  VecX x;
  VecN pose = robot.home_pose();
  pose.tail<3>() << 0.1, -0.2, 0.3;
  plant.initial_state(pose, VecX::Constant(8, 50.0), x);
  VecX dx(plant.state_size());
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 w = plant_test_random_vec(rng, 2.0);
    x.segment<3>(10) = w;
    plant.derivatives(x, VecX::Zero(8), Vec6::Zero(), dx);
    const double h = 1e-6;
    VecX xp = x + h * dx, xm = x - h * dx;
    const Mat3 Rdot = (plant.pose(xp).R - plant.pose(xm).R) / (2 * h);
    worst = std::fmax(worst, (Rdot - skew(w) * plant.pose(x).R).norm());
  }
  CHECK(worst < 1e-8);
}

// With locked winches (l0 constant) and no damping or friction the model is exactly conservative;
// RK4 is not: it damps the stiff cable modes (omega dt ~ 0.2 at dt = 2.5e-4) by ~(omega dt)^6 / 144
// per step, so E(t) decreases slowly. The test bounds that drift and checks that it vanishes with
// dt at RK4's rate (a modelling error, e.g. a wrong bias term, would not converge to zero).
// The displacement (2 mm along y, 0.01 rad about x, plus a small twist) keeps every cable taut
// (the max(0, .) of a slack cable is a kink that RK4 integrates only to low order).
TEST_CASE("plant: energy is conserved with locked winches and no damping (RK4)") {
  const Robot robot(cdpr_test::rowc_offset_description());
  PlantParameters pp;
  pp.winches_locked = true;
  Plant plant(robot, pp);
  PlantStepper stepper(plant);
  VecX x_start;
  plant.initial_state(robot.home_pose(), plant_test_equilibrium_tensions(robot, robot.home_pose()), x_start);
  const double E_eq = plant.energy(x_start);
  Vec6 dX;
  dX << 0.0, 0.002, 0.0, 0.01, 0.0, 0.0;
  plant_test_displace(x_start, dX);
  x_start.segment<3>(7) << 0.01, -0.02, 0.005;
  x_start.segment<3>(10) << 0.05, 0.02, -0.04;
  const double E0 = plant.energy(x_start);
  const VecX tau = VecX::Zero(8);
  double drift[2] = {0.0, 0.0}, t_min = 1e300;
  VecX t(8);
  for (int level = 0; level < 2; ++level) {
    const double dt = 2.5e-4 / (1 << level);
    VecX x = x_start;
    const int steps = 40000 << level;
    for (int k = 0; k < steps; ++k) {
      stepper.step(Integrator::Rk4, dt, tau, Vec6::Zero(), x);
      drift[level] = std::fmax(drift[level], std::fabs(plant.energy(x) - E0));
      if (level == 0 && k % 10 == 0) {
        plant.cable_tensions(x, t);
        t_min = std::fmin(t_min, t.minCoeff());
      }
    }
  }
  std::printf("  energy: E0 = %.6f J, E0 - E_eq = %.4e J, max |E - E0| over 10 s = %.3e J at dt = 2.5e-4 "
              "(%.2e of E0, %.2e of E0 - E_eq), %.3e J at dt/2 (ratio %.1f); min tension %.1f N\n",
              E0, E0 - E_eq, drift[0], drift[0] / std::fabs(E0), drift[0] / (E0 - E_eq), drift[1],
              drift[0] / drift[1], t_min);
  CHECK(E0 - E_eq > 1e-2);  // the test really excites the platform
  CHECK(t_min > 10.0);      // every cable stayed taut
  CHECK(drift[0] < 3e-6 * (E0 - E_eq));
  CHECK(drift[0] < 1e-8 * std::fabs(E0));
  CHECK(drift[0] / drift[1] > 20.0);  // RK4's amplitude error: O(dt^5) per unit time
}

TEST_CASE("plant: free fall with slack cables is exact under RK4") {
  const Robot robot(cdpr_test::rowc_offset_description());
  PlantParameters pp;
  Plant plant(robot, pp);
  PlantStepper stepper(plant);
  VecX x;
  plant.initial_state(robot.home_pose(), VecX::Zero(8), x);
  CHECK(plant.set_l0_ref(plant.l0_ref() + VecX::Constant(8, 1.0)) == Status::Ok);
  const Vec3 p0 = x.head<3>(), v0(0.1, -0.2, 0.3);
  x.segment<3>(7) = v0;
  const VecX tau = VecX::Zero(8);
  const double dt = 2.5e-4;
  for (int k = 0; k < 1200; ++k) stepper.step(Integrator::Rk4, dt, tau, Vec6::Zero(), x);
  const double T = 1200 * dt;
  const Vec3 expected = p0 + v0 * T + 0.5 * robot.gravity() * T * T;
  CHECK((x.head<3>() - expected).norm() < 1e-9);
  CHECK((x.segment<3>(7) - (v0 + robot.gravity() * T)).norm() < 1e-9);
  CHECK(x.segment<3>(10).norm() < 1e-12);  // no rotation (gravity at an offset com: a = g, alpha = 0)
  VecX t(8);
  plant.cable_tensions(x, t);
  CHECK(t.cwiseAbs().maxCoeff() == 0.0);
  std::printf("  free fall: |p - p_exact| = %.2e m after %.2f s\n", (x.head<3>() - expected).norm(), T);
}

// Locked winches over 1 s; free winches (constant holding torques) over 0.1 s only: with constant
// motor torques the cables act as constant forces, the platform then has only the active/geometric
// stiffness K_a + K_g, which is indefinite at ROWC X0, so the open-loop plant diverges (growth
// ~30 /s) and differences between step sizes are amplified past the asymptotic regime after ~0.2 s.
TEST_CASE("plant: step halving shows 4th order for RK4 and 1st for semi-implicit Euler") {
  const Robot robot(cdpr_test::rowc_offset_description());
  for (int locked = 1; locked >= 0; --locked) {
    const double horizon = locked ? 1.0 : 0.1;
    PlantParameters pp;
    pp.damping_ratio = 0.02;
    pp.winches_locked = locked == 1;
    Plant plant(robot, pp);
    PlantStepper stepper(plant);
    const VecX t_eq = plant_test_equilibrium_tensions(robot, robot.home_pose());
    VecX x0;
    plant.initial_state(robot.home_pose(), t_eq, x0);
    Vec6 dX;
    dX << 0.0005, -0.001, 0.0003, 0.004, -0.002, 0.002;
    plant_test_displace(x0, dX);
    x0.segment<3>(7) << 0.005, 0.0, -0.01;
    const VecX tau = t_eq * (robot.winch().drum_radius / robot.winch().gear_ratio);  // holding torques
    auto run = [&](Integrator method, double dt) {
      VecX x = x0;
      const int steps = static_cast<int>(std::lround(horizon / dt));
      for (int k = 0; k < steps; ++k) stepper.step(method, dt, tau, Vec6::Zero(), x);
      return x;
    };
    {
      const VecX a = run(Integrator::Rk4, 5e-4), b = run(Integrator::Rk4, 2.5e-4), c = run(Integrator::Rk4, 1.25e-4);
      const double ratio = (a - b).norm() / (b - c).norm();
      std::printf("  %s RK4: |x(dt) - x(dt/2)| = %.3e, |x(dt/2) - x(dt/4)| = %.3e, ratio %.2f (dt = 5e-4, %.1f s)\n",
                  locked ? "locked" : "free winches", (a - b).norm(), (b - c).norm(), ratio, horizon);
      CHECK(ratio > 13.0 && ratio < 19.0);
    }
    {
      const VecX a = run(Integrator::SemiImplicitEuler, 1e-4), b = run(Integrator::SemiImplicitEuler, 5e-5),
                 c = run(Integrator::SemiImplicitEuler, 2.5e-5);
      const double ratio = (a - b).norm() / (b - c).norm();
      std::printf("  %s semi-implicit Euler: |x(dt) - x(dt/2)| = %.3e, |x(dt/2) - x(dt/4)| = %.3e, ratio %.2f "
                  "(dt = 1e-4, %.1f s)\n", locked ? "locked" : "free winches", (a - b).norm(), (b - c).norm(), ratio,
                  horizon);
      CHECK(ratio > 1.7 && ratio < 2.3);
    }
  }
}

TEST_CASE("plant: a step's start tensions are the cable tensions at the state it started from") {
  // The simulator logs them instead of evaluating the cables again: both integrators, and an odd
  // cable count (the padded arrays).
  RobotDescription seven = cdpr_test::rowc_offset_description();
  for (Mat3X* points : {&seven.exit_points, &seven.anchor_points}) *points = points->leftCols(7).eval();
  for (VecX* values : {&seven.t_min, &seven.t_max, &seven.ES, &seven.l_extra}) *values = values->head(7).eval();
  for (const RobotDescription& d : {cdpr_test::rowc_offset_description(), seven}) {
    const Robot robot(d);
    PlantParameters pp;
    pp.damping_ratio = 0.05;
    Plant plant(robot, pp);
    PlantStepper stepper(plant);
    VecX x;
    CHECK(plant.initial_state(robot.home_pose(), VecX::Constant(robot.n_cables(), 40.0), x) == Status::Ok);
    Vec6 dX;
    dX << 0.001, -0.002, 0.0005, 0.003, -0.001, 0.002;
    plant_test_displace(x, dX);
    x.segment<3>(7) << 0.01, -0.02, 0.005;  // moving, so that damping contributes
    const VecX tau = VecX::Constant(robot.n_cables(), 0.3);
    for (Integrator method : {Integrator::Rk4, Integrator::SemiImplicitEuler})
      for (int k = 0; k < 5; ++k) {
        VecX t(robot.n_cables());
        plant.cable_tensions(x, t);
        stepper.step(method, 2.5e-4, tau, Vec6::Zero(), x);
        CHECK(stepper.start_tensions() == t);
        CHECK(t.minCoeff() > 0.0);
      }
  }
}

TEST_CASE("plant: locked-winch static displacement matches K^-1 dw_e and a static Newton solve") {
  const Robot robot(cdpr_test::rowc_description());
  const int m = robot.n_cables();
  PlantParameters pp;
  pp.winches_locked = true;
  pp.damping_ratio = 0.05;
  Plant plant(robot, pp);
  PlantStepper stepper(plant);
  const VecX t_eq = plant_test_equilibrium_tensions(robot, robot.home_pose());
  VecX x;
  plant.initial_state(robot.home_pose(), t_eq, x);
  const Pose X0 = plant.pose(x);
  Vec6 w_e;
  w_e << 0.0, 30.0, 0.0, 0.0, 0.0, 0.0;

  // Simulation: the force is ramped in smoothly over 2 s (a step would ring the lightly damped
  // lateral mode for longer than the 5 s budget), then held.
  const double dt = 2.5e-4, T_ramp = 2.0;
  const VecX tau = VecX::Zero(m);
  for (int k = 0; k < 20000; ++k) {
    const double s = plant_test_smoothstep((k * dt) / T_ramp);
    stepper.step(Integrator::Rk4, dt, tau, s * w_e, x);
  }
  const Pose X_sim = plant.pose(x);
  const Vec6 d_sim = plant_test_screw(X0, X_sim);

  // Linear prediction dX = K^-1 dw_e at X0 (conventions' K, spatial pattern).
  Geometry g(robot);
  update_geometry(robot, X0, g);
  MatN K;
  stiffness(robot, g, t_eq, K);
  const VecN w_n = w_e;
  const VecN d_lin = K.partialPivLu().solve(w_n);
  const double rel_lin = (d_sim - Vec6(d_lin)).norm() / d_lin.norm();

  // Static Newton solve of W(X) t(X) + w_e + w_g = 0 at the locked unstrained lengths, with a
  // central-difference Jacobian along the conventions' screw (independent of the plant's dynamics).
  VecX l0;
  plant.unstrained_lengths(x, l0);
  auto residual = [&](const Pose& P) {
    Geometry gg(robot);
    update_geometry(robot, P, gg);
    Vec6 r = w_e + gg.wg6;
    for (int i = 0; i < m; ++i) {
      const double k = robot.ES()(i) / (l0(i) + robot.l_extra()(i));
      r += std::fmax(0.0, k * (gg.l(i) - l0(i))) * gg.W6.col(i);
    }
    return r;
  };
  Pose X = X0;
  for (int it = 0; it < 30; ++it) {
    const Vec6 r = residual(X);
    if (r.norm() < 1e-10) break;
    Mat6 J;
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-7;
      Vec6 e = Vec6::Zero();
      e(j) = h;
      Pose Pp = X, Pm = X;
      apply_screw(e, Pp);
      apply_screw(-e, Pm);
      J.col(j) = (residual(Pp) - residual(Pm)) / (2 * h);
    }
    apply_screw(-J.partialPivLu().solve(r), X);
  }
  CHECK(residual(X).norm() < 1e-8);
  const Vec6 d_newton = plant_test_screw(X0, X);
  const double err_newton = (d_sim - d_newton).cwiseAbs().maxCoeff();
  std::printf("  static: |dp| = %.4f mm, sim vs K^-1 dw_e %.3f %%, sim vs Newton %.2e (m, rad), "
              "Newton vs K^-1 dw_e %.3f %%\n", 1e3 * d_sim.head<3>().norm(), 100 * rel_lin, err_newton,
              100 * (d_newton - Vec6(d_lin)).norm() / d_lin.norm());
  CHECK(d_sim(1) > 1e-3);  // a real displacement along y
  CHECK(rel_lin < 0.02);
  CHECK(err_newton < 1e-6);
  CHECK(x.segment<6>(7).norm() < 1e-5);  // at rest
}

TEST_CASE("plant: motor saturation and speed limit") {
  const Robot robot(cdpr_test::rowc_description());
  const int m = robot.n_cables();
  PlantParameters pp;
  Plant plant(robot, pp);
  const WinchParameters& wp = robot.winch();
  VecX x;
  plant.initial_state(robot.home_pose(), VecX::Zero(m), x);
  const double over = 1.01 * wp.speed_limit / wp.gear_ratio;  // drum speed just past the limit
  VecX tau(m);
  tau << 10.0, -10.0, 1.0, 2.0, -2.0, -2.0, 1e9, NAN;
  x.segment(13 + m, m) << 0.0, 0.0, 0.0, over, over, -over, 0.5 * over, 0.0;
  VecX applied(m);
  plant.applied_torques(x, tau, applied);
  CHECK(applied(0) == wp.torque_limit);
  CHECK(applied(1) == -wp.torque_limit);
  CHECK(applied(2) == 1.0);
  CHECK(applied(3) == 0.0);   // would speed up past the limit
  CHECK(applied(4) == -2.0);  // braking is allowed
  CHECK(applied(5) == 0.0);   // same in the other direction
  CHECK(applied(6) == wp.torque_limit);
  CHECK(applied(7) == 0.0);   // a non-finite command gives no torque
  CHECK(plant.max_motor_tension() == wp.gear_ratio * wp.torque_limit / wp.drum_radius);
  // The evaluations see the same torques (set_command saturates, each evaluation applies the
  // speed limit): the cables are slack-free at zero tension, so J theta_ddot = G tau_applied.
  VecX dx(plant.state_size());
  plant.derivatives(x, tau, Vec6::Zero(), dx);
  VecX t(m);
  plant.cable_tensions(x, t);
  CHECK(t.norm() < 1e-9);
  for (int i = 0; i < m; ++i)
    CHECK(std::fabs(dx(13 + m + i) - wp.gear_ratio * applied(i) / plant.winch_inertia()) <= 1e-12 * std::fabs(dx(13 + m + i)) + 1e-9);
  plant.derivatives(x, VecX::Constant(3, 1.0), Vec6::Zero(), dx);  // a wrong-sized command: none
  CHECK(dx.segment(13 + m, m).cwiseAbs().maxCoeff() < 1e-9);

  // Free winches (slack cables) driven with huge torques both ways.
  CHECK(plant.set_l0_ref(plant.l0_ref() + VecX::Constant(m, 5.0)) == Status::Ok);
  x.segment(13 + m, m).setZero();
  tau.setZero();
  tau(0) = 1e3;
  tau(1) = -1e3;
  PlantStepper stepper(plant);
  const double dt = 2.5e-4;
  const double one_step = dt * wp.gear_ratio * (wp.gear_ratio * wp.torque_limit / plant.winch_inertia());
  for (Integrator method : {Integrator::Rk4, Integrator::SemiImplicitEuler}) {
    VecX xs = x;
    double peak0 = 0.0, peak1 = 0.0;
    for (int k = 0; k < 2000; ++k) {
      stepper.step(method, dt, tau, Vec6::Zero(), xs);
      peak0 = std::fmax(peak0, wp.gear_ratio * xs(13 + m));
      peak1 = std::fmax(peak1, -wp.gear_ratio * xs(13 + m + 1));
    }
    std::printf("  speed limit %.2f rad/s (motor); peak %.2f / %.2f rad/s, final %.2f; one step of full torque "
                "= %.2f rad/s\n", wp.speed_limit, peak0, peak1, wp.gear_ratio * xs(13 + m), one_step);
    CHECK(peak0 >= wp.speed_limit && peak1 >= wp.speed_limit);  // the limit was reached
    CHECK(peak0 <= wp.speed_limit + one_step && peak1 <= wp.speed_limit + one_step);
    CHECK(std::fabs(wp.gear_ratio * xs(13 + m) - wp.speed_limit) <= one_step);
  }
}

TEST_CASE("plant: derivatives and step allocate nothing") {
  RobotDescription d = cdpr_test::rowc_offset_description();
  d.winch.coulomb_friction = 0.01;
  const Robot robot(d);
  PlantParameters pp;
  pp.damping_ratio = 0.05;
  Plant plant(robot, pp);
  PlantStepper stepper(plant);
  VecX x;
  plant.initial_state(robot.home_pose(), plant_test_equilibrium_tensions(robot, robot.home_pose()), x);
  const VecX tau = VecX::Constant(8, 0.5);
  const Vec6 w_e = Vec6::Constant(1.0);
  VecX dx(plant.state_size()), t(8), l0(8), applied(8);
  plant.derivatives(x, tau, w_e, dx);
  stepper.step(Integrator::Rk4, 1e-4, tau, w_e, x);
  stepper.step(Integrator::SemiImplicitEuler, 1e-4, tau, w_e, x);
  cdpr_test::AllocationScope scope;
  double sink = 0.0;
  for (int k = 0; k < 10; ++k) {
    plant.derivatives(x, tau, w_e, dx);
    stepper.step(Integrator::Rk4, 1e-4, tau, w_e, x);
    stepper.step(Integrator::SemiImplicitEuler, 1e-4, tau, w_e, x);
    plant.cable_tensions(x, t);
    plant.unstrained_lengths(x, l0);
    plant.applied_torques(x, tau, applied);
    sink += plant.energy(x) + plant.pose(x).p.x();
  }
  CHECK(scope.count() == 0);
  CHECK(std::isfinite(sink));
}

TEST_CASE("plant: accelerations and tensions match update_geometry and the masked M(X) solve") {
  // The plant's hot path skips Geometry and uses a constant inverse mass matrix in F_p; this
  // rebuilds every quantity the direct way (update_geometry, the conventions' tension law,
  // platform_mass_matrix / platform_bias at R, frozen rows replaced by the identity, LLT).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  double worst_acc = 0.0, worst_t = 0.0, worst_winch = 0.0;
  // ROWC with an offset centre of mass, ROWC, a planar (1R2T) robot, where the frozen
  // coordinates must come out as in the masked solve, and ROWC without its last cable (an odd
  // count: the plant pads its per-cable arrays to pairs).
  RobotDescription seven = cdpr_test::rowc_offset_description();
  for (Mat3X* points : {&seven.exit_points, &seven.anchor_points}) *points = points->leftCols(7).eval();
  for (VecX* values : {&seven.t_min, &seven.t_max, &seven.ES, &seven.l_extra}) *values = values->head(7).eval();
  for (int variant = 0; variant < 4; ++variant) {
    RobotDescription d = variant == 0   ? cdpr_test::rowc_offset_description()
                         : variant == 1 ? cdpr_test::rowc_description()
                         : variant == 2 ? cdpr_test::planar4_description()
                                        : seven;
    d.winch.viscous_friction = 0.01;
    d.winch.coulomb_friction = 0.02;
    const Robot robot(d);
    const WinchParameters& winch = robot.winch();
    const int m = robot.n_cables();
    PlantParameters pp;
    pp.damping_ratio = 0.1;
    Plant plant(robot, pp);
    for (int trial = 0; trial < 50; ++trial) {
      VecX x;
      plant.initial_state(robot.home_pose(), plant_test_equilibrium_tensions(robot, robot.home_pose()), x);
      Vec6 dX, mask = plant.coordinate_mask();
      dX << plant_test_random_vec(rng, 0.005), plant_test_random_vec(rng, 0.02);
      plant_test_displace(x, dX.cwiseProduct(mask));
      x.segment<3>(7) = plant_test_random_vec(rng, 0.3).cwiseProduct(mask.head<3>());
      x.segment<3>(10) = plant_test_random_vec(rng, 2.0).cwiseProduct(mask.tail<3>());
      for (int i = 0; i < m; ++i) {
        x(13 + i) = 0.02 * U(rng);
        x(13 + m + i) = 5.0 * U(rng);
      }
      const VecX tau = VecX::Constant(m, 0.5) + 0.3 * VecX::Random(m);
      Vec6 w_e;
      w_e << plant_test_random_vec(rng, 20.0), plant_test_random_vec(rng, 2.0);
      VecX dx(plant.state_size());
      plant.derivatives(x, tau, w_e, dx);
      // Direct: geometry, tensions, M a = W t + w_e + w_g - b.
      const Pose P = plant.pose(x);
      Geometry g(robot);
      CHECK(update_geometry(robot, P, g) == Status::Ok);
      VecX t(m), l0(m), t_plant(m);
      plant.unstrained_lengths(x, l0);
      Vec6 V;
      V << x.segment<3>(7), x.segment<3>(10);
      for (int i = 0; i < m; ++i) {
        const double k = robot.ES()(i) / (l0(i) + robot.l_extra()(i));
        const double e = g.l(i) - l0(i), e_dot = -g.W6.col(i).dot(V) + winch.drum_radius * x(13 + m + i);
        t(i) = e > 0.0 ? std::fmax(0.0, k * e + 2.0 * pp.damping_ratio * std::sqrt(k * robot.mass()) * e_dot) : 0.0;
      }
      plant.cable_tensions(x, t_plant);
      worst_t = std::fmax(worst_t, (t - t_plant).cwiseAbs().maxCoeff());
      Mat6 M;
      Vec6 b;
      platform_mass_matrix(robot, P.R, M);
      platform_bias(robot, P.R, x.segment<3>(10), b);
      Vec6 rhs = g.W6 * t + w_e + g.wg6 - b;
      for (int r = 0; r < 6; ++r)  // frozen coordinates: identity rows and columns, zero right-hand side
        if (mask(r) == 0.0) {
          M.row(r).setZero();
          M.col(r).setZero();
          M(r, r) = 1.0;
          rhs(r) = 0.0;
        }
      const Vec6 acc = M.llt().solve(rhs);
      worst_acc = std::fmax(worst_acc, (acc - dx.segment<6>(7)).norm() / (1.0 + acc.norm()));
      VecX applied(m);
      plant.applied_torques(x, tau, applied);
      for (int i = 0; i < m; ++i) {
        const double rate = x(13 + m + i);
        const double torque = winch.gear_ratio * applied(i) - winch.drum_radius * t(i) -
                              winch.viscous_friction * rate -
                              winch.coulomb_friction * std::tanh(rate / winch.coulomb_smoothing);
        worst_winch = std::fmax(worst_winch, std::fabs(torque / plant.winch_inertia() - dx(13 + m + i)));
      }
    }
  }
  std::printf("  plant vs direct: accelerations %.2e (relative), tensions %.2e N, winch %.2e rad/s^2\n", worst_acc,
              worst_t, worst_winch);
  CHECK(worst_acc < 1e-10);
  CHECK(worst_t < 1e-8);
  CHECK(worst_winch < 1e-8);
}

TEST_CASE("plant: point-mass and planar patterns keep their frozen coordinates") {
  // 3T: ROWC's exit points with every cable at P.
  {
    RobotDescription d = cdpr_test::rowc_description();
    d.pattern = MotionPattern::Point3T;
    d.anchor_points.setZero();
    d.inertia.setZero();
    d.home_pose = d.home_pose.head(3).eval();
    const Robot robot(d);
    PlantParameters pp;
    pp.winches_locked = true;
    Plant plant(robot, pp);
    PlantStepper stepper(plant);
    VecX x;
    CHECK(plant.initial_state(robot.home_pose(), plant_test_equilibrium_tensions(robot, robot.home_pose()), x) ==
          Status::Ok);
    VecX dx(plant.state_size());
    plant.derivatives(x, VecX::Zero(8), Vec6::Zero(), dx);
    CHECK(dx.segment<6>(7).norm() < 1e-9);
    const VecX q0 = x.segment<4>(3);
    x(7) = 0.01;
    x.segment<3>(10) << 1.0, 2.0, 3.0;  // an angular velocity of a point mass is ignored
    for (Integrator method : {Integrator::Rk4, Integrator::SemiImplicitEuler})
      for (int k = 0; k < 1000; ++k) stepper.step(method, 2.5e-4, VecX::Zero(8), Vec6::Zero(), x);
    CHECK((x.segment<4>(3) - q0).norm() == 0.0);
    CHECK((x.segment<3>(10) - Vec3(1.0, 2.0, 3.0)).norm() == 0.0);
    CHECK(std::fabs(x(0) - 1.5) > 1e-6);  // it did move
  }
  // 1R2T: a planar robot in the x-z plane, disturbed in plane, with an offset com (in plane).
  {
    const Robot robot(cdpr_test::planar4_description());
    PlantParameters pp;
    pp.winches_locked = true;
    Plant plant(robot, pp);
    PlantStepper stepper(plant);
    const VecX t_eq = plant_test_equilibrium_tensions(robot, robot.home_pose());
    CHECK(t_eq.minCoeff() > 0.0);
    VecX x;
    CHECK(plant.initial_state(robot.home_pose(), t_eq, x) == Status::Ok);
    VecX dx(plant.state_size());
    plant.derivatives(x, VecX::Zero(4), Vec6::Zero(), dx);
    CHECK(dx.segment<6>(7).norm() < 1e-9);
    Vec6 dX;
    dX << 0.001, 0.0, -0.001, 0.0, 0.01, 0.0;
    plant_test_displace(x, dX);
    x(11) = 0.1;  // w_y
    Vec6 w_e;
    w_e << 1.0, 5.0, 0.0, 2.0, 0.0, 3.0;  // out-of-plane components are taken by the (rigid) plane
    for (int k = 0; k < 2000; ++k) stepper.step(Integrator::Rk4, 2.5e-4, VecX::Zero(4), w_e, x);
    CHECK(x(1) == 0.0 && x(8) == 0.0);                      // y and v_y
    CHECK(x(4) == 0.0 && x(6) == 0.0);                      // q_x, q_z: rotation about y only
    CHECK(x(10) == 0.0 && x(12) == 0.0);                    // w_x, w_z
    CHECK(std::fabs(x(5)) > 1e-4);                          // it did rotate about y
  }
}

TEST_CASE("settle: the step is checked against the stiffest mode (step_stability.hpp)") {
  // ROWC with a small inertia and stiff cables: cable damping (zeta 0.5) on 0.0083 kg m^2 needs an
  // RK4 step near 7e-5 s, where 2.5e-4 s settled 0.34 mm away from an exact equilibrium.
  cdpr::RobotDescription d = cdpr_test::rowc_description();
  d.inertia = cdpr::Mat3::Identity() * 0.0083;
  d.ES.setConstant(8.9e5);
  const cdpr::Robot robot(d);
  cdpr::Geometry g(robot);
  cdpr::update_geometry(robot, robot.home_pose(), g);
  cdpr::TensionDistribution tda(robot);
  cdpr::TdaResult hold(robot.n_cables());
  CHECK(tda.solve(cdpr::TdaMethod::Barycenter, robot.home_pose(), cdpr::VecN::Zero(6), cdpr::TdaSettings(), hold) ==
        cdpr::Status::Ok);
  cdpr::SettleSettings s;
  s.duration = 0.5;
  cdpr::SettleResult r(6);
  CHECK(cdpr::settle(robot, robot.home_pose(), hold.tensions, cdpr::VecN::Zero(6), s, r) == cdpr::Status::Ok);
  CHECK(r.dt < cdpr::kSettleStep && r.dt > 0.0);
  CHECK((r.pose - robot.home_pose()).cwiseAbs().maxCoeff() < 1e-12);
  s.dt = cdpr::kSettleStep;
  CHECK(cdpr::settle(robot, robot.home_pose(), hold.tensions, cdpr::VecN::Zero(6), s, r) == cdpr::Status::InvalidInput);
  CHECK(r.largest_stable_dt > 5e-5 && r.largest_stable_dt < 1e-4);
  s.dt = 0.99 * r.largest_stable_dt;
  CHECK(cdpr::settle(robot, robot.home_pose(), hold.tensions, cdpr::VecN::Zero(6), s, r) == cdpr::Status::Ok);
  CHECK((r.pose - robot.home_pose()).cwiseAbs().maxCoeff() < 1e-12);
  // ROWC itself takes the default step.
  const cdpr::Robot rowc(cdpr_test::rowc_description());
  s.dt = 0.0;
  CHECK(tda.solve(cdpr::TdaMethod::Barycenter, rowc.home_pose(), cdpr::VecN::Zero(6), cdpr::TdaSettings(), hold) ==
        cdpr::Status::Ok);
  CHECK(cdpr::settle(rowc, rowc.home_pose(), hold.tensions, cdpr::VecN::Zero(6), s, r) == cdpr::Status::Ok);
  CHECK(r.dt == cdpr::kSettleStep);
}
