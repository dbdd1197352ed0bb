// The closed loop with MuJoCo as the plant (Python: simulate(plant="mujoco")): the controller of
// controller.hpp, the winch rules of plant.hpp, the cable law of cable_law.hpp and the log of
// simulation.hpp, with MuJoCo integrating a model the caller built (src/cdpr/sim/mujoco_plant.py
// writes it: a platform body, free or on the pattern's joints, one spatial tendon per cable, and
// with free winches one carriage on a slide joint per cable, the carriages first in qpos and
// qvel; over swivelling pulleys one hinged pulley per such cable, after the platform). No control
// tick goes through Python.
//
// MuJoCo is reached through its C API's mj_step and mj_forward, as function pointers, and through
// the arrays of the caller's mjModel and mjData: the core needs no MuJoCo header or library to
// build, and runs against the MuJoCo the caller loaded (load_mujoco_library finds the functions in
// it at run time).
//
// Control tick k: mj_forward (the derived quantities at the state mj_step reached); the tendon
// stiffness k_i and damping c_i at the carriage positions (l0_i = l0_ref_i - s_i); the
// controller reads l0, theta_dot = s_dot / r and the true pose and twist; the motor force on
// each carriage is G tau_applied / r (tau_applied: the winch's torque and speed limits); the
// external wrench, held over the tick, goes to the platform's xfrc_applied (force at the centre
// of mass, moment minus c x F); then T / dt calls of mj_step.
#pragma once
#include <string>

#include "cdpr/sim/simulation.hpp"

namespace cdpr {

// A view of one of MuJoCo's arrays: its first element and its length.
template <typename T>
struct MujocoArray {
  T* data = nullptr;
  Eigen::Index size = 0;
  T& operator[](Eigen::Index i) const { return data[i]; }
};

struct MujocoPlant {
  // mj_step and mj_forward, guarded by the caller: 0 when MuJoCo reported no error, else nonzero
  // with `error` saying what MuJoCo said (the run then stops, NotConverged).
  using Function = int (*)(const void* model, void* data);
  Function step = nullptr, forward = nullptr;
  const char* (*error)() = nullptr;
  const void* model = nullptr;  // mjModel*
  void* data = nullptr;         // mjData*
  // Views into the model and data: qpos (nq), qvel (nv), the platform body's rows of xpos (3),
  // xmat (9) and xfrc_applied (6), the tendons' ten_length, ten_velocity, tendon_stiffness,
  // tendon_damping (m each), and ctrl (one per carriage; none with locked winches). The
  // carriages' coordinates come first in qpos and qvel, then the platform's: a free joint for
  // 3R3T (7 and 6), else one joint per coordinate of the pattern, in its order (slides along the
  // base frame's axes, a hinge about y: qvel is the pattern's twist).
  MujocoArray<const double> qpos, qvel, xpos, xmat, ten_length, ten_velocity;
  MujocoArray<double> tendon_stiffness, tendon_damping, xfrc_applied, ctrl;
  // Over swivelling pulleys: the pulleys' hinges, one per cable with a pulley in cable order,
  // follow the platform's coordinates in qpos, and swivel_spring views their spring angles
  // (mjModel's qpos_spring there; empty without pulleys). MuJoCo's wrapping cylinder has no
  // groove, so a cable does not hold its pulley in the anchor's plane (mujoco_plant.py): each tick
  // the loop sets each hinge's spring angle to the pulley's swivel angle at the platform's pose.
  MujocoArray<double> swivel_spring;
  bool winches_locked = false;  // true: no carriages, the tendons start before the exit points
  // Each tendon's length before its exit point at s = 0 (its spring length is l0_ref + this):
  // carriage to exit point with free winches; with locked winches 0, or over pulleys the short
  // stretch of the swivel axis before the exit point that MuJoCo's wrapping needs.
  double carriage_offset = 0.0;
  // MuJoCo's global error handler (mju_user_error) and the handler that turns an error into a
  // guarded call's nonzero return: run_mujoco_loop sets the one for the run and restores the
  // other after it (both null: the handler is left alone).
  void (**error_handler)(const char*) = nullptr;
  void (*trap)(const char*) = nullptr;
};

// Points plant.step, forward, error, error_handler and trap at the MuJoCo library at `path` (the
// copy already loaded in this process if there is one, else loaded now and kept loaded): calls of
// mj_step and mj_forward that return nonzero, with the message of MuJoCo's error, instead of
// letting MuJoCo's default handler exit the process. Only MuJoCo's C frames lie between such a
// call's setjmp and the handler's longjmp. Set-up only: throws std::invalid_argument when the
// library cannot be loaded, lacks mj_step, mj_forward, mju_user_error or mj_version, or is not
// MuJoCo `version` (mj_version()).
void load_mujoco_library(const std::string& path, int version, MujocoPlant& plant);

// Runs the loop (arguments as Simulation::run; any motion pattern). `l0_ref` are the
// unstrained lengths with every carriage at s = 0 and `tensions0` the command the start state
// holds (start_at_rest gives both; the caller built MuJoCo's model from them).
// InvalidInput for sizes, non-finite numbers, dt or rate out of range or a plant with a missing
// function or an array of the wrong length; NotConverged if MuJoCo's state stops being finite or MuJoCo reports an error.
// log.status and log.message say so.
Status run_mujoco_loop(const Robot& robot, const SimulationSettings& settings, const MujocoPlant& plant,
                       const VecX& l0_ref, const VecX& tensions0, const Simulation::Columns& pose_d,
                       const Simulation::Columns& twist_d, const Simulation::Columns& twist_rate_d,
                       const ExternalWrench& w_e, SimulationLog& log);

}  // namespace cdpr
