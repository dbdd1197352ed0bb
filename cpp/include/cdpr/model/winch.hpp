// The winch of every cable: drum, gearbox and motor (part of the robot's description). The cable
// tension a motor can hold is G torque_limit / r (max_tension).
#pragma once

namespace cdpr {

struct WinchParameters {
  double drum_radius = 0.045;        // r (m)
  double gear_ratio = 5.0;           // G: motor turns per drum turn
  // Inertias: ROWC's motor and drum are not published beyond 2.6 N m and 2100 rpm; these are
  // ASSUMED typical values (a ~0.75 kW servo rotor; a 0.5 kg drum of 45 mm radius). They matter:
  // with encoder feedback, a much lighter winch lets cable-stretch changes look like fast motion
  // to the D term, and the loop goes unstable (see docs/simulation.md).
  double rotor_inertia = 1.5e-4;     // kg m^2 at the motor
  double drum_inertia = 5.0e-4;      // kg m^2 at the drum
  double viscous_friction = 0.0;     // N m s / rad at the drum
  double coulomb_friction = 0.0;     // N m at the drum
  double coulomb_smoothing = 1e-2;   // rad/s: tanh width of the Coulomb term
  double torque_limit = 2.6;         // N m at the motor (ROWC nominal)
  double speed_limit = 2100.0 * 2.0 * 3.14159265358979323846 / 60.0;  // rad/s at the motor (2100 rpm)
};

// The fields by their robot-file names (the winch section's keys), in declaration order: the one
// list, read by the C++ loader (robot_file.cpp) and by the bindings (cdpr.WinchParameters).
struct WinchField {
  const char* name;
  double WinchParameters::*member;
};
inline constexpr WinchField kWinchFields[] = {
    {"drum_radius", &WinchParameters::drum_radius},
    {"gear_ratio", &WinchParameters::gear_ratio},
    {"rotor_inertia", &WinchParameters::rotor_inertia},
    {"drum_inertia", &WinchParameters::drum_inertia},
    {"viscous_friction", &WinchParameters::viscous_friction},
    {"coulomb_friction", &WinchParameters::coulomb_friction},
    {"coulomb_smoothing", &WinchParameters::coulomb_smoothing},
    {"torque_limit", &WinchParameters::torque_limit},
    {"speed_limit", &WinchParameters::speed_limit},
};
static_assert(sizeof(kWinchFields) / sizeof(kWinchFields[0]) * sizeof(double) == sizeof(WinchParameters),
              "every field of WinchParameters is in kWinchFields");

// The cable tension at which the motor saturates: G torque_limit / r (N).
inline double max_tension(const WinchParameters& w) { return w.gear_ratio * w.torque_limit / w.drum_radius; }

// What is wrong with the parameters (the field, named as in a robot file's winch section), or
// nullptr: r, G, speed_limit and coulomb_smoothing must be > 0, inertias, frictions and
// torque_limit >= 0, all finite.
const char* winch_error(const WinchParameters& w);

}  // namespace cdpr
