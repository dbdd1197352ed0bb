// The elastic cable, one law for every plant (the built-in plant, the MuJoCo loop's tendons, an
// exported MuJoCo model): with unstrained length l0_i and extra length l_extra,i (drum to exit
// point), cable i is a spring of stiffness
//     k_i = E S / (l0_i + l_extra,i), in series with the frame's spring at its exit point
//     (robot.hpp's series_stiffness; a rigid frame leaves k_i as it is),
// in parallel with a damper c_i = 2 zeta sqrt(k_i m) (zeta: the damping ratio, m: the platform's
// mass), and it cannot push (a dead band): with elongation e_i = l_i - l0_i,
//     t_i = max(0, k_i e_i + c_i de_i/dt)  for e_i > 0,   t_i = 0 for e_i <= 0 (slack).
// The scalar rules take doubles or Eigen arrays alike (the plant evaluates two cables at a time).
#pragma once
#include <cmath>

#include "cdpr/core/status.hpp"
#include "cdpr/model/robot.hpp"

namespace cdpr {

namespace cable_law_detail {
inline double at_least_zero(double x) { return x > 0.0 ? x : 0.0; }
inline double smaller(double a, double b) { return b < a ? b : a; }
template <typename A>
auto at_least_zero(const Eigen::ArrayBase<A>& x) {
  return x.derived().max(0.0);
}
template <typename A, typename B>
auto smaller(const Eigen::ArrayBase<A>& a, const Eigen::ArrayBase<B>& b) {
  return a.derived().min(b.derived());
}
}  // namespace cable_law_detail

// k_i = E S / (l0_i + l_extra,i).
template <typename T>
T cable_stiffness(const T& ES, const T& l0, const T& l_extra) {
  return ES / (l0 + l_extra);
}

// The factor 2 zeta sqrt(m) of c_i = 2 zeta sqrt(k_i m), the same for every cable.
inline double cable_damping_factor(double damping_ratio, double mass) { return 2.0 * damping_ratio * std::sqrt(mass); }

// c_i = factor sqrt(k_i), factor = cable_damping_factor(zeta, m).
template <typename T>
T cable_damping(double factor, const T& stiffness) {
  using std::sqrt;
  return factor * sqrt(stiffness);
}

// t_i from the spring, the damper and the elongation e and its rate (file comment). Branch-free:
// the dead band is min(pull, 1e300 max(e, 0)), 0 for e <= 0 and the pull itself for any
// elongation above 1e-290 m (a branch would run an array one cable at a time). A NaN elongation
// gives no defined tension (0 or NaN): the loops check that the state stays finite instead.
template <typename T>
T cable_tension(const T& stiffness, const T& damping, const T& e, const T& e_dot) {
  using namespace cable_law_detail;
  return smaller(at_least_zero(stiffness * e + damping * e_dot), 1e300 * at_least_zero(e));
}

// The unstrained length at which a cable of length l carries tension t at rest: k (l - l0) = t
// solved for l0, l0 = (E S (l - t c) - t l_extra) / (E S + t) (E S + t > 0), c the frame's
// compliance at the exit point (0 for a rigid frame: the frame's spring takes t c of l - l0).
inline double cable_rest_length(double ES, double l_extra, double length, double tension, double compliance) {
  return (ES * (length - tension * compliance) - tension * l_extra) / (ES + tension);
}

// The elongation under tension t of a cable at unstrained length l0: t / k_i, which is the
// stretch of one metre of cable, t / E S, times the cable's spring length l0 + l_extra, plus the
// frame's give t c at the exit point (c its compliance, 0 for a rigid frame).
inline double cable_stretch_per_metre(double ES, double tension) { return tension / ES; }
inline double cable_stretch(double stretch_per_metre, double l0, double l_extra, double frame_give) {
  return stretch_per_metre * (l0 + l_extra) + frame_give;
}

// Every cable's unstrained length at which, of length lengths_i, it carries tensions_i at rest
// (cable_rest_length), into l0 (resized to m). InvalidInput for sizes, non-finite values or a
// tension at or below -E S. Allocation-free for an l0 of size m.
Status cable_rest_lengths(const Robot& robot, const VecX& lengths, const VecX& tensions, VecX& l0);
// Every cable's k_i at the unstrained lengths l0 (m each), into stiffness.
void cable_stiffness(const Robot& robot, const Eigen::Ref<const VecX>& l0, Eigen::Ref<VecX> stiffness);
// Every cable's c_i = 2 zeta sqrt(k_i m) for the stiffnesses k (m each), into damping.
void cable_damping(const Robot& robot, double damping_ratio, const Eigen::Ref<const VecX>& stiffness,
                   Eigen::Ref<VecX> damping);

}  // namespace cdpr
