// MuJoCo's C API found at run time (mujoco_loop.hpp, load_mujoco_library), its errors trapped.
#include <cstdio>
#include <cstdlib>
#include <csetjmp>
#include <stdexcept>

#include "cdpr/sim/mujoco_loop.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <dlfcn.h>
#define CDPR_HAVE_DLOPEN 1
#endif

namespace cdpr {

namespace {

using RawFunction = void (*)(const void*, void*);
RawFunction g_step = nullptr, g_forward = nullptr;  // one MuJoCo library per process
thread_local std::jmp_buf* t_jump = nullptr;         // the guarded call of this thread, if any
thread_local char t_error[512] = "";

// MuJoCo's mju_error calls its user handler, set to this for a run: it jumps back to the guarded
// call, so that the error ends the run with a message instead of MuJoCo's default, which exits.
void on_mujoco_error(const char* message) {
  std::snprintf(t_error, sizeof t_error, "not converged: MuJoCo reported an error: %s", message);
  if (t_jump) std::longjmp(*t_jump, 1);
  std::fprintf(stderr, "MuJoCo error outside a cdpr run: %s\n", message);  // never expected: the handler is
  std::abort();                                                             // only set during a run
}

// Calls MuJoCo's function; 1 when MuJoCo reported an error during it (t_error says which).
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
int guarded_step(const void* model, void* data) { return guarded(g_step, model, data); }
int guarded_forward(const void* model, void* data) { return guarded(g_forward, model, data); }
const char* last_error() { return t_error; }

}  // namespace

void load_mujoco_library(const std::string& path, int version, MujocoPlant& plant) {
#ifdef CDPR_HAVE_DLOPEN
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (!handle) handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept loaded: never closed
  if (!handle) throw std::invalid_argument("cannot load MuJoCo's library " + path + ": " + dlerror());
  const auto step = reinterpret_cast<RawFunction>(dlsym(handle, "mj_step"));
  const auto forward = reinterpret_cast<RawFunction>(dlsym(handle, "mj_forward"));
  const auto handler = reinterpret_cast<void (**)(const char*)>(dlsym(handle, "mju_user_error"));
  const auto mj_version = reinterpret_cast<int (*)()>(dlsym(handle, "mj_version"));
  if (!step || !forward || !handler || !mj_version)
    throw std::invalid_argument(path + " lacks mj_step, mj_forward, mju_user_error or mj_version");
  if (mj_version() != version)
    throw std::invalid_argument(path + " is MuJoCo " + std::to_string(mj_version()) + ", not the expected " +
                                std::to_string(version));
  g_step = step;
  g_forward = forward;
  plant.step = guarded_step;
  plant.forward = guarded_forward;
  plant.error = last_error;
  plant.error_handler = handler;
  plant.trap = on_mujoco_error;
#else
  (void)version;
  (void)plant;
  throw std::invalid_argument("cannot load MuJoCo's library " + path + ": no dlopen on this system");
#endif
}

}  // namespace cdpr
