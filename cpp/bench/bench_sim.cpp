// Benchmarks of the closed-loop simulator on ROWC (t_max = 150 N): the parts of one control tick
// and the whole straight-line experiment of issue 4 (10 s, 1 kHz SOTDA with nu = 0.9, RK4 at
// 0.25 ms, encoder feedback, 30 N along y). Figures, never assertions.
//   cdpr_bench_sim [--quick]
#include <chrono>
#include <cstring>

#include "bench.hpp"
#include "cdpr/sim/simulation.hpp"
#include "../tests/test_robots.hpp"

using namespace cdpr;
using cdpr_bench::keep;
using cdpr_bench::measure;

namespace {

// The quintic line of benchmarks/sim_speed.py: x from 0.9 to 2.1 m in `duration` seconds.
void quintic_line(const VecN& start, const VecN& end, double duration, double rate, MatX& q, MatX& qd, MatX& qdd) {
  const int ticks = static_cast<int>(std::lround(duration * rate)) + 1;
  const int n = static_cast<int>(start.size());
  q.resize(n, ticks);
  qd.resize(n, ticks);
  qdd.resize(n, ticks);
  for (int k = 0; k < ticks; ++k) {
    const double s = std::min(1.0, k / rate / duration);
    const double pos = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    const double vel = 30.0 * s * s * (1.0 - s) * (1.0 - s) / duration;
    const double acc = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (duration * duration);
    q.col(k) = start + pos * (end - start);
    qd.col(k) = vel * (end - start);
    qdd.col(k) = acc * (end - start);
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--quick") == 0) cdpr_bench::quick() = true;
  RobotDescription d = cdpr_test::rowc_description();
  d.t_max = VecX::Constant(8, 150.0);
  const Robot robot(d);
  const int m = robot.n_cables();

  SimulationSettings s;
  s.controller.kp = VecN(6);
  s.controller.kd = VecN(6);
  const double bw = 25.0, bw_rot = 75.0;
  for (int r = 0; r < 3; ++r) {
    s.controller.kp(r) = robot.mass() * bw * bw;
    s.controller.kd(r) = 2.0 * robot.mass() * bw;
    s.controller.kp(3 + r) = robot.inertia()(r, r) * bw_rot * bw_rot;
    s.controller.kd(3 + r) = 2.0 * robot.inertia()(r, r) * bw_rot;
  }
  s.plant.damping_ratio = 0.05;
  s.method = TdaMethod::Sotda;
  s.tda.sotda.nu = 0.9;

  std::printf("cdpr simulator benchmarks, ROWC (8 cables, 3R3T, t_max 150 N)\n");
  Plant plant(robot, s.plant);
  PlantStepper stepper(plant);
  VecX x(plant.state_size()), dx(plant.state_size());
  TensionDistribution tda(robot);
  TdaResult res(m);
  VecN we = VecN::Zero(6);
  we(1) = 30.0;
  tda.solve(TdaMethod::Sotda, robot.home_pose(), we, s.tda, res);
  plant.initial_state(robot.home_pose(), res.tensions, x);
  const VecX tau = VecX::Constant(m, 100.0 * 0.045 / 5.0);
  const Vec6 w_e = Vec6::Zero();
  plant.set_command(tau);  // once per step, as the stepper does
  measure("plant derivatives (one evaluation)", [&] {
    plant.derivatives(x, w_e, dx);
    keep(dx);
  });
  VecX xs = x;
  measure("plant RK4 step (4 evaluations)", [&] {
    xs = x;
    stepper.step(Integrator::Rk4, 2.5e-4, tau, w_e, xs);
    keep(xs);
  });
  ForwardGeometry fk(robot);
  ForwardGeometrySettings fk_settings;
  fk_settings.max_iterations = 1;  // as in the controller after the first tick
  fk_settings.tolerance = 1e-12;
  ForwardGeometryResult fk_result;
  VecX l0(m);
  plant.unstrained_lengths(x, l0);
  VecN guess = robot.home_pose();
  guess(0) += 1e-4;
  measure("encoder forward geometry (1 Newton step, warm start)", [&] {
    fk.solve(l0, guess, fk_settings, fk_result);
    keep(fk_result.pose);
  });
  measure("tda sotda nu = 0.9 (pose -> tensions)", [&] {
    tda.solve(TdaMethod::Sotda, robot.home_pose(), we, s.tda, res);
    keep(res.tensions);
  });

  VecN start = robot.home_pose(), end = robot.home_pose();
  start(0) = 0.9;
  end(0) = 2.1;
  MatX q, qd, qdd;
  quintic_line(start, end, 10.0, s.control_rate, q, qd, qdd);
  ExternalWrench wrench;
  wrench.kind = ExternalWrench::Kind::Constant;
  wrench.wrench(1) = 30.0;
  Simulation sim(robot, s);
  const int ticks = static_cast<int>(q.cols());
  const int runs = cdpr_bench::quick() ? 1 : 5;
  std::vector<double> seconds;
  SimulationLog log(6, m, ticks);
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = sim.run(q, qd, qdd, wrench, log);
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (st != Status::Ok) std::printf("run status %s\n", to_string(st));
  }
  std::sort(seconds.begin(), seconds.end());
  const double med = seconds[seconds.size() / 2];
  std::printf("%-58s %9.1f ms (median) %9.1f (best) -> %.0fx real time (median)\n",
              "ROWC line, 10 s, SOTDA every 1 ms tick, RK4 0.25 ms", med * 1e3, seconds.front() * 1e3, 10.0 / med);
  std::printf("%-58s %9.3f us\n", "  per control tick", med / ticks * 1e6);
  // What the run computed (tests/test_cpp_core.py compares it with cdpr.simulate's run of the same
  // experiment): the pose and tensions at t = 5 s, mid-line at full speed, and the events' tick counts.
  const int mid = ticks / 2;
  std::printf("pose at %.3f s:", log.time(mid));
  for (int i = 0; i < 6; ++i) std::printf(" %.17g", log.pose(i, mid));
  std::printf("\ntensions at %.3f s:", log.time(mid));
  for (int i = 0; i < m; ++i) std::printf(" %.17g", log.tensions(i, mid));
  std::printf("\nticks: %d, infeasible %d, slack %d, saturated %d\n", ticks, log.tda_infeasible, log.slack_ticks,
              log.saturated_ticks);
  return cdpr_bench::finish();
}
