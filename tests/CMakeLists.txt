find_package(GTest REQUIRED)
file(GLOB_RECURSE INFERMOD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cpp)
add_executable(infermod_tests ${INFERMOD_TEST_SOURCES})
target_link_libraries(infermod_tests PRIVATE infermod_core GTest::gtest GTest::gtest_main TBB::tbb)
target_include_directories(infermod_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
if(INFERMOD_PRECOMPILED_HEADERS)
  target_precompile_headers(infermod_tests PRIVATE ${INFERMOD_COMMON_PCH} <gtest/gtest.h>)
endif()
# Tests find bundled data in tests/data and the team's real data in ../shared/data (skipped when absent).
target_compile_definitions(infermod_tests PRIVATE
  INFERMOD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  INFERMOD_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
include(GoogleTest)
gtest_discover_tests(infermod_tests DISCOVERY_TIMEOUT 60)
