# The Python extension cdpr._core: thin nanobind bindings over the C++ core in cpp/.
cmake_minimum_required(VERSION 3.18)
project(cdpr LANGUAGES CXX)

set(CDPR_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(CDPR_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
set(CDPR_INSTALL OFF CACHE BOOL "" FORCE)  # the wheel holds the Python package only, not the C++ package
add_subdirectory(cpp)

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(nanobind CONFIG REQUIRED)

# NOMINSIZE: nanobind would otherwise build with -Os, which slows Eigen code down.
nanobind_add_module(_core NB_STATIC NOMINSIZE
  src/_core/module.cpp
  src/_core/bind_pose.cpp
  src/_core/bind_robot.cpp
  src/_core/bind_tda.cpp
  src/_core/bind_sim.cpp
  src/_core/bind_workspace.cpp
)
target_link_libraries(_core PRIVATE cdpr::core ${CMAKE_DL_LIBS})  # dlopen: MuJoCo's library (bind_sim.cpp)
install(TARGETS _core LIBRARY DESTINATION cdpr)
