# The core library: no Python, no Blender. Sources are picked up by folder so that a new
# algorithm file needs no build edit; the folder tree is the architecture (see docs/architecture.md).
file(GLOB_RECURSE INFERMOD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(infermod_core STATIC ${INFERMOD_CORE_SOURCES})
target_include_directories(infermod_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(infermod_core PUBLIC Eigen3::Eigen
                                    PRIVATE nanoflann::nanoflann TBB::tbb embree liblzf::liblzf OpenVDB::openvdb
                                            nlohmann_json::nlohmann_json)
target_compile_options(infermod_core PRIVATE -Wall -Wextra)
target_compile_definitions(infermod_core PUBLIC INFERMOD_VERSION="${PROJECT_VERSION}")
if(INFERMOD_PRECOMPILED_HEADERS)
  target_precompile_headers(infermod_core PRIVATE ${INFERMOD_COMMON_PCH} <tbb/parallel_for.h>)
endif()

if(INFERMOD_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  file(GLOB INFERMOD_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
  add_executable(infermod_cli ${INFERMOD_CLI_SOURCES})
  set_target_properties(infermod_cli PROPERTIES OUTPUT_NAME infermod)
  target_link_libraries(infermod_cli PRIVATE infermod_core CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
  if(INFERMOD_PRECOMPILED_HEADERS)
    target_precompile_headers(infermod_cli PRIVATE ${INFERMOD_COMMON_PCH} <CLI/CLI.hpp> <nlohmann/json.hpp>)
  endif()
endif()

if(INFERMOD_BUILD_PYTHON)
  # Blender embeds CPython 3.11 (Debian's 3.4 and 4.1-5.0). Build against the interpreter given
  # by Python3_EXECUTABLE (scripts pass /usr/bin/python3.11, the one Debian's Blender embeds).
  find_package(Python3 3.11 EXACT REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB INFERMOD_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/*.cpp)
  pybind11_add_module(_infermod MODULE ${INFERMOD_PY_SOURCES})
  target_link_libraries(_infermod PRIVATE infermod_core TBB::tbb)
  if(INFERMOD_PRECOMPILED_HEADERS)
    target_precompile_headers(_infermod PRIVATE ${INFERMOD_COMMON_PCH} <pybind11/pybind11.h> <pybind11/numpy.h> <pybind11/stl.h>)
  endif()
  # Shared libraries a user's Blender machine lacks are copied next to the module by
  # build_addon.py into libs/; the module finds them there.
  set_target_properties(_infermod PROPERTIES INSTALL_RPATH "$ORIGIN/libs" BUILD_WITH_INSTALL_RPATH OFF)
endif()
