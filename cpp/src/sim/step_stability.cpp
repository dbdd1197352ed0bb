#include "cdpr/sim/step_stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace cdpr {

namespace {

// The central-difference Jacobian of map at x into J. A relative step of 1e-6 (positions in m,
// angles in rad, quaternion entries, velocities): the differences err by ~1e-12 relative, far
// below kStableGrowth.
template <typename Map>
void jacobian(const VecX& x, Map&& map, MatX& J) {
  const auto n = x.size();
  J.resize(n, n);
  VecX plus(n), minus(n), f_plus(n), f_minus(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(1.0, std::fabs(x(j)));
    plus = x;
    plus(j) += h;
    minus = x;
    minus(j) -= h;
    map(plus, f_plus);
    map(minus, f_minus);
    J.col(j) = (f_plus - f_minus) / (2.0 * h);
  }
}

// The eigenvalues of J, or none when J is not finite or they cannot be found.
bool eigenvalues(const MatX& J, Eigen::VectorXcd& lambda) {
  if (!J.allFinite()) return false;
  const Eigen::EigenSolver<MatX> eigen(J, false);
  if (eigen.info() != Eigen::Success) return false;
  lambda = eigen.eigenvalues();
  return true;
}

}  // namespace

double step_spectral_radius(Plant& plant, Integrator method, double dt, const VecX& tau, const Vec6& w_e,
                            const VecX& x) {
  PlantStepper stepper(plant);
  MatX J;
  jacobian(x, [&](const VecX& y, VecX& next) {
    next = y;
    stepper.step(method, dt, tau, w_e, next);
  }, J);
  Eigen::VectorXcd mu;
  return eigenvalues(J, mu) ? mu.cwiseAbs().maxCoeff() : std::numeric_limits<double>::infinity();
}

double plant_growth_rate(Plant& plant, const VecX& tau, const Vec6& w_e, const VecX& x) {
  MatX J;
  jacobian(x, [&](const VecX& y, VecX& dy) { plant.derivatives(y, tau, w_e, dy); }, J);
  Eigen::VectorXcd lambda;
  return eigenvalues(J, lambda) ? lambda.real().maxCoeff() : std::numeric_limits<double>::infinity();
}

bool step_is_stable(Plant& plant, Integrator method, double dt, const VecX& tau, const Vec6& w_e, const VecX& x) {
  const double growth = std::max(0.0, plant_growth_rate(plant, tau, w_e, x));
  return step_spectral_radius(plant, method, dt, tau, w_e, x) <= std::exp(dt * growth) + kStableGrowth;
}

double largest_stable_step(Plant& plant, Integrator method, double dt_max, const VecX& tau, const Vec6& w_e,
                           const VecX& x) {
  if (step_is_stable(plant, method, dt_max, tau, w_e, x)) return dt_max;
  double lo = 1e-9 * dt_max, hi = dt_max;  // hi unstable
  if (!step_is_stable(plant, method, lo, tau, w_e, x)) return 0.0;
  while (hi > 1.01 * lo) {
    const double mid = std::sqrt(lo * hi);
    (step_is_stable(plant, method, mid, tau, w_e, x) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace cdpr
