// The workspace evaluator over a batch of poses, run without the GIL so that threads evaluate
// batches side by side (each thread its own evaluator: the C++ object holds its buffers).
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "cdpr/workspace/workspace.hpp"

namespace nb = nanobind;
using namespace cdpr;
using namespace cdpr_py;

namespace {

struct PyWorkspace {
  PyWorkspace(const Robot& robot) : robot(robot), evaluator(robot) {}
  const Robot& robot;
  WorkspaceEvaluator evaluator;
};

// Every output of a batch, in the order of WorkspacePoint's fields.
constexpr const char* kQuantities[] = {"margin",
                                       "closure",
                                       "set_size",
                                       "k_min",
                                       "k_condition",
                                       "directional_displacement_bary",
                                       "directional_displacement_so",
                                       "directional_displacement_is",
                                       "so_gain",
                                       "rule_gap"};

nb::dict evaluate(PyWorkspace& self, const In2& poses, const In2& wrenches, const In1& load,
                  const WorkspaceSettings& settings) {
  const size_t N = poses.shape(0), n = self.robot.dof();
  if (poses.shape(1) != n) raise_value("poses: expected an (N, " + std::to_string(n) + ") array");
  if (wrenches.shape(1) != n || wrenches.shape(0) < 1)
    raise_value("wrenches: expected a (k, " + std::to_string(n) + ") array with k >= 1");
  if (load.shape(0) != n) raise_value("load: expected " + std::to_string(n) + " values");
  const size_t k = wrenches.shape(0);
  MatX W(n, k);  // one wrench per column
  for (size_t j = 0; j < k; ++j) W.col(j) = row_x(wrenches, j);
  const VecN w_load = Eigen::Map<const VecN>(load.data(), n);
  constexpr size_t kCount = sizeof(kQuantities) / sizeof(kQuantities[0]);
  std::vector<Array> arrays;
  for (size_t q = 0; q < kCount; ++q) arrays.push_back(new_array({N}));
  Eigen::Matrix<int8_t, Eigen::Dynamic, 1> feasible(N), status(N);
  Eigen::Matrix<int32_t, Eigen::Dynamic, 1> limiting(N), message_code(N);
  std::vector<const char*> messages;
  {
    nb::gil_scoped_release release;
    WorkspacePoint p;
    std::vector<double*> out(kCount);
    for (size_t q = 0; q < kCount; ++q) out[q] = data(arrays[q]);
    for (size_t i = 0; i < N; ++i) {
      self.evaluator.evaluate(row_n(poses, i), W, w_load, settings, p);
      const double values[kCount] = {p.margin,
                                     p.closure,
                                     p.set_size,
                                     p.k_min,
                                     p.k_condition,
                                     p.directional_displacement_bary,
                                     p.directional_displacement_so,
                                     p.directional_displacement_is,
                                     p.so_gain,
                                     p.rule_gap};
      for (size_t q = 0; q < kCount; ++q) out[q][i] = values[q];
      feasible(i) = p.feasible;
      status(i) = static_cast<int8_t>(p.status);
      limiting(i) = p.limiting_wrench;
      const auto seen = std::find(messages.begin(), messages.end(), p.message);
      message_code(i) = static_cast<int32_t>(seen - messages.begin());
      if (seen == messages.end()) messages.push_back(p.message);
    }
  }
  nb::dict result;
  for (size_t q = 0; q < kCount; ++q) result[kQuantities[q]] = arrays[q];
  result["feasible"] = nb::cast(std::move(feasible));
  result["status_code"] = nb::cast(std::move(status));
  result["limiting_wrench"] = nb::cast(std::move(limiting));
  result["message_code"] = nb::cast(std::move(message_code));
  nb::list texts;
  for (const char* m : messages) texts.append(std::string(m));
  result["messages"] = texts;
  return result;
}

}  // namespace

void bind_workspace(nb::module_& m) {
  nb::class_<WorkspaceSettings>(m, "WorkspaceSettings")
      .def(nb::init<>())
      .def_rw("closure", &WorkspaceSettings::closure)
      .def_rw("set_size", &WorkspaceSettings::set_size)
      .def_rw("stiffness", &WorkspaceSettings::stiffness)
      .def_rw("sotda", &WorkspaceSettings::sotda)
      .def_rw("rule_gap", &WorkspaceSettings::rule_gap)
      .def_rw("sotda_settings", &WorkspaceSettings::sotda_settings)
      .def_rw("lp", &WorkspaceSettings::lp);
  nb::list names;
  for (const char* q : kQuantities) names.append(q);
  m.attr("WORKSPACE_OUTPUTS") = nb::tuple(names);
  m.attr("WORKSPACE_MAX_WRENCHES") = WorkspaceEvaluator::kMaxWrenches;
  nb::class_<PyWorkspace>(m, "WorkspaceEvaluator")
      .def(nb::init<const Robot&>(), nb::arg("robot"), nb::keep_alive<1, 2>())
      .def("evaluate", &evaluate, nb::arg("poses"), nb::arg("wrenches"), nb::arg("load"), nb::arg("settings"));
}
