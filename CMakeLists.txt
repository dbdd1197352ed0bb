# The Python extension cdpr._core: thin nanobind bindings over the C++ core in cpp/.
cmake_minimum_required(VERSION 3.18)
project(cdpr LANGUAGES CXX)

set(CDPR_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(CDPR_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
set(CDPR_INSTALL OFF CACHE BOOL "" FORCE)  # the wheel holds the Python package only, not the C++ package

# pip builds each install in a new isolated environment, so Eigen's and nanobind's files would
# come from a new temporary path each time and every object would recompile. Copied under the
# build tree (a file rewritten only where its content changed), they keep one path and their
# timestamps, and a second install of the same source reuses the build (pyproject.toml's
# build-dir): only what changed recompiles. The targets live in subdirectories (cpp/, src/_core/)
# because scikit-build-core clears the top level's CMakeFiles/ when the environment moves.
function(cdpr_stable_copy from to)
  file(GLOB_RECURSE files RELATIVE "${from}" "${from}/*")
  foreach(file IN LISTS files)
    if(NOT file MATCHES "__pycache__")
      configure_file("${from}/${file}" "${to}/${file}" COPYONLY)
    endif()
  endforeach()
endfunction()
set(CDPR_DEPS "${CMAKE_BINARY_DIR}/deps")

include(cpp/cmake/cmeel_prefixes.cmake)
foreach(prefix IN LISTS CDPR_CMEEL_PREFIXES)
  if(EXISTS "${prefix}/share/eigen3/cmake/Eigen3Config.cmake")
    cdpr_stable_copy("${prefix}/include/eigen3" "${CDPR_DEPS}/eigen/include/eigen3")
    cdpr_stable_copy("${prefix}/share/eigen3/cmake" "${CDPR_DEPS}/eigen/share/eigen3/cmake")
    set(Eigen3_DIR "${CDPR_DEPS}/eigen/share/eigen3/cmake" CACHE PATH "Eigen's copy under the build tree" FORCE)
    break()
  endif()
endforeach()
add_subdirectory(cpp)

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import nanobind, os; print(os.path.dirname(nanobind.__file__))"
                OUTPUT_VARIABLE nanobind_package OUTPUT_STRIP_TRAILING_WHITESPACE)
cdpr_stable_copy("${nanobind_package}" "${CDPR_DEPS}/nanobind")
set(nanobind_DIR "${CDPR_DEPS}/nanobind/cmake" CACHE PATH "nanobind's copy under the build tree" FORCE)
find_package(nanobind CONFIG REQUIRED)

add_subdirectory(src/_core)
