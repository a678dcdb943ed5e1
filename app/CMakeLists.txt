file(GLOB _app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(forestinv ${_app_srcs})
target_compile_options(forestinv PRIVATE ${FORESTINV_WARNINGS})
target_link_libraries(forestinv PRIVATE forestinv_pipeline CLI11::CLI11)
target_compile_definitions(forestinv PRIVATE FORESTINV_VERSION="${PROJECT_VERSION}")
set_target_properties(forestinv PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(forestinv ${FORESTINV_PLUGINS})  # the plugins it loads on demand
