# ../shared/ holds real public files for tests; tests skip when it is absent.
get_filename_component(_shared "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(FORESTINV_SHARED_DIR "${_shared}" CACHE PATH "Folder with the shared real test data")

file(GLOB _support_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(forestinv_test_support STATIC ${_support_srcs})
target_include_directories(forestinv_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(forestinv_test_support SYSTEM PUBLIC
  ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS})
target_compile_definitions(forestinv_test_support PUBLIC
  FORESTINV_SHARED_DIR="${FORESTINV_SHARED_DIR}"
  FORESTINV_BINARY="$<TARGET_FILE:forestinv>"
  FORESTINV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(forestinv_test_support PRIVATE ${FORESTINV_WARNINGS})
target_link_libraries(forestinv_test_support PUBLIC forestinv_core GTest::gtest GTest::gmock
  ${rosbag_storage_LIBRARIES} ${roscpp_serialization_LIBRARIES} ${rostime_LIBRARIES})

forestinv_test_module(core forestinv_core)
forestinv_test_module(config forestinv_config)
forestinv_test_module(io forestinv_io)
forestinv_test_module(sim forestinv_sim)
forestinv_test_module(dem forestinv_dem forestinv_pipeline)
forestinv_test_module(trees forestinv_trees forestinv_pipeline)
forestinv_test_module(odometry forestinv_odometry forestinv_pipeline)
forestinv_test_module(segment forestinv_segment forestinv_pipeline)
forestinv_test_module(report forestinv_report forestinv_pipeline)
forestinv_test_module(eval forestinv_eval forestinv_pipeline)
forestinv_test_module(pipeline forestinv_pipeline)
forestinv_test_module(e2e forestinv_pipeline)
# The fault catalogue (issue 9): damaged inputs, files and runs end to end.
forestinv_test_module(faults forestinv_pipeline)
# Replays every crashing input the fuzzers found (tests/fuzz/regressions/).
forestinv_test_module(fuzz forestinv_fuzz_targets)

# The batch workflow's merge step (scripts/batch/merge_inventory.py): plain Python, no PyPI.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME e2e.merge_inventory
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/merge_inventory_test.py)
  set_tests_properties(e2e.merge_inventory PROPERTIES LABELS e2e TIMEOUT 60)
endif()
