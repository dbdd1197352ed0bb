// Robot files (docs/robot-files.md) read from C++: the same format and the same structural checks
// as Python's loader (cdpr.model.robot_file), the numbers then checked by Robot's constructor.
// Built when CMake finds yaml-cpp (CDPR_HAS_ROBOT_FILES is then defined); set-up code only.
#pragma once
#include <string>

#include "cdpr/model/robot.hpp"

namespace cdpr {

// The description a robot file holds. Throws std::invalid_argument with one line naming the file
// and the field ("rowc.yaml: cables[2].t_min: not given, and defaults has no t_min"), as Python's
// loader does; a file that cannot be read or parsed says so.
RobotDescription read_robot_file(const std::string& path);

// read_robot_file, validated: Robot(read_robot_file(path)).
Robot load_robot_file(const std::string& path);

}  // namespace cdpr
