# Dependencies point one way: core ← config ← io ← algorithms ← pipeline ← app.
forestinv_module(core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt Threads::Threads
  PRIVATE ${CMAKE_DL_LIBS})
# Where core/plugin.cpp looks for plugins when the binary runs from the build tree.
target_compile_definitions(forestinv_core PRIVATE FORESTINV_PLUGIN_BUILD_DIR="${PROJECT_BINARY_DIR}")
forestinv_module(config PUBLIC forestinv_core)

# ROS 2 bags: MCAP chunks (zstd, lz4 frames) and sqlite3 storage, from
# Debian's libzstd-dev, liblz4-dev and libsqlite3-dev through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FORESTINV_ROS2_DEPS REQUIRED IMPORTED_TARGET libzstd liblz4 sqlite3)

# ROS 1 message headers are catkin-style: include dirs and libraries as variables.
# GDAL (GeoTIFF, CRS) and PCL's PCD reader are plugins (below), not linked.
forestinv_module(io
  PUBLIC forestinv_config
  PRIVATE ${rosbag_storage_LIBRARIES} ${roscpp_serialization_LIBRARIES} ${rostime_LIBRARIES}
          BZip2::BZip2 PNG::PNG TBB::tbb PkgConfig::FORESTINV_ROS2_DEPS)
target_include_directories(forestinv_io SYSTEM PRIVATE
  ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS})

# forestinv_plugin(NAME FOLDER LIBS...) builds lib/forestinv/FOLDER/*.cpp into
# the plugin libNAME.so beside the executable (core/plugin.hpp: linking these
# libraries would cost every process its start-up). It carries its own copy of
# the static forestinv code it uses, hidden (--exclude-libs), so those
# libraries are built as PIC; it exports only its entry point.
function(forestinv_plugin name folder)
  file(GLOB _srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/forestinv/${folder}/*.cpp)
  add_library(${name} MODULE ${_srcs})
  target_compile_options(${name} PRIVATE ${FORESTINV_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE LINKER:--exclude-libs,ALL LINKER:--as-needed)
  if(NOT FORESTINV_SANITIZE)
    # Sanitizer runtimes live in the executable that loads the plugin.
    target_link_options(${name} PRIVATE LINKER:--no-undefined)
  endif()
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()
set(FORESTINV_PLUGINS forestinv_gdal forestinv_pcl forestinv_torch CACHE INTERNAL "plugins a forestinv process may load")
forestinv_plugin(forestinv_gdal io_gdal forestinv_core GDAL::GDAL)
forestinv_plugin(forestinv_pcl io_pcl forestinv_core ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES})
target_include_directories(forestinv_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# The forest/sensor simulator: pure algorithms, no file access.
forestinv_module(sim PUBLIC forestinv_config TBB::tbb)

# Inventory algorithms: DEM and height normalisation; stems, clustering, DBH.
forestinv_module(dem PUBLIC forestinv_config TBB::tbb)
forestinv_module(trees PUBLIC forestinv_config TBB::tbb PRIVATE Ceres::ceres)

# LiDAR-inertial odometry and mapping; range-image and geometric segmentation.
forestinv_module(odometry PUBLIC forestinv_config TBB::tbb PRIVATE Ceres::ceres)
forestinv_module(segment PUBLIC forestinv_config TBB::tbb PRIVATE forestinv_io forestinv_dem)
# The network's libtorch half (lib/forestinv/segment_torch/) is the plugin
# libforestinv_torch.so, loaded the first time a network runs
# (segment/network_backend.hpp): linking libtorch costs ~1.3 s of CPU.
set_target_properties(forestinv_core forestinv_config forestinv_dem forestinv_segment PROPERTIES
  POSITION_INDEPENDENT_CODE ON)
forestinv_plugin(forestinv_torch segment_torch forestinv_segment ${TORCH_LIBRARIES})
# Plot statistics, plots and the HTML report; comparisons with ground truth.
forestinv_module(report PUBLIC forestinv_config TBB::tbb PRIVATE forestinv_io opencv_core opencv_imgproc)
forestinv_module(eval PUBLIC forestinv_config TBB::tbb)

forestinv_module(pipeline PUBLIC forestinv_io forestinv_sim forestinv_dem forestinv_trees
  forestinv_odometry forestinv_segment forestinv_report forestinv_eval TBB::tbb)
# Where `simulate --preset NAME` finds configs/sim/NAME.json when the binary
# runs from the build tree.
target_compile_definitions(forestinv_pipeline PRIVATE FORESTINV_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs"
  FORESTINV_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
