# Benchmark drivers: each prints its figures (Google Benchmark).
file(GLOB _bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(_src ${_bench_srcs})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_compile_options(${_name} PRIVATE ${FORESTINV_WARNINGS})
  target_link_libraries(${_name} PRIVATE forestinv_pipeline benchmark::benchmark)
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
