# The parsers that read user files, as functions (fuzz_targets.hpp): linked by
# the libFuzzer executables (FORESTINV_FUZZ=ON) and by the ordinary test that
# replays tests/fuzz/regressions/ (module fuzz, tests/CMakeLists.txt).
add_library(forestinv_fuzz_targets STATIC fuzz_targets.cpp)
target_include_directories(forestinv_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_include_directories(forestinv_fuzz_targets SYSTEM PRIVATE ${roscpp_serialization_INCLUDE_DIRS})
target_compile_options(forestinv_fuzz_targets PRIVATE ${FORESTINV_WARNINGS})
target_link_libraries(forestinv_fuzz_targets PUBLIC forestinv_io PRIVATE ${roscpp_serialization_LIBRARIES})

if(NOT FORESTINV_FUZZ)
  return()
endif()

# forestinv_fuzz_seeds OUT_DIR writes the seed corpora with forestinv's writers.
add_executable(forestinv_fuzz_seeds make_seeds.cpp)
target_compile_options(forestinv_fuzz_seeds PRIVATE ${FORESTINV_WARNINGS})
target_link_libraries(forestinv_fuzz_seeds PRIVATE forestinv_io forestinv_test_support)
set_target_properties(forestinv_fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)

# One libFuzzer executable per target: <name>_fuzz runs Fuzz<Name>().
set(FORESTINV_FUZZ_TARGETS
  rosbag_scanner:FuzzRosbagScanner rosbag_reader:FuzzRosbagReader ros1_messages:FuzzRos1Messages
  mcap:FuzzMcap cdr_messages:FuzzCdrMessages pointcloud2_layout:FuzzPointCloud2Layout db3:FuzzDb3
  ros2_metadata:FuzzRos2Metadata las:FuzzLas pcd:FuzzPcd ply:FuzzPly config:FuzzConfig)
foreach(_pair ${FORESTINV_FUZZ_TARGETS})
  string(REPLACE ":" ";" _pair ${_pair})
  list(GET _pair 0 _name)
  list(GET _pair 1 _function)
  add_executable(${_name}_fuzz fuzz_main.cpp)
  target_compile_definitions(${_name}_fuzz PRIVATE FORESTINV_FUZZ_FUNCTION=${_function})
  target_compile_options(${_name}_fuzz PRIVATE ${FORESTINV_WARNINGS})
  target_link_options(${_name}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${_name}_fuzz PRIVATE forestinv_fuzz_targets)
  set_target_properties(${_name}_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  list(APPEND _fuzzers ${_name}_fuzz)
endforeach()
add_custom_target(fuzzers DEPENDS ${_fuzzers} forestinv_fuzz_seeds)
