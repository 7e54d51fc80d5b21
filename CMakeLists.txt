# infermod: C++ core library, pybind11 module, CLI and GoogleTest suite.
#
# Built with Debian's cmake (3.25). A pip-installed cmake 4.x also configures this file, but it
# rejects old cmake_minimum_required() lines inside some of Debian's package config files, so
# scripts/ always call /usr/bin/cmake.
cmake_minimum_required(VERSION 3.22)
project(infermod VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(INFERMOD_BUILD_PYTHON "Build the pybind11 module _infermod" ON)
option(INFERMOD_BUILD_CLI "Build the infermod command-line tool" ON)
option(INFERMOD_BUILD_TESTS "Build the GoogleTest suite" ON)

# Every dependency comes from Debian's packages (see scripts/setup.sh); nothing is vendored.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(liblzf REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Debian installs FindOpenVDB.cmake outside CMake's default module path.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

# Precompiled headers (per target, INFERMOD_COMMON_PCH plus each target's heavy headers): Eigen,
# the standard library, CLI11, pybind11 and GoogleTest are parsed once per target instead of once
# per source file, the larger part of a fresh build (CI builds from scratch). Every source still
# includes what it uses, so the build is the same with the option off.
option(INFERMOD_PRECOMPILED_HEADERS "Precompile the headers most sources include" ON)
set(INFERMOD_COMMON_PCH <algorithm> <cmath> <memory> <optional> <string> <vector> <Eigen/Core> <Eigen/Geometry>)

# AddressSanitizer and UndefinedBehaviorSanitizer over the core, the CLI and the C++ tests
# (scripts/sanitize.sh). Any report aborts the process, so ctest counts it as a failure.
option(INFERMOD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(INFERMOD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(native)

if(INFERMOD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
