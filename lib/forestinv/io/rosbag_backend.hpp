#pragma once
// Where the ROS 1 bag reader's serialized messages come from: rosbag_storage's
// index (a bag that was closed properly) or the linear BagScanner (a bag cut
// short, whose index is missing). Both stream in receive-time order and hand
// out bytes only; message types are rosbag_messages.hpp's business. ROS types
// stay inside the .cpp.
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "forestinv/io/bag_scanner.hpp"
#include "forestinv/io/survey_reader.hpp"

namespace forestinv::io {

// One serialized message; the pointers stay valid until the backend's next Next() or Start().
struct RawBagMessage {
  const std::string* topic = nullptr;
  int64_t receive_ns = 0;
  const uint8_t* data = nullptr;
  uint32_t size = 0;
};

class BagBackend {
 public:
  virtual ~BagBackend() = default;
  virtual std::vector<TopicSummary> Topics() = 0;
  virtual std::vector<std::string> Compressions() = 0;
  // (Re)starts a receive-time ordered stream over `topics`.
  virtual void Start(const std::vector<std::string>& topics) = 0;
  virtual bool Next(RawBagMessage* m) = 0;
};

// Through rosbag_storage and the bag's index. Throws Error when the index is
// damaged (IndexProblem) or a message record it points at lies outside its
// chunk (IndexedRecordProblem), both checked before rosbag reads them;
// rosbag::BagException when the index the header points at is not (all) there.
std::unique_ptr<BagBackend> OpenIndexedBagBackend(const std::string& path, const BagFileHead& head);

// Through the linear scanner: every complete record up to the first cut-off one.
class ScannedBagBackend : public BagBackend {
 public:
  explicit ScannedBagBackend(const std::string& path) : scanner_(path) {}
  const BagScanner& scanner() const { return scanner_; }
  std::vector<TopicSummary> Topics() override;
  std::vector<std::string> Compressions() override { return scanner_.chunk_compressions(); }
  void Start(const std::vector<std::string>& topics) override;
  bool Next(RawBagMessage* m) override;

 private:
  BagScanner scanner_;
  std::set<uint32_t> wanted_;
  size_t next_ = 0;
};

}  // namespace forestinv::io
