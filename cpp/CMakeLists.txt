# The cdpr C++ core: a library of its own (target cdpr::core), usable without Python.
#   cmake -S cpp -B build/cpp -DCMAKE_BUILD_TYPE=Release && cmake --build build/cpp
# builds the library, the C++ tests (cdpr_core_tests) and the benchmarks (cdpr_bench);
#   cmake --install build/cpp --prefix <dir>
# installs the headers, the library and a CMake package (find_package(cdpr), target cdpr::core;
# docs/cpp.md).
cmake_minimum_required(VERSION 3.18)
# The version is the Python package's (pyproject.toml; tests/test_cpp_install.py checks they agree).
project(cdpr_core VERSION 0.2.0 LANGUAGES CXX)

# Tests and benchmarks by default when this is the top-level project (PROJECT_IS_TOP_LEVEL needs
# CMake 3.21; this works from 3.18 on).
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(CDPR_TOP_LEVEL ON)
else()
  set(CDPR_TOP_LEVEL OFF)
endif()
option(CDPR_BUILD_TESTS "Build the C++ tests" ${CDPR_TOP_LEVEL})
option(CDPR_BUILD_BENCHMARKS "Build the C++ benchmarks" ${CDPR_TOP_LEVEL})
# Install rules for the headers, the library and the CMake package. Off inside the Python build
# (the top-level CMakeLists.txt), so that the wheel holds only the Python package and _core.
option(CDPR_INSTALL "Install the C++ core (headers, library, CMake package config)" ${CDPR_TOP_LEVEL})
# A second build type for the tests: AddressSanitizer + UndefinedBehaviorSanitizer on the library
# and everything that links it (-O1 -g1, any report aborts the run). See docs/testing.md.
option(CDPR_SANITIZE "Build with -fsanitize=address,undefined (tests only; not for the Python module)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Eigen from the cmeel-eigen wheel, or any Eigen 3.4 CMake finds.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/cmeel_prefixes.cmake)
find_package(Eigen3 3.4 CONFIG REQUIRED)

# One folder a layer, each using only the ones above it (docs/architecture.md; tests/test_include_graph.py).
set(CDPR_CORE_SOURCES
  src/core/pose.cpp
  src/model/motion_pattern.cpp
  src/model/winch.cpp
  src/model/pulley.cpp
  src/model/robot.cpp
  src/kinematics/geometry.cpp
  src/kinematics/forward_geometry.cpp
  src/kinematics/stiffness.cpp
  src/tension/tension_space.cpp
  src/tension/feasible/polygon.cpp
  src/tension/feasible/polytope.cpp
  src/tda/barycenter.cpp
  src/tda/closed_form.cpp
  src/tda/dykstra.cpp
  src/tda/gradient.cpp
  src/tda/lp.cpp
  src/tda/puncture.cpp
  src/tda/qp.cpp
  src/tda/simplex.cpp
  src/tda/affine_stiffness.cpp
  src/tda/sotda.cpp
  src/tda/sotda_optimal.cpp
  src/tda/tension_distribution.cpp
  src/tda/feasible_set.cpp
  src/tda/solutions.cpp
  src/workspace/workspace.cpp
  src/sim/platform.cpp
  src/sim/cable_law.cpp
  src/sim/plant.cpp
  src/sim/controller.cpp
  src/sim/simulation.cpp
  src/sim/step_stability.cpp
  src/sim/mujoco_loop.cpp
  src/sim/mujoco_library.cpp
  src/sim/path_check.cpp
)
add_library(cdpr_core STATIC ${CDPR_CORE_SOURCES})
add_library(cdpr::core ALIAS cdpr_core)
include(GNUInstallDirs)
target_include_directories(cdpr_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cdpr_core PUBLIC Eigen3::Eigen PRIVATE ${CMAKE_DL_LIBS})  # dlopen: MuJoCo (sim/mujoco_loop.hpp)
target_compile_features(cdpr_core PUBLIC cxx_std_17)
# PIC so that it can be linked into a shared module (the Python extension); hidden visibility so
# that, there, calls inside the core bind directly instead of through the PLT (the simulator
# loop makes many small calls).
set_target_properties(cdpr_core PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                      EXPORT_NAME core)  # cdpr::core when installed, as the alias above
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(cdpr_core PRIVATE -Wall -Wextra)
endif()

if(CDPR_SANITIZE)
  # A compiler without the sanitizer runtimes (libasan, libubsan) fails here, with this message,
  # which tests/test_cpp_core.py reads to skip rather than fail.
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=address,undefined")
  set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=address,undefined")
  check_cxx_source_compiles("int main() { return 0; }" CDPR_SANITIZERS_LINK)
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(NOT CDPR_SANITIZERS_LINK)
    message(FATAL_ERROR "CDPR_SANITIZE: the compiler cannot link a program with -fsanitize=address,undefined "
                        "(no sanitizer runtime: install libasan and libubsan for this compiler)")
  endif()
  # After the build type's flags, so these win: -O1 is fast enough and keeps the reports
  # readable; -g1 (line tables) gives every report its file:line, where full -g makes GCC's
  # variable tracking take much longer on the large test files. -fno-sanitize-recover: a UB
  # report aborts instead of printing and going on, so it cannot pass unnoticed (ASan always stops
  # at its first report).
  set(CDPR_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
      -O1 -g1)
  # The core itself with every check. The code that links it (the tests; the core's inline
  # headers and Eigen as instantiated there) with every check but UBSan's null and alignment
  # ones, which are most of the compile time on the Eigen-heavy test files (test_polygon.cpp)
  # and add little there: a null dereference still stops the run (ASan reports
  # the SEGV), and Eigen's own assertions (Debug) check the alignment of its fixed-size objects.
  target_compile_options(cdpr_core PRIVATE ${CDPR_SANITIZE_FLAGS})
  target_compile_options(cdpr_core INTERFACE ${CDPR_SANITIZE_FLAGS} -fno-sanitize=null,alignment)
  target_link_options(cdpr_core PUBLIC -fsanitize=address,undefined)
endif()

# Robot files read from C++ (cdpr/model/robot_file.hpp): a library of its own, cdpr::robot_files,
# built when yaml-cpp is found (a robot controller's usual dependency); the core, the Python
# module and the installed package do not need it.
option(CDPR_ROBOT_FILES "Build cdpr::robot_files (cdpr::load_robot_file; needs yaml-cpp)" ${CDPR_TOP_LEVEL})
if(CDPR_ROBOT_FILES AND NOT CDPR_SANITIZE)
  find_package(yaml-cpp CONFIG QUIET)
  if(yaml-cpp_FOUND)
    add_library(cdpr_robot_files STATIC src/model/robot_file.cpp)
    add_library(cdpr::robot_files ALIAS cdpr_robot_files)
    if(TARGET yaml-cpp::yaml-cpp)
      target_link_libraries(cdpr_robot_files PUBLIC cdpr_core PRIVATE yaml-cpp::yaml-cpp)
    else()
      target_link_libraries(cdpr_robot_files PUBLIC cdpr_core PRIVATE yaml-cpp)
    endif()
    if(CDPR_BUILD_TESTS)
      add_executable(cdpr_robot_file_dump tools/robot_file_dump.cpp)
      target_link_libraries(cdpr_robot_file_dump PRIVATE cdpr::robot_files)
    endif()
  else()
    message(STATUS "cdpr: yaml-cpp not found: cdpr::robot_files (cdpr::load_robot_file) is not built "
                   "(install yaml-cpp, e.g. apt install libyaml-cpp-dev)")
  endif()
endif()

if(CDPR_BUILD_TESTS)
  add_executable(cdpr_core_tests
    tests/test_main.cpp
    tests/alloc_counter.cpp
    tests/test_geometry.cpp
    tests/test_stiffness.cpp
    tests/test_pulley.cpp
    tests/test_tension_space.cpp
    tests/test_polygon.cpp
    tests/test_polytope.cpp
    tests/test_sotda.cpp
    tests/test_tda_closed_form.cpp
    tests/test_tda_dykstra.cpp
    tests/test_tda_gradient.cpp
    tests/test_tda_lp.cpp
    tests/test_tda_puncture.cpp
    tests/test_tda_qp.cpp
    tests/test_tension_distribution.cpp
    tests/test_solutions.cpp
    tests/test_sim_plant.cpp
    tests/test_lu6.cpp
    tests/test_sim_controller.cpp
    tests/test_sim_cable_law.cpp
    tests/test_workspace.cpp
  )
  target_link_libraries(cdpr_core_tests PRIVATE cdpr::core)
  if(CDPR_SANITIZE)
    # alloc_counter.cpp defines malloc itself (forwarding to glibc), which would replace ASan's
    # malloc and break it; the sanitizer build counts through ASan's allocation hook instead.
    set_source_files_properties(tests/alloc_counter.cpp PROPERTIES HEADER_FILE_ONLY ON)
    target_sources(cdpr_core_tests PRIVATE tests/alloc_counter_sanitizer.cpp)
  endif()
  add_executable(cdpr_example_controller_loop examples/controller_loop.cpp)  # run by the tests
  if(TARGET cdpr_robot_files)  # the robot from the shipped robot file
    target_link_libraries(cdpr_example_controller_loop PRIVATE cdpr::robot_files)
    target_compile_definitions(cdpr_example_controller_loop PRIVATE
                               CDPR_ROBOT_FILE="${CMAKE_CURRENT_SOURCE_DIR}/../src/cdpr/model/models/rowc.yaml")
  else()
    target_link_libraries(cdpr_example_controller_loop PRIVATE cdpr::core)
  endif()
endif()

if(CDPR_BUILD_BENCHMARKS)
  # Each measured call's heap allocations are counted (tests/alloc_counter.cpp interposes malloc;
  # under the sanitizers, their allocation hook counts instead).
  if(CDPR_SANITIZE)
    set(CDPR_BENCH_COUNTER tests/alloc_counter_sanitizer.cpp)
  else()
    set(CDPR_BENCH_COUNTER tests/alloc_counter.cpp)
  endif()
  add_executable(cdpr_bench bench/bench_core.cpp ${CDPR_BENCH_COUNTER})
  target_link_libraries(cdpr_bench PRIVATE cdpr::core)
  add_executable(cdpr_bench_sim bench/bench_sim.cpp ${CDPR_BENCH_COUNTER})
  target_link_libraries(cdpr_bench_sim PRIVATE cdpr::core)
endif()

# The real-time contract, measured (cpp/tests/rt_contract.cpp): allocations, exceptions and
# result promises over many calls of every real-time entry point. Run by tests/test_cpp_core.py.
if(CDPR_BUILD_TESTS)
  add_executable(cdpr_rt_contract tests/rt_contract.cpp tests/exception_counter.cpp)
  if(CDPR_SANITIZE)
    target_sources(cdpr_rt_contract PRIVATE tests/alloc_counter_sanitizer.cpp)
  else()
    target_sources(cdpr_rt_contract PRIVATE tests/alloc_counter.cpp)
  endif()
  target_link_libraries(cdpr_rt_contract PRIVATE cdpr::core ${CMAKE_DL_LIBS})  # dlsym
endif()

# The installed package: <prefix>/include/cdpr/**, <prefix>/lib/libcdpr_core.a and, in
# <prefix>/lib/cmake/cdpr/, cdprConfig.cmake (finds Eigen 3.4 itself), cdprConfigVersion.cmake
# and cdprTargets*.cmake (the imported target cdpr::core). Everything in the component cdpr_dev.
if(CDPR_INSTALL)
  include(CMakePackageConfigHelpers)
  set(CDPR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cdpr)
  install(TARGETS cdpr_core EXPORT cdprTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cdpr_dev)
  install(DIRECTORY include/cdpr DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT cdpr_dev
          FILES_MATCHING PATTERN "*.hpp")
  install(EXPORT cdprTargets NAMESPACE cdpr:: DESTINATION ${CDPR_CMAKE_DIR} COMPONENT cdpr_dev)
  if(TARGET cdpr_robot_files)  # cdpr::robot_files, with yaml-cpp found by the package's config
    set_target_properties(cdpr_robot_files PROPERTIES EXPORT_NAME robot_files)
    install(TARGETS cdpr_robot_files EXPORT cdprRobotFilesTargets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cdpr_dev)
    install(EXPORT cdprRobotFilesTargets NAMESPACE cdpr:: DESTINATION ${CDPR_CMAKE_DIR} COMPONENT cdpr_dev)
  endif()
  configure_package_config_file(cmake/cdprConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/cdprConfig.cmake
                                INSTALL_DESTINATION ${CDPR_CMAKE_DIR})
  # 0.x: a new minor version may change the API, so only the same minor version is compatible.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cdprConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cdprConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/cdprConfigVersion.cmake
          DESTINATION ${CDPR_CMAKE_DIR} COMPONENT cdpr_dev)
endif()
