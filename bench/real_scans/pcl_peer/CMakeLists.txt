# The PCL peer of the real-scan suite (bench/real_scans/run.py builds it into bench/out/).
# Not part of the project's build or CI: PCL is a benchmark peer, never a dependency.
cmake_minimum_required(VERSION 3.16)
project(infermod_pcl_peer CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Only the modules the correspondence-grouping pipeline uses. VTK is an optional dependency of
# PCL's io module that nothing here needs, and Debian's VTK 9.1 config fails to load without an
# MPI target, so it is not looked for at all.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.13 REQUIRED COMPONENTS common io search kdtree features filters keypoints recognition registration)
find_package(OpenMP REQUIRED)

add_executable(pcl_peer pcl_peer.cpp)
target_include_directories(pcl_peer PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(pcl_peer PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(pcl_peer PRIVATE ${PCL_LIBRARIES} OpenMP::OpenMP_CXX)
