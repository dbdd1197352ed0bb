// Micro-benchmarks of the C++ core on the ROWC model at X0, w_e = [0, 50, 0, 0, 0, 0] (one core).
//   cdpr_bench [--quick]
// Every TDA figure includes the geometry (W, w_g) and the tension space at the pose.
#include <cstring>
#include <random>
#include <string>

#include "bench.hpp"
#include "cdpr/kinematics/forward_geometry.hpp"
#include "cdpr/kinematics/stiffness.hpp"
#include "cdpr/tension/feasible/polytope.hpp"
#include "cdpr/tda/tension_distribution.hpp"
#include "../tests/tda_redundant_robots.hpp"
#include "../tests/test_robots.hpp"

using namespace cdpr;
using cdpr_bench::keep;
using cdpr_bench::measure;

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--quick") == 0) cdpr_bench::quick() = true;
  const Robot robot(cdpr_test::rowc_description());
  Geometry g(robot);
  const VecN x0 = robot.home_pose();
  VecN we = VecN::Zero(6);
  we(1) = 50.0;
  const VecX t = VecX::Constant(8, 100.0);
  MatN K;
  TensionSpaceSolver ts(6, 8);
  TensionSpace space{VecX(8), MatX(8, 2), 0};
  update_geometry(robot, x0, g);
  const VecX lengths = g.l;
  ForwardGeometry fk(robot);
  ForwardGeometryResult fk_result;
  ForwardGeometrySettings fk_settings;
  VecN guess = x0;
  guess(0) += 0.01;

  std::printf("cdpr C++ core benchmarks, ROWC (8 cables, 3R3T) at X0, w_e = 50 N along y\n");
  measure("geometry (cable vectors, lengths, W, w_g)", [&] {
    update_geometry(robot, x0, g);
    keep(g.W);
  });
  measure("stiffness K = K_p + K_a + K_g (geometry given)", [&] {
    stiffness(robot, g, t, K);
    keep(K);
  });
  measure("tension space t0 = W^+ f, N (geometry given)", [&] {
    VecN f = -(we + g.wg);
    ts.compute(g.W, f, space);
    keep(space.t0);
  });
  measure("forward geometry from a 1 cm guess", [&] {
    fk.solve(lengths, guess, fk_settings, fk_result);
    keep(fk_result.pose);
  });

  TensionDistribution tda(robot);
  TdaSettings settings;
  settings.sotda.nu = 0.9;
  TdaResult res(8);
  for (int mi = 0; mi < kTdaMethodCount; ++mi) {
    const auto method = static_cast<TdaMethod>(mi);
    char name[96];
    std::snprintf(name, sizeof name, "tda %-20s (pose -> tensions)", to_string(method));
    measure(name, [&] {
      tda.solve(method, x0, we, settings, res);
      keep(res.tensions);
    });
  }
  for (SotdaMode mode : {SotdaMode::AllVertices, SotdaMode::Grid, SotdaMode::Optimal}) {
    settings.sotda.mode = mode;
    settings.sotda.grid = 50;
    char name[96];
    std::snprintf(name, sizeof name, "tda sotda, mode %-12s (pose -> tensions)", to_string(mode));
    measure(name, [&] {
      tda.solve(TdaMethod::Sotda, x0, we, settings, res);
      keep(res.tensions);
    });
  }
  // Over swivelling pulleys (the shipped rowc_pulleys): what the route over each pulley adds to the
  // geometry, the stiffness and the solvers that use them.
  {
    const Robot pulleys(cdpr_test::rowc_pulleys_description());
    Geometry pg(pulleys);
    TensionDistribution ptda(pulleys);
    settings.sotda.mode = SotdaMode::Vertices;
    measure("pulleys: geometry (routes, lengths, W, w_g)", [&] {
      update_geometry(pulleys, x0, pg);
      keep(pg.W);
    });
    update_geometry(pulleys, x0, pg);
    measure("pulleys: stiffness K (geometry given)", [&] {
      stiffness(pulleys, pg, t, K);
      keep(K);
    });
    for (TdaMethod method : {TdaMethod::Barycenter, TdaMethod::Sotda, TdaMethod::ClosedForm}) {
      char name[96];
      std::snprintf(name, sizeof name, "pulleys: tda %-12s (pose -> tensions)", to_string(method));
      measure(name, [&] {
        ptda.solve(method, x0, we, settings, res);
        keep(res.tensions);
      });
    }
  }
  // The tension space and the feasible set (barycenter TDA) on robots of other sizes: what the
  // size-specific code paths (tension_space.cpp, polygon.cpp) are measured against.
  RobotDescription rowc7 = cdpr_test::rowc_description();  // ROWC without its last cable (r = 1)
  rowc7.name = "rowc7";
  rowc7.exit_points.conservativeResize(3, 7);
  rowc7.anchor_points.conservativeResize(3, 7);
  for (VecX* v : {&rowc7.t_min, &rowc7.t_max, &rowc7.ES, &rowc7.l_extra}) v->conservativeResize(7);
  RobotDescription planar5 = cdpr_test::planar4_description();  // a fifth cable on top (r = 2)
  planar5.name = "planar5";
  planar5.exit_points.conservativeResize(3, 5);
  planar5.anchor_points.conservativeResize(3, 5);
  planar5.exit_points.col(4) << 1.5, 0.0, 1.5;
  planar5.anchor_points.col(4) << 0.0, 0.0, 0.15;
  for (VecX* v : {&planar5.t_min, &planar5.t_max, &planar5.ES, &planar5.l_extra}) v->conservativeResize(5);
  planar5.t_min(4) = 10.0;
  planar5.t_max(4) = 200.0;
  planar5.ES(4) = 6e4;
  planar5.l_extra(4) = 0.0;
  for (const RobotDescription& d : {cdpr_test::rowc_description(), rowc7, cdpr_test::rowc_extra_cables_description(1),
                                    cdpr_test::rowc_extra_cables_description(2), planar5}) {
    const Robot other(d);
    const int n = other.dof(), m = other.n_cables();
    Geometry og(other);
    update_geometry(other, other.home_pose(), og);
    const VecN f = -og.wg;
    TensionSpaceSolver solver(n, m);
    TensionSpace s{VecX(m), MatX(m, m - n), 0};
    char name[96];
    std::snprintf(name, sizeof name, "%-8s tension space (geometry given)", d.name.c_str());
    measure(name, [&] {
      solver.compute(og.W, f, s);
      keep(s.t0);
    });
    TensionDistribution otda(other);
    TdaResult ores(m);
    const VecN zero = VecN::Zero(n);
    std::snprintf(name, sizeof name, "%-8s tda barycenter (pose -> tensions)", d.name.c_str());
    measure(name, [&] {
      otda.solve(TdaMethod::Barycenter, other.home_pose(), zero, settings, ores);
      keep(ores.tensions);
    });
    if (m - n < 3) continue;
    // r = 3, 4: the feasible polytope by the edge walk and by every combination, at home under
    // gravity (a symmetric, degenerate set) and off centre under a lateral force (a simple one).
    for (bool centred : {true, false}) {
      VecN pose = other.home_pose();
      VecN fc = f;
      if (!centred) {
        pose(0) += 0.3;
        pose(1) += 0.05;
        update_geometry(other, pose, og);
        fc = -og.wg;
        fc(1) -= 20.0;
      }
      solver.compute(og.W, fc, s);
      for (bool walk : {true, false}) {
        PolytopeSolver ps(m, m - n);
        ps.walk_edges = walk;
        FeasiblePolytope P(m, m - n);
        ps.compute(s.t0, s.N, other.t_min(), other.t_max(), P);
        std::snprintf(name, sizeof name, "%-8s %s polytope (%2d vertices), %s", d.name.c_str(),
                      centred ? "home  " : "offset", P.count, walk ? "edge walk" : "every combination");
        measure(name, [&] {
          ps.compute(s.t0, s.N, other.t_min(), other.t_max(), P);
          keep(P.centroid);
        });
      }
    }
  }
  // The closed-form family against the number of cables (geometry given): random spatial robots
  // (exit points on a 3 x 2 x 2 m box, anchors on a 0.3 m platform), beside the same closed form
  // by the QR tension space (t0, N, then t0 + N N^T t_m), measured in the same run.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int m : {7, 8, 10, 12, 16}) {
    RobotDescription d = cdpr_test::rowc_description();
    d.name = "random" + std::to_string(m);
    d.exit_points.resize(3, m);
    d.anchor_points.resize(3, m);
    for (int i = 0; i < m; ++i) {
      d.exit_points.col(i) << 1.5 + 1.5 * unit(rng), 1.0 + 1.0 * unit(rng), 1.0 + 1.0 * unit(rng);
      d.anchor_points.col(i) << 0.15 * unit(rng), 0.15 * unit(rng), 0.15 * unit(rng);
    }
    d.t_min = VecX::Constant(m, 5.0);
    d.t_max = VecX::Constant(m, 500.0);
    d.ES = VecX::Constant(m, 6e4);
    d.l_extra = VecX::Zero(m);
    d.home_pose = VecN::Zero(6);
    d.home_pose.head(3) << 1.5, 1.0, 1.0;
    const Robot other(d);
    Geometry og(other);
    update_geometry(other, other.home_pose(), og);
    const VecN f = -og.wg;
    const TdaProblem problem{og.W, f, other.t_min(), other.t_max()};
    TdaResult r(m);
    ClosedFormSolver cf(6, m);
    ImprovedClosedFormSolver icf(6, m);
    PunctureSolver pu(6, m);
    TensionSpaceSolver qr(6, m);
    TensionSpace s{VecX(m), MatX(m, m - 6), 0};
    const VecX tm = 0.5 * (other.t_min() + other.t_max());
    VecX lam(m - 6), t(m);
    char name[96];
    std::snprintf(name, sizeof name, "m = %2d  closed form (geometry given)", m);
    measure(name, [&] { cf.solve(problem, r); keep(r.tensions); });
    std::snprintf(name, sizeof name, "m = %2d  closed form by the QR tension space", m);
    measure(name, [&] {
      qr.compute(og.W, f, s);
      lam.noalias() = s.N.transpose() * tm;
      t = s.t0;
      t.noalias() += s.N * lam;
      keep(t);
    });
    std::snprintf(name, sizeof name, "m = %2d  improved closed form (geometry given)", m);
    measure(name, [&] { icf.solve(problem, r); keep(r.tensions); });
    std::snprintf(name, sizeof name, "m = %2d  puncture (geometry given)", m);
    measure(name, [&] { pu.solve(problem, r); keep(r.tensions); });
  }
  return cdpr_bench::finish();
}
