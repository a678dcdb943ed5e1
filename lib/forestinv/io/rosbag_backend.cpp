#include "forestinv/io/rosbag_backend.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <map>
#include <set>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

namespace ser = ros::serialization;

class IndexedBagBackend : public BagBackend {
 public:
  IndexedBagBackend(const std::string& path, const BagFileHead& head) : path_(path), head_(head) {
    // Before rosbag reads the index: it trusts every length in it (a
    // connection header field past its record read past rosbag's buffer), and
    // it reads as many index entries as a record's count says, past the record
    // (2.3 GB allocated for the garbage header after it: rosbag_reader_fuzz).
    // OpenRosbag has checked the index already, to fall back on the records;
    // a caller that has not (ConvertRosbagToRos2) relies on this.
    const std::string index_problem = IndexProblem(path, head);
    if (!index_problem.empty()) throw Error(path + ": damaged index (" + index_problem + ")");
    const std::string problem = IndexedRecordProblem(path, head);
    if (!problem.empty()) throw Error(path + ": damaged record (" + problem + ")");
    bag_.open(path, rosbag::bagmode::Read);
    for (const BagChunkHead& c : ReadChunkHeads(path, head)) {
      largest_chunk_ = std::max(largest_chunk_, c.uncompressed_size);
    }
  }
  std::vector<TopicSummary> Topics() override {
    std::vector<TopicSummary> topics;
    rosbag::View all(bag_);
    std::set<std::string> seen;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      if (!seen.insert(c->topic).second) continue;
      rosbag::View view(bag_, rosbag::TopicQuery(c->topic));
      TopicSummary t{c->topic, c->datatype, view.size(), 0, 0};
      if (t.message_count > 0) {
        t.first_stamp_ns = int64_t(view.getBeginTime().toNSec());
        t.last_stamp_ns = int64_t(view.getEndTime().toNSec());
      }
      topics.push_back(t);
    }
    return topics;
  }
  std::vector<std::string> Compressions() override { return ReadChunkCompressions(path_, head_); }
  void Start(const std::vector<std::string>& topics) override {
    view_ = std::make_unique<rosbag::View>(bag_, rosbag::TopicQuery(topics));
    it_ = view_->begin();
  }
  bool Next(RawBagMessage* m) override {
    if (!view_ || it_ == view_->end()) return false;
    // A record the index points at may still be damaged; rosbag says so with
    // its own exception type, which becomes an Error naming the bag.
    try {
      const rosbag::MessageInstance& instance = *it_;
      // rosbag allocates what the message record declares, which no message
      // larger than its chunk can honestly declare.
      const uint32_t size = instance.size();
      if (size > largest_chunk_) {
        throw Error(path_ + ": damaged record (declares a message of " + std::to_string(size) +
                    " bytes, larger than any chunk)");
      }
      buffer_.resize(size);
      ser::OStream out(buffer_.data(), uint32_t(buffer_.size()));
      instance.write(out);
      *m = RawBagMessage{&instance.getTopic(), int64_t(instance.getTime().toNSec()), buffer_.data(),
                         uint32_t(buffer_.size())};
      ++it_;
    } catch (const rosbag::BagException& e) {
      throw Error(path_ + ": damaged record (" + e.what() + ")");
    }
    return true;
  }

 private:
  std::string path_;
  BagFileHead head_;
  rosbag::Bag bag_;
  uint32_t largest_chunk_ = 0;  // declared uncompressed bytes
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::vector<uint8_t> buffer_;
};

}  // namespace

std::unique_ptr<BagBackend> OpenIndexedBagBackend(const std::string& path, const BagFileHead& head) {
  return std::make_unique<IndexedBagBackend>(path, head);
}

std::vector<TopicSummary> ScannedBagBackend::Topics() {
  std::vector<TopicSummary> topics;
  std::map<std::string, size_t> index;
  for (const auto& c : scanner_.connections()) {
    if (index.emplace(c.topic, topics.size()).second) topics.push_back({c.topic, c.type, 0, 0, 0});
  }
  for (const auto& e : scanner_.entries()) {
    TopicSummary& t = topics[index[scanner_.FindConnection(e.connection_id)->topic]];
    if (t.message_count++ == 0) t.first_stamp_ns = e.time_ns;
    t.last_stamp_ns = e.time_ns;
  }
  return topics;
}

void ScannedBagBackend::Start(const std::vector<std::string>& topics) {
  wanted_.clear();
  for (const auto& c : scanner_.connections()) {
    for (const auto& t : topics) {
      if (c.topic == t) wanted_.insert(c.id);
    }
  }
  next_ = 0;
}

bool ScannedBagBackend::Next(RawBagMessage* m) {
  const auto& entries = scanner_.entries();
  while (next_ < entries.size() && wanted_.count(entries[next_].connection_id) == 0) ++next_;
  if (next_ >= entries.size()) return false;
  const BagScanner::Entry& e = entries[next_++];
  const auto bytes = scanner_.Read(e);
  *m = RawBagMessage{&scanner_.FindConnection(e.connection_id)->topic, e.time_ns, bytes.first, bytes.second};
  return true;
}

}  // namespace forestinv::io
