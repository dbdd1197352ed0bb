#include <nanobind/eigen/dense.h>

#include "arrays.hpp"
#include "cdpr/core/pose.hpp"

namespace nb = nanobind;
using namespace cdpr;

void bind_pose(nb::module_& m) {
  m.def("rotation_from_rpy", &rotation_from_rpy, nb::arg("phi"), nb::arg("theta"), nb::arg("psi"),
        "R = Rz(psi) Ry(theta) Rx(phi)");
  m.def("rpy_from_rotation", &rpy_from_rotation, nb::arg("R"), "roll-pitch-yaw angles of R");
  m.def("rotation_from_quaternion", &rotation_from_quaternion, nb::arg("w"), nb::arg("x"), nb::arg("y"),
        nb::arg("z"), "rotation of the quaternion (w, x, y, z) normalised (I for zero)");
  m.def("quaternion_from_rotation", &quaternion_from_rotation, nb::arg("R"), "unit quaternion (w, x, y, z), w >= 0");
  m.def("exp_so3", &exp_so3, nb::arg("w"), "exp([w]x)");
  m.def("log_so3", &log_so3, nb::arg("R"), "rotation vector of R");
}
