# libFuzzer targets for every reader a user's file reaches: the cloud and mesh formats (PLY, PCD
# with LZF, XYZ/CSV, OBJ) and the JSON files (SCENE.json, RESULT.json, annotation sidecars).
#
# Its own project, because libFuzzer needs clang while the main build uses GCC:
#   /usr/bin/cmake -S fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14
# (scripts/fuzz.sh does this). Only the reader sources and the few they call are compiled, with
# AddressSanitizer and UndefinedBehaviorSanitizer, so a target builds in well under a minute.
cmake_minimum_required(VERSION 3.22)
project(infermod_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/ needs clang for -fsanitize=fuzzer (Debian 12: apt-get install clang-14 "
                      "libclang-rt-14-dev; configure with -DCMAKE_CXX_COMPILER=clang++-14)")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(liblzf REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(NATIVE ${CMAKE_CURRENT_SOURCE_DIR}/../native)
# Abort on the first undefined-behavior report, so a finding is a crash libFuzzer keeps.
set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# The readers and what they call, instrumented for coverage (fuzzer-no-link) and sanitized.
file(GLOB READER_SOURCES CONFIGURE_DEPENDS ${NATIVE}/src/io/*.cpp ${NATIVE}/src/io/detail/*.cpp)
add_library(fuzz_readers STATIC ${READER_SOURCES}
            ${NATIVE}/src/base/printable_text.cpp
            ${NATIVE}/src/geometry/point_cloud.cpp
            ${NATIVE}/src/geometry/mesh.cpp
            ${NATIVE}/src/geometry/remove_degenerate_faces.cpp
            ${NATIVE}/src/scan/scene_json.cpp
            ${NATIVE}/src/scan/scene.cpp
            ${NATIVE}/src/eval/result_json.cpp
            ${NATIVE}/src/generate/annotations.cpp)
target_include_directories(fuzz_readers PUBLIC ${NATIVE}/include PRIVATE ${NATIVE}/src)
target_compile_options(fuzz_readers PUBLIC ${SANITIZE} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(fuzz_readers PUBLIC ${SANITIZE})
target_link_libraries(fuzz_readers PUBLIC Eigen3::Eigen PRIVATE liblzf::liblzf nlohmann_json::nlohmann_json)

# One target per reader: fuzz_<name> from fuzz_<name>.cpp.
foreach(name ply pcd xyz obj scene_json result_json annotations)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE fuzz_readers)
endforeach()

# Writes the generated part of the seed corpus (fuzz/corpus/<target>/gen_*); not a fuzzer.
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE fuzz_readers)
