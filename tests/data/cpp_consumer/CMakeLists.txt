# A project of your own that uses the installed cdpr C++ core (docs/cpp.md):
#   cmake -S . -B build -DCMAKE_PREFIX_PATH="<cdpr prefix>;<Eigen prefix>" && cmake --build build
cmake_minimum_required(VERSION 3.18)
project(cdpr_consumer LANGUAGES CXX)

find_package(cdpr 0.2 REQUIRED)  # also finds Eigen 3.4

add_executable(tensions main.cpp)
target_link_libraries(tensions PRIVATE cdpr::core)  # headers, C++17 and Eigen come with it
