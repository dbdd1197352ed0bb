# The extension module cdpr._core (nanobind, found by the top-level CMakeLists.txt).
# NOMINSIZE: nanobind would otherwise build with -Os, which slows Eigen code down.
nanobind_add_module(_core NB_STATIC NOMINSIZE
  module.cpp
  bind_pose.cpp
  bind_robot.cpp
  bind_tda.cpp
  bind_sim.cpp
  bind_workspace.cpp
)
target_link_libraries(_core PRIVATE cdpr::core ${CMAKE_DL_LIBS})  # dlopen: MuJoCo's library (bind_sim.cpp)
install(TARGETS _core LIBRARY DESTINATION cdpr)
