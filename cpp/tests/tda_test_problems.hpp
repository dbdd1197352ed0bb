// Random tension distribution problems shared by the C++ TDA tests.
#pragma once
#include <random>

#include "cdpr/core/types.hpp"

namespace cdpr_test {

struct TdaCase {
  cdpr::MatX W;
  cdpr::VecN f;
  cdpr::VecX t_min, t_max;
};

// Gaussian W (n x m); t_min in [10, 100] (small_min: [0, 2], so that the minimum-norm solution is
// sometimes feasible), t_max = t_min + [100, 1000]; f = W t* for a t* drawn inside the bounds
// (feasible), or with far_out, half of t*'s cables far above t_max (usually infeasible), or with
// extreme, t* feasible with every cable within 5 % of the range from one of its bounds.
inline TdaCase random_tda_case(std::mt19937& rng, int n, int m, bool far_out, bool extreme = false,
                               bool small_min = false) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TdaCase c;
  c.W.resize(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) c.W(i, j) = g(rng);
  c.t_min.resize(m);
  c.t_max.resize(m);
  cdpr::VecX ts(m);
  for (int j = 0; j < m; ++j) {
    c.t_min(j) = small_min ? 2.0 * u(rng) : 10.0 + 90.0 * u(rng);
    c.t_max(j) = c.t_min(j) + 100.0 + 900.0 * u(rng);
    ts(j) = c.t_min(j) + (c.t_max(j) - c.t_min(j)) * u(rng);
    if (far_out && u(rng) < 0.5) ts(j) = c.t_max(j) + 2000.0 * u(rng);
    if (extreme) {
      const double e = 0.05 * u(rng);
      ts(j) = c.t_min(j) + (c.t_max(j) - c.t_min(j)) * (u(rng) < 0.5 ? e : 1.0 - e);
    }
  }
  c.f = c.W * ts;
  return c;
}

}  // namespace cdpr_test
