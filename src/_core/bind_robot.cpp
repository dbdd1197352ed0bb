// Robot (the immutable model) and its per-pose geometry and stiffness, batched over poses.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <sstream>

#include "arrays.hpp"
#include "cdpr/kinematics/forward_geometry.hpp"
#include "cdpr/model/robot_file_keys.hpp"
#include "cdpr/kinematics/stiffness.hpp"

namespace nb = nanobind;
using namespace cdpr;
using namespace cdpr_py;

namespace {

Robot make_robot(const std::string& name, const std::string& pattern, const RowMatX& exit_points,
                 const RowMatX& anchor_points, const VecX& t_min, const VecX& t_max, const VecX& ES,
                 const VecX& l_extra, double mass, const Vec3& com, const Mat3& inertia, const Vec3& gravity,
                 const VecX& home_pose, const WinchParameters& winch, const VecX& pulley_radius,
                 const RowMatX& pulley_axis, const VecX& frame_stiffness) {
  RobotDescription d;
  d.name = name;
  if (!motion_pattern_from_string(pattern, d.pattern))
    raise_value("motion_pattern: unknown pattern '" + pattern + "' (expected 3R3T, 1R2T, 3T or 2T)");
  if (exit_points.cols() != 3) raise_value("exit_points: expected an (m, 3) array");
  if (anchor_points.cols() != 3) raise_value("anchor_points: expected an (m, 3) array");
  if (pulley_axis.cols() != 3) raise_value("pulley_axis: expected an (m, 3) array");
  d.exit_points = exit_points.transpose();
  d.anchor_points = anchor_points.transpose();
  d.t_min = t_min;
  d.t_max = t_max;
  d.ES = ES;
  d.l_extra = l_extra;
  d.mass = mass;
  d.com = com;
  d.inertia = inertia;
  d.gravity = gravity;
  d.home_pose = home_pose;
  d.winch = winch;
  d.pulley_radius = pulley_radius;
  d.pulley_axis = pulley_axis.transpose();
  d.frame_stiffness = frame_stiffness;
  try {
    return Robot(std::move(d));
  } catch (const std::invalid_argument& e) {
    raise_value(e.what());
  }
}

// Updates g at pose k of a batch, raising a ValueError that names the pose and the problem.
void geometry_at(const Robot& robot, const In2& poses, size_t k, Geometry& g) {
  if (poses.shape(1) != static_cast<size_t>(robot.dof())) {
    std::ostringstream s;
    s << "pose: motion pattern " << to_string(robot.pattern()) << " has " << robot.dof() << " coordinates, got "
      << poses.shape(1);
    raise_value(s.str());
  }
  const VecN q = row_n(poses, k);
  const Status status = update_geometry(robot, q, g);
  if (status == Status::InvalidInput)
    raise_value("pose " + std::to_string(k) + (all_finite(q) ? ": the cable lengths overflow (coordinates beyond 1e150 m)"
                                                              : ": non-finite coordinate"));
  if (status == Status::Singular) raise_value("pose " + std::to_string(k) + ": " + g.message);
}

template <typename Fill>
Array per_pose(const Robot& robot, const In2& poses, std::initializer_list<size_t> item_shape, Fill fill) {
  const size_t N = poses.shape(0);
  size_t item = 1;
  for (size_t s : item_shape) item *= s;
  Array out = item_shape.size() == 1   ? new_array({N, item_shape.begin()[0]})
              : item_shape.size() == 2 ? new_array({N, item_shape.begin()[0], item_shape.begin()[1]})
                                       : new_array({N, item_shape.begin()[0], item_shape.begin()[1], item_shape.begin()[2]});
  Geometry g(robot);
  for (size_t k = 0; k < N; ++k) {
    geometry_at(robot, poses, k, g);
    fill(g, k, data(out) + k * item);
  }
  return out;
}

}  // namespace

void bind_robot(nb::module_& m) {
  // The motion patterns: names, degrees of freedom, the rows of a 6-D screw or wrench each keeps,
  // and the default lateral axis (robot.hpp). Python reads them from here.
  nb::dict patterns;
  for (MotionPattern p : {MotionPattern::Spatial3R3T, MotionPattern::Planar1R2T, MotionPattern::Point3T,
                          MotionPattern::Point2T}) {
    nb::list rows;
    for (int c = 0; c < dof(p); ++c) rows.append(screw_indices(p)[c]);
    nb::dict info;
    info["dof"] = dof(p);
    info["rows"] = nb::tuple(rows);
    info["default_direction"] = Vec3(default_direction(p));
    patterns[to_string(p)] = info;
  }
  m.attr("PATTERNS") = patterns;

  // The winch (winch.hpp): its fields in declaration order, for cdpr.WinchParameters.
  nb::class_<WinchParameters> winch(m, "WinchParameters");
  winch.def(nb::init<>());
  nb::list winch_fields;
  for (const WinchField& f : kWinchFields) {
    winch.def_rw(f.name, f.member);
    winch_fields.append(f.name);
  }
  winch.def_prop_ro("max_tension", [](const WinchParameters& w) { return max_tension(w); });
  m.attr("WINCH_FIELDS") = nb::tuple(winch_fields);
  // The keys of a robot file's sections (robot_file_keys.hpp), for Python's loader.
  nb::dict keys;
  auto key_tuple = [](const auto& list) {
    nb::list out;
    for (const char* key : list) out.append(key);
    return nb::tuple(out);
  };
  keys["top"] = key_tuple(robot_file_keys::kTop);
  keys["defaults"] = key_tuple(robot_file_keys::kDefaults);
  keys["platform"] = key_tuple(robot_file_keys::kPlatform);
  keys["cables"] = key_tuple(robot_file_keys::kCable);
  keys["pulley"] = key_tuple(robot_file_keys::kPulley);
  m.attr("ROBOT_FILE_KEYS") = keys;

  nb::class_<Robot>(m, "Robot", "The immutable robot model of the C++ core (see cdpr.Robot)")
      .def(nb::new_(&make_robot), nb::arg("name"), nb::arg("motion_pattern"), nb::arg("exit_points"),
           nb::arg("anchor_points"), nb::arg("t_min"), nb::arg("t_max"), nb::arg("ES"), nb::arg("l_extra"),
           nb::arg("mass"), nb::arg("com"), nb::arg("inertia"), nb::arg("gravity"), nb::arg("home_pose"),
           nb::arg("winch"), nb::arg("pulley_radius"), nb::arg("pulley_axis"),
           nb::arg("frame_stiffness"))
      .def_prop_ro("name", &Robot::name)
      .def_prop_ro("motion_pattern", [](const Robot& r) { return std::string(to_string(r.pattern())); })
      .def_prop_ro("n_cables", &Robot::n_cables)
      .def_prop_ro("dof", &Robot::dof)
      .def_prop_ro("exit_points", [](const Robot& r) { return RowMatX(r.exit_points().transpose()); })
      .def_prop_ro("anchor_points", [](const Robot& r) { return RowMatX(r.anchor_points().transpose()); })
      .def_prop_ro("t_min", [](const Robot& r) { return VecX(r.t_min()); })
      .def_prop_ro("t_max", [](const Robot& r) { return VecX(r.t_max()); })
      .def_prop_ro("ES", [](const Robot& r) { return VecX(r.ES()); })
      .def_prop_ro("l_extra", [](const Robot& r) { return VecX(r.l_extra()); })
      .def_prop_ro("mass", &Robot::mass)
      .def_prop_ro("com", [](const Robot& r) { return Vec3(r.com()); })
      .def_prop_ro("inertia", [](const Robot& r) { return Mat3(r.inertia()); })
      .def_prop_ro("gravity", [](const Robot& r) { return Vec3(r.gravity()); })
      .def_prop_ro("home_pose", [](const Robot& r) { return VecX(r.home_pose()); })
      .def_prop_ro("winch", [](const Robot& r) { return r.winch(); })
      .def_prop_ro("pulley_radius", [](const Robot& r) { return VecX(r.pulley_radius()); })
      .def_prop_ro("pulley_axis", [](const Robot& r) { return RowMatX(r.pulley_axis().transpose()); })
      .def_prop_ro("has_pulleys", &Robot::has_pulleys)
      .def_prop_ro("frame_stiffness", [](const Robot& r) { return VecX(r.frame_stiffness()); });

  m.def("inertia_error", [](const std::string& pattern, const Mat3& inertia) -> nb::object {
    MotionPattern p;
    if (!motion_pattern_from_string(pattern, p)) raise_value("motion pattern: unknown '" + pattern + "'");
    const char* why = inertia_error(p, inertia);
    return why ? nb::cast(std::string(why)) : nb::none();
  });
  m.def("cable_lengths", [](const Robot& robot, const In2& poses) {
    const size_t mc = robot.n_cables();
    return per_pose(robot, poses, {mc}, [&](const Geometry& g, size_t, double* out) { store(g.l.transpose(), out); });
  });
  m.def("cable_vectors", [](const Robot& robot, const In2& poses) {
    const size_t mc = robot.n_cables();
    return per_pose(robot, poses, {mc, 3},
                    [&](const Geometry& g, size_t, double* out) { store(g.L.transpose(), out); });
  });
  m.def("unit_vectors", [](const Robot& robot, const In2& poses) {
    const size_t mc = robot.n_cables();
    return per_pose(robot, poses, {mc, 3},
                    [&](const Geometry& g, size_t, double* out) { store(g.u.transpose(), out); });
  });
  m.def("tangent_points", [](const Robot& robot, const In2& poses) {
    const size_t mc = robot.n_cables();
    return per_pose(robot, poses, {mc, 3},
                    [&](const Geometry& g, size_t, double* out) { store(g.tangent_points.transpose(), out); });
  });
  m.def("swivel_directions", [](const Robot& robot, const In2& poses) {
    const size_t mc = robot.n_cables();
    return per_pose(robot, poses, {mc, 3},
                    [&](const Geometry& g, size_t, double* out) { store(g.swivel_direction.transpose(), out); });
  });
  // Row 0 the swivel angles, row 1 the wrap angles (geometry.hpp's pulley_angles).
  m.def("pulley_angles", [](const Robot& robot, const In2& poses) {
    const size_t mc = robot.n_cables();
    VecX swivel, wrap;
    return per_pose(robot, poses, {2, mc}, [&](const Geometry& g, size_t, double* out) {
      pulley_angles(robot, g, swivel, wrap);
      store(swivel.transpose(), out);
      store(wrap.transpose(), out + mc);
    });
  });
  m.def("cable_stiffness", [](const Robot& robot, const In2& poses) {
    const size_t mc = robot.n_cables();
    return per_pose(robot, poses, {mc}, [&](const Geometry& g, size_t, double* out) { store(g.k.transpose(), out); });
  });
  m.def("wrench_matrix", [](const Robot& robot, const In2& poses) {
    const size_t n = robot.dof(), mc = robot.n_cables();
    return per_pose(robot, poses, {n, mc}, [&](const Geometry& g, size_t, double* out) { store(g.W, out); });
  });
  m.def("gravity_wrench", [](const Robot& robot, const In2& poses) {
    const size_t n = robot.dof();
    return per_pose(robot, poses, {n}, [&](const Geometry& g, size_t, double* out) { store(g.wg.transpose(), out); });
  });
  // part: "total" (K), "passive" (K_p), "active" (K_a), "gravity" (K_g).
  m.def("stiffness", [](const Robot& robot, const In2& poses, const In2& tensions, const std::string& part) {
    const size_t n = robot.dof();
    if (tensions.shape(0) != poses.shape(0) || tensions.shape(1) != static_cast<size_t>(robot.n_cables())) {
      std::ostringstream s;
      s << "tensions: expected shape (" << poses.shape(0) << ", " << robot.n_cables() << "), got ("
        << tensions.shape(0) << ", " << tensions.shape(1) << ")";
      raise_value(s.str());
    }
    if (part != "total" && part != "passive" && part != "active" && part != "gravity")
      raise_value("part: expected 'total', 'passive', 'active' or 'gravity', got '" + part + "'");
    return per_pose(robot, poses, {n, n}, [&](const Geometry& g, size_t k, double* out) {
      const VecX t = row_x(tensions, k);
      if (!t.allFinite()) raise_value("tensions " + std::to_string(k) + ": non-finite value");
      Mat6 K6;
      MatN K;
      if (part == "total") {
        stiffness(robot, g, t, K);
      } else {
        if (part == "passive") passive_stiffness(g, K6);
        if (part == "active") active_stiffness(g, t, K6);
        if (part == "gravity") gravity_stiffness(robot, g, K6);
        reduce_to_pattern(robot.pattern(), K6, K);
      }
      if (!all_finite(K)) raise_value("tensions " + std::to_string(k) + ": the stiffness overflows (tensions near the double range)");
      store(K, out);
    });
  });
  m.def(
      "forward_geometry",
      [](const Robot& robot, const VecX& lengths, const VecX& guess, int max_iterations, double tolerance) {
        if (lengths.size() != robot.n_cables())
          raise_value("lengths: expected " + std::to_string(robot.n_cables()) + " values, got " +
                      std::to_string(lengths.size()));
        if (guess.size() != robot.dof())
          raise_value("guess: expected " + std::to_string(robot.dof()) + " coordinates, got " +
                      std::to_string(guess.size()));
        ForwardGeometry fk(robot);
        ForwardGeometrySettings settings;
        settings.max_iterations = max_iterations;
        settings.tolerance = tolerance;
        ForwardGeometryResult result;
        fk.solve(lengths, VecN(guess), settings, result);
        return std::make_tuple(std::string(to_string(result.status)), VecX(result.pose), result.iterations,
                               result.residual, std::string(result.message));
      },
      nb::arg("robot"), nb::arg("lengths"), nb::arg("guess"), nb::arg("max_iterations"), nb::arg("tolerance"));
}
