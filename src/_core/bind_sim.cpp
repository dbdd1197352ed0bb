// Closed-loop simulation and settling (the loop runs in C++; Python sets it up).
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>

#include "arrays.hpp"
#include <dlfcn.h>

#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "cdpr/sim/mujoco_loop.hpp"
#include "cdpr/sim/simulation.hpp"

namespace nb = nanobind;
using namespace cdpr;
using namespace cdpr_py;

namespace {

// A C-ordered (ticks, n) array read in place as the n x ticks column-major matrix it is.
Eigen::Map<const MatX> columns(const In2& a) { return {a.data(), static_cast<Eigen::Index>(a.shape(1)), static_cast<Eigen::Index>(a.shape(0))}; }

// An n x ticks column-major log as a (ticks, n) numpy array owning it (the same memory layout).
nb::ndarray<nb::numpy, double, nb::ndim<2>> rows_of(MatX&& columns) {
  auto* owned = new MatX(std::move(columns));
  nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<MatX*>(p); });
  const size_t shape[2] = {static_cast<size_t>(owned->cols()), static_cast<size_t>(owned->rows())};
  return nb::ndarray<nb::numpy, double, nb::ndim<2>>(owned->data(), 2, shape, owner);
}

const char* feedback_name(Feedback f) { return f == Feedback::TruePose ? "true_pose" : "encoders"; }

Feedback feedback_from(const std::string& name) {
  if (name == "encoders") return Feedback::Encoders;
  if (name == "true_pose") return Feedback::TruePose;
  raise_value("feedback: expected 'encoders' or 'true_pose', got '" + name + "'");
}

const char* integrator_name(Integrator i) { return i == Integrator::Rk4 ? "rk4" : "semi_implicit_euler"; }

Integrator integrator_from(const std::string& name) {
  if (name == "rk4") return Integrator::Rk4;
  if (name == "semi_implicit_euler") return Integrator::SemiImplicitEuler;
  raise_value("integrator: expected 'rk4' or 'semi_implicit_euler', got '" + name + "'");
}

TdaMethod method_from(const std::string& name) {
  TdaMethod method;
  if (!tda_method_from_string(name.c_str(), method)) raise_value("method: unknown method '" + name + "'");
  return method;
}

const char* const kKinds[] = {"none", "constant", "step", "water_jet", "function"};

ExternalWrench::Kind kind_from(const std::string& name) {
  for (int k = 0; k < 5; ++k)
    if (name == kKinds[k]) return static_cast<ExternalWrench::Kind>(k);
  raise_value("external wrench: unknown kind '" + name + "'");
}

// A run's logs and counts as the dictionary simulate() reads (the logs handed over without a copy).
nb::dict log_dict(Status st, SimulationLog& log, double max_motor_tension) {
  nb::dict out;
  out["status"] = std::string(to_string(st));
  out["message"] = std::string(log.message);
  out["time"] = VecX(log.time);  // a copy: older nanobind casts an Eigen lvalue as a view of this local
  // The logs are n x ticks column-major, the memory of (ticks, n) C-ordered arrays: handed over
  // without a copy.
  out["pose"] = rows_of(std::move(log.pose));
  out["pose_desired"] = rows_of(std::move(log.pose_desired));
  out["pose_measured"] = rows_of(std::move(log.pose_measured));
  out["tensions"] = rows_of(std::move(log.tensions));
  out["tensions_cmd"] = rows_of(std::move(log.tensions_cmd));
  out["l0"] = rows_of(std::move(log.l0));
  out["l0_measured"] = rows_of(std::move(log.l0_measured));
  out["motor_torque"] = rows_of(std::move(log.motor_torque));
  using RowMatI = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  out["slack"] = RowMatI(log.slack.transpose());
  out["saturated"] = RowMatI(log.saturated.transpose());
  out["speed_limited"] = RowMatI(log.speed_limited.transpose());
  out["fk_failed_at"] = Eigen::VectorXi(log.fk_failed_at);
  out["tda_status"] = Eigen::VectorXi(log.tda_status);  // Status codes; names in "status_names"
  nb::list names;
  for (int code = 0; code <= static_cast<int>(Status::InvalidInput); ++code)
    names.append(to_string(static_cast<Status>(code)));
  out["status_names"] = names;
  out["tda_infeasible"] = log.tda_infeasible;
  out["tda_failed"] = log.tda_failed;
  out["slack_ticks"] = log.slack_ticks;
  out["fk_failed"] = log.fk_failed;
  out["saturated_ticks"] = log.saturated_ticks;
  out["largest_stable_dt"] = log.largest_stable_dt;
  out["max_motor_tension"] = max_motor_tension;
  return out;
}

nb::dict run_simulation(const Robot& robot, const In2& pose_d, const In2& twist_d, const In2& twist_rate_d,
                        const SimulationSettings& s, const ExternalWrench& ext) {
  Simulation sim(robot, s);
  const int ticks = static_cast<int>(pose_d.shape(0));
  SimulationLog log(robot.dof(), robot.n_cables(), ticks);
  Status st;
  {
    nb::gil_scoped_release release;  // the loop runs without the GIL (its callbacks take it back)
    st = sim.run(columns(pose_d), columns(twist_d), columns(twist_rate_d), ext, log);
  }
  return log_dict(st, log, sim.plant().max_motor_tension());
}

// MuJoCo's C API, from the library the mujoco package loaded (found by its path; loaded here if
// it was not), its errors caught: MuJoCo's mju_error calls mju_user_error, which (set for the run)
// jumps back to the guarded call, so that an error ends the run with a message instead of
// MuJoCo's default, which exits the process. Only MuJoCo's C frames lie between the setjmp and
// the longjmp.
using RawFunction = void (*)(const void*, void*);
struct MujocoApi {
  RawFunction step = nullptr, forward = nullptr;
  void (**user_error)(const char*) = nullptr;  // MuJoCo's global error handler
  int (*version)() = nullptr;
};
MujocoApi g_mujoco;  // one MuJoCo library per process
thread_local std::jmp_buf* t_jump = nullptr;
thread_local char t_error[512] = "";

void on_mujoco_error(const char* message) {
  std::snprintf(t_error, sizeof t_error, "not converged: MuJoCo reported an error: %s", message);
  if (t_jump) std::longjmp(*t_jump, 1);
  std::fprintf(stderr, "MuJoCo error outside a cdpr run: %s\n", message);  // never expected: the handler is
  std::abort();                                                             // only set during a run
}

int guarded(RawFunction call, const void* model, void* data) {
  std::jmp_buf here;
  t_jump = &here;
  if (setjmp(here) != 0) {
    t_jump = nullptr;
    return 1;
  }
  call(model, data);
  t_jump = nullptr;
  return 0;
}
int guarded_step(const void* model, void* data) { return guarded(g_mujoco.step, model, data); }
int guarded_forward(const void* model, void* data) { return guarded(g_mujoco.forward, model, data); }
const char* mujoco_error() { return t_error; }

// The library's functions, checked against the version the mujoco package reports. Raises if the
// library or a function cannot be found, or if the versions differ.
void load_mujoco(const std::string& library, int version) {
  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (!handle) handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept loaded: never closed
  if (!handle) raise_value("plant='mujoco': cannot load MuJoCo's library " + library + ": " + dlerror());
  MujocoApi api;
  api.step = reinterpret_cast<RawFunction>(dlsym(handle, "mj_step"));
  api.forward = reinterpret_cast<RawFunction>(dlsym(handle, "mj_forward"));
  api.user_error = reinterpret_cast<void (**)(const char*)>(dlsym(handle, "mju_user_error"));
  api.version = reinterpret_cast<int (*)()>(dlsym(handle, "mj_version"));
  if (!api.step || !api.forward || !api.user_error || !api.version)
    raise_value("plant='mujoco': " + library + " lacks mj_step, mj_forward, mju_user_error or mj_version");
  if (api.version() != version)
    raise_value("plant='mujoco': " + library + " is MuJoCo " + std::to_string(api.version()) +
                ", not the mujoco package's " + std::to_string(version));
  g_mujoco = api;
}

using Out1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

// The loop with MuJoCo as the plant (mujoco_loop.hpp): the model and data by address, their
// arrays as numpy views into them (mujoco_plant.py passes both; they outlive the call): never
// converted, since a copy would not be the model's memory.
nb::dict run_mujoco(const Robot& robot, const In2& pose_d, const In2& twist_d, const In2& twist_rate_d,
                    const SimulationSettings& s, const ExternalWrench& ext, const std::string& library, int version,
                    std::uintptr_t model, std::uintptr_t data, const In1& qpos, const In1& qvel, const In1& xpos,
                    const In1& xmat,
                    const In1& ten_length, const In1& ten_velocity, Out1 tendon_stiffness, Out1 tendon_damping,
                    Out1 xfrc_applied, Out1 ctrl, const VecX& l0_ref, const VecX& tensions0, bool winches_locked,
                    double carriage_offset) {
  const size_t m = robot.n_cables(), nw = winches_locked ? 0 : m, n = robot.dof();
  const bool free_joint = robot.pattern() == MotionPattern::Spatial3R3T;
  if (qpos.shape(0) < nw + (free_joint ? 7 : n) || qvel.shape(0) < nw + (free_joint ? 6 : n) || xpos.shape(0) != 3 ||
      xmat.shape(0) != 9 || ten_length.shape(0) != m ||
      ten_velocity.shape(0) != m || tendon_stiffness.shape(0) != m || tendon_damping.shape(0) != m ||
      xfrc_applied.shape(0) != 6 || ctrl.shape(0) != nw)
    raise_value("plant='mujoco': the model's arrays do not match the robot's " + std::to_string(m) + " cables");
  load_mujoco(library, version);
  MujocoPlant mj;
  mj.step = guarded_step;
  mj.forward = guarded_forward;
  mj.error = mujoco_error;
  mj.model = reinterpret_cast<const void*>(model);
  mj.data = reinterpret_cast<void*>(data);
  mj.qpos = qpos.data();
  mj.qvel = qvel.data();
  mj.xpos = xpos.data();
  mj.xmat = xmat.data();
  mj.ten_length = ten_length.data();
  mj.ten_velocity = ten_velocity.data();
  mj.tendon_stiffness = tendon_stiffness.data();
  mj.tendon_damping = tendon_damping.data();
  mj.xfrc_applied = xfrc_applied.data();
  mj.ctrl = nw ? ctrl.data() : nullptr;
  mj.winches_locked = winches_locked;
  mj.carriage_offset = carriage_offset;
  SimulationLog log(robot.dof(), robot.n_cables(), static_cast<int>(pose_d.shape(0)));
  Status st;
  {
    nb::gil_scoped_release release;  // the loop runs without the GIL (its callbacks take it back)
    void (*previous)(const char*) = *g_mujoco.user_error;
    *g_mujoco.user_error = on_mujoco_error;
    st = run_mujoco_loop(robot, s, mj, l0_ref, tensions0, columns(pose_d), columns(twist_d), columns(twist_rate_d),
                         ext, log);
    *g_mujoco.user_error = previous;
  }
  // A Python callback of MuJoCo's (mujoco.set_mjcb_control, ...) that raised left its exception
  // set: raised here, as the mujoco package would.
  if (PyErr_Occurred()) throw nb::python_error();
  return log_dict(st, log, max_tension(robot.winch()));
}

}  // namespace

// The controller alone, one tick per call, for plants outside the C++ loop (MuJoCo, hardware).
struct PyController {
  PyController(const Robot& robot, const SimulationSettings& s)
      : controller(robot, s.controller, s.method, s.tda, 1.0 / s.control_rate),
        in(robot),
        out(robot) {}
  Controller controller;
  ControllerInput in;
  ControllerOutput out;
};

// The winches' torque limits (saturation, speed limit) for a plant outside the C++ loop.
struct PyWinches {
  explicit PyWinches(const Robot& robot)
      : plant(robot, PlantParameters{}), x(VecX::Zero(plant.state_size())), applied(VecX::Zero(robot.n_cables())) {}
  Plant plant;
  VecX x, applied;
};

// The settings of a run, bound as classes (their fields as in C++; enums as their names).
void bind_settings(nb::module_& m) {
  nb::class_<ControllerSettings>(m, "ControllerSettings")
      .def(nb::init<>())
      .def_prop_rw("kp", [](const ControllerSettings& c) { return VecX(c.kp); },
                   [](ControllerSettings& c, const VecX& v) { c.kp = v; })
      .def_prop_rw("kd", [](const ControllerSettings& c) { return VecX(c.kd); },
                   [](ControllerSettings& c, const VecX& v) { c.kd = v; })
      .def_prop_rw("feedback", [](const ControllerSettings& c) { return std::string(feedback_name(c.feedback)); },
                   [](ControllerSettings& c, const std::string& name) { c.feedback = feedback_from(name); })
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
      .def_prop_rw("integrator", [](const SimulationSettings& s) { return std::string(integrator_name(s.integrator)); },
                   [](SimulationSettings& s, const std::string& name) { s.integrator = integrator_from(name); })
      .def_rw("plant", &SimulationSettings::plant)
      .def_rw("controller", &SimulationSettings::controller)
      .def_prop_rw("method", [](const SimulationSettings& s) { return std::string(to_string(s.method)); },
                   [](SimulationSettings& s, const std::string& name) { s.method = method_from(name); })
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
      .def_prop_rw("kind", [](const ExternalWrench& e) { return std::string(kKinds[static_cast<int>(e.kind)]); },
                   [](ExternalWrench& e, const std::string& name) { e.kind = kind_from(name); })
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
}

void bind_sim(nb::module_& m) {
  bind_settings(m);
  nb::class_<PyController>(m, "Controller")
      .def(nb::init<const Robot&, const SimulationSettings&>(), nb::arg("robot"), nb::arg("settings"),
           nb::keep_alive<1, 2>())
      .def(
          "reset", [](PyController& c, const VecX& pose, const VecX& tensions) { c.controller.reset(VecN(pose), tensions); },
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
            const Status st = c.controller.update(c.in, c.out);
            nb::dict r;
            r["status"] = std::string(to_string(st));
            r["message"] = std::string(c.out.message);
            r["tau"] = VecX(c.out.tau);  // copies: the controller reuses these buffers
            r["tensions"] = VecX(c.out.tensions);
            r["pose_measured"] = VecX(c.out.pose_measured);
            r["twist_measured"] = VecX(c.out.twist_measured);
            r["fk_failed"] = c.out.fk_failed;
            return r;
          },
          nb::arg("l0"), nb::arg("theta_dot"), nb::arg("pose"), nb::arg("twist"), nb::arg("pose_d"),
          nb::arg("twist_d"), nb::arg("twist_rate_d"));
  // The simulator's rules that another plant must share: its start (at rest, the cables carrying
  // the TDA's tensions for the wrench at t = 0), the external wrench, and the torque limits.
  m.def(
      "start_at_rest",
      [](const Robot& robot, const SimulationSettings& s, const ExternalWrench& external, const VecX& pose) {
        Plant plant(robot, PlantParameters{});
        TensionDistribution tda(robot);
        VecX x, tensions(robot.n_cables());
        const Status st = start_at_rest(plant, tda, s.method, s.tda, VecN(pose), external, x, tensions);
        nb::dict out;
        out["status"] = std::string(to_string(st));
        out["message"] = std::string(st == Status::Ok ? "" : "the start state cannot be found at the first pose");
        out["tensions"] = tensions;
        out["l0_ref"] = VecX(plant.l0_ref());
        return out;
      },
      nb::arg("robot"), nb::arg("settings"), nb::arg("external"), nb::arg("pose"));
  // The unstrained lengths l0 at which the cables carry `tensions` at `pose` (winches at rest):
  // the plant's rule k_i (l_i - l0_i) = t_i, k_i = E S / (l0_i + l_extra,i).
  m.def(
      "unstrained_lengths",
      [](const Robot& robot, const VecX& pose, const VecX& tensions) {
        PlantParameters locked;
        locked.winches_locked = true;
        Plant plant(robot, locked);
        VecX x;
        const Status st = plant.initial_state(VecN(pose), tensions, x);
        if (st == Status::Singular) raise_value("pose: a cable has zero length (singular)");
        if (st != Status::Ok)
          raise_value("pose, tensions: one pose of the pattern and one finite tension per cable, each above -E S");
        return VecX(plant.l0_ref());
      },
      nb::arg("robot"), nb::arg("pose"), nb::arg("tensions"));
  m.def(
      "external_wrench_at",
      [](const ExternalWrench& external, double time, const VecX& state) {
        if (state.size() < 13) raise_value("state: expected the plant's state [p, q, v, w, theta, theta_dot]");
        const Mat3 R = rotation_from_quaternion(state(3), state(4), state(5), state(6));  // q = (w, x, y, z)
        return Vec6(external.at(time, state, R));
      },
      nb::arg("external"), nb::arg("time"), nb::arg("state"));
  nb::class_<PyWinches>(m, "Winches")
      .def(nb::init<const Robot&>(), nb::arg("robot"), nb::keep_alive<1, 2>())
      .def(
          "applied_torques",
          [](PyWinches& w, const VecX& theta_dot, const VecX& tau) {
            const int m = w.plant.robot().n_cables();
            if (theta_dot.size() != m || tau.size() != m) raise_value("theta_dot, tau: one value per cable");
            w.x.tail(m) = theta_dot;
            w.plant.applied_torques(w.x, tau, w.applied);
            return w.applied;
          },
          nb::arg("theta_dot"), nb::arg("tau"));
  // The wrench M(X) [a; alpha] + b(X, w) (platform.hpp) the cables and the external wrench must
  // produce to follow a trajectory, per pose: poses (N, n), twists and twist rates (N, n, screw
  // rows of the pattern); returns (N, n) in the pattern's rows.
  m.def(
      "platform_wrench",
      [](const Robot& robot, const In2& poses, const In2& twists, const In2& rates) {
        const size_t N = poses.shape(0), n = robot.dof();
        if (poses.shape(1) != n || twists.shape(1) != n || rates.shape(1) != n || twists.shape(0) != N ||
            rates.shape(0) != N)
          raise_value("poses, twists, twist rates: expected three (N, " + std::to_string(n) + ") arrays");
        Array out = new_array({N, n});
        for (size_t k = 0; k < N; ++k) {
          const Pose P = pose_from_coordinates(robot.pattern(), row_n(poses, k));
          const Vec6 w = screw_from_coordinates(robot.pattern(), row_n(twists, k));
          const Vec6 a = screw_from_coordinates(robot.pattern(), row_n(rates, k));
          const VecN wrench = coordinates_from_screw(robot.pattern(), platform_wrench(robot, P.R, a.head<3>(), a.tail<3>(), w.tail<3>()));
          for (size_t c = 0; c < n; ++c) data(out)[k * n + c] = wrench(c);
        }
        return out;
      },
      nb::arg("robot"), nb::arg("poses"), nb::arg("twists"), nb::arg("twist_rates"));
  // The plant's state [p, q, v, w, theta = 0, theta_dot = 0] (plant.hpp) at poses (N, n) moving
  // with twists (N, n, screw rows of the pattern): what a state-dependent external wrench reads.
  m.def(
      "plant_states",
      [](const Robot& robot, const In2& poses, const In2& twists) {
        const size_t N = poses.shape(0), n = robot.dof(), size = 13 + 2 * robot.n_cables();
        if (poses.shape(1) != n || twists.shape(1) != n || twists.shape(0) != N)
          raise_value("poses, twists: expected two (N, " + std::to_string(n) + ") arrays");
        Array out = new_array({N, size});
        for (size_t k = 0; k < N; ++k) {
          const Pose P = pose_from_coordinates(robot.pattern(), row_n(poses, k));
          const Vec6 w = screw_from_coordinates(robot.pattern(), row_n(twists, k));
          double* state = data(out) + k * size;
          Eigen::Map<Vec3>{state} = P.p;
          Eigen::Map<Eigen::Vector4d>{state + 3} = quaternion_from_rotation(P.R);
          Eigen::Map<Vec6>{state + 7} = w;
        }
        return out;
      },
      nb::arg("robot"), nb::arg("poses"), nb::arg("twists"));
  m.def("simulate", &run_simulation, nb::arg("robot"), nb::arg("pose_d"), nb::arg("twist_d"), nb::arg("twist_rate_d"),
        nb::arg("settings"), nb::arg("external"));
  m.def("simulate_mujoco", &run_mujoco, nb::arg("robot"), nb::arg("pose_d"), nb::arg("twist_d"),
        nb::arg("twist_rate_d"), nb::arg("settings"), nb::arg("external"), nb::arg("library"), nb::arg("version"),
        nb::arg("model"), nb::arg("data"), nb::arg("qpos").noconvert(), nb::arg("qvel").noconvert(),
        nb::arg("xpos").noconvert(), nb::arg("xmat").noconvert(), nb::arg("ten_length").noconvert(), nb::arg("ten_velocity").noconvert(),
        nb::arg("tendon_stiffness").noconvert(), nb::arg("tendon_damping").noconvert(),
        nb::arg("xfrc_applied").noconvert(), nb::arg("ctrl").noconvert(), nb::arg("l0_ref"), nb::arg("tensions0"),
        nb::arg("winches_locked"), nb::arg("carriage_offset"));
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
        if (pose.size() != robot.dof() || w_e.size() != robot.dof())
          raise_value("settle: the pose and wrench need " + std::to_string(robot.dof()) + " values each");
        settle(robot, VecN(pose), tensions, VecN(w_e), settings, result);
        return result;
      },
      nb::arg("robot"), nb::arg("pose"), nb::arg("tensions"), nb::arg("w_e"), nb::arg("settings"));
  m.attr("SETTLE_STEP") = kSettleStep;
}
