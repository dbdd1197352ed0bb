// One-dimensional searches the solvers share: bisection of a monotone predicate, bisection on a
// sign change, golden-section search. Header-only and allocation-free; the callers pass what to
// evaluate as a function object.
#pragma once
#include <cmath>

namespace cdpr {

// The least x in [lo, hi] at which a monotone predicate holds, to `resolution`: holds(hi) is
// assumed, holds(lo) not; at most 200 halvings. The result is from above (holds there when it
// holds at hi).
template <typename Holds>
double bisect_threshold(double lo, double hi, double resolution, Holds&& holds) {
  for (int it = 0; it < 200 && hi - lo > resolution; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (holds(mid))
      hi = mid;
    else
      lo = mid;
  }
  return hi;
}

// A zero of f between pos (f > 0) and neg (f < 0), points of any type with a midpoint 0.5 (a + b)
// (a number, an Eigen vector along a segment): halves until distance(pos, neg) <= tol, at most
// 200 times; stops at an exact zero, and where f cannot be evaluated (evaluate(p, value) false).
// Returns the midpoint of the last bracket.
template <typename Point, typename Evaluate, typename Distance>
Point bisect_sign_change(Point pos, Point neg, double tol, Evaluate&& evaluate, Distance&& distance) {
  for (int it = 0; it < 200 && distance(pos, neg) > tol; ++it) {
    const Point mid = 0.5 * (pos + neg);
    double value;
    if (!evaluate(mid, value)) break;
    if (value == 0.0) {
      pos = neg = mid;
      break;
    }
    (value > 0.0 ? pos : neg) = mid;
  }
  return 0.5 * (pos + neg);
}

// Golden-section search for the minimum of f on [lo, hi] (f unimodal there), one evaluation per
// step, until the bracket times `unit` (what a unit of x measures) is below tol. Returns the
// midpoint of the last bracket.
template <typename F>
double golden_section_minimum(double lo, double hi, double unit, double tol, F&& f) {
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);  // the golden ratio's inverse
  double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  while ((hi - lo) * unit > tol) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - phi * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + phi * (hi - lo);
      f2 = f(x2);
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace cdpr
