// Reads a robot file with cdpr::load_robot_file and prints the validated description as JSON
// (numbers in full precision), or the error on stderr with exit status 2: what
// tests/test_cpp_robot_files.py compares with Python's loader.
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>
#include <string>

#include "cdpr/model/robot_file.hpp"

namespace {

void print_numbers(const double* v, long n) {
  std::printf("[");
  // JSON has no infinity: 1e999, which a JSON reader takes as one (a rigid frame's stiffness).
  for (long k = 0; k < n; ++k)
    std::isinf(v[k]) ? std::printf("%s%s1e999", k ? ", " : "", v[k] < 0 ? "-" : "")
                     : std::printf("%s%.17g", k ? ", " : "", v[k]);
  std::printf("]");
}

template <typename M>
void field(const char* name, const M& m, bool last = false) {
  std::printf("\"%s\": ", name);
  const cdpr::MatX copy = m;  // column-major: points are columns
  print_numbers(copy.data(), static_cast<long>(copy.size()));
  std::printf(last ? "\n" : ",\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cdpr_robot_file_dump ROBOT.yaml\n");
    return 2;
  }
  try {
    const cdpr::Robot robot = cdpr::load_robot_file(argv[1]);
    const cdpr::RobotDescription& d = robot.description();
    const cdpr::WinchParameters& w = d.winch;
    std::printf("{\"name\": \"%s\", \"motion_pattern\": \"%s\",\n", d.name.c_str(), cdpr::to_string(d.pattern));
    field("exit_points", d.exit_points);
    field("anchor_points", d.anchor_points);
    field("t_min", d.t_min);
    field("t_max", d.t_max);
    field("ES", d.ES);
    field("l_extra", d.l_extra);
    field("pulley_radius", d.pulley_radius);
    field("pulley_axis", d.pulley_axis);
    field("frame_stiffness", d.frame_stiffness);
    field("mass", cdpr::VecX::Constant(1, d.mass));
    field("com", d.com);
    field("inertia", d.inertia);
    field("gravity", d.gravity);
    field("home_pose", cdpr::VecX(d.home_pose));
    cdpr::VecX winch(std::size(cdpr::kWinchFields));  // in kWinchFields' order (cdpr._core.WINCH_FIELDS)
    for (std::size_t k = 0; k < std::size(cdpr::kWinchFields); ++k) winch(k) = w.*(cdpr::kWinchFields[k].member);
    field("winch", winch, true);
    std::printf("}\n");
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
