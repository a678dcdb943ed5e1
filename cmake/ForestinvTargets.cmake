# Helpers shared by lib/, app/, tests/ and bench/.

# forestinv_module(NAME DEPS...) builds lib/forestinv/NAME/*.cpp into the static
# library forestinv_NAME. Sources are globbed so adding a file needs no CMake edit.
function(forestinv_module name)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/lib/forestinv/${name}/*.cpp)
  string(REPLACE "/" "_" _target "forestinv_${name}")
  if(NOT _srcs)
    # A module that has only headers so far (or none yet) still links.
    add_library(${_target} INTERFACE)
    target_include_directories(${_target} INTERFACE ${PROJECT_SOURCE_DIR}/lib)
    target_link_libraries(${_target} INTERFACE ${ARG_PUBLIC})
    return()
  endif()
  add_library(${_target} STATIC ${_srcs})
  target_include_directories(${_target} PUBLIC ${PROJECT_SOURCE_DIR}/lib)
  target_compile_options(${_target} PRIVATE ${FORESTINV_WARNINGS})
  target_link_libraries(${_target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
endfunction()

# forestinv_test_module(MODULE LIBS...) builds every tests/MODULE/*_test.cpp into
# one GoogleTest executable (one test file per source file, one binary per module
# to keep link time down) and registers each test with ctest.
function(forestinv_test_module module)
  file(GLOB _srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${module}/*_test.cpp)
  if(NOT _srcs)
    return()
  endif()
  set(_target forestinv_${module}_tests)
  add_executable(${_target} ${_srcs})
  target_compile_options(${_target} PRIVATE ${FORESTINV_WARNINGS})
  target_include_directories(${_target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${_target} PRIVATE ${ARGN} forestinv_test_support GTest::gtest GTest::gmock GTest::gtest_main)
  add_dependencies(${_target} ${FORESTINV_PLUGINS})  # loaded by tests that read rasters, run a network, ...
  if(module STREQUAL "e2e" OR module STREQUAL "faults")
    add_dependencies(${_target} forestinv)  # end-to-end and fault tests run the real binary
  endif()
  include(GoogleTest)
  # Sanitizer builds run 5-15x slower (TSan on the simulated surveys the most).
  set(_timeout 600)
  if(FORESTINV_SANITIZE)
    set(_timeout 3600)
  endif()
  gtest_discover_tests(${_target} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${module} TIMEOUT ${_timeout})
endfunction()
