// The cable law of cable_law.hpp against the formulas written out here (k = E S / (l0 + l_extra),
// c = 2 zeta sqrt(k m), t = max(0, k e + c de/dt) for e > 0 and 0 for e <= 0), its array form
// against its scalar form, and the sim enums' names parsed back by enum_from_name.
#include <cmath>
#include <cstring>

#include "alloc_counter.hpp"
#include "cdpr/sim/cable_law.hpp"
#include "cdpr/sim/controller.hpp"
#include "cdpr/sim/plant.hpp"
#include "cdpr/sim/simulation.hpp"
#include "harness.hpp"
#include "test_robots.hpp"

using namespace cdpr;
using cdpr_test::AllocationScope;

TEST_CASE("cable law: rest lengths carry the tensions at rest, stiffness and damping by their formulas") {
  const Robot robot(cdpr_test::rowc_description());
  const int m = robot.n_cables();
  VecX lengths(m), tensions(m), l0(m), k(m), c(m);
  for (int i = 0; i < m; ++i) {
    lengths(i) = 1.0 + 0.1 * i;
    tensions(i) = 10.0 + 25.0 * i;
  }
  {
    AllocationScope scope;
    CHECK(cable_rest_lengths(robot, lengths, tensions, l0) == Status::Ok);
    cable_stiffness(robot, l0, k);
    cable_damping(robot, 0.3, k, c);
    CHECK(scope.count() == 0);
  }
  for (int i = 0; i < m; ++i) {
    const double ES = robot.ES()(i), lx = robot.l_extra()(i);
    const double k_direct = ES / (l0(i) + lx);
    CHECK_NEAR(k(i), k_direct, 1e-12 * k_direct);
    CHECK_NEAR(k_direct * (lengths(i) - l0(i)), tensions(i), 1e-9 * tensions(i));  // carries t_i at rest
    CHECK_NEAR(c(i), 2.0 * 0.3 * std::sqrt(k_direct * robot.mass()), 1e-12 * c(i));
    CHECK_NEAR(cable_stretch(cable_stretch_per_metre(ES, tensions(i)), l0(i), lx, 0.0), lengths(i) - l0(i),
               1e-12 * lengths(i));
  }
  VecX bad = tensions;
  bad(2) = -2.0 * robot.ES()(2);  // at or below -E S: no length carries it
  CHECK(cable_rest_lengths(robot, lengths, bad, l0) == Status::InvalidInput);
  bad(2) = std::nan("");
  CHECK(cable_rest_lengths(robot, lengths, bad, l0) == Status::InvalidInput);
  CHECK(cable_rest_lengths(robot, lengths.head(m - 1), tensions, l0) == Status::InvalidInput);
}

TEST_CASE("cable law: the dead band, scalar and two cables at a time alike") {
  const double k = 2.0e5, c = 300.0;
  const double cases[][2] = {{1e-3, 0.0}, {1e-3, -1.0}, {1e-3, -0.5}, {0.0, 1.0}, {-1e-3, 2.0}, {1e-6, 1e-4}};
  for (const auto& ce : cases) {
    const double e = ce[0], e_dot = ce[1];
    const double direct = e > 0.0 ? std::max(0.0, k * e + c * e_dot) : 0.0;
    CHECK(cable_tension(k, c, e, e_dot) == direct);
    const Eigen::Array2d two = cable_tension<Eigen::Array2d>(Eigen::Array2d::Constant(k), Eigen::Array2d::Constant(c),
                                                             Eigen::Array2d(e, -e), Eigen::Array2d(e_dot, e_dot));
    CHECK(two(0) == direct);
    CHECK(two(1) == (-e > 0.0 ? std::max(0.0, -k * e + c * e_dot) : 0.0));
  }
}

TEST_CASE("sim enums: every name parses back to its enumerator, an unknown one is refused") {
  for (int i = 0; i < kFeedbackCount; ++i) {
    Feedback f;
    CHECK(feedback_from_string(to_string(static_cast<Feedback>(i)), f) && f == static_cast<Feedback>(i));
  }
  for (int i = 0; i < kIntegratorCount; ++i) {
    Integrator it;
    CHECK(integrator_from_string(to_string(static_cast<Integrator>(i)), it) && it == static_cast<Integrator>(i));
  }
  for (int i = 0; i < ExternalWrench::kKindCount; ++i) {
    ExternalWrench::Kind kind;
    const auto want = static_cast<ExternalWrench::Kind>(i);
    CHECK(external_wrench_kind_from_string(to_string(want), kind) && kind == want);
  }
  CHECK(std::strcmp(to_string(Feedback::TruePose), "true_pose") == 0);
  CHECK(std::strcmp(to_string(Integrator::SemiImplicitEuler), "semi_implicit_euler") == 0);
  Feedback f = Feedback::TruePose;
  CHECK(!feedback_from_string("camera", f) && f == Feedback::TruePose);  // untouched on failure
  TdaMethod method;
  CHECK(tda_method_from_string("sotda", method) && method == TdaMethod::Sotda);
  CHECK(!tda_method_from_string("", method));
}
