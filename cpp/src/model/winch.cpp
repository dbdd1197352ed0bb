#include "cdpr/model/winch.hpp"

#include <cmath>

namespace cdpr {

const char* winch_error(const WinchParameters& w) {
  auto bad = [](double x, bool positive) { return !std::isfinite(x) || (positive ? !(x > 0.0) : !(x >= 0.0)); };
  if (bad(w.drum_radius, true)) return "winch.drum_radius: must be a finite number > 0 (m)";
  if (bad(w.gear_ratio, true)) return "winch.gear_ratio: must be a finite number > 0";
  if (bad(w.rotor_inertia, false)) return "winch.rotor_inertia: must be a finite number >= 0 (kg m^2)";
  if (bad(w.drum_inertia, false)) return "winch.drum_inertia: must be a finite number >= 0 (kg m^2)";
  if (bad(w.viscous_friction, false)) return "winch.viscous_friction: must be a finite number >= 0 (N m s/rad)";
  if (bad(w.coulomb_friction, false)) return "winch.coulomb_friction: must be a finite number >= 0 (N m)";
  if (bad(w.coulomb_smoothing, true)) return "winch.coulomb_smoothing: must be a finite number > 0 (rad/s)";
  if (bad(w.torque_limit, false)) return "winch.torque_limit: must be a finite number >= 0 (N m)";
  if (bad(w.speed_limit, true)) return "winch.speed_limit: must be a finite number > 0 (rad/s)";
  return nullptr;
}

}  // namespace cdpr
