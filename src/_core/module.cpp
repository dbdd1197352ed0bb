// cdpr._core: thin bindings of the C++ core (numpy in, numpy out, statuses as strings).
#include <nanobind/nanobind.h>

namespace nb = nanobind;

void bind_pose(nb::module_& m);
void bind_robot(nb::module_& m);
void bind_tda(nb::module_& m);
void bind_sim(nb::module_& m);
void bind_workspace(nb::module_& m);

NB_MODULE(_core, m) {
  m.doc() = "C++ core of cdpr (bindings; use the cdpr package, not this module directly)";
  bind_pose(m);
  bind_robot(m);
  bind_tda(m);
  bind_sim(m);
  bind_workspace(m);
}
