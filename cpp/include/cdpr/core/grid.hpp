// A grid x grid meshgrid over a 2-D box, the one place its points are written (SOTDA's Grid mode
// and the Optimal mode's interior samples).
#pragma once
#include <Eigen/Core>

namespace cdpr {

// Calls visit(p) for p = lo + (hi - lo) .* (gx, gy) / (grid - 1), gy outer, gx inner, over
// 0..grid-1 with the box's border, 1..grid-2 without it.
template <typename Visit>
void for_each_grid_point(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int grid, bool border,
                         Visit&& visit) {
  const int first = border ? 0 : 1, end = border ? grid : grid - 1;
  for (int gy = first; gy < end; ++gy)
    for (int gx = first; gx < end; ++gx)
      visit(Eigen::Vector2d(lo(0) + (hi(0) - lo(0)) * gx / (grid - 1), lo(1) + (hi(1) - lo(1)) * gy / (grid - 1)));
}

}  // namespace cdpr
