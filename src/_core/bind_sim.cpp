// Closed-loop simulation and settling (the loop runs in C++; Python sets it up): the settings as
// classes, enums by the core's names, results as read-only classes whose arrays view the C++
// storage.
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/string.h>

#include <cstdint>

#include "arrays.hpp"
#include "cdpr/sim/cable_law.hpp"
#include "cdpr/sim/mujoco_loop.hpp"
#include "cdpr/sim/path_check.hpp"
#include "cdpr/sim/simulation.hpp"

namespace nb = nanobind;
using namespace cdpr;
using namespace cdpr_py;

namespace {

// An enum's names in its order (the core's to_string), as Python reads them.
template <typename Enum, int Count>
nb::tuple names() {
  nb::list out;
  for (int k = 0; k < Count; ++k) out.append(to_string(static_cast<Enum>(k)));
  return nb::tuple(out);
}

// The enumerator named `name` (the core's *_from_string), or a ValueError naming `field` and the
// names it takes.
template <typename Enum, int Count>
Enum parsed(const std::string& name, const char* field, bool (*from_string)(const char*, Enum&)) {
  Enum value;
  if (from_string(name.c_str(), value)) return value;
  std::string expected;
  for (int k = 0; k < Count; ++k)
    expected += std::string(k ? ", '" : "'") + to_string(static_cast<Enum>(k)) + "'";
  raise_value(std::string(field) + ": expected one of " + expected + ", got '" + name + "'");
}

// A C-ordered (ticks, n) array read in place as the n x ticks column-major matrix it is.
Eigen::Map<const MatX> columns(const In2& a) {
  return {a.data(), static_cast<Eigen::Index>(a.shape(1)), static_cast<Eigen::Index>(a.shape(0))};
}

// Binds a read-only property viewing a member of C++ storage (arrays.hpp's views, kept alive by
// the result's Python object): an n x ticks column-major log is a C-ordered (ticks, n) array.
template <typename Class, typename Member>
void bind_rows(nb::class_<Class>& cls, const char* name, Member Class::*member, const char* doc) {
  cls.def_prop_ro(name, [member](const Class& c) { return columns_as_rows(c.*member, nb::find(c)); }, doc);
}
template <typename Class, typename Member>
void bind_vector(nb::class_<Class>& cls, const char* name, Member Class::*member, const char* doc) {
  cls.def_prop_ro(name, [member](const Class& c) { return vector_view(c.*member, nb::find(c)); }, doc);
}

// The controller alone, one tick per call, for plants outside the C++ loop (MuJoCo, hardware).
struct PyController {
  PyController(const Robot& robot, const SimulationSettings& s)
      : controller(robot, s.controller, s.method, s.tda, 1.0 / s.control_rate), in(robot), out(robot) {}
  Controller controller;
  ControllerInput in;
  ControllerOutput out;
};

// The settings of a run, bound as classes (their fields as in C++; enums by their names).
void bind_settings(nb::module_& m) {
  nb::class_<ControllerSettings>(m, "ControllerSettings")
      .def(nb::init<>())
      .def_prop_rw("kp", [](const ControllerSettings& c) { return VecX(c.kp); },
                   [](ControllerSettings& c, const VecX& v) { c.kp = v; })
      .def_prop_rw("kd", [](const ControllerSettings& c) { return VecX(c.kd); },
                   [](ControllerSettings& c, const VecX& v) { c.kd = v; })
      .def_prop_rw("feedback", [](const ControllerSettings& c) { return std::string(to_string(c.feedback)); },
                   [](ControllerSettings& c, const std::string& name) {
                     c.feedback = parsed<Feedback, kFeedbackCount>(name, "feedback", feedback_from_string);
                   })
      .def_rw("friction_compensation", &ControllerSettings::friction_compensation);
  nb::class_<PlantParameters>(m, "PlantParameters")
      .def(nb::init<>())
      .def_rw("damping_ratio", &PlantParameters::damping_ratio)
      .def_rw("winches_locked", &PlantParameters::winches_locked);
  nb::class_<SimulationFaults>(m, "SimulationFaults")
      .def(nb::init<>())
      .def_rw("snap_time", &SimulationFaults::snap_time)
      .def_rw("freeze_start", &SimulationFaults::freeze_start)
      .def_rw("freeze_end", &SimulationFaults::freeze_end);
  nb::class_<SimulationSettings>(m, "SimulationSettings")
      .def(nb::init<>())
      .def_rw("dt", &SimulationSettings::dt)
      .def_rw("control_rate", &SimulationSettings::control_rate)
      .def_prop_rw("integrator", [](const SimulationSettings& s) { return std::string(to_string(s.integrator)); },
                   [](SimulationSettings& s, const std::string& name) {
                     s.integrator = parsed<Integrator, kIntegratorCount>(name, "integrator", integrator_from_string);
                   })
      .def_rw("plant", &SimulationSettings::plant)
      .def_rw("controller", &SimulationSettings::controller)
      .def_prop_rw("method", [](const SimulationSettings& s) { return std::string(to_string(s.method)); },
                   [](SimulationSettings& s, const std::string& name) {
                     s.method = parsed<TdaMethod, kTdaMethodCount>(name, "method", tda_method_from_string);
                   })
      .def_rw("tda", &SimulationSettings::tda)
      .def_rw("faults", &SimulationSettings::faults)
      .def_rw("progress_every", &SimulationSettings::progress_every)
      .def_prop_rw(
          "progress", [](const SimulationSettings& s) { return static_cast<bool>(s.progress); },
          [](SimulationSettings& s, nb::object fn) {
            nb::callable call = nb::cast<nb::callable>(fn);
            s.progress = [call](double fraction) {
              nb::gil_scoped_acquire gil;
              call(fraction);
            };
          },
          "set: a callable(fraction); get: whether one is set");
  nb::class_<ExternalWrench>(m, "ExternalWrench")
      .def(nb::init<>())
      .def_prop_rw("kind", [](const ExternalWrench& e) { return std::string(to_string(e.kind)); },
                   [](ExternalWrench& e, const std::string& name) {
                     e.kind = parsed<ExternalWrench::Kind, ExternalWrench::kKindCount>(name, "external wrench kind",
                                                                                      external_wrench_kind_from_string);
                   })
      .def_rw("wrench", &ExternalWrench::wrench)
      .def_rw("step_time", &ExternalWrench::step_time)
      .def_rw("axis", &ExternalWrench::axis)
      .def_rw("point", &ExternalWrench::point)
      .def_rw("magnitude", &ExternalWrench::magnitude)
      .def_prop_rw(
          "function", [](const ExternalWrench& e) { return static_cast<bool>(e.function); },
          [](ExternalWrench& e, nb::object fn) {
            nb::callable call = nb::cast<nb::callable>(fn);
            e.function = [call](double t, const VecX& state) {
              nb::gil_scoped_acquire gil;
              return nb::cast<Vec6>(call(t, state));
            };
          },
          "set: a callable(time, state) -> 6-D wrench; get: whether one is set");
  m.attr("FEEDBACKS") = names<Feedback, kFeedbackCount>();
  m.attr("INTEGRATORS") = names<Integrator, kIntegratorCount>();
  m.attr("EXTERNAL_WRENCH_KINDS") = names<ExternalWrench::Kind, ExternalWrench::kKindCount>();
}

// ControllerOutput, read-only (a copy of one tick's output: the controller reuses its own).
void bind_controller_output(nb::module_& m) {
  nb::class_<ControllerOutput> cls(m, "ControllerOutput",
                                   "One control tick's result (cdpr::ControllerOutput): motor torques (N m at the "
                                   "motor, before saturation), the commanded tensions, the measured pose and twist, "
                                   "the TDA's status and message, whether encoder forward geometry failed.");
  bind_vector(cls, "tau", &ControllerOutput::tau, "motor torques (m,), N m at the motor, before saturation");
  bind_vector(cls, "tensions", &ControllerOutput::tensions, "the commanded tensions (m,), N");
  bind_vector(cls, "pose_measured", &ControllerOutput::pose_measured, "the pose the controller used (n,)");
  bind_vector(cls, "twist_measured", &ControllerOutput::twist_measured,
              "the twist it used (n,), the pattern's screw coordinates [v; w]");
  cls.def_prop_ro("tda_status", [](const ControllerOutput& o) { return std::string(to_string(o.tda_status)); },
                  "the TDA's status: 'infeasible' applied the least-violating tensions, any other failure kept the "
                  "previous command")
      .def_prop_ro("message", [](const ControllerOutput& o) { return std::string(o.message); },
                   "why tda_status is not 'ok' ('' when it is)")
      .def_ro("fk_failed", &ControllerOutput::fk_failed, "whether encoder forward geometry failed")
      .def("__eq__", [](const ControllerOutput& a, const ControllerOutput& b) { return a == b; })
      .def("__repr__", [](nb::handle self) {
        const ControllerOutput& o = nb::cast<const ControllerOutput&>(self);
        return nb::str("ControllerOutput(tda_status={!r}, tau={!r}, tensions={!r}, pose_measured={!r}, "
                       "twist_measured={!r}, fk_failed={!r}, message={!r})")
            .format(to_string(o.tda_status), self.attr("tau"), self.attr("tensions"), self.attr("pose_measured"),
                    self.attr("twist_measured"), o.fk_failed, o.message);
      });
  cls.attr("__hash__") = nb::none();
}

// SimulationLog, read-only: what a run returns (either loop).
void bind_log(nb::module_& m) {
  nb::class_<SimulationLog> cls(m, "SimulationLog",
                                "A run's logs at the control ticks (cdpr::SimulationLog), its counts and status; the "
                                "arrays are read-only views of the C++ storage, (ticks, n) and (ticks, m).");
  bind_vector(cls, "time", &SimulationLog::time, "tick times (ticks,), s");
  bind_rows(cls, "pose", &SimulationLog::pose, "the true pose (ticks, n)");
  bind_rows(cls, "pose_desired", &SimulationLog::pose_desired, "the desired pose (ticks, n)");
  bind_rows(cls, "pose_measured", &SimulationLog::pose_measured, "the pose the controller used (ticks, n)");
  bind_rows(cls, "tensions", &SimulationLog::tensions, "the plant's cable tensions (ticks, m), N");
  bind_rows(cls, "tensions_cmd", &SimulationLog::tensions_cmd, "the commanded tensions (ticks, m), N");
  bind_rows(cls, "motor_torque", &SimulationLog::motor_torque, "the applied motor torques (ticks, m), N m");
  bind_rows(cls, "l0", &SimulationLog::l0, "the plant's unstrained lengths (ticks, m), m");
  bind_rows(cls, "l0_measured", &SimulationLog::l0_measured, "what the encoders read of them (ticks, m), m");
  bind_rows(cls, "slack", &SimulationLog::slack, "1 where a cable is slack (ticks, m)");
  bind_rows(cls, "saturated", &SimulationLog::saturated, "1 where a motor's command is beyond its torque limit");
  bind_rows(cls, "speed_limited", &SimulationLog::speed_limited, "1 where a motor's speed limit held it back");
  bind_vector(cls, "tda_status", &SimulationLog::tda_status, "the TDA's status per tick, as an index of STATUSES");
  bind_vector(cls, "fk_failed_at", &SimulationLog::fk_failed_at, "1 where encoder forward geometry failed");
  cls.def_ro("tda_infeasible", &SimulationLog::tda_infeasible)
      .def_ro("tda_failed", &SimulationLog::tda_failed)
      .def_ro("slack_ticks", &SimulationLog::slack_ticks)
      .def_ro("fk_failed", &SimulationLog::fk_failed)
      .def_ro("saturated_ticks", &SimulationLog::saturated_ticks)
      .def_ro("largest_stable_dt", &SimulationLog::largest_stable_dt)
      .def_prop_ro("status", [](const SimulationLog& l) { return std::string(to_string(l.status)); })
      .def_prop_ro("message", [](const SimulationLog& l) { return std::string(l.message); })
      .def("__eq__", [](const SimulationLog& a, const SimulationLog& b) { return a == b; })
      .def("__repr__", [](const SimulationLog& l) {
        return nb::str("SimulationLog(status={!r}, ticks={}, n={}, m={}, message={!r})")
            .format(to_string(l.status), l.time.size(), l.pose.rows(), l.tensions.rows(), l.message);
      });
  cls.attr("__hash__") = nb::none();
}

// PathCheck and RestStart, read-only.
void bind_checks(nb::module_& m) {
  nb::class_<PathCheck> path(m, "PathCheck", "cdpr::PathCheck: the samples of a trajectory and their flags");
  bind_vector(path, "ticks", &PathCheck::ticks, "the samples' ticks");
  bind_vector(path, "time", &PathCheck::time, "their times, s");
  bind_vector(path, "infeasible", &PathCheck::infeasible, "1 where no tensions within the limits hold the platform");
  bind_vector(path, "beyond_winches", &PathCheck::beyond_winches, "1 where the winches cannot give them");
  path.def_ro("stride", &PathCheck::stride)
      .def_ro("first_infeasible", &PathCheck::first_infeasible)
      .def_prop_ro("first_message", [](const PathCheck& c) { return std::string(c.first_message); })
      .def_ro("winch_tension", &PathCheck::winch_tension)
      .def_prop_ro("status", [](const PathCheck& c) { return std::string(to_string(c.status)); })
      .def_prop_ro("message", [](const PathCheck& c) { return std::string(c.message); });
  nb::class_<RestStart> rest(m, "RestStart", "cdpr::RestStart: the start state's tensions and unstrained lengths");
  bind_vector(rest, "tensions", &RestStart::tensions, "the tensions the start state holds (m,), N");
  bind_vector(rest, "l0_ref", &RestStart::l0_ref, "the unstrained lengths that give them (m,), m");
  rest.def_prop_ro("status", [](const RestStart& r) { return std::string(to_string(r.status)); })
      .def_prop_ro("message", [](const RestStart& r) { return std::string(r.message); });
}

SimulationLog run_simulation(const Robot& robot, const In2& pose_d, const In2& twist_d, const In2& twist_rate_d,
                             const SimulationSettings& s, const ExternalWrench& ext) {
  Simulation sim(robot, s);
  SimulationLog log(robot.dof(), robot.n_cables(), static_cast<int>(pose_d.shape(0)));
  nb::gil_scoped_release release;  // the loop runs without the GIL (its callbacks take it back)
  sim.run(columns(pose_d), columns(twist_d), columns(twist_rate_d), ext, log);
  return log;
}

template <typename T, typename Array>
MujocoArray<T> mujoco_array(Array& a) {
  return {a.data(), static_cast<Eigen::Index>(a.shape(0))};
}

// The loop with MuJoCo as the plant (mujoco_loop.hpp): the model and data by address, their
// arrays as numpy views into them (mujoco_plant.py passes both; they outlive the call): never
// converted, since a copy would not be the model's memory.
SimulationLog run_mujoco(const Robot& robot, const In2& pose_d, const In2& twist_d, const In2& twist_rate_d,
                         const SimulationSettings& s, const ExternalWrench& ext, const std::string& library, int version,
                         std::uintptr_t model, std::uintptr_t data, const In1& qpos, const In1& qvel, const In1& xpos,
                         const In1& xmat, const In1& ten_length, const In1& ten_velocity, Out1 tendon_stiffness,
                         Out1 tendon_damping, Out1 xfrc_applied, Out1 ctrl, const VecX& l0_ref, const VecX& tensions0,
                         bool winches_locked, double carriage_offset, Out1 swivel_spring) {
  MujocoPlant mj;
  load_mujoco_library(library, version, mj);
  mj.model = reinterpret_cast<const void*>(model);
  mj.data = reinterpret_cast<void*>(data);
  mj.qpos = mujoco_array<const double>(qpos);
  mj.qvel = mujoco_array<const double>(qvel);
  mj.xpos = mujoco_array<const double>(xpos);
  mj.xmat = mujoco_array<const double>(xmat);
  mj.ten_length = mujoco_array<const double>(ten_length);
  mj.ten_velocity = mujoco_array<const double>(ten_velocity);
  mj.tendon_stiffness = mujoco_array<double>(tendon_stiffness);
  mj.tendon_damping = mujoco_array<double>(tendon_damping);
  mj.xfrc_applied = mujoco_array<double>(xfrc_applied);
  mj.ctrl = mujoco_array<double>(ctrl);
  mj.swivel_spring = mujoco_array<double>(swivel_spring);
  mj.winches_locked = winches_locked;
  mj.carriage_offset = carriage_offset;
  SimulationLog log(robot.dof(), robot.n_cables(), static_cast<int>(pose_d.shape(0)));
  {
    nb::gil_scoped_release release;  // the loop runs without the GIL (its callbacks take it back)
    run_mujoco_loop(robot, s, mj, l0_ref, tensions0, columns(pose_d), columns(twist_d), columns(twist_rate_d), ext,
                    log);
  }
  // A Python callback of MuJoCo's (mujoco.set_mjcb_control, ...) that raised left its exception
  // set: raised here, as the mujoco package would.
  if (PyErr_Occurred()) throw nb::python_error();
  return log;
}

// The rules of the cable (cable_law.hpp) per cable, for a model built outside the core.
void bind_cable_law(nb::module_& m) {
  m.def(
      "cable_rest_lengths",
      [](const Robot& robot, const VecX& lengths, const VecX& tensions) {
        VecX l0;
        if (cable_rest_lengths(robot, lengths, tensions, l0) != Status::Ok)
          raise_value("lengths, tensions: one finite length and one finite tension above -E S per cable");
        return l0;
      },
      nb::arg("robot"), nb::arg("lengths"), nb::arg("tensions"));
  m.def(
      "cable_stiffness",
      [](const Robot& robot, const VecX& l0) {
        if (l0.size() != robot.n_cables()) raise_value("l0: one unstrained length per cable");
        VecX k(l0.size());
        cable_stiffness(robot, l0, k);
        return k;
      },
      nb::arg("robot"), nb::arg("l0"));
  m.def(
      "cable_damping",
      [](const Robot& robot, double damping_ratio, const VecX& stiffness) {
        if (stiffness.size() != robot.n_cables()) raise_value("stiffness: one stiffness per cable");
        VecX c(stiffness.size());
        cable_damping(robot, damping_ratio, stiffness, c);
        return c;
      },
      nb::arg("robot"), nb::arg("damping_ratio"), nb::arg("stiffness"));
}

// The controller's rules that need no run: its default gains and the drum loop's ratio.
void bind_gains(nb::module_& m) {
  nb::class_<GainRule>(m, "GainRule")
      .def(nb::init<>())
      .def_rw("bandwidth", &GainRule::bandwidth)
      .def_rw("damping", &GainRule::damping)
      .def_rw("rotation_bandwidth", &GainRule::rotation_bandwidth)
      .def_rw("control_rate", &GainRule::control_rate);
  m.def("default_gains", &default_gains, nb::arg("robot"), nb::arg("rule"));
  m.def(
      "drum_loop_ratio",
      [](const Robot& robot, const VecX& kd, double control_rate, const VecX& pose) {
        if (pose.size() != robot.dof()) raise_value("pose: expected " + std::to_string(robot.dof()) + " coordinates");
        if (kd.size() != robot.dof()) raise_value("kd: expected " + std::to_string(robot.dof()) + " gains");
        return drum_loop_ratio(robot, VecN(kd), control_rate, VecN(pose));
      },
      nb::arg("robot"), nb::arg("kd"), nb::arg("control_rate"), nb::arg("pose"));
  m.attr("DRUM_LOOP_LIMIT") = kDrumLoopLimit;
  m.attr("DRUM_LOOP_UNSTABLE") = kDrumLoopUnstable;
}

}  // namespace

void bind_sim(nb::module_& m) {
  bind_settings(m);
  bind_controller_output(m);
  bind_log(m);
  bind_checks(m);
  bind_cable_law(m);
  bind_gains(m);
  nb::class_<PyController>(m, "Controller")
      .def(nb::init<const Robot&, const SimulationSettings&>(), nb::arg("robot"), nb::arg("settings"),
           nb::keep_alive<1, 2>())
      .def(
          "reset",
          [](PyController& c, const VecX& pose, const VecX& tensions) { c.controller.reset(VecN(pose), tensions); },
          nb::arg("pose"), nb::arg("tensions"))
      .def(
          "update",
          [](PyController& c, const VecX& l0, const VecX& theta_dot, const VecX& pose, const VecX& twist,
             const VecX& pose_d, const VecX& twist_d, const VecX& twist_rate_d) {
            c.in.l0 = l0;
            c.in.theta_dot = theta_dot;
            c.in.pose = pose;
            c.in.twist = twist;
            c.in.pose_d = pose_d;
            c.in.twist_d = twist_d;
            c.in.twist_rate_d = twist_rate_d;
            c.controller.update(c.in, c.out);
            return c.out;  // a copy: the controller reuses its buffers
          },
          nb::arg("l0"), nb::arg("theta_dot"), nb::arg("pose"), nb::arg("twist"), nb::arg("pose_d"),
          nb::arg("twist_d"), nb::arg("twist_rate_d"));
  m.def(
      "check_settings", [](const Robot& robot, const SimulationSettings& s) { check_settings(robot, s); },
      nb::arg("robot"), nb::arg("settings"));
  m.def(
      "rest_start",
      [](const Robot& robot, const SimulationSettings& s, const ExternalWrench& external, const VecX& pose) {
        if (pose.size() != robot.dof()) raise_value("pose: expected " + std::to_string(robot.dof()) + " coordinates");
        return rest_start(robot, s, VecN(pose), external);
      },
      nb::arg("robot"), nb::arg("settings"), nb::arg("external"), nb::arg("pose"));
  m.def(
      "check_path",
      [](const Robot& robot, const VecX& time, const In2& pose_d, const In2& twist_d, const In2& twist_rate_d,
         const ExternalWrench& external, double period) {
        PathCheck out;
        check_path(robot, time, columns(pose_d), columns(twist_d), columns(twist_rate_d), external, period, out);
        return out;
      },
      nb::arg("robot"), nb::arg("time"), nb::arg("pose_d"), nb::arg("twist_d"), nb::arg("twist_rate_d"),
      nb::arg("external"), nb::arg("period"));
  m.def("simulate", &run_simulation, nb::arg("robot"), nb::arg("pose_d"), nb::arg("twist_d"), nb::arg("twist_rate_d"),
        nb::arg("settings"), nb::arg("external"));
  m.def("simulate_mujoco", &run_mujoco, nb::arg("robot"), nb::arg("pose_d"), nb::arg("twist_d"),
        nb::arg("twist_rate_d"), nb::arg("settings"), nb::arg("external"), nb::arg("library"), nb::arg("version"),
        nb::arg("model"), nb::arg("data"), nb::arg("qpos").noconvert(), nb::arg("qvel").noconvert(),
        nb::arg("xpos").noconvert(), nb::arg("xmat").noconvert(), nb::arg("ten_length").noconvert(),
        nb::arg("ten_velocity").noconvert(), nb::arg("tendon_stiffness").noconvert(),
        nb::arg("tendon_damping").noconvert(), nb::arg("xfrc_applied").noconvert(), nb::arg("ctrl").noconvert(),
        nb::arg("l0_ref"), nb::arg("tensions0"), nb::arg("winches_locked"), nb::arg("carriage_offset"),
        nb::arg("swivel_spring").noconvert());
  nb::class_<SettleSettings>(m, "SettleSettings")
      .def(nb::init<>())
      .def_rw("duration", &SettleSettings::duration)
      .def_rw("dt", &SettleSettings::dt)
      .def_rw("damping_ratio", &SettleSettings::damping_ratio);
  nb::class_<SettleResult>(m, "SettleResult")
      .def_prop_ro("status", [](const SettleResult& r) { return std::string(to_string(r.status)); })
      .def_prop_ro("pose", [](const SettleResult& r) { return VecX(r.pose); })
      .def_ro("dt", &SettleResult::dt)
      .def_ro("largest_stable_dt", &SettleResult::largest_stable_dt)
      .def_prop_ro("message", [](const SettleResult& r) { return std::string(r.message); });
  m.def(
      "settle",
      [](const Robot& robot, const VecX& pose, const VecX& tensions, const VecX& w_e, const SettleSettings& settings) {
        SettleResult result(robot.dof());
        if (pose.size() != robot.dof() || w_e.size() != robot.dof())  // (VecN holds at most 6)
          raise_value("settle: the pose and wrench need " + std::to_string(robot.dof()) + " values each");
        settle(robot, VecN(pose), tensions, VecN(w_e), settings, result);
        return result;
      },
      nb::arg("robot"), nb::arg("pose"), nb::arg("tensions"), nb::arg("w_e"), nb::arg("settings"));
  m.attr("SETTLE_STEP") = kSettleStep;
}
