// io::OpenSurvey: chooses the reader by content. A directory with
// metadata.yaml (or .mcap/.db3 files) is a ROS 2 bag, any other a scan
// folder; a file starting with the ROS bag magic is a ROS 1 bag, one starting
// with the MCAP or SQLite magic a ROS 2 bag, whatever its name.
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/io/bag_scanner.hpp"
#include "forestinv/io/ros2_bag.hpp"
#include "forestinv/io/ros2_reader.hpp"
#include "forestinv/io/rosbag_reader.hpp"
#include "forestinv/io/scan_folder.hpp"
#include "forestinv/io/survey_reader.hpp"

namespace forestinv::io {

std::unique_ptr<SurveyReader> OpenSurvey(const std::string& path, const config::InputOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) {
    if (IsRos2Bag(path)) return OpenRos2Bag(path, options);
    if (IsScanFolder(path)) return OpenScanFolder(path, options);
    throw Error(path +
                ": not a survey log (a directory without metadata.yaml, .mcap or .db3 files, "
                "or .bin, .pcd or .ply scans directly or in velodyne/)");
  }
  const BagFileHead head = ReadBagFileHead(path);
  if (head.is_bag) return OpenRosbag(path, options);
  if (IsRos2Bag(path)) return OpenRos2Bag(path, options);
  if (head.magic.rfind("#ROSBAG V", 0) == 0) {
    throw Error(path + ": not a ROS1 bag v2.0 (found \"" + head.magic +
                "\"; only bag format 2.0 is supported)");
  }
  // A file named as a ROS 2 bag gets the ROS 2 reader's error (bad magic, ...);
  // any other file is taken for a ROS 1 bag, whose reader phrases the error.
  const std::string ext = std::filesystem::path(path).extension().string();
  const std::string name = std::filesystem::path(path).filename().string();
  if (ext == ".mcap" || ext == ".db3" || name == "metadata.yaml") return OpenRos2Bag(path, options);
  return OpenRosbag(path, options);
}

}  // namespace forestinv::io
