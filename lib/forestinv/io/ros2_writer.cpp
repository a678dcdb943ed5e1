#include "forestinv/io/ros2_writer.hpp"

#include <ros/serialization.h>
#include <rosbag/exceptions.h>

#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/io/bag_scanner.hpp"
#include "forestinv/io/db3_writer.hpp"
#include "forestinv/io/mcap_writer.hpp"
#include "forestinv/io/ros2_messages.hpp"
#include "forestinv/io/ros2_metadata.hpp"
#include "forestinv/io/rosbag_backend.hpp"
#include "forestinv/io/rosbag_messages.hpp"

namespace fs = std::filesystem;

namespace forestinv::io {

// One open storage file and its topic registrations.
struct Ros2BagWriter::Storage {
  std::unique_ptr<McapWriter> mcap;
  std::unique_ptr<Db3Writer> db3;
  std::map<std::string, int64_t> ids;  // topic -> channel id / topic id
  std::map<std::string, uint16_t> schemas;
  void Close() {
    if (mcap) mcap->Close();
    if (db3) db3->Close();
  }
};

Ros2BagWriter::Ros2BagWriter(const std::string& folder, const Ros2WriterOptions& options)
    : folder_(folder), options_(options) {
  std::error_code ec;
  if (fs::exists(fs::path(folder) / "metadata.yaml", ec)) throw Error(folder + ": already holds a ROS2 bag");
  fs::create_directories(folder, ec);
  if (ec) throw Error(folder + ": cannot create (" + ec.message() + ")");
  OpenFile();
}

Ros2BagWriter::~Ros2BagWriter() {
  try {
    Close();
  } catch (...) {
    // Lost: Close() reports it to callers who want to know.
  }
}

void Ros2BagWriter::OpenFile() {
  if (storage_) storage_->Close();
  storage_ = std::make_unique<Storage>();
  std::string name = fs::path(folder_).lexically_normal().filename().string();
  if (name.empty() || name == ".") name = "bag";
  const bool mcap = options_.storage == Ros2Storage::kMcap;
  const std::string file =
      (fs::path(folder_) / (name + "_" + std::to_string(files_.size()) + (mcap ? ".mcap" : ".db3"))).string();
  if (mcap) {
    McapWriterOptions o;
    o.compression = options_.mcap_compression;
    o.chunk_size_bytes = options_.mcap_chunk_size_bytes;
    o.write_summary = options_.mcap_summary;
    storage_->mcap = std::make_unique<McapWriter>(file, o);
  } else {
    storage_->db3 = std::make_unique<Db3Writer>(file);
  }
  files_.push_back(file);
  file_messages_ = 0;
}

void Ros2BagWriter::WriteSerialized(const std::string& topic, const std::string& type, int64_t receive_ns,
                                    const std::vector<uint8_t>& bytes, const std::string& serialization_format) {
  if (closed_) throw Error(folder_ + ": write after Close()");
  if (receive_ns < 0) throw Error(folder_ + ": " + topic + ": negative receive time");
  if (options_.split_every_messages > 0 && file_messages_ >= options_.split_every_messages) OpenFile();
  Storage& s = *storage_;
  auto it = s.ids.find(topic);
  if (it == s.ids.end()) {
    int64_t id = 0;
    if (s.mcap) {
      auto schema = s.schemas.find(type);
      if (schema == s.schemas.end()) {
        schema = s.schemas.emplace(type, s.mcap->AddSchema(type, "ros2msg", Ros2MessageDefinition(type))).first;
      }
      id = s.mcap->AddChannel(schema->second, topic, serialization_format, {{"offered_qos_profiles", ""}});
    } else {
      id = s.db3->AddTopic(topic, type, serialization_format);
    }
    it = s.ids.emplace(topic, id).first;
  }
  if (s.mcap) {
    s.mcap->Write(uint16_t(it->second), uint64_t(receive_ns), uint64_t(receive_ns), bytes.data(), bytes.size());
  } else {
    s.db3->Write(it->second, receive_ns, bytes.data(), bytes.size());
  }
  bool known = false;
  for (auto& [name, count] : topics_) {
    if (name != topic) continue;
    ++count.count;
    known = true;
  }
  if (!known) topics_.push_back({topic, {type, serialization_format, 1}});
  if (messages_ == 0) first_ns_ = last_ns_ = receive_ns;
  first_ns_ = std::min(first_ns_, receive_ns);
  last_ns_ = std::max(last_ns_, receive_ns);
  ++messages_;
  ++file_messages_;
}

void Ros2BagWriter::WritePointCloud2(const std::string& topic, int64_t receive_ns, const RawPointCloud2& cloud,
                                     int64_t header_stamp_ns, const std::string& frame_id, bool is_dense) {
  WriteSerialized(topic, kRos2PointCloud2, receive_ns,
                  EncodePointCloud2Cdr(cloud, header_stamp_ns, frame_id, is_dense, options_.big_endian_cdr));
}

void Ros2BagWriter::WritePointCloud2(const std::string& topic, int64_t receive_ns, const EncodedCloud& cloud,
                                     int64_t header_stamp_ns, const std::string& frame_id) {
  WritePointCloud2(topic, receive_ns, cloud.View(), header_stamp_ns, frame_id, cloud.is_dense);
}

void Ros2BagWriter::WriteImu(const std::string& topic, int64_t receive_ns, const ImuSample& sample,
                             double accel_scale, const std::string& frame_id) {
  WriteSerialized(topic, kRos2Imu, receive_ns, EncodeImuCdr(sample, accel_scale, frame_id, options_.big_endian_cdr));
}

void Ros2BagWriter::WriteNavSatFix(const std::string& topic, int64_t receive_ns, const GnssFix& fix,
                                   const std::string& frame_id) {
  WriteSerialized(topic, kRos2NavSatFix, receive_ns, EncodeNavSatFixCdr(fix, frame_id, options_.big_endian_cdr));
}

void Ros2BagWriter::Close() {
  if (closed_) return;
  closed_ = true;
  storage_->Close();
  if (!options_.write_metadata) return;
  Ros2BagMetadata m;
  m.storage_identifier = options_.storage == Ros2Storage::kMcap ? "mcap" : "sqlite3";
  for (const auto& f : files_) m.relative_file_paths.push_back(fs::path(f).filename().string());
  for (const auto& [name, count] : topics_) m.topics.push_back({name, count.type, count.format, count.count});
  m.starting_time_ns = first_ns_;
  m.duration_ns = last_ns_ - first_ns_;
  m.message_count = messages_;
  WriteRos2Metadata((fs::path(folder_) / "metadata.yaml").string(), m);
}

void ConvertRosbagToRos2(const std::string& bag_path, const std::string& folder, const Ros2WriterOptions& options) {
  const BagFileHead head = ReadBagFileHead(bag_path);
  if (!head.is_bag || !head.IndexInFile()) throw Error(bag_path + ": not a complete ROS1 bag");
  // The backend checks the index and the records it points at before rosbag
  // reads them (IndexProblem, IndexedRecordProblem), as for OpenRosbag.
  std::unique_ptr<BagBackend> backend;
  try {
    backend = OpenIndexedBagBackend(bag_path, head);
  } catch (const rosbag::BagException& e) {
    throw Error(bag_path + ": not a complete ROS1 bag (" + e.what() + ")");
  }
  std::vector<std::string> topics;
  std::map<std::string, std::string> types;
  for (const auto& t : backend->Topics()) {
    if (t.type == "sensor_msgs/PointCloud2" || t.type == "sensor_msgs/Imu" || t.type == "sensor_msgs/NavSatFix") {
      topics.push_back(t.name);
      types[t.name] = t.type;
    }
  }
  backend->Start(topics);
  Ros2BagWriter writer(folder, options);
  RawBagMessage m;
  while (backend->Next(&m)) {
    const std::string& type = types[*m.topic];
    // As the reader does (rosbag_reader.cpp, CutShortIsBad): the codec would
    // advance a null pointer over an empty message, and throws its own type
    // for one cut short.
    const std::string at = bag_path + ": " + *m.topic + " at " + std::to_string(m.receive_ns) + " ns: ";
    if (m.size == 0) throw Error(at + "message cut short (0 bytes)");
    try {
      if (type == "sensor_msgs/PointCloud2") {
        const RawPointCloud2 cloud = ParsePointCloud2(m);
        writer.WritePointCloud2(*m.topic, m.receive_ns, cloud, cloud.stamp_ns, cloud.frame_id);
      } else if (type == "sensor_msgs/Imu") {
        writer.WriteImu(*m.topic, m.receive_ns, ParseImu(m), 1.0, "imu");
      } else {
        writer.WriteNavSatFix(*m.topic, m.receive_ns, ParseNavSatFix(m), "gnss");
      }
    } catch (const ros::serialization::StreamOverrunException& e) {
      throw Error(at + "message cut short (" + e.what() + ")");
    }
  }
  writer.Close();
}

}  // namespace forestinv::io
