// Micro-benchmarks of the C++ core on the ROWC model at X0, w_e = [0, 50, 0, 0, 0, 0] (one core).
//   cdpr_bench [--quick]
// Every TDA figure includes the geometry (W, w_g) and the tension space at the pose.
#include <cstring>

#include "bench.hpp"
#include "cdpr/kinematics/forward_geometry.hpp"
#include "cdpr/kinematics/stiffness.hpp"
#include "cdpr/tda/tension_distribution.hpp"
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
  return 0;
}
