cmake_minimum_required(VERSION 3.22)
project(forestinv VERSION 0.1.0 LANGUAGES C CXX)

# forestinv: LiDAR-inertial forest survey → map → per-tree inventory.
# Every dependency comes from Debian packages through find_package; nothing is
# downloaded at configure, build or run time.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FORESTINV_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(FORESTINV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FORESTINV_BUILD_BENCH "Build the benchmark drivers" ON)
# Reliability builds (scripts/check-sanitizers.sh, scripts/fuzz.sh).
set(FORESTINV_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread")
option(FORESTINV_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)

set(FORESTINV_WARNINGS -Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND FORESTINV_WARNINGS -Wshadow=local)
else()
  list(APPEND FORESTINV_WARNINGS -Wshadow-uncaptured-local)  # clang's closest to -Wshadow=local
endif()
list(APPEND FORESTINV_WARNINGS -Wnon-virtual-dtor)
if(FORESTINV_WERROR)
  list(APPEND FORESTINV_WARNINGS -Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(Threads REQUIRED)
# Debian's VTK (pulled in by PCL io) names MPI::MPI_C in its link interface
# without finding MPI itself.
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.12 REQUIRED COMPONENTS common io)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(PNG REQUIRED)
find_package(GDAL REQUIRED)
find_package(Torch REQUIRED)
# ROS 1 bag storage and message definitions (Debian's catkin-generated configs).
# rosbag_storage's config pulls in pluginlib → ament_cmake_core, which runs a
# Python helper needing Debian's python3-ament-package: point it at the system
# interpreter, not whatever python3 comes first on PATH (e.g. pyenv).
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python with ament_package")
endif()
find_package(rosbag_storage REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(roscpp_serialization REQUIRED)
find_package(rostime REQUIRED)

include(cmake/ForestinvTargets.cmake)
include(cmake/ForestinvSanitizers.cmake)

add_subdirectory(lib)
add_subdirectory(app)
if(FORESTINV_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FORESTINV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(FORESTINV_BUILD_TESTS OR FORESTINV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
