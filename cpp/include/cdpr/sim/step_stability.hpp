// Whether the plant's fixed integration step is stable at a state. The step's map x -> step(x)
// is linearised there (central differences of PlantStepper::step, for a constant motor command
// and external wrench: exactly the integrator that runs, RK4 or semi-implicit Euler), and so are
// the plant's own dynamics (of Plant::derivatives). The step is stable when no mode of the map
// grows faster than the fastest mode of the plant itself: spectral radius of the map <=
// exp(dt max(0, max Re lambda)) + kStableGrowth, lambda the eigenvalues of the dynamics. (With
// the winches free and the motor torques held, the plant alone can be unstable, a few percent
// per millisecond, which its controller corrects; a step too long for a stiff mode multiplies
// that mode by 2 to 100 at every step.) Stiff cables on a light platform, or cable damping
// c_i = 2 zeta sqrt(k_i m) on a small inertia, can need a step far below the default.
// Set-up only (allocates); not for a real-time loop.
#pragma once
#include "cdpr/sim/plant.hpp"

namespace cdpr {

// The margin of the test above (the differences' round-off stays far below it).
constexpr double kStableGrowth = 1e-6;

// The spectral radius of d step(x) / dx at x for the step dt.
double step_spectral_radius(Plant& plant, Integrator method, double dt, const VecX& tau, const Vec6& w_e,
                            const VecX& x);

// max Re lambda over the eigenvalues of d derivatives(x) / dx: the plant's fastest growth (1/s;
// <= 0 when it is stable at x).
double plant_growth_rate(Plant& plant, const VecX& tau, const Vec6& w_e, const VecX& x);

// Whether the step dt is stable at x (file comment).
bool step_is_stable(Plant& plant, Integrator method, double dt, const VecX& tau, const Vec6& w_e, const VecX& x);

// The largest stable step in (0, dt_max] at x, to 1 % (bisection on a geometric scale); dt_max
// when that is stable, 0 when no step above 1e-9 dt_max is.
double largest_stable_step(Plant& plant, Integrator method, double dt_max, const VecX& tau, const Vec6& w_e,
                           const VecX& x);

}  // namespace cdpr
