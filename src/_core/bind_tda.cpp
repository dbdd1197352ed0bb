// Tension distribution: the feasible set, every TDA method (single pose and batched over a path).
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "cdpr/tda/feasible_set.hpp"
#include "cdpr/tda/solutions.hpp"
#include "cdpr/tda/tension_distribution.hpp"

namespace nb = nanobind;
using namespace cdpr;
using namespace cdpr_py;

namespace {

std::string method_names() {
  std::string names;
  for (int k = 0; k < kTdaMethodCount; ++k) names += std::string(k ? ", " : "") + to_string(static_cast<TdaMethod>(k));
  return names;
}

TdaMethod method_from(const std::string& name) {
  TdaMethod m;
  if (!tda_method_from_string(name.c_str(), m))
    raise_value("method: unknown method '" + name + "' (expected one of " + method_names() + ")");
  return m;
}

// Binds a settings struct field by field, recording the field names: the option table of a
// method (cdpr.solve's options, the CLI's --option) is read from here.
template <typename S>
struct SettingsBinder {
  nb::class_<S> cls;
  nb::list names;
  template <typename T>
  SettingsBinder& field(const char* name, T S::*member) {
    cls.def_rw(name, member);
    names.append(name);
    return *this;
  }
  template <typename Get, typename Set>
  SettingsBinder& property(const char* name, Get get, Set set) {
    cls.def_prop_rw(name, get, set);
    names.append(name);
    return *this;
  }
};

void check_size(const VecX& v, int n, const char* what) {
  if (v.size() != n) raise_value(std::string(what) + ": expected " + std::to_string(n) + " values, got " + std::to_string(v.size()));
}

// The pose and the wrench a solve reads in place: n values each.
void check_pose_and_wrench(const Robot& robot, const Eigen::Ref<const VecX>& pose, const Eigen::Ref<const VecX>& w_e) {
  if (pose.size() != robot.dof() || w_e.size() != robot.dof())
    raise_value("pose and wrench: expected " + std::to_string(robot.dof()) + " values each");
}

// The results as read-only classes, their arrays views of the result's own storage.
void bind_results(nb::module_& m) {
  nb::class_<TdaResult>(m, "TdaResult")
      .def_prop_ro("status", [](const TdaResult& r) { return to_string(r.status); })
      .def_prop_ro("message", [](const TdaResult& r) { return r.message; })
      .def_prop_ro("tensions", [](const TdaResult& r) { return vector_view(r.tensions, nb::find(r)); })
      .def_ro("iterations", &TdaResult::iterations)
      .def_ro("residual", &TdaResult::residual)
      .def_ro("bound_violation", &TdaResult::bound_violation);
  nb::class_<SotdaResult>(m, "SotdaResult")
      .def_prop_ro("status", [](const SotdaResult& r) { return to_string(r.status); })
      .def_prop_ro("message", [](const SotdaResult& r) { return r.message; })
      .def_prop_ro("direction", [](const SotdaResult& r) { return vector_view(r.direction, nb::find(r)); })
      .def_prop_ro("point_so", [](const SotdaResult& r) { return vector_view(r.point_so, nb::find(r)); })
      .def_prop_ro("point_is", [](const SotdaResult& r) { return vector_view(r.point_is, nb::find(r)); })
      .def_prop_ro("point_bary", [](const SotdaResult& r) { return vector_view(r.point_bary, nb::find(r)); })
      .def_prop_ro("tensions_so", [](const SotdaResult& r) { return vector_view(r.tensions_so, nb::find(r)); })
      .def_prop_ro("tensions_is", [](const SotdaResult& r) { return vector_view(r.tensions_is, nb::find(r)); })
      .def_prop_ro("tensions_bary", [](const SotdaResult& r) { return vector_view(r.tensions_bary, nb::find(r)); })
      .def_prop_ro("displacement_so", [](const SotdaResult& r) { return vector_view(r.displacement_so, nb::find(r)); })
      .def_prop_ro("displacement_is", [](const SotdaResult& r) { return vector_view(r.displacement_is, nb::find(r)); })
      .def_prop_ro("displacement_bary", [](const SotdaResult& r) { return vector_view(r.displacement_bary, nb::find(r)); })
      .def_ro("directional_displacement_so", &SotdaResult::directional_displacement_so)
      .def_ro("directional_displacement_is", &SotdaResult::directional_displacement_is)
      .def_ro("directional_displacement_bary", &SotdaResult::directional_displacement_bary)
      .def_ro("count", &SotdaResult::count)
      .def_prop_ro("candidate_points", [](const SotdaResult& r) { return columns_as_rows(r.candidate_points, nb::find(r)); })
      .def_prop_ro("candidate_tensions",
                   [](const SotdaResult& r) { return columns_as_rows(r.candidate_tensions, nb::find(r)); })
      .def_prop_ro("candidate_directional_displacements", [](const SotdaResult& r) { return vector_view(r.candidate_directional_displacements, nb::find(r)); })
      .def_ro("chosen", &SotdaResult::chosen)
      .def_ro("fallback_used", &SotdaResult::fallback_used)
      .def_ro("residual", &SotdaResult::residual)
      .def_prop_ro("small_wrench", [](const SotdaResult& r) { return vector_view(r.small_wrench, nb::find(r)); })
      .def_ro("small_wrench_assumed", &SotdaResult::small_wrench_assumed);
  nb::class_<TdaSolution>(m, "TdaSolution")
      .def_prop_ro("method", [](const TdaSolution& s) { return to_string(s.method); })
      .def_ro("result", &TdaSolution::result)
      .def_prop_ro(
          "sotda", [](const TdaSolution& s) { return s.has_sotda ? &s.sotda : nullptr; }, nb::rv_policy::reference_internal)
      .def_ro("margin", &TdaSolution::margin);
  nb::class_<FeasibleSet>(m, "FeasibleSet")
      .def_prop_ro("status", [](const FeasibleSet& s) { return to_string(s.status); })
      .def_prop_ro("message", [](const FeasibleSet& s) { return s.message; })
      .def_prop_ro("t0", [](const FeasibleSet& s) { return vector_view(s.t0, nb::find(s)); })
      .def_prop_ro("N", [](const FeasibleSet& s) { return matrix_view(s.N, nb::find(s)); })
      .def_prop_ro("f", [](const FeasibleSet& s) { return vector_view(s.f, nb::find(s)); })
      .def_prop_ro("vertices", [](const FeasibleSet& s) { return columns_as_rows(s.vertices, nb::find(s)); })
      .def_prop_ro("vertex_tensions", [](const FeasibleSet& s) { return columns_as_rows(s.vertex_tensions, nb::find(s)); })
      .def_prop_ro("active", [](const FeasibleSet& s) { return columns_as_rows(s.active, nb::find(s)); })
      .def_prop_ro("bounds", [](const FeasibleSet& s) { return columns_as_rows(s.bounds, nb::find(s)); })
      .def_prop_ro("barycenter", [](const FeasibleSet& s) { return vector_view(s.barycenter, nb::find(s)); })
      .def_prop_ro("barycenter_tensions",
                   [](const FeasibleSet& s) { return vector_view(s.barycenter_tensions, nb::find(s)); })
      .def_prop_ro("shape", [](const FeasibleSet& s) { return to_string(s.shape); })
      .def_ro("area", &FeasibleSet::area)
      .def_ro("dimension", &FeasibleSet::dimension)
      .def_ro("volume", &FeasibleSet::volume);
  nb::class_<PathSolution>(m, "PathSolution")
      .def_prop_ro("tensions", [](const PathSolution& p) { return columns_as_rows(p.tensions, nb::find(p)); })
      .def_prop_ro("residual", [](const PathSolution& p) { return vector_view(p.residual, nb::find(p)); })
      .def_prop_ro("bound_violation", [](const PathSolution& p) { return vector_view(p.bound_violation, nb::find(p)); })
      .def_prop_ro("directional_displacement",
                   [](const PathSolution& p) { return vector_view(p.directional_displacement, nb::find(p)); })
      .def_prop_ro("iterations", [](const PathSolution& p) { return vector_view(p.iterations, nb::find(p)); })
      .def_prop_ro("status_code", [](const PathSolution& p) {
        static_assert(sizeof(Status) == sizeof(int), "Status codes are read as int");
        return View1<int>(reinterpret_cast<const int*>(p.status.data()), {p.status.size()}, nb::find(p));
      })
      .def_prop_ro("message_index", [](const PathSolution& p) { return vector_view(p.message_index, nb::find(p)); })
      .def_prop_ro("messages", [](const PathSolution& p) {
        nb::list texts;
        for (const char* text : p.messages) texts.append(text);
        return nb::tuple(texts);
      });
}

struct PyTda {
  PyTda(const Robot& robot, int capacity) : robot(robot), tda(robot, capacity) {}
  const Robot& robot;
  TensionDistribution tda;
};

}  // namespace

void bind_tda(nb::module_& m) {
  nb::dict fields;  // settings group -> its option names
  {
    SettingsBinder<SotdaSettings> b{nb::class_<SotdaSettings>(m, "SotdaSettings").def(nb::init<>())};
    b.field("nu", &SotdaSettings::nu)
        .field("direction", &SotdaSettings::direction)
        .property(
            "small_wrench", [](const SotdaSettings& s) { return VecX(s.small_wrench); },
            [](SotdaSettings& s, const VecX& v) {
              if (v.size() > kMaxDof) raise_value("small_wrench: at most 6 values");
              s.small_wrench = v;
            })
        .property(
            "mode", [](const SotdaSettings& s) { return std::string(to_string(s.mode)); },
            [](SotdaSettings& s, const std::string& name) {
              if (!sotda_mode_from_string(name.c_str(), s.mode))
                raise_value("mode: unknown SOTDA mode '" + name + "' (expected vertices, all_vertices, grid or optimal)");
            })
        .field("grid", &SotdaSettings::grid)
        .field("optimal_tolerance", &SotdaSettings::optimal_tolerance);
    fields["sotda"] = b.names;
  }
  {
    SettingsBinder<QpSettings> b{nb::class_<QpSettings>(m, "QpSettings").def(nb::init<>())};
    b.field("max_iterations", &QpSettings::max_iterations).field("tolerance", &QpSettings::tolerance);
    fields["qp"] = b.names;
  }
  {
    SettingsBinder<LpSettings> b{nb::class_<LpSettings>(m, "LpSettings").def(nb::init<>())};
    b.field("max_iterations", &LpSettings::max_iterations).field("tolerance", &LpSettings::tolerance);
    fields["lp"] = b.names;
  }
  {
    SettingsBinder<DykstraSettings> b{nb::class_<DykstraSettings>(m, "DykstraSettings").def(nb::init<>())};
    b.field("max_iterations", &DykstraSettings::max_iterations)
        .field("tolerance", &DykstraSettings::tolerance)
        .field("feasibility_tolerance", &DykstraSettings::feasibility_tolerance)
        .field("t_ref", &DykstraSettings::t_ref);
    fields["dykstra"] = b.names;
  }
  {
    SettingsBinder<GradientSettings> b{nb::class_<GradientSettings>(m, "GradientSettings").def(nb::init<>())};
    b.field("p", &GradientSettings::p)
        .field("max_iterations", &GradientSettings::max_iterations)
        .field("tolerance", &GradientSettings::tolerance);
    fields["gradient"] = b.names;
  }
  {
    SettingsBinder<PunctureSettings> b{nb::class_<PunctureSettings>(m, "PunctureSettings").def(nb::init<>())};
    b.field("use_improved_closed_form", &PunctureSettings::use_improved_closed_form);
    fields["puncture"] = b.names;
  }
  nb::class_<TdaSettings>(m, "TdaSettings")
      .def(nb::init<>())
      .def_rw("sotda", &TdaSettings::sotda)
      .def_rw("qp", &TdaSettings::qp)
      .def_rw("lp", &TdaSettings::lp)
      .def_rw("dykstra", &TdaSettings::dykstra)
      .def_rw("gradient", &TdaSettings::gradient)
      .def_rw("puncture", &TdaSettings::puncture);
  // The method table: names in enum order, and each method's settings group and option names.
  nb::list methods;
  nb::dict options;
  for (int k = 0; k < kTdaMethodCount; ++k) {
    const TdaMethod method = static_cast<TdaMethod>(k);
    methods.append(to_string(method));
    const std::string group = settings_group(method);
    options[to_string(method)] = nb::make_tuple(group, group.empty() ? nb::list() : nb::list(fields[group.c_str()]));
  }
  m.attr("METHODS") = nb::tuple(methods);
  m.attr("METHOD_OPTIONS") = options;
  nb::list modes;
  for (SotdaMode mode : {SotdaMode::Vertices, SotdaMode::AllVertices, SotdaMode::Grid, SotdaMode::Optimal})
    modes.append(to_string(mode));
  m.attr("SOTDA_MODES") = nb::tuple(modes);
  nb::list statuses;
  for (int code = 0; code <= static_cast<int>(Status::InvalidInput); ++code) statuses.append(to_string(static_cast<Status>(code)));
  m.attr("STATUSES") = nb::tuple(statuses);
  m.attr("FEASIBILITY_TOLERANCE") = kFeasibilityTolerance;

  bind_results(m);
  m.def("feasible_set", [](const Robot& robot, const VecX& pose, const VecX& w_e) {
    return std::make_unique<FeasibleSet>(feasible_set(robot, pose, w_e));
  }, nb::arg("robot"), nb::arg("pose"), nb::arg("wrench"));

  nb::class_<PyTda>(m, "TensionDistribution")
      .def(nb::init<const Robot&, int>(), nb::arg("robot"), nb::arg("sotda_capacity"), nb::keep_alive<1, 2>())
      // One solve by the method of index `method` (in METHODS), its whole answer kept.
      .def("solve",
           [](PyTda& self, int method, const Eigen::Ref<const VecX>& pose, const Eigen::Ref<const VecX>& w_e,
              const TdaSettings& s) {
             if (method < 0 || method >= kTdaMethodCount) raise_value("method: index out of range");
             check_pose_and_wrench(self.robot, pose, w_e);
             auto out = std::make_unique<TdaSolution>();
             solve(self.tda, static_cast<TdaMethod>(method), VecN(pose), VecN(w_e), s, *out);
             return out;
           },
           nb::arg("method"), nb::arg("pose"), nb::arg("w_e"), nb::arg("settings"))
      // The time per call of `calls` solves in a C++ loop (s), the GIL released: what the call
      // costs without Python (cdpr bench's "cdpr-cpp" records).
      .def("time_solve",
           [](PyTda& self, const std::string& method, const VecX& pose, const VecX& w_e, const TdaSettings& s,
              int calls) {
             const TdaMethod tm = method_from(method);
             check_size(pose, self.robot.dof(), "pose");
             check_size(w_e, self.robot.dof(), "wrench");
             if (calls < 1) raise_value("calls: expected at least 1");
             const VecN q(pose), w(w_e);
             TdaResult res(self.robot.n_cables());
             double sink = 0.0;
             nb::gil_scoped_release release;
             const auto start = std::chrono::steady_clock::now();
             for (int k = 0; k < calls; ++k) {
               self.tda.solve(tm, q, w, s, res);
               sink += res.tensions(0);
             }
             const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
             volatile double keep = sink;  // the loop's results are used
             (void)keep;
             return elapsed.count() / calls;
           })
      // One method along a path: poses and wrenches (N, n), read in place.
      .def("solve_path", [](PyTda& self, const std::string& method, const In2& poses, const In2& wrenches,
                            const TdaSettings& s) {
        const size_t N = poses.shape(0), n = self.robot.dof();
        if (poses.shape(1) != n || wrenches.shape(1) != n || wrenches.shape(0) != N)
          raise_value("poses and wrenches: expected two (N, " + std::to_string(n) + ") arrays");
        auto out = std::make_unique<PathSolution>();
        const Eigen::Map<const MatX> q(poses.data(), n, N), w(wrenches.data(), n, N);  // (N, n) C order: n x N
        solve_path(self.tda, method_from(method), q, w, s, *out);
        return out;
      });
}
