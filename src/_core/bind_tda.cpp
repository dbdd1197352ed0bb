// Tension distribution: the feasible set, every TDA method (single pose and batched over a path).
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <utility>
#include <vector>

#include "arrays.hpp"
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

// The feasible set at a pose: tension space, vertices, barycenter (any redundancy).
nb::dict feasible_set(const Robot& robot, const VecX& pose, const VecX& w_e) {
  check_size(pose, robot.dof(), "pose");
  check_size(w_e, robot.dof(), "wrench");
  Geometry g(robot);
  Status st = update_geometry(robot, VecN(pose), g);
  nb::dict out;
  out["status"] = std::string(to_string(st));
  if (st != Status::Ok) {
    out["message"] = std::string(st == Status::Singular ? "singular: a cable has zero length at this pose (no direction)"
                                                        : "invalid input: the pose has a non-finite coordinate");
    if (st == Status::Singular) out["f_only"] = VecX(-(VecN(w_e) + g.wg));  // the geometry is complete but for that cable
    return out;
  }
  const VecN f = -(VecN(w_e) + g.wg);
  BarycenterSolver solver(robot.dof(), robot.n_cables());
  TdaResult res(robot.n_cables());
  st = solver.solve(TdaProblem{g.W, f, robot.t_min(), robot.t_max()}, res);
  out["status"] = std::string(to_string(st));
  out["message"] = std::string(st == Status::Ok ? kNoMessage : res.message[0] ? res.message : default_message(st));
  out["t0"] = VecX(solver.tension_space().t0);
  out["N"] = MatX(solver.tension_space().N);
  out["f"] = VecX(f);
  out["barycenter"] = VecX(solver.barycenter());
  out["barycenter_tensions"] = VecX(res.tensions);
  const int k = solver.vertex_count(), r = robot.redundancy(), m = robot.n_cables();
  RowMatX vertices(k, std::max(r, 0)), tensions(k, m);
  VecX lam(std::max(r, 0));
  for (int v = 0; v < k; ++v) {
    solver.vertex(v, lam);
    vertices.row(v) = lam.transpose();
    for (int i = 0; i < m; ++i) tensions(v, i) = solver.vertex_tension(v, i);
  }
  out["vertices"] = nb::cast(std::move(vertices));
  out["tensions"] = nb::cast(std::move(tensions));
  if (r >= 3 && st == Status::Ok) {
    out["dimension"] = solver.polytope().dimension;
    out["volume"] = solver.polytope().volume;
  }
  if (r == 2) {
    const FeasiblePolygon& p = solver.polygon();
    out["shape"] = std::string(to_string(p.shape));
    out["area"] = p.area;
    Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> cables(k, 2), bounds(k, 2);
    for (int v = 0; v < k; ++v) {
      cables.row(v) = p.cables.col(v).transpose();
      bounds.row(v) = p.bounds.col(v).transpose();
    }
    out["cables"] = nb::cast(std::move(cables));
    out["bounds"] = nb::cast(std::move(bounds));
  }
  return out;
}

// solve_tuple's and solve_sotda's pose and wrench, read in place: n values each.
void check_pose_and_wrench(const Robot& robot, const Eigen::Ref<const VecX>& pose, const Eigen::Ref<const VecX>& w_e) {
  if (pose.size() != robot.dof() || w_e.size() != robot.dof())
    raise_value("pose and wrench: expected " + std::to_string(robot.dof()) + " values each");
}

struct PyTda {
  PyTda(const Robot& robot, int capacity) : robot(robot), tda(robot, capacity), result(robot.n_cables()) {}
  const Robot& robot;
  TensionDistribution tda;
  TdaResult result;  // solve_tuple's (its tensions are copied out)
};

}  // namespace

void bind_tda(nb::module_& m) {
  nb::dict fields;  // settings group -> its option names
  {
    SettingsBinder<SotdaSettings> b{nb::class_<SotdaSettings>(m, "SotdaSettings").def(nb::init<>())};
    b.field("nu", &SotdaSettings::nu)
        .field("direction", &SotdaSettings::direction)
        .property(
            "dwe", [](const SotdaSettings& s) { return VecX(s.dwe); },
            [](SotdaSettings& s, const VecX& v) {
              if (v.size() > kMaxDof) raise_value("dwe: at most 6 values");
              s.dwe = v;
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

  m.def("feasible_set", &feasible_set, nb::arg("robot"), nb::arg("pose"), nb::arg("wrench"));

  nb::class_<PyTda>(m, "TensionDistribution")
      .def(nb::init<const Robot&, int>(), nb::arg("robot"), nb::arg("sotda_capacity"), nb::keep_alive<1, 2>())
      // One solve, answered as a tuple (status code, message, residual, bound violation,
      // iterations, margin or NaN), the tensions written into an array: for a caller that needs no
      // SOTDA details (TensionDistribution.solve's path for every method but SOTDA).
      // The tensions go into `tensions`, a new float64 array of m values the caller made (numpy
      // makes one faster than a conversion from Eigen does).
      .def("solve_tuple",
           [](PyTda& self, int method, const Eigen::Ref<const VecX>& pose, const Eigen::Ref<const VecX>& w_e,
              const TdaSettings& s, nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu> tensions) {
             // method: its index in METHODS; Ref: numpy's memory, no copy
             if (method < 0 || method >= kTdaMethodCount) raise_value("method: index out of range");
             const TdaMethod tm = static_cast<TdaMethod>(method);
             check_pose_and_wrench(self.robot, pose, w_e);
             if (tensions.shape(0) != static_cast<size_t>(self.robot.n_cables()))
               raise_value("tensions: expected an array of " + std::to_string(self.robot.n_cables()) + " values");
             TdaResult& res = self.result;
             self.tda.solve(tm, VecN(pose), VecN(w_e), s, res);
             Eigen::Map<VecX>(tensions.data(), self.robot.n_cables()) = res.tensions;
             const double margin = tm == TdaMethod::OptimallySafe ? self.tda.optimally_safe_solver().margin() : std::nan("");
             return nb::make_tuple(static_cast<int>(res.status), res.message, res.residual, res.bound_violation,
                                   res.iterations, margin);
           },
           nb::arg("method"), nb::arg("pose"), nb::arg("w_e"), nb::arg("settings"), nb::arg("tensions").noconvert())
      // SOTDA answered without a dict: the fixed-size arrays written one after another into
      // `fixed` (a float64 array of 4 m + 3 r + 4 n + 3 values the caller made: tensions, SO, IS and
      // barycenter tensions, their points lam, their dX, the direction d, the small wrench dw_e),
      // the rest as a tuple (status code, message, residual, bound violation, iterations, d^T dp at
      // SO, IS and the barycenter, chosen, fallback_used, small_wrench_assumed, and the candidates
      // as one (k, r + m + 1) array: lam, tensions, d^T dp).
      .def("solve_sotda",
           [](PyTda& self, const Eigen::Ref<const VecX>& pose, const Eigen::Ref<const VecX>& w_e, const TdaSettings& s,
              nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu> fixed) {
             const int n = self.robot.dof(), m = self.robot.n_cables(), r = m - n;
             check_pose_and_wrench(self.robot, pose, w_e);
             if (fixed.shape(0) != static_cast<size_t>(4 * m + 3 * r + 4 * n + 3))
               raise_value("fixed: expected an array of 4 m + 3 r + 4 n + 3 values");
             TdaResult& res = self.result;
             self.tda.solve(TdaMethod::Sotda, VecN(pose), VecN(w_e), s, res);
             const SotdaResult& so = self.tda.sotda();
             double* o = fixed.data();
             auto put = [&o](const auto& v, int size) {  // NaN where the solver left a vector unsized
               for (int i = 0; i < size; ++i) *o++ = i < v.size() ? v(i) : std::nan("");
             };
             put(res.tensions, m);
             put(so.tensions_so, m);
             put(so.tensions_is, m);
             put(so.tensions_bary, m);
             put(so.lam_so, r);
             put(so.lam_is, r);
             put(so.lam_bary, r);
             put(so.dX_so, n);
             put(so.dX_is, n);
             put(so.dX_bary, n);
             put(so.direction, 3);
             put(so.small_wrench, n);
             RowMatX candidates(so.count, r + m + 1);
             for (int k = 0; k < so.count; ++k) {
               candidates.row(k).head(r) = so.candidate_lam.col(k).transpose();
               candidates.row(k).segment(r, m) = so.candidate_tensions.col(k).transpose();
               candidates(k, r + m) = so.candidate_dpd(k);
             }
             return nb::make_tuple(static_cast<int>(res.status), res.message, res.residual, res.bound_violation,
                                   res.iterations, so.dpd_so, so.dpd_is, so.dpd_bary, so.chosen, so.fallback_used,
                                   so.small_wrench_assumed, std::move(candidates));
           },
           nb::arg("pose"), nb::arg("w_e"), nb::arg("settings"), nb::arg("fixed").noconvert())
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
      // One method along a path: poses (N, n) and wrenches (N, n); returns tensions (N, m),
      // residuals, bound violations, iterations and statuses, and for SOTDA d^T dp at t_IS.
      .def("solve_path", [](PyTda& self, const std::string& method, const In2& poses, const In2& wrenches,
                            const TdaSettings& s) {
        const TdaMethod tm = method_from(method);
        const size_t N = poses.shape(0), n = self.robot.dof(), mc = self.robot.n_cables();
        if (poses.shape(1) != n || wrenches.shape(1) != n || wrenches.shape(0) != N)
          raise_value("poses and wrenches: expected two (N, " + std::to_string(n) + ") arrays");
        Array tensions = new_array({N, mc}), residual = new_array({N}), violation = new_array({N}),
              dpd = new_array({N}), iterations = new_array({N});
        // Statuses and messages as codes into small tables (a message is a string literal, so equal
        // messages are the same pointer): no N Python strings to build.
        Eigen::Matrix<int8_t, Eigen::Dynamic, 1> status(N);
        Eigen::Matrix<int32_t, Eigen::Dynamic, 1> message_code(N);
        std::vector<const char*> messages;
        TdaResult res(mc);
        for (size_t k = 0; k < N; ++k) {
          self.tda.solve(tm, row_n(poses, k), row_n(wrenches, k), s, res);
          store(res.tensions.transpose(), data(tensions) + k * mc);
          data(residual)[k] = res.residual;
          data(violation)[k] = res.bound_violation;
          data(iterations)[k] = res.iterations;
          data(dpd)[k] = tm == TdaMethod::Sotda ? self.tda.sotda().dpd_is : std::nan("");
          status(k) = static_cast<int8_t>(res.status);
          const auto seen = std::find(messages.begin(), messages.end(), res.message);
          message_code(k) = static_cast<int32_t>(seen - messages.begin());
          if (seen == messages.end()) messages.push_back(res.message);
        }
        nb::dict out;
        out["tensions"] = tensions;
        out["residual"] = residual;
        out["bound_violation"] = violation;
        out["iterations"] = iterations;
        out["dpd"] = dpd;
        out["status_code"] = nb::cast(std::move(status));
        nb::list texts;
        for (const char* m : messages) texts.append(std::string(m));
        out["message_code"] = nb::cast(std::move(message_code));
        out["messages"] = texts;
        return out;
      });
}
