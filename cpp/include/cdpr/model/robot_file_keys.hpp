// The keys of each section of a robot file (docs/robot-files.md): any other key is an error. The
// one list, read by the C++ loader (robot_file.cpp) and, through _core, by Python's loader.
#pragma once

namespace cdpr::robot_file_keys {

inline constexpr const char* kTop[] = {"name",      "description", "source",   "motion_pattern", "gravity",
                                       "home_pose", "defaults",    "platform", "cables",         "winch"};
inline constexpr const char* kDefaults[] = {"t_min", "t_max", "E", "S", "EA", "l_extra", "pulley", "frame_stiffness"};
inline constexpr const char* kPlatform[] = {"mass", "com", "inertia"};
inline constexpr const char* kCable[] = {"name", "exit_point", "anchor_point", "t_min", "t_max", "E", "S", "EA", "l_extra",
                                         "pulley", "frame_stiffness"};
// A cable's swivelling pulley (model/pulley.hpp), per cable or under defaults, key by key.
inline constexpr const char* kPulley[] = {"radius", "axis"};

}  // namespace cdpr::robot_file_keys
