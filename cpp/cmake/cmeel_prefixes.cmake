# CDPR_CMEEL_PREFIXES: the cmeel.prefix folders on the Python path (where the cmeel-eigen wheel
# installs Eigen; CMake does not look there by itself), appended to CMAKE_PREFIX_PATH.
find_package(Python3 COMPONENTS Interpreter QUIET)
set(CDPR_CMEEL_PREFIXES "")
if(Python3_Interpreter_FOUND)
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
            "import os, sys; print(';'.join(os.path.join(p, 'cmeel.prefix') for p in sys.path if os.path.isdir(os.path.join(p, 'cmeel.prefix'))))"
    OUTPUT_VARIABLE CDPR_CMEEL_PREFIXES OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND CMAKE_PREFIX_PATH ${CDPR_CMEEL_PREFIXES})
endif()
